#include "usv/sim/ais_transponder.hpp"

#include <cmath>
#include <cstring>

#include "usv/control/angles.hpp"
#include "usv/n2k/ais.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/messages.hpp"

namespace usv::sim {

namespace {

// Little-endian bit writer over a payload, as NMEA 2000 fields are laid out (bit 0 = the
// least significant bit of byte 0).
class Bits {
 public:
  Bits(std::uint8_t* d, std::size_t len) : d_(d), len_(len) { std::memset(d_, 0, len_); }
  void put(unsigned off, unsigned n, std::uint64_t v) noexcept {
    for (unsigned i = 0; i < n; ++i) {
      const unsigned b = off + i;
      if (b / 8u >= len_) return;
      const auto mask = static_cast<std::uint8_t>(1u << (b % 8u));
      if ((v >> i) & 1u) {
        d_[b / 8u] = static_cast<std::uint8_t>(d_[b / 8u] | mask);
      } else {
        d_[b / 8u] = static_cast<std::uint8_t>(d_[b / 8u] & ~mask);
      }
    }
  }
  void ones(unsigned off, unsigned n) noexcept { put(off, n, ~std::uint64_t{0}); }
  // Fixed-length text, padded with spaces (canboat and the firmware strip them).
  void text(unsigned byte_off, std::size_t field, const std::string& s) noexcept {
    for (std::size_t i = 0; i < field && byte_off + i < len_; ++i) {
      d_[byte_off + i] = static_cast<std::uint8_t>(i < s.size() ? s[i] : ' ');
    }
  }

