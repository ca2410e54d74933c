#pragma once
// Errors of the board and mission file loaders. A loader returns a ConfigStatus and
// fills a ConfigError whose message names the file, the key (dotted path, e.g.
// `controller.Np`), the line when toml++ knows it, what was wrong and what is accepted.
// Loading runs once at start-up, before the loop, so these may allocate.
#include <cstdint>
#include <string>

namespace usv::fw {

enum class ConfigStatus : std::uint8_t {
  kOk = 0,
  kFileNotFound,  // cannot be read: missing, unreadable, not a regular file, too large
  kParseError,    // not valid TOML
  kMissingKey,    // a required key is absent
  kWrongType,     // e.g. a string where a number is expected
  kOutOfRange,    // a number outside its accepted range
  kNotFinite,     // nan or inf
  kUnknownKey,    // a key or table the schema does not have
  kUnknownValue,  // an enum string that is not one of the accepted words
  kDuplicate,     // e.g. the same source address listed twice
  kInconsistent,  // values valid one by one but not together (Nc > Np, waypoints too close)
  kTooMany,       // more elements than the fixed-size storage holds
  kTooLong,       // a string longer than its fixed-size storage
};

// Short stable name of a status ("out of range", ...). O(1), cannot fail.
[[nodiscard]] const char* to_string(ConfigStatus s) noexcept;

struct ConfigError {
  ConfigStatus status = ConfigStatus::kOk;
  std::string file;        // path (or the source name given to a *_from_string loader)
  std::string key;         // dotted path of the offending key, empty for file-level errors
  std::uint32_t line = 0;  // 1-based; 0 when unknown
  // The complete human-readable message, e.g.
  // `board.toml:14: vessel.K: out of range: 0 (accepted: 0.01 to 10, 1/s)`.
  std::string message;
};

}  // namespace usv::fw
