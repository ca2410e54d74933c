// Golden frames: frames checked once with canboat's analyzer (an independent decoder)
// decode to exactly the listed values and encode back to exactly the listed bytes.
// The additional golden frames (129283, 126993, 60928, 59904, 127237) were written by
// hand from the field tables; each is first checked against the independent reference
// reader (reference_decoder.hpp), then against the production codec.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "reference_decoder.hpp"
#include "test_util.hpp"
#include "usv/n2k/fast_packet.hpp"
#include "usv/n2k/messages.hpp"

namespace usv::n2k {
namespace {
using test::bytes_of;
using test::frame_from;

struct Golden {
  std::string text;  // id#data
  std::function<void(const hal::CanFrame&)> check_decode;
  std::function<hal::CanFrame()> encode_values;
};

hal::CanFrame must(EncodeStatus s, const hal::CanFrame& f) {
  EXPECT_EQ(s, EncodeStatus::kOk) << to_string(s);
  return f;
}

const std::vector<Golden>& goldens() {
  static const std::vector<Golden> all = {
      {"09F11223#01AE1EFF7FFF7FFD",
       [](const hal::CanFrame& f) {
         VesselHeading m;
         DecodeDiagnostics d;
         ASSERT_EQ(decode(f, m, d), DecodeStatus::kOk);
         EXPECT_EQ(m.sid, 1);
         EXPECT_EQ(m.heading_rad, 0.7854);
         EXPECT_FALSE(m.deviation_rad.has_value());
         EXPECT_FALSE(m.variation_rad.has_value());
         EXPECT_EQ(m.reference, DirectionReference::kMagnetic);
       },
       [] {
         VesselHeading m{1, 0.7854, std::nullopt, std::nullopt, DirectionReference::kMagnetic};
         hal::CanFrame f;
         return must(encode(m, 0x23, f), f);
       }},
      {"09F11223#02AE1EFF7F9DFDFC",
       [](const hal::CanFrame& f) {
         VesselHeading m;
         DecodeDiagnostics d;
         ASSERT_EQ(decode(f, m, d), DecodeStatus::kOk);
         EXPECT_EQ(m.sid, 2);
         EXPECT_EQ(m.heading_rad, 0.7854);
         EXPECT_FALSE(m.deviation_rad.has_value());
         EXPECT_EQ(m.variation_rad, -0.0611);
         EXPECT_EQ(m.reference, DirectionReference::kTrue);
       },
       [] {
         VesselHeading m{2, 0.7854, std::nullopt, -0.0611, DirectionReference::kTrue};
         hal::CanFrame f;
         return must(encode(m, 0x23, f), f);
       }},
      {"09F11323#01006A1800FFFFFF",
       [](const hal::CanFrame& f) {
         RateOfTurn m;
         DecodeDiagnostics d;
         ASSERT_EQ(decode(f, m, d), DecodeStatus::kOk);
         EXPECT_EQ(m.sid, 1);
         EXPECT_EQ(m.rate_radps, 0.05);
       },
       [] {
         RateOfTurn m{1, 0.05};
         hal::CanFrame f;
         return must(encode(m, 0x23, f), f);
       }},
      {"09F10D23#00F8D1067A06FFFF",
       [](const hal::CanFrame& f) {
         Rudder m;
         DecodeDiagnostics d;
         ASSERT_EQ(decode(f, m, d), DecodeStatus::kOk);
         EXPECT_EQ(m.instance, 0);
         EXPECT_EQ(m.direction_order, RudderDirectionOrder::kNoOrder);
         EXPECT_EQ(m.angle_order_rad, 0.1745);
         EXPECT_EQ(m.position_rad, 0.1658);
       },
       [] {
         Rudder m{0, RudderDirectionOrder::kNoOrder, 0.1745, 0.1658};
         hal::CanFrame f;
         return must(encode(m, 0x23, f), f);
       }},
      {"09F80123#A0C80712606F9D47",
       [](const hal::CanFrame& f) {
         PositionRapid m;
         DecodeDiagnostics d;
         ASSERT_EQ(decode(f, m, d), DecodeStatus::kOk);
         EXPECT_EQ(m.latitude_deg, 30.25);
         EXPECT_EQ(m.longitude_deg, 120.15);
       },
       [] {
         PositionRapid m{30.25, 120.15};
         hal::CanFrame f;
         return must(encode(m, 0x23, f), f);
       }},
      {"09F80223#01FCAE1E9600FFFF",
       [](const hal::CanFrame& f) {
         CogSogRapid m;
         DecodeDiagnostics d;
         ASSERT_EQ(decode(f, m, d), DecodeStatus::kOk);
         EXPECT_EQ(m.sid, 1);
         EXPECT_EQ(m.cog_reference, DirectionReference::kTrue);
         EXPECT_EQ(m.cog_rad, 0.7854);
         EXPECT_EQ(m.sog_mps, 1.50);
       },
       [] {
         CogSogRapid m{1, DirectionReference::kTrue, 0.7854, 1.50};
         hal::CanFrame f;
         return must(encode(m, 0x23, f), f);
       }},
      // --- hand-made, cross-checked against the reference reader below -------------
      // 129283 prio 3: SID 5, autonomous, not terminated, XTE -2.54 m (vessel 2.54 m to
      // port of the track).
      {"0DF90323#053002FFFFFFFFFF",
       [](const hal::CanFrame& f) {
         CrossTrackError m;
         DecodeDiagnostics d;
         ASSERT_EQ(decode(f, m, d), DecodeStatus::kOk);
         EXPECT_EQ(m.sid, 5);
         EXPECT_EQ(m.mode, XteMode::kAutonomous);
         EXPECT_EQ(m.navigation_terminated, false);
         EXPECT_EQ(m.xte_m, -2.54);
       },
       [] {
         CrossTrackError m{5, XteMode::kAutonomous, false, -2.54};
         hal::CanFrame f;
         return must(encode(m, 0x23, f), f);
       }},
      // 126993 prio 7: interval 60 s, sequence 7, both controllers error active,
      // operational.
      {"1DF01123#60EA07C0FFFFFFFF",
       [](const hal::CanFrame& f) {
         Heartbeat m;
         DecodeDiagnostics d;
         ASSERT_EQ(decode(f, m, d), DecodeStatus::kOk);
         EXPECT_EQ(m.interval_ms, 60000);
         EXPECT_EQ(m.sequence_counter, 7);
         EXPECT_EQ(m.can1_state, CanControllerState::kErrorActive);
         EXPECT_EQ(m.can2_state, CanControllerState::kErrorActive);
         EXPECT_EQ(m.equipment_status, EquipmentStatus::kOperational);
       },
       [] {
         Heartbeat m{60000, 7, CanControllerState::kErrorActive, CanControllerState::kErrorActive,
                     EquipmentStatus::kOperational};
         hal::CanFrame f;
         return must(encode(m, 0x23, f), f);
       }},
      // 60928 to global: unique 0x12345, manufacturer 999, function 150 (autopilot),
      // class 40, industry 4, arbitrary address capable.
      {"18EEFF23#4523E17C009650C0",
       [](const hal::CanFrame& f) {
         AddressClaim m;
         DecodeDiagnostics d;
         ASSERT_EQ(decode(f, m, d), DecodeStatus::kOk);
         EXPECT_EQ(m.unique_number, 0x12345u);
         EXPECT_EQ(m.manufacturer_code, 999);
         EXPECT_EQ(m.device_instance_lower, 0);
         EXPECT_EQ(m.device_instance_upper, 0);
         EXPECT_EQ(m.device_function, 150);
         EXPECT_EQ(m.device_class, 40);
         EXPECT_EQ(m.system_instance, 0);
         EXPECT_EQ(m.industry_group, 4);
         EXPECT_TRUE(m.arbitrary_address_capable);
       },
       [] {
         AddressClaim m;
         m.unique_number = 0x12345;
         m.manufacturer_code = 999;
         m.device_function = 150;
         m.device_class = 40;
         m.industry_group = 4;
         m.arbitrary_address_capable = true;
         hal::CanFrame f;
         return must(encode(m, 0x23, kGlobalAddress, f), f);
       }},
      // 59904 to global: request for 60928 (address claim), 3 bytes.
      {"18EAFF23#00EE00",
       [](const hal::CanFrame& f) {
         IsoRequest m;
         DecodeDiagnostics d;
         ASSERT_EQ(decode(f, m, d), DecodeStatus::kOk);
         EXPECT_EQ(m.requested_pgn, 60928u);
       },
       [] {
         hal::CanFrame f;
         return must(encode(IsoRequest{60928}, 0x23, kGlobalAddress, f), f);
       }},
      // 59904 to global from the null address (a device that holds no address yet asks
      // who holds which): request for 60928.
      {"18EAFFFE#00EE00",
       [](const hal::CanFrame& f) {
         IsoRequest m;
         DecodeDiagnostics d;
         ASSERT_EQ(decode(f, m, d), DecodeStatus::kOk);
         EXPECT_EQ(m.requested_pgn, 60928u);
         EXPECT_EQ(parse_id(f.id).source, kNullAddress);
       },
       [] {
         hal::CanFrame f;
         return must(encode(IsoRequest{60928}, kNullAddress, kGlobalAddress, f), f);
       }},
      // 59904 addressed to 0x10: request for 126993.
      {"18EA1023#11F001",
       [](const hal::CanFrame& f) {
         IsoRequest m;
         DecodeDiagnostics d;
         ASSERT_EQ(decode(f, m, d), DecodeStatus::kOk);
         EXPECT_EQ(m.requested_pgn, 126993u);
         EXPECT_EQ(parse_id(f.id).destination, 0x10);
       },
       [] {
         hal::CanFrame f;
         return must(encode(IsoRequest{126993}, 0x23, 0x10, f), f);
       }},
  };
  return all;
}

TEST(Golden, DecodeToExactValues) {
  for (const auto& g : goldens()) {
    SCOPED_TRACE(g.text);
    g.check_decode(frame_from(g.text));
  }
}

TEST(Golden, EncodeToExactBytes) {
  for (const auto& g : goldens()) {
    SCOPED_TRACE(g.text);
    const hal::CanFrame expected = frame_from(g.text);
    const hal::CanFrame got = g.encode_values();
    EXPECT_EQ(got.id, expected.id);
    EXPECT_TRUE(got.extended);
    EXPECT_EQ(bytes_of(got), bytes_of(expected));
  }
}

// The hand-made golden bytes mean what we claim according to the independent reader.
TEST(Golden, HandMadeFramesAgreeWithReferenceReader) {
  auto chk = [](const std::string& text, unsigned pgn,
                std::initializer_list<std::pair<const char*, std::int64_t>> fields) {
    SCOPED_TRACE(text);
    const hal::CanFrame f = frame_from(text);
    const ref::Layout& l = ref::layout(pgn);
    for (const auto& [name, value] : fields) {
      EXPECT_EQ(ref::field(l, f.data.data(), f.len, name), value) << name;
    }
    EXPECT_TRUE(ref::reserved_ok(l, f.data.data(), f.len));
  };
  chk("0DF90323#053002FFFFFFFFFF", 129283,
      {{"sid", 5}, {"mode", 0}, {"terminated", 0}, {"xte", -254}});
  chk("1DF01123#60EA07C0FFFFFFFF", 126993,
      {{"interval", 60000}, {"sequence", 7}, {"can1", 0}, {"can2", 0}, {"equipment", 0}});
  chk("18EEFF23#4523E17C009650C0", 60928,
      {{"unique", 0x12345},
       {"manufacturer", 999},
       {"instance_lower", 0},
       {"instance_upper", 0},
       {"function", 150},
       {"class", 40},
       {"system_instance", 0},
       {"industry", 4},
       {"aac", 1}});
  chk("18EAFF23#00EE00", 59904, {{"pgn", 60928}});
  chk("18EA1023#11F001", 59904, {{"pgn", 126993}});
}

// 127237 over four frames (sequence 0): track control, rudder 0.1745 rad to starboard,
// heading to steer and track 1.5708 rad, rudder limit 0.5236, off-heading limit 0.3491,
// radius and rate order not available, off-track limit 10 m, vessel heading 1.5 rad.
const char* const kHtcFrames[] = {"09F10523#001500053FD1065C", "09F10523#013D5C3D7414A30D",
                                  "09F10523#02FF7FFF7F0A0098", "09F10523#033AFFFFFFFFFFFF"};

HeadingTrackControl htc_values() {
  HeadingTrackControl m;
  m.rudder_limit_exceeded = false;
  m.off_heading_limit_exceeded = false;
  m.off_track_limit_exceeded = false;
  m.override_active = false;
  m.steering_mode = SteeringMode::kTrackControl;
  m.turn_mode = TurnMode::kRudderLimitControlled;
  m.heading_reference = DirectionReference::kTrue;
  m.commanded_rudder_direction = RudderDirectionOrder::kToStarboard;
  m.commanded_rudder_angle_rad = 0.1745;
  m.heading_to_steer_rad = 1.5708;
  m.track_rad = 1.5708;
  m.rudder_limit_rad = 0.5236;
  m.off_heading_limit_rad = 0.3491;
  m.off_track_limit_m = 10.0;
  m.vessel_heading_rad = 1.5;
  return m;
}

TEST(Golden, HeadingTrackControlFastPacket) {
  // Reference reader on the reassembled payload (bytes 2.. of frame 0, 1.. of others).
  std::vector<std::uint8_t> payload;
  for (int i = 0; i < 4; ++i) {
    const hal::CanFrame f = frame_from(kHtcFrames[i]);
    for (std::size_t b = (i == 0 ? 2 : 1); b < f.len; ++b) payload.push_back(f.data[b]);
  }
  ASSERT_EQ(frame_from(kHtcFrames[0]).data[1], 21);
  payload.resize(21);
  const ref::Layout& l = ref::layout(127237);
  const std::uint8_t* p = payload.data();
  EXPECT_EQ(ref::field(l, p, 21, "steering_mode"), 5);
  EXPECT_EQ(ref::field(l, p, 21, "turn_mode"), 0);
  EXPECT_EQ(ref::field(l, p, 21, "rudder_direction"), 1);
  EXPECT_EQ(ref::field(l, p, 21, "rudder_angle"), 1745);
  EXPECT_EQ(ref::field(l, p, 21, "heading_to_steer"), 15708);
  EXPECT_EQ(ref::field(l, p, 21, "track"), 15708);
  EXPECT_EQ(ref::field(l, p, 21, "rudder_limit"), 5236);
  EXPECT_EQ(ref::field(l, p, 21, "off_heading_limit"), 3491);
  EXPECT_EQ(ref::field(l, p, 21, "radius"), 0x7FFF);
  EXPECT_EQ(ref::field(l, p, 21, "rate_order"), 0x7FFF);
  EXPECT_EQ(ref::field(l, p, 21, "off_track_limit"), 10);
  EXPECT_EQ(ref::field(l, p, 21, "vessel_heading"), 15000);
  EXPECT_TRUE(ref::reserved_ok(l, p, 21));

  // Encode: exactly these four frames.
  std::array<hal::CanFrame, 4> frames;
  std::size_t n = 0;
  ASSERT_EQ(encode(htc_values(), 0x23, 0, frames, n), EncodeStatus::kOk);
  ASSERT_EQ(n, 4u);
  for (std::size_t i = 0; i < n; ++i) {
    const hal::CanFrame e = frame_from(kHtcFrames[i]);
    EXPECT_EQ(frames[i].id, e.id);
    EXPECT_EQ(bytes_of(frames[i]), bytes_of(e)) << i;
  }

  // Decode: reassemble and compare every field exactly.
  FastPacketAssembler a;
  FastPacketMessage msg;
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(a.accept(frame_from(kHtcFrames[i]), msg), FastPacketStatus::kInProgress);
  }
  ASSERT_EQ(a.accept(frame_from(kHtcFrames[3]), msg), FastPacketStatus::kComplete);
  HeadingTrackControl m;
  DecodeDiagnostics d;
  ASSERT_EQ(decode(msg, m, d), DecodeStatus::kOk);
  const HeadingTrackControl e = htc_values();
  EXPECT_EQ(m.rudder_limit_exceeded, e.rudder_limit_exceeded);
  EXPECT_EQ(m.steering_mode, e.steering_mode);
  EXPECT_EQ(m.turn_mode, e.turn_mode);
  EXPECT_EQ(m.heading_reference, e.heading_reference);
  EXPECT_EQ(m.commanded_rudder_direction, e.commanded_rudder_direction);
  EXPECT_EQ(m.commanded_rudder_angle_rad, e.commanded_rudder_angle_rad);
  EXPECT_EQ(m.heading_to_steer_rad, e.heading_to_steer_rad);
  EXPECT_EQ(m.track_rad, e.track_rad);
  EXPECT_EQ(m.rudder_limit_rad, e.rudder_limit_rad);
  EXPECT_EQ(m.off_heading_limit_rad, e.off_heading_limit_rad);
  EXPECT_FALSE(m.radius_of_turn_order_m.has_value());
  EXPECT_FALSE(m.rate_of_turn_order_radps.has_value());
  EXPECT_EQ(m.off_track_limit_m, e.off_track_limit_m);
  EXPECT_EQ(m.vessel_heading_rad, e.vessel_heading_rad);
}

}  // namespace
}  // namespace usv::n2k
