#pragma once
// An independent NMEA 2000 field reader for the tests: a generic (offset, length)
// extractor driven by field tables copied by hand from
// /work/shared/reference/nmea2000-frames.md. It shares no code with the production codec
// (different bit extraction: a little-endian byte window instead of a bit loop; its own
// sentinel rules; resolutions written as in the document, as multipliers), so agreement
// between the two is evidence, not tautology.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

namespace usv::n2k::ref {

enum class Kind { kUnsigned, kSigned, kReserved, kSpare };

struct Field {
  const char* name = nullptr;
  unsigned off = 0;
  unsigned len = 0;
  Kind kind = Kind::kUnsigned;
  double resolution = 1.0;  // physical = raw * resolution (1 for plain integers/enums)
};

struct Layout {
  const char* name = nullptr;
  unsigned pgn = 0;
  std::size_t bytes = 0;
  std::vector<Field> fields;
};

// Raw bits of [off, off+len) with off%8 + len <= 64: a little-endian window of the
// bytes that cover the field, shifted and masked.
inline std::uint64_t raw(const std::uint8_t* d, std::size_t n, unsigned off, unsigned len) {
  const std::size_t first = off / 8;
  const std::size_t last = (off + len - 1) / 8;
  std::uint64_t window = 0;
  for (std::size_t b = last + 1; b-- > first;) {
    window = (window * 256u) + (b < n ? d[b] : 0u);
  }
  window >>= (off % 8);
  return len == 64 ? window : window % (std::uint64_t{1} << len);
}

inline std::int64_t as_signed(std::uint64_t v, unsigned len) {
  const std::uint64_t half = std::uint64_t{1} << (len - 1);
  return v >= half ? static_cast<std::int64_t>(v) - static_cast<std::int64_t>(half) -
                         static_cast<std::int64_t>(half)
                   : static_cast<std::int64_t>(v);
}

// "Not available" raw value: top of the raw range (largest positive for signed).
inline std::uint64_t not_available(const Field& f) {
  const std::uint64_t full = f.len == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << f.len) - 1;
  return f.kind == Kind::kSigned ? full >> 1 : full;
}

inline const Field* find(const Layout& l, const std::string& name) {
  for (const auto& f : l.fields) {
    if (name == f.name) return &f;
  }
  return nullptr;
}