 private:
  std::uint8_t* d_;
  std::size_t len_;
};

constexpr std::uint32_t kNotAvailable32 = 0xFFFFFFFFu;
constexpr std::uint8_t kMsgClassA = 1;    // scheduled class A position report
constexpr std::uint8_t kMsgStaticA = 5;   // static and voyage related data
constexpr std::uint8_t kMsgClassB = 18;   // standard class B position report
constexpr std::uint8_t kMsgStaticB = 24;  // static data report
constexpr std::uint8_t kGnssGps = 1;
// Ship types (M.1371 table 53): what the simulated vessels are, for the display only.
constexpr std::uint8_t kShipTypeCargo = 70;
constexpr std::uint8_t kShipTypePleasure = 37;

bool mmsi_ok(std::uint32_t m) noexcept { return m > 0 && m <= n2k::kMaxMmsi; }

std::uint64_t raw_angle(double rad) noexcept {
  const double w = control::wrap_two_pi(rad);
  auto r = static_cast<std::int64_t>(std::llround(w * 1e4));
  if (r >= 62832) r = 0;  // 2*pi rounds up to 62832 = "not available" for COG
  return static_cast<std::uint64_t>(r);
}

std::uint64_t raw_u16(double v, double scale) noexcept {
  const double r = std::round(v * scale);
  if (!(r >= 0.0) || r > 65532.0) return 0xFFFF;  // not available
  return static_cast<std::uint64_t>(r);
}

// The fields of 129038 and 129039 up to the heading (bits 0..183).
bool position_common(Bits& b, std::uint8_t msg, const AisPositionFix& p) noexcept {
  if (!mmsi_ok(p.mmsi) || !std::isfinite(p.latitude_deg) || !std::isfinite(p.longitude_deg) ||
      std::fabs(p.latitude_deg) > 90.0 || std::fabs(p.longitude_deg) > 180.0 ||
      !std::isfinite(p.cog_rad) || !std::isfinite(p.sog_mps) || !std::isfinite(p.heading_rad)) {
    return false;
  }
  b.put(0, 6, msg);
  b.put(6, 2, 0);  // not repeated
  b.put(8, 32, p.mmsi);
  b.put(40, 32,
        static_cast<std::uint64_t>(static_cast<std::uint32_t>(
            static_cast<std::int32_t>(std::llround(p.longitude_deg * 1e7)))));
  b.put(72, 32,
        static_cast<std::uint64_t>(static_cast<std::uint32_t>(
            static_cast<std::int32_t>(std::llround(p.latitude_deg * 1e7)))));
  b.put(104, 1, 1);  // position accuracy high (a simulated fix is exact)
  b.put(105, 1, 0);  // RAIM not in use
  b.put(106, 6, p.utc_second > 60 ? 60 : p.utc_second);
  b.put(112, 16, raw_angle(p.cog_rad));
  b.put(128, 16, raw_u16(p.sog_mps, 100.0));
  b.put(144, 19, 0);  // communication state
  b.put(163, 5, 0);   // received on channel A
  b.put(168, 16, raw_angle(p.heading_rad));
  return true;
}

std::uint64_t nav_code(TrafficNavStatus s) noexcept {
  switch (s) {
    case TrafficNavStatus::kUnderWay:
      return 0;  // under way using engine
    case TrafficNavStatus::kAtAnchor:
      return 1;
    case TrafficNavStatus::kMoored:
      return 5;
  }
  return 15;
}

// Length and beam with the reference point (the reported position) at the hull's centre.
bool dimensions(Bits& b, unsigned off, const TrafficSpec& v) noexcept {
  const std::uint64_t l = raw_u16(v.length_m, 10.0);
  const std::uint64_t w = raw_u16(v.beam_m, 10.0);
  if (l == 0xFFFF || w == 0xFFFF) return false;
  b.put(off, 16, l);
  b.put(off + 16, 16, w);
  b.put(off + 32, 16, raw_u16(0.5 * v.beam_m, 10.0));
  b.put(off + 48, 16, raw_u16(0.5 * v.length_m, 10.0));
  return true;
}

}  // namespace

std::size_t encode_class_a_position(const AisPositionFix& p,
                                    std::array<std::uint8_t, 32>& out) noexcept {
  Bits b(out.data(), kAisClassAPositionLen);
  if (!position_common(b, kMsgClassA, p)) return 0;
  b.put(184, 16, 0);  // rate of turn: 0 (the legs change course at once)
  b.put(200, 4, nav_code(p.nav_status));
  b.put(204, 2, 0);     // special manoeuvre: not available
  b.ones(206, 2);       // reserved
  b.put(208, 3, 0);     // spare
  b.ones(211, 5);       // reserved
  b.put(216, 8, 0xFF);  // sequence ID: not available
  return kAisClassAPositionLen;
}

std::size_t encode_class_b_position(const AisPositionFix& p,
                                    std::array<std::uint8_t, 32>& out) noexcept {
  Bits b(out.data(), kAisClassBPositionLen);
  if (!position_common(b, kMsgClassB, p)) return 0;
  b.put(184, 8, 0);  // regional application
  b.put(192, 2, 0);
  b.put(194, 1, 1);     // unit type: CS
  b.put(195, 1, 0);     // no integrated display
  b.put(196, 1, 0);     // no DSC
  b.put(197, 1, 1);     // the whole marine band
  b.put(198, 1, 0);     // does not handle message 22
  b.put(199, 1, 0);     // autonomous mode
  b.put(200, 1, 1);     // communication state: ITDMA (a CS unit)
  b.ones(201, 7);       // reserved
  b.put(208, 8, 0xFF);  // sequence ID: not available
  return kAisClassBPositionLen;
}

std::size_t encode_class_a_static(const TrafficSpec& v,
                                  std::array<std::uint8_t, 80>& out) noexcept {
  Bits b(out.data(), kAisClassAStaticLen);
  if (!mmsi_ok(v.mmsi) || v.name.size() > n2k::kAisNameLen) return 0;
  b.put(0, 6, kMsgStaticA);
  b.put(6, 2, 0);
  b.put(8, 32, v.mmsi);
  b.put(40, 32, kNotAvailable32);  // no IMO number
  b.text(9, n2k::kAisCallsignLen, "");
  b.text(16, n2k::kAisNameLen, v.name);
  b.put(288, 8, kShipTypeCargo);
  if (!dimensions(b, 296, v)) return 0;
  b.put(360, 16, 0xFFFF);  // ETA date: not available
  b.put(376, 32, kNotAvailable32);
  b.put(408, 16, 0xFFFF);  // draught: not available
  b.text(53, n2k::kAisNameLen, "");
  b.put(584, 2, 2);  // ITU-R M.1371-5
  b.put(586, 4, kGnssGps);
  b.put(590, 1, 0);  // DTE available
  b.ones(591, 1);
  b.put(592, 5, 0);  // received on channel A
  b.ones(597, 3);
  b.put(600, 8, 0xFF);
  return kAisClassAStaticLen;
}

std::size_t encode_class_b_static_a(const TrafficSpec& v,
                                    std::array<std::uint8_t, 32>& out) noexcept {
  Bits b(out.data(), kAisClassBStaticALen);
  if (!mmsi_ok(v.mmsi) || v.name.size() > n2k::kAisNameLen) return 0;
  b.put(0, 6, kMsgStaticB);
  b.put(6, 2, 0);
  b.put(8, 32, v.mmsi);
  b.text(5, n2k::kAisNameLen, v.name);
  b.put(200, 5, 0);
  b.ones(205, 3);
  b.put(208, 8, 0xFF);
  return kAisClassBStaticALen;
}

std::size_t encode_class_b_static_b(const TrafficSpec& v,
                                    std::array<std::uint8_t, 40>& out) noexcept {
  Bits b(out.data(), kAisClassBStaticBLen);
  if (!mmsi_ok(v.mmsi)) return 0;
  b.put(0, 6, kMsgStaticB);
  b.put(6, 2, 0);
  b.put(8, 32, v.mmsi);
  b.put(40, 8, kShipTypePleasure);
  b.text(6, n2k::kAisCallsignLen, "USVSIM");  // vendor ID
  b.text(13, n2k::kAisCallsignLen, "");
  if (!dimensions(b, 160, v)) return 0;
  b.put(224, 32, kNotAvailable32);  // no mothership
  b.ones(256, 2);
  b.put(258, 2, 0);
  b.put(260, 4, kGnssGps);
  b.put(264, 5, 0);
  b.ones(269, 3);
  b.put(272, 8, 0xFF);
  return kAisClassBStaticBLen;
}

AisTransponder::AisTransponder(const std::vector<TrafficSpec>& traffic, const RouteSpec& route,
                               std::uint8_t address, std::uint16_t mfr)
    : address_(address), mfr_(mfr) {
  for (const TrafficSpec& t : traffic) {
    if (t.ais) vessels_.push_back(Vessel{t, 0, 0, ~std::uint64_t{0}});
  }
  // NOLINTNEXTLINE(cppcoreguidelines-prefer-member-initializer)
  datum_ok_ = control::make_datum(control::deg_to_rad(route.datum_lat_deg),
                                  control::deg_to_rad(route.datum_lon_deg), 0.0,
                                  datum_) == control::GeodesyStatus::kOk;
}

std::uint64_t AisTransponder::name() const noexcept {
  n2k::AddressClaim c;
  c.unique_number = 0x5100u + address_;
  c.manufacturer_code = mfr_;
  c.device_function = 195;  // Automatic Identification System (AIS)
  c.device_class = 60;      // Navigation
  c.industry_group = 4;
  c.arbitrary_address_capable = false;
  return n2k::name_of(c);
}

bool AisTransponder::claim(hal::CanFrame& f) noexcept {
  if (n2k::encode(n2k::address_claim_of(name()), address_, n2k::kGlobalAddress, f) !=
      n2k::EncodeStatus::kOk) {
    ++encode_failures;
    return false;
  }
  return true;
}

std::size_t AisTransponder::send(Vessel& v, Kind k, std::uint64_t t_us, std::uint64_t due_us,
                                 std::array<hal::CanFrame, kAisMaxFramesPerStep>& out) noexcept {
  const double t_s = static_cast<double>(t_us) * 1e-6;
  const bool class_a = v.spec.ais_class == AisClassSpec::kA;
  std::array<std::uint8_t, 80> buf{};
  std::size_t len = 0;
  n2k::Pgn pgn = 0;
  std::uint8_t prio = 6;
  std::uint8_t seq = 0;
  const TrafficState s = traffic_state(v.spec, t_s);
  if (k == Kind::kPosition) {
    bool turning = false;
    double prev_course = v.spec.course_rad;
    for (const TrafficLeg& leg : v.spec.legs) {
      if (leg.t_s > t_s) break;
      turning = t_s - leg.t_s < kAisTurningWindow_s && leg.course_rad != prev_course;
      prev_course = leg.course_rad;
    }
    v.next_position_us =
        t_us + static_cast<std::uint64_t>(
                   std::llround(1e6 * ais_position_interval_s(v.spec.ais_class, v.spec.nav_status,
                                                              s.speed_mps, turning)));
    control::GeodeticPoint g;
    if (!datum_ok_ ||
        control::local_to_geodetic(datum_, s.x_m, s.y_m, g) != control::GeodesyStatus::kOk) {
      ++encode_failures;
      return 0;
    }
    AisPositionFix p;
    p.mmsi = v.spec.mmsi;
    p.latitude_deg = control::rad_to_deg(g.lat_rad);
    p.longitude_deg = control::rad_to_deg(g.lon_rad);
    p.cog_rad = s.course_rad;
    p.sog_mps = s.speed_mps;
    p.heading_rad = s.course_rad;
    p.utc_second = static_cast<std::uint8_t>((t_us / 1000000u) % 60u);
    p.nav_status = v.spec.nav_status;
    std::array<std::uint8_t, 32> pb{};
    len = class_a ? encode_class_a_position(p, pb) : encode_class_b_position(p, pb);
    std::memcpy(buf.data(), pb.data(), len);
    pgn = class_a ? n2k::pgn::kAisClassAPosition : n2k::pgn::kAisClassBPosition;
    prio = 4;
    seq = class_a ? seq_a_pos_.take() : seq_b_pos_.take();
  } else if (k == Kind::kStatic) {
    v.next_static_us = t_us + static_cast<std::uint64_t>(std::llround(1e6 * kAisStaticInterval_s));
    if (class_a) {
      len = encode_class_a_static(v.spec, buf);
      pgn = n2k::pgn::kAisClassAStatic;
      seq = seq_a_static_.take();
    } else {
      std::array<std::uint8_t, 32> pb{};
      len = encode_class_b_static_a(v.spec, pb);
      std::memcpy(buf.data(), pb.data(), len);
      pgn = n2k::pgn::kAisClassBStaticA;
      seq = seq_b_static_a_.take();
      v.next_static_b_us = due_us;  // part B in the next slot, before anything due later
    }
  } else {
    v.next_static_b_us = ~std::uint64_t{0};
    std::array<std::uint8_t, 40> pb{};
    len = encode_class_b_static_b(v.spec, pb);
    std::memcpy(buf.data(), pb.data(), len);
    pgn = n2k::pgn::kAisClassBStaticB;
    seq = seq_b_static_b_.take();
  }
  if (len == 0) {
    ++encode_failures;
    return 0;
  }
  std::size_t n = 0;
  if (n2k::split_fast_packet(pgn, prio, address_, n2k::kGlobalAddress, seq, buf.data(), len,
                             out.data(), out.size(), n) != n2k::EncodeStatus::kOk) {
    ++encode_failures;
    return 0;
  }
  ++messages_sent;
  return n;
}

std::size_t AisTransponder::due(std::uint64_t t_us,
                                std::array<hal::CanFrame, kAisMaxFramesPerStep>& out) noexcept {
  // The earliest-due message; ties go to the first vessel, static data before position
  // (a display shows the name with the first position).
  Vessel* best = nullptr;
  Kind best_kind = Kind::kPosition;
  std::uint64_t best_t = ~std::uint64_t{0};
  for (Vessel& v : vessels_) {
    const std::pair<std::uint64_t, Kind> cand[] = {{v.next_static_us, Kind::kStatic},
                                                   {v.next_static_b_us, Kind::kStaticB},
                                                   {v.next_position_us, Kind::kPosition}};
    for (const auto& [when, kind] : cand) {
      if (when <= t_us && when < best_t) {
        best = &v;
        best_kind = kind;
        best_t = when;
      }
    }
  }
  if (best == nullptr) return 0;
  return send(*best, best_kind, t_us, best_t, out);
}

}  // namespace usv::sim
