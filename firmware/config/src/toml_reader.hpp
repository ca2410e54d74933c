#pragma once
// Private: typed, range-checked access to a toml++ tree that turns every problem into one
// ConfigError naming file, dotted key, line and the accepted range. Start-up only
// (allocates strings for messages).
// toml++ 3.3 checks a precondition of parse_key() with an assert that malformed table
// headers violate ("[\nx]", "[[[1]]]", "[[="; upstream marzer/tomlplusplus PR #301): a
// Debug build aborts on such a file instead of returning the parse error the library
// produces next. A config file must never abort the autopilot, so the library's internal
// asserts are compiled out here, as in every NDEBUG build (tests cover these inputs).
#ifndef TOML_ASSERT
#define TOML_ASSERT(expr) static_assert(true)
#endif
#include <toml++/toml.h>

#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>

#include "usv/control/angles.hpp"
#include "usv/fw/bounded_file.hpp"
#include "usv/fw/config_error.hpp"

// Returns the status of `expr` from the enclosing function unless it is kOk: the loaders
// stop at the first problem so the message is about the first thing a reader meets.
#define USV_TRY(expr)                                     \
  do {                                                    \
    const ConfigStatus usv_try_s = (expr);                \
    if (usv_try_s != ConfigStatus::kOk) return usv_try_s; \
  } while (false)

namespace usv::fw::detail {

// Degrees to radians as one factor, for the loaders that also divide by it (a file's
// figure back from its radian default); the same value as control::deg_to_rad(1.0).
inline constexpr double kDegToRad = control::deg_to_rad(1.0);

// The node at `key` of table `t`, nullptr when the table (an absent optional one) or the key
// is missing: where a message points when the key's value is wrong.
[[nodiscard]] inline const toml::node* get(const toml::table* t, std::string_view key) {
  return t == nullptr ? nullptr : t->get(key);
}

// A closed or half-open interval of accepted numbers and its unit for messages.
struct Range {
  double lo = 0;
  double hi = 0;
  const char* unit = "";  // "" when dimensionless
  bool lo_open = false;
  bool hi_open = false;
};

// "from 0.01 to 10 1/s", "greater than 0 and at most 45 deg", ...
[[nodiscard]] std::string range_text(const Range& r);
[[nodiscard]] std::string number_text(double v);
[[nodiscard]] const char* type_name(const toml::node& n) noexcept;
[[nodiscard]] std::string join_key(std::string_view prefix, std::string_view key);

class Reader {
 public:
  Reader(std::string_view file, ConfigError& err) : file_(file), err_(err) {}

  // Records the first failure (later ones are ignored so the message is about the first
  // problem) and returns its status.
  ConfigStatus fail(ConfigStatus status, std::string_view key, const toml::node* where,
                    const std::string& what);
  ConfigStatus fail_at(ConfigStatus status, std::string_view key, std::uint32_t line,
                       const std::string& what);

  // Reads the whole file through read_bounded_file (kFileNotFound when it cannot: missing,
  // unreadable, not a regular file or over the kind's size limit), then parses it.
  ConfigStatus parse_file(const std::string& path, InputKind kind, toml::table& out);
  ConfigStatus parse_text(std::string_view text, toml::table& out);

  // Every key of `t` must be in `allowed`; `prefix` is t's dotted path ("" = root).
  ConfigStatus check_keys(const toml::table& t, std::string_view prefix,
                          std::initializer_list<std::string_view> allowed);

  // Sub-table `name` of `parent` (nullptr when absent and optional).
  ConfigStatus table(const toml::table& parent, std::string_view prefix, std::string_view name,
                     bool required, const toml::table*& out);

  // Absent optional key: `out` untouched, kOk. Integers are accepted for numbers.
  ConfigStatus number(const toml::table* t, std::string_view prefix, std::string_view key,
                      const Range& range, bool required, double& out);
  // An integer in [lo, hi]; a float (even 60.0) is a wrong type.
  ConfigStatus integer(const toml::table* t, std::string_view prefix, std::string_view key,
                       std::int64_t lo, std::int64_t hi, bool required, std::int64_t& out);
  ConfigStatus boolean(const toml::table* t, std::string_view prefix, std::string_view key,
                       bool required, bool& out);
  // A string of at most max_len bytes (min_len 1 rejects the empty string).
  ConfigStatus string(const toml::table* t, std::string_view prefix, std::string_view key,
                      std::size_t min_len, std::size_t max_len, bool required, std::string& out);
  // One of `words`; out = its index.
  ConfigStatus word(const toml::table* t, std::string_view prefix, std::string_view key,
                    std::initializer_list<std::string_view> words, bool required, std::size_t& out);

  // Checks a number already taken out of an array element.
  ConfigStatus number_node(const toml::node& n, std::string_view key, const Range& range,
                           double& out);

  [[nodiscard]] std::uint32_t line_of(const toml::node* n) const noexcept;
  [[nodiscard]] std::string_view file() const noexcept { return file_; }

 private:
  std::string_view file_;
  ConfigError& err_;
};

}  // namespace usv::fw::detail