// Tables (off:len in bits), transcribed from nmea2000-frames.md; 129283 from canboat's
// pgns database (SID, XTE mode 4 bits, reserved 2, navigation terminated 2, XTE s32
// 0.01 m, reserved 16); 127258 from canboat's pgns database (SID, source 4 bits, reserved
// 4, age of service u16 days, variation s16 1e-4 rad, reserved 16). Proprietary layouts from
// docs/can-interface.md.
inline const std::vector<Layout>& layouts() {
  static const std::vector<Layout> all = {
      {"127250",
       127250,
       8,
       {{"sid", 0, 8, Kind::kUnsigned, 1},
        {"heading", 8, 16, Kind::kUnsigned, 1e-4},
        {"deviation", 24, 16, Kind::kSigned, 1e-4},
        {"variation", 40, 16, Kind::kSigned, 1e-4},
        {"reference", 56, 2, Kind::kUnsigned, 1},
        {"reserved", 58, 6, Kind::kReserved, 1}}},
      {"127251",
       127251,
       8,
       {{"sid", 0, 8, Kind::kUnsigned, 1},
        {"rate", 8, 32, Kind::kSigned, 3.125e-8},
        {"reserved", 40, 24, Kind::kReserved, 1}}},
      {"127258",
       127258,
       8,
       {{"sid", 0, 8, Kind::kUnsigned, 1},
        {"source", 8, 4, Kind::kUnsigned, 1},
        {"reserved1", 12, 4, Kind::kReserved, 1},
        {"age", 16, 16, Kind::kUnsigned, 1},
        {"variation", 32, 16, Kind::kSigned, 1e-4},
        {"reserved2", 48, 16, Kind::kReserved, 1}}},
      {"127245",
       127245,
       8,
       {{"instance", 0, 8, Kind::kUnsigned, 1},
        {"direction", 8, 3, Kind::kUnsigned, 1},
        {"reserved1", 11, 5, Kind::kReserved, 1},
        {"angle_order", 16, 16, Kind::kSigned, 1e-4},
        {"position", 32, 16, Kind::kSigned, 1e-4},
        {"reserved2", 48, 16, Kind::kReserved, 1}}},
      {"129025",
       129025,
       8,
       {{"latitude", 0, 32, Kind::kSigned, 1e-7}, {"longitude", 32, 32, Kind::kSigned, 1e-7}}},
      {"129026",
       129026,
       8,
       {{"sid", 0, 8, Kind::kUnsigned, 1},
        {"reference", 8, 2, Kind::kUnsigned, 1},
        {"reserved1", 10, 6, Kind::kReserved, 1},
        {"cog", 16, 16, Kind::kUnsigned, 1e-4},
        {"sog", 32, 16, Kind::kUnsigned, 0.01},
        {"reserved2", 48, 16, Kind::kReserved, 1}}},
      {"129283",
       129283,
       8,
       {{"sid", 0, 8, Kind::kUnsigned, 1},
        {"mode", 8, 4, Kind::kUnsigned, 1},
        {"reserved1", 12, 2, Kind::kReserved, 1},
        {"terminated", 14, 2, Kind::kUnsigned, 1},
        {"xte", 16, 32, Kind::kSigned, 0.01},
        {"reserved2", 48, 16, Kind::kReserved, 1}}},
      {"126993",
       126993,
       8,
       {{"interval", 0, 16, Kind::kUnsigned, 1},
        {"sequence", 16, 8, Kind::kUnsigned, 1},
        {"can1", 24, 2, Kind::kUnsigned, 1},
        {"can2", 26, 2, Kind::kUnsigned, 1},
        {"equipment", 28, 2, Kind::kUnsigned, 1},
        {"reserved", 30, 34, Kind::kReserved, 1}}},
      {"60928",
       60928,
       8,
       {{"unique", 0, 21, Kind::kUnsigned, 1},
        {"manufacturer", 21, 11, Kind::kUnsigned, 1},
        {"instance_lower", 32, 3, Kind::kUnsigned, 1},
        {"instance_upper", 35, 5, Kind::kUnsigned, 1},
        {"function", 40, 8, Kind::kUnsigned, 1},
        {"spare", 48, 1, Kind::kSpare, 1},
        {"class", 49, 7, Kind::kUnsigned, 1},
        {"system_instance", 56, 4, Kind::kUnsigned, 1},
        {"industry", 60, 3, Kind::kUnsigned, 1},
        {"aac", 63, 1, Kind::kUnsigned, 1}}},
      {"59904", 59904, 3, {{"pgn", 0, 24, Kind::kUnsigned, 1}}},
      {"127237",
       127237,
       21,
       {{"rudder_limit_exceeded", 0, 2, Kind::kUnsigned, 1},
        {"off_heading_exceeded", 2, 2, Kind::kUnsigned, 1},
        {"off_track_exceeded", 4, 2, Kind::kUnsigned, 1},
        {"override", 6, 2, Kind::kUnsigned, 1},
        {"steering_mode", 8, 3, Kind::kUnsigned, 1},
        {"turn_mode", 11, 3, Kind::kUnsigned, 1},
        {"heading_reference", 14, 2, Kind::kUnsigned, 1},
        {"reserved", 16, 5, Kind::kReserved, 1},
        {"rudder_direction", 21, 3, Kind::kUnsigned, 1},
        {"rudder_angle", 24, 16, Kind::kSigned, 1e-4},
        {"heading_to_steer", 40, 16, Kind::kUnsigned, 1e-4},
        {"track", 56, 16, Kind::kUnsigned, 1e-4},
        {"rudder_limit", 72, 16, Kind::kUnsigned, 1e-4},
        {"off_heading_limit", 88, 16, Kind::kUnsigned, 1e-4},
        {"radius", 104, 16, Kind::kSigned, 1},
        {"rate_order", 120, 16, Kind::kSigned, 3.125e-5},
        {"off_track_limit", 136, 16, Kind::kSigned, 1},
        {"vessel_heading", 152, 16, Kind::kUnsigned, 1e-4}}},
      // Proprietary: header then 48 data bits (docs/can-interface.md).
      {"65400",
       65400,
       8,
       {{"manufacturer", 0, 11, Kind::kUnsigned, 1},
        {"reserved", 11, 2, Kind::kReserved, 1},
        {"industry", 13, 3, Kind::kUnsigned, 1},
        {"id", 16, 8, Kind::kUnsigned, 1},
        {"range", 24, 16, Kind::kUnsigned, 0.01},
        {"bearing", 40, 16, Kind::kUnsigned, 1e-4},
        {"radius", 56, 8, Kind::kUnsigned, 0.1}}},
      {"65401",
       65401,
       8,
       {{"manufacturer", 0, 11, Kind::kUnsigned, 1},
        {"reserved", 11, 2, Kind::kReserved, 1},
        {"industry", 13, 3, Kind::kUnsigned, 1},
        {"id", 16, 8, Kind::kUnsigned, 1},
        {"vel_east", 24, 16, Kind::kSigned, 0.01},
        {"vel_north", 40, 16, Kind::kSigned, 0.01},
        {"reserved2", 56, 8, Kind::kReserved, 1}}},
      {"65402",
       65402,
       8,
       {{"manufacturer", 0, 11, Kind::kUnsigned, 1},
        {"reserved", 11, 2, Kind::kReserved, 1},
        {"industry", 13, 3, Kind::kUnsigned, 1},
        {"command", 16, 8, Kind::kUnsigned, 1},
        {"sequence", 24, 8, Kind::kUnsigned, 1},
        {"heading", 32, 16, Kind::kUnsigned, 1e-4},
        {"reserved2", 48, 16, Kind::kReserved, 1}}},
      {"65403",
       65403,
       8,
       {{"manufacturer", 0, 11, Kind::kUnsigned, 1},
        {"reserved", 11, 2, Kind::kReserved, 1},
        {"industry", 13, 3, Kind::kUnsigned, 1},
        {"mode", 16, 4, Kind::kUnsigned, 1},
        {"faults", 20, 12, Kind::kUnsigned, 1},
        {"overruns", 32, 16, Kind::kUnsigned, 1},
        {"worst_us", 48, 16, Kind::kUnsigned, 1}}},
      {"65404",
       65404,
       8,
       {{"manufacturer", 0, 11, Kind::kUnsigned, 1},
        {"reserved", 11, 2, Kind::kReserved, 1},
        {"industry", 13, 3, Kind::kUnsigned, 1},
        {"tick", 16, 32, Kind::kUnsigned, 1},
        {"period", 48, 16, Kind::kUnsigned, 100e-6}}},
  };
  return all;
}

