// The simulator's frames decoded by the project's NMEA 2000 decoders carry what the world
// measured: heading, rate, position (through the datum and back), COG/SOG, rudder
// feedback, obstacle detection; and the autopilot's frames are read back.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>

#include "usv/control/angles.hpp"
#include "usv/control/geodesy.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/messages.hpp"
#include "usv/n2k/proprietary.hpp"
#include "usv/sim/sim_frames.hpp"

namespace usv::sim {
namespace {

RouteSpec route() {
  RouteSpec r;
  r.waypoints = {{0, 0}, {100, 100}};
  r.datum_lat_deg = 30.25;
  r.datum_lon_deg = 120.15;
  return r;
}

TEST(SimFrames, SensorFramesDecodeToTheMeasurement) {
  SimAddresses a;
  SimFrames fr(a, route());
  ASSERT_TRUE(fr.datum_ok());
  Measurements m;
  m.heading_rad = 1.2345;
  m.yaw_rate_radps = -0.0876;
  m.x_m = 123.456;
  m.y_m = -78.9;
  m.cog_rad = 5.0;
  m.sog_mps = 2.03;
  m.rudder_rad = -0.3;
  n2k::DecodeDiagnostics d;
  hal::CanFrame f;

  ASSERT_TRUE(fr.heading(m, f));
  EXPECT_EQ(n2k::parse_id(f.id).source, a.heading);
  n2k::VesselHeading h;
  ASSERT_EQ(n2k::decode(f, h, d), n2k::DecodeStatus::kOk);
  EXPECT_NEAR(*h.heading_rad, m.heading_rad, 0.5e-4);

  ASSERT_TRUE(fr.rate(m, f));
  n2k::RateOfTurn r;
  ASSERT_EQ(n2k::decode(f, r, d), n2k::DecodeStatus::kOk);
  EXPECT_NEAR(*r.rate_radps, m.yaw_rate_radps, 1e-7);

  ASSERT_TRUE(fr.position(m, f));
  EXPECT_EQ(n2k::parse_id(f.id).source, a.position);
  n2k::PositionRapid p;
  ASSERT_EQ(n2k::decode(f, p, d), n2k::DecodeStatus::kOk);
  control::GeodeticDatum datum;
  ASSERT_EQ(
      control::make_datum(control::deg_to_rad(30.25), control::deg_to_rad(120.15), 0.0, datum),
      control::GeodesyStatus::kOk);
  control::LocalPoint lp;
  ASSERT_EQ(control::geodetic_to_local(datum, control::deg_to_rad(*p.latitude_deg),
                                       control::deg_to_rad(*p.longitude_deg), lp),
            control::GeodesyStatus::kOk);
  EXPECT_NEAR(lp.east_m, m.x_m, 0.01);  // 1e-7 deg resolution: ~1 cm
  EXPECT_NEAR(lp.north_m, m.y_m, 0.01);

  ASSERT_TRUE(fr.cog_sog(m, f));
  n2k::CogSogRapid c;
  ASSERT_EQ(n2k::decode(f, c, d), n2k::DecodeStatus::kOk);
  EXPECT_NEAR(*c.cog_rad, 5.0, 0.5e-4);
  EXPECT_NEAR(*c.sog_mps, 2.03, 0.005);

  ASSERT_TRUE(fr.rudder_feedback(m, f));
  n2k::Rudder rd;
  ASSERT_EQ(n2k::decode(f, rd, d), n2k::DecodeStatus::kOk);
  EXPECT_FALSE(rd.angle_order_rad.has_value());  // a sensor reports, it does not order
  EXPECT_NEAR(*rd.position_rad, -0.3, 0.5e-4);

  ASSERT_TRUE(fr.obstacle(3, 25.5, 0.7854, 2.5, f));
  n2k::ObstacleDetection o;
  ASSERT_EQ(n2k::decode(f, n2k::ProprietaryConfig{a.manufacturer_code}, o, d),
            n2k::DecodeStatus::kOk);
  EXPECT_EQ(o.obstacle_id, 3);
  EXPECT_NEAR(o.range_m, 25.5, 0.005);
  EXPECT_NEAR(o.bearing_rad, 0.7854, 0.5e-4);
  EXPECT_GE(o.radius_m, 2.5);

  ASSERT_TRUE(fr.clock(7, f));
  n2k::LockstepClock k;
  ASSERT_EQ(n2k::decode(f, n2k::ProprietaryConfig{a.manufacturer_code}, k, d),
            n2k::DecodeStatus::kOk);
  EXPECT_EQ(k.now_us(), 7u * 80000u);
  EXPECT_EQ(fr.encode_failures, 0u);
}

// A magnetic compass sends true - variation with reference "magnetic", the variation in
// its own field only when asked; the GNSS's 127258 carries the variation from its address.
TEST(SimFrames, MagneticCompassAndVariation) {
  SimAddresses a;
  SimFrames fr(a, route());
  EnvironmentSpec e;
  e.heading_magnetic = true;
  e.magnetic_variation_rad = control::deg_to_rad(15.0);
  fr.set_compass(e);
  Measurements m;
  m.heading_rad = control::deg_to_rad(10.0);  // magnetic: 355 deg, across north
  n2k::DecodeDiagnostics d;
  hal::CanFrame f;
  ASSERT_TRUE(fr.heading(m, f));
  n2k::VesselHeading h;
  ASSERT_EQ(n2k::decode(f, h, d), n2k::DecodeStatus::kOk);
  ASSERT_TRUE(h.reference.has_value());
  EXPECT_EQ(*h.reference, n2k::DirectionReference::kMagnetic);
  EXPECT_NEAR(*h.heading_rad, control::deg_to_rad(355.0), 0.5e-4);
  EXPECT_FALSE(h.variation_rad.has_value());

  e.variation_in_heading = true;
  fr.set_compass(e);
  ASSERT_TRUE(fr.heading(m, f));
  ASSERT_EQ(n2k::decode(f, h, d), n2k::DecodeStatus::kOk);
  ASSERT_TRUE(h.variation_rad.has_value());
  EXPECT_NEAR(*h.variation_rad, control::deg_to_rad(15.0), 0.5e-4);
  EXPECT_NEAR(control::wrap_two_pi(*h.heading_rad + *h.variation_rad), m.heading_rad, 1e-4);

  ASSERT_TRUE(fr.variation(f));
  EXPECT_EQ(n2k::parse_id(f.id).source, a.position);
  EXPECT_EQ(n2k::parse_id(f.id).pgn, n2k::pgn::kMagneticVariation);
  n2k::MagneticVariation v;
  ASSERT_EQ(n2k::decode(f, v, d), n2k::DecodeStatus::kOk);
  ASSERT_TRUE(v.variation_rad.has_value());
  EXPECT_NEAR(*v.variation_rad, control::deg_to_rad(15.0), 0.5e-4);

  e.heading_magnetic = false;  // a true compass: as sent before these keys existed
  fr.set_compass(e);
  ASSERT_TRUE(fr.heading(m, f));
  ASSERT_EQ(n2k::decode(f, h, d), n2k::DecodeStatus::kOk);
  EXPECT_EQ(*h.reference, n2k::DirectionReference::kTrue);
  EXPECT_NEAR(*h.heading_rad, m.heading_rad, 0.5e-4);
}

TEST(SimFrames, ReadsTheAutopilotsOrderAndIgnoresItsOwnFrames) {
  SimAddresses a;
  SimFrames fr(a, route());
  n2k::Rudder order;
  order.instance = 0;
  order.direction_order = n2k::RudderDirectionOrder::kToPort;
  order.angle_order_rad = -0.2;
  hal::CanFrame f;
  ASSERT_EQ(n2k::encode(order, 0x23, f), n2k::EncodeStatus::kOk);
  SimFrames::Rx rx = fr.decode(f);
  EXPECT_EQ(rx.kind, SimFrames::Rx::kRudderOrder);
  EXPECT_NEAR(rx.rudder_order_rad, -0.2, 0.5e-4);
  // The same frame from the simulator's own rudder sensor address is not an order.
  ASSERT_EQ(n2k::encode(order, a.rudder, f), n2k::EncodeStatus::kOk);
  EXPECT_EQ(fr.decode(f).kind, SimFrames::Rx::kOther);
  n2k::AutopilotStatus st;
  st.mode = n2k::AutopilotMode::kTrack;
  st.fault_flags = n2k::fault::kRudderJam;
  ASSERT_EQ(n2k::encode(st, n2k::ProprietaryConfig{a.manufacturer_code}, 0x23, f),
            n2k::EncodeStatus::kOk);
  rx = fr.decode(f);
  EXPECT_EQ(rx.kind, SimFrames::Rx::kStatus);
  EXPECT_EQ(rx.mode, 2);
  EXPECT_EQ(rx.fault_flags, n2k::fault::kRudderJam);
}

// Each simulated device claims its address once (roles sharing an address are one
// device), with the board's NAME for the role when given, and the simulator answers a
// request for 60928 that is global or addressed to one of its devices.
TEST(SimFrames, DevicesClaimTheirAddressesAndAnswerRequests) {
  SimAddresses a;  // heading and rate at 10, position and COG/SOG at 20, 30, 40, 50
  a.heading_name = (0xA0962800ull << 32) | 0x0F203E8Cull;
  SimFrames fr(a, route());
  std::array<hal::CanFrame, kMaxSimDevices> claims{};
  const std::size_t n = fr.device_claims(claims);
  ASSERT_EQ(n, 5u);
  const std::uint8_t expected_sa[] = {10, 20, 30, 40, 50};
  const SimDevice expected_dev[] = {SimDevice::kHeading, SimDevice::kPosition, SimDevice::kRudder,
                                    SimDevice::kPerception, SimDevice::kCommand};
  const int expected_class[] = {40, 60, 40, 60, 40};
  const int expected_function[] = {160, 145, 155, 200, 140};
  const char* const expected_what[] = {"Heading Sensors", "Ownship Position (GNSS)", "Rudder",
                                       "Radar", "Mode Controller"};
  for (std::size_t i = 0; i < n; ++i) {
    const n2k::CanId id = n2k::parse_id(claims[i].id);
    EXPECT_EQ(id.pgn, n2k::pgn::kIsoAddressClaim);
    EXPECT_EQ(id.source, expected_sa[i]);
    EXPECT_EQ(id.destination, n2k::kGlobalAddress);
    n2k::AddressClaim c;
    n2k::DecodeDiagnostics d;
    ASSERT_EQ(n2k::decode(claims[i], c, d), n2k::DecodeStatus::kOk);
    // The NAME as the payload's little-endian number, not through name_of.
    std::uint64_t name = 0;
    for (int b = 7; b >= 0; --b) name = (name << 8) | claims[i].data[static_cast<std::size_t>(b)];
    EXPECT_EQ(name, i == 0 ? a.heading_name
                           : sim_device_name(expected_sa[i], a.manufacturer_code, expected_dev[i]));
    if (i > 0) {
      EXPECT_EQ(c.unique_number, 0x5100u + expected_sa[i]);
      EXPECT_FALSE(c.arbitrary_address_capable);
      // What canboat's analyzer prints for the NAME (its DEVICE_CLASS / DEVICE_FUNCTION
      // lookup tables, canboat 01d0dc3), so a device list shows what each device is.
      EXPECT_EQ(c.device_class, expected_class[i]) << expected_what[i];
      EXPECT_EQ(c.device_function, expected_function[i]) << expected_what[i];
    }
  }
  hal::CanFrame f;
  ASSERT_EQ(n2k::encode(n2k::IsoRequest{n2k::pgn::kIsoAddressClaim}, n2k::kNullAddress,
                        n2k::kGlobalAddress, f),
            n2k::EncodeStatus::kOk);
  EXPECT_EQ(fr.decode(f).kind, SimFrames::Rx::kClaimRequest);
  ASSERT_EQ(n2k::encode(n2k::IsoRequest{n2k::pgn::kIsoAddressClaim}, 0x23, 20, f),
            n2k::EncodeStatus::kOk);
  EXPECT_EQ(fr.decode(f).kind, SimFrames::Rx::kClaimRequest);
  ASSERT_EQ(n2k::encode(n2k::IsoRequest{n2k::pgn::kIsoAddressClaim}, 0x23, 77, f),
            n2k::EncodeStatus::kOk);
  EXPECT_EQ(fr.decode(f).kind, SimFrames::Rx::kOther);  // for someone else
  ASSERT_EQ(n2k::encode(n2k::IsoRequest{126993}, 0x23, n2k::kGlobalAddress, f),
            n2k::EncodeStatus::kOk);
  EXPECT_EQ(fr.decode(f).kind, SimFrames::Rx::kOther);  // not a claim request
}

// A board that lists one device (a satellite compass) by the same NAME for heading, rate,
// position and COG/SOG: the simulator plays it as one device at one address, so the
// autopilot, which keeps one address per NAME, trusts all four streams.
TEST(SimFrames, OneNameForSeveralRolesIsOneDevice) {
  std::ifstream in(std::string(USV_SCENARIO_DIR) + "/../../boards/host-sim/board.toml");
  ASSERT_TRUE(in.good());
  std::stringstream text;
  text << in.rdbuf();
  std::string board = text.str();
  const std::string name = "[\"0xC0788C00FFC01234\"]";
  for (const char* key :
       {"heading = [10]", "rate_of_turn = [10]", "position = [20]", "cog_sog = [20]"}) {
    const std::string k(key);
    const std::size_t at = board.find(k);
    ASSERT_NE(at, std::string::npos) << key;
    board.replace(at, k.size(), k.substr(0, k.find('=') + 2) + name);
  }
  const std::string path = ::testing::TempDir() + "/board-one-compass.toml";
  std::ofstream(path) << board;
  SimAddresses a;
  std::string err;
  ASSERT_TRUE(load_sim_addresses(path, a, err)) << err;
  EXPECT_EQ(a.heading, 10);
  EXPECT_EQ(a.rate, 10);
  EXPECT_EQ(a.position, 10);  // not its default 20: the same device as the heading
  EXPECT_EQ(a.cog_sog, 10);
  EXPECT_EQ(a.position_name, a.heading_name);
  SimFrames fr(a, route());
  std::array<hal::CanFrame, kMaxSimDevices> claims{};
  const std::size_t n = fr.device_claims(claims);
  int with_name = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t v = 0;
    for (int b = 7; b >= 0; --b) v = (v << 8) | claims[i].data[static_cast<std::size_t>(b)];
    if (v == a.heading_name) {
      ++with_name;
      EXPECT_EQ(n2k::parse_id(claims[i].id).source, 10);
    }
  }
  EXPECT_EQ(with_name, 1);
}

}  // namespace
}  // namespace usv::sim
