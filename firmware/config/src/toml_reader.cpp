// toml++ is used header-only with TOML_EXCEPTIONS=0 (usv_tomlpp), so parse errors come
// back in a toml::parse_result instead of an exception: the firmware path has none.
#include "toml_reader.hpp"

#include <cmath>
#include <cstdio>

namespace usv::fw::detail {

std::string number_text(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string range_text(const Range& r) {
  std::string s;
  if (r.lo_open && r.hi_open) {
    s = "greater than " + number_text(r.lo) + " and less than " + number_text(r.hi);
  } else if (r.lo_open) {
    s = "greater than " + number_text(r.lo) + " and at most " + number_text(r.hi);
  } else if (r.hi_open) {
    s = "at least " + number_text(r.lo) + " and less than " + number_text(r.hi);
  } else {
    s = "from " + number_text(r.lo) + " to " + number_text(r.hi);
  }
  if (r.unit != nullptr && r.unit[0] != '\0') {
    s += ' ';
    s += r.unit;
  }
  return s;
}

const char* type_name(const toml::node& n) noexcept {
  switch (n.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

std::string join_key(std::string_view prefix, std::string_view key) {
  std::string s(prefix);
  if (!s.empty() && !key.empty() && key.front() != '[') s += '.';
  s += key;
  return s;
}

std::uint32_t Reader::line_of(const toml::node* n) const noexcept {
  return n == nullptr ? 0u : n->source().begin.line;
}

ConfigStatus Reader::fail_at(ConfigStatus status, std::string_view key, std::uint32_t line,
                             const std::string& what) {
  if (err_.status != ConfigStatus::kOk) return status;
  err_.status = status;
  err_.file = std::string(file_);
  err_.key = std::string(key);
  err_.line = line;
  std::string m = err_.file;
  if (line != 0) m += ":" + std::to_string(line);
  m += ": ";
  if (!key.empty()) m += std::string(key) + ": ";
  m += what;
  err_.message = m;
  return status;
}

ConfigStatus Reader::fail(ConfigStatus status, std::string_view key, const toml::node* where,
                          const std::string& what) {
  return fail_at(status, key, line_of(where), what);
}

ConfigStatus Reader::parse_text(std::string_view text, toml::table& out) {
  toml::parse_result res = toml::parse(text, file_);
  if (!res) {
    const toml::parse_error& e = res.error();
    return fail_at(ConfigStatus::kParseError, "", e.source().begin.line,
                   "not valid TOML: " + std::string(e.description()));
  }
  out = std::move(res).table();
  return ConfigStatus::kOk;
}

ConfigStatus Reader::parse_file(const std::string& path, InputKind kind, toml::table& out) {
  std::string text;
  std::string why;
  if (read_bounded_file(path, kind, text, why) != FileReadStatus::kOk) {
    if (err_.status != ConfigStatus::kOk) return ConfigStatus::kFileNotFound;
    err_.status = ConfigStatus::kFileNotFound;
    err_.file = std::string(file_);
    err_.key.clear();
    err_.line = 0;
    err_.message = why;  // names the file already
    return err_.status;
  }
  return parse_text(text, out);
}

ConfigStatus Reader::check_keys(const toml::table& t, std::string_view prefix,
                                std::initializer_list<std::string_view> allowed) {
  for (auto&& [k, v] : t) {
    bool ok = false;
    for (std::string_view a : allowed) ok = ok || (k.str() == a);
    if (ok) continue;
    std::string list;
    for (std::string_view a : allowed) {
      if (!list.empty()) list += ", ";
      list += a;
    }
    const std::uint32_t line = k.source().begin.line != 0 ? k.source().begin.line : line_of(&v);
    return fail_at(ConfigStatus::kUnknownKey, join_key(prefix, k.str()), line,
                   "unknown key (accepted " +
                       std::string(prefix.empty() ? "at top level" : "here") + ": " + list + ")");
  }
  return ConfigStatus::kOk;
}

ConfigStatus Reader::table(const toml::table& parent, std::string_view prefix,
                           std::string_view name, bool required, const toml::table*& out) {
  out = nullptr;
  const toml::node* n = parent.get(name);
  const std::string key = join_key(prefix, name);
  if (n == nullptr) {
    if (!required) return ConfigStatus::kOk;
    return fail(ConfigStatus::kMissingKey, key, &parent, "missing required table [" + key + "]");
  }
  out = n->as_table();
  if (out == nullptr) {
    return fail(ConfigStatus::kWrongType, key, n,
                std::string("wrong type: expected a table, got ") + type_name(*n));
  }
  return ConfigStatus::kOk;
}

ConfigStatus Reader::number_node(const toml::node& n, std::string_view key, const Range& r,
                                 double& out) {
  double v = 0.0;
  if (const auto* i = n.as_integer()) {
    v = static_cast<double>(i->get());
  } else if (const auto* f = n.as_floating_point()) {
    v = f->get();
  } else {
    return fail(
        ConfigStatus::kWrongType, key, &n,
        std::string("wrong type: expected a number ") + range_text(r) + ", got " + type_name(n));
  }
  if (!std::isfinite(v)) {
    return fail(ConfigStatus::kNotFinite, key, &n,
                "not a finite number: " + number_text(v) + " (accepted: " + range_text(r) + ")");
  }
  const bool below = r.lo_open ? !(v > r.lo) : !(v >= r.lo);
  const bool above = r.hi_open ? !(v < r.hi) : !(v <= r.hi);
  if (below || above) {
    return fail(ConfigStatus::kOutOfRange, key, &n,
                "out of range: " + number_text(v) + " (accepted: " + range_text(r) + ")");
  }
  out = v;
  return ConfigStatus::kOk;
}

ConfigStatus Reader::number(const toml::table* t, std::string_view prefix, std::string_view key,
                            const Range& r, bool required, double& out) {
  const std::string k = join_key(prefix, key);
  const toml::node* n = t == nullptr ? nullptr : t->get(key);
  if (n == nullptr) {
    if (!required) return ConfigStatus::kOk;
    return fail(ConfigStatus::kMissingKey, k, t,
                "missing required key (a number " + range_text(r) + ")");
  }
  return number_node(*n, k, r, out);
}

ConfigStatus Reader::integer(const toml::table* t, std::string_view prefix, std::string_view key,
                             std::int64_t lo, std::int64_t hi, bool required, std::int64_t& out) {
  const std::string k = join_key(prefix, key);
  const std::string accepted =
      "an integer from " + std::to_string(lo) + " to " + std::to_string(hi);
  const toml::node* n = t == nullptr ? nullptr : t->get(key);
  if (n == nullptr) {
    if (!required) return ConfigStatus::kOk;
    return fail(ConfigStatus::kMissingKey, k, t, "missing required key (" + accepted + ")");
  }
  const auto* i = n->as_integer();
  if (i == nullptr) {
    return fail(ConfigStatus::kWrongType, k, n,
                "wrong type: expected " + accepted + ", got " + type_name(*n));
  }
  const std::int64_t v = i->get();
  if (v < lo || v > hi) {
    return fail(ConfigStatus::kOutOfRange, k, n,
                "out of range: " + std::to_string(v) + " (accepted: " + accepted + ")");
  }
  out = v;
  return ConfigStatus::kOk;
}

ConfigStatus Reader::boolean(const toml::table* t, std::string_view prefix, std::string_view key,
                             bool required, bool& out) {
  const std::string k = join_key(prefix, key);
  const toml::node* n = t == nullptr ? nullptr : t->get(key);
  if (n == nullptr) {
    if (!required) return ConfigStatus::kOk;
    return fail(ConfigStatus::kMissingKey, k, t, "missing required key (true or false)");
  }
  const auto* b = n->as_boolean();
  if (b == nullptr) {
    return fail(ConfigStatus::kWrongType, k, n,
                std::string("wrong type: expected true or false, got ") + type_name(*n));
  }
  out = b->get();
  return ConfigStatus::kOk;
}

ConfigStatus Reader::string(const toml::table* t, std::string_view prefix, std::string_view key,
                            std::size_t min_len, std::size_t max_len, bool required,
                            std::string& out) {
  const std::string k = join_key(prefix, key);
  const std::string accepted =
      "a string of " + std::to_string(min_len) + " to " + std::to_string(max_len) + " bytes";
  const toml::node* n = t == nullptr ? nullptr : t->get(key);
  if (n == nullptr) {
    if (!required) return ConfigStatus::kOk;
    return fail(ConfigStatus::kMissingKey, k, t, "missing required key (" + accepted + ")");
  }
  const auto* s = n->as_string();
  if (s == nullptr) {
    return fail(ConfigStatus::kWrongType, k, n,
                "wrong type: expected " + accepted + ", got " + type_name(*n));
  }
  const std::string& v = s->get();
  if (v.size() < min_len || v.size() > max_len || v.find('\0') != std::string::npos) {
    return fail(v.size() > max_len ? ConfigStatus::kTooLong : ConfigStatus::kOutOfRange, k, n,
                "bad length: " + std::to_string(v.size()) + " bytes (accepted: " + accepted + ")");
  }
  out = v;
  return ConfigStatus::kOk;
}

ConfigStatus Reader::word(const toml::table* t, std::string_view prefix, std::string_view key,
                          std::initializer_list<std::string_view> words, bool required,
                          std::size_t& out) {
  std::string list;
  for (std::string_view w : words) {
    if (!list.empty()) list += ", ";
    list += "\"" + std::string(w) + "\"";
  }
  const std::string k = join_key(prefix, key);
  const toml::node* n = t == nullptr ? nullptr : t->get(key);
  if (n == nullptr) {
    if (!required) return ConfigStatus::kOk;
    return fail(ConfigStatus::kMissingKey, k, t, "missing required key (one of " + list + ")");
  }
  const auto* s = n->as_string();
  if (s == nullptr) {
    return fail(ConfigStatus::kWrongType, k, n,
                "wrong type: expected one of " + list + ", got " + type_name(*n));
  }
  std::size_t idx = 0;
  for (std::string_view w : words) {
    if (s->get() == w) {
      out = idx;
      return ConfigStatus::kOk;
    }
    ++idx;
  }
  return fail(ConfigStatus::kUnknownValue, k, n,
              "unknown value \"" + s->get() + "\" (accepted: " + list + ")");
}

}  // namespace usv::fw::detail