// A field that must exist (a typo in a test's field name aborts loudly).
inline const Field& get(const Layout& l, const std::string& name) {
  const Field* f = find(l, name);
  if (f == nullptr) std::abort();
  return *f;
}

inline const Layout& layout(unsigned pgn) {
  for (const auto& l : layouts()) {
    if (l.pgn == pgn) return l;
  }
  static const Layout none{"none", 0, 0, {}};
  return none;
}

// Field value as the document defines it: raw (unsigned or sign-extended).
inline std::int64_t field(const Layout& l, const std::uint8_t* d, std::size_t n,
                          const std::string& name) {
  const Field* f = find(l, name);
  if (f == nullptr) return INT64_MIN;
  const std::uint64_t v = raw(d, n, f->off, f->len);
  return f->kind == Kind::kSigned ? as_signed(v, f->len) : static_cast<std::int64_t>(v);
}

inline std::int64_t field(const Field& f, const std::uint8_t* d, std::size_t n) {
  const std::uint64_t v = raw(d, n, f.off, f.len);
  return f.kind == Kind::kSigned ? as_signed(v, f.len) : static_cast<std::int64_t>(v);
}

// True when every reserved field is all ones and every spare field all zeros.
inline bool reserved_ok(const Layout& l, const std::uint8_t* d, std::size_t n) {
  for (const auto& f : l.fields) {
    const std::uint64_t v = raw(d, n, f.off, f.len);
    if (f.kind == Kind::kReserved && v != not_available(f)) return false;
    if (f.kind == Kind::kSpare && v != 0) return false;
  }
  return true;
}

}  // namespace usv::n2k::ref

namespace usv::n2k::ref {
// Test-side injection of a raw value into a field (for sentinel / corruption tests).
inline void put(std::uint8_t* d, const Field& f, std::uint64_t v) {
  for (unsigned i = 0; i < f.len; ++i) {
    const unsigned bit = f.off + i;
    const auto m = static_cast<std::uint8_t>(1u << (bit % 8));
    d[bit / 8] = static_cast<std::uint8_t>(((v >> i) & 1u) ? (d[bit / 8] | m) : (d[bit / 8] & ~m));
  }
}
}  // namespace usv::n2k::ref
