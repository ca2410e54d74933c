#pragma once
// Test harness: the Autopilot on a LoopbackNetwork with a ManualClock, and on the other
// side a scripted peer: a first-order Nomoto vessel (Euler, 10 ms steps) with a rate-limited
// rudder that follows the 127245 angle orders it receives, and its sensors (heading, rate,
// position through the mission datum, COG/SOG, rudder feedback) sent from the board's
// trusted addresses. Each call to tick() = sensors sent, 80 ms pass, one run_tick, peer reads.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "usv/control/angles.hpp"
#include "usv/control/geodesy.hpp"
#include "usv/fw/autopilot.hpp"
#include "usv/fw/board_config.hpp"
#include "usv/fw/lockstep_bus.hpp"
#include "usv/fw/mission_config.hpp"
#include "usv/hal/loopback_bus.hpp"
#include "usv/hal/manual_clock.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/fast_packet.hpp"
#include "usv/n2k/messages.hpp"
#include "usv/n2k/proprietary.hpp"

namespace usv::fw::test {

// Keeps the last lines in fixed storage (no heap while logging).
class RingLogger final : public Logger {
 public:
  void line(const char* text) noexcept override {
    std::snprintf(lines_[n_ % kN].data(), kLogLineMax, "%s", text);
    ++n_;
    if (echo) std::fprintf(stderr, "  [ap] %s\n", text);
  }
  void identified(const char* vessel_table) noexcept override {
    std::snprintf(table.data(), table.size(), "%s", vessel_table);
    ++tables;
  }
  std::array<char, 1024> table{};  // the last [vessel] table handed over
  int tables = 0;
  bool contains(const char* needle) const {
    const std::size_t first = n_ > kN ? n_ - kN : 0;
    for (std::size_t i = first; i < n_; ++i) {
      if (std::strstr(lines_[i % kN].data(), needle) != nullptr) return true;
    }
    return false;
  }
  std::size_t count() const { return n_; }
  bool echo = false;

 private:
  static constexpr std::size_t kN = 256;
  std::array<std::array<char, kLogLineMax>, kN> lines_{};
  std::size_t n_ = 0;
};

inline void load_configs(BoardConfig& b, MissionConfig& m) {
  ConfigError err;
  ASSERT_EQ(load_board(USV_SOURCE_DIR "/boards/host-sim/board.toml", b, err), ConfigStatus::kOk)
      << err.message;
  ASSERT_EQ(load_mission(USV_SOURCE_DIR "/boards/host-sim/mission.toml", m, err), ConfigStatus::kOk)
      << err.message;
}

struct SentFrame {
  hal::CanFrame f;
  std::uint64_t t_us;
};

class Harness {
 public:
  // Ticks after start() that send nothing but the claim: the 250 ms ISO 11783-5 hold-off
  // covers the ticks at +80, +160 and +240 ms.
  static constexpr int kHoldOffTicks = 3;

  explicit Harness(bool init_now = true) : net(clock), ap_bus(net, 1024), peer(net, 8192) {
    board = std::make_unique<BoardConfig>();
    mission = std::make_unique<MissionConfig>();
    load_configs(*board, *mission);
    if (init_now) init();
  }

  // lockstep: the Autopilot on a LockstepBus over its node (frames without receive
  // times), as the lock-step runners build it.
  void init(bool lockstep = false) {
    lockstep_bus = std::make_unique<LockstepBus>(ap_bus, board->proprietary_manufacturer_code);
    hal::CanBus& bus = lockstep ? static_cast<hal::CanBus&>(*lockstep_bus) : ap_bus;
    ap = std::make_unique<Autopilot>(*board, *mission, bus, log);
    char why[256] = {};
    ASSERT_EQ(ap->init(why, sizeof why), AutopilotStatus::kOk) << why;
    cfg.manufacturer_code = board->proprietary_manufacturer_code;
    ASSERT_EQ(control::make_datum(control::deg_to_rad(mission->datum_lat_deg),
                                  control::deg_to_rad(mission->datum_lon_deg), 0.0, datum),
              control::GeodesyStatus::kOk);
    clock.set_us(1000000);
    ap->start(clock.now_us());
    read_peer();
  }

  // --- the scripted vessel --------------------------------------------------------
  double x_m = 0, y_m = 0, heading_rad = control::deg_to_rad(45.0), r_radps = 0;
  double rudder_rad = 0, order_rad = 0, speed_mps = 2.0;
  bool rudder_jammed = false;
  // The plant's own model when > 0 (else the board's): a boat the controller does not know.
  double plant_K = 0, plant_T = 0, plant_offset_rad = 0;

  void integrate(double dt_s) {
    const int n = static_cast<int>(std::lround(dt_s / 0.01));
    for (int i = 0; i < n; ++i) {
      const double h = 0.01;
      if (!rudder_jammed) {
        const double step = board->rudder_rate_limit_radps * h;
        double d = order_rad - rudder_rad;
        if (d > step) d = step;
        if (d < -step) d = -step;
        rudder_rad += d;
      }
      const double K = plant_K > 0 ? plant_K : board->vessel_K_per_s;
      const double T = plant_T > 0 ? plant_T : board->vessel_T_s;
      r_radps += h * (K * (rudder_rad + plant_offset_rad) - r_radps) / T;
      heading_rad = control::wrap_two_pi(heading_rad + h * r_radps);
      x_m += h * speed_mps * std::sin(heading_rad);
      y_m += h * speed_mps * std::cos(heading_rad);
    }
  }

  // --- sensors (which ones to send this tick) --------------------------------------
  bool send_heading = true, send_rate = true, send_position = true, send_speed = true,
       send_rudder = true;
  // The compass says "magnetic" (no variation field) for the same heading value.
  bool magnetic_heading = false;
  std::uint8_t heading_source() const { return board->sources.heading.address[0]; }

  void send_frame(const hal::CanFrame& f) { ASSERT_EQ(peer.send(f), hal::CanStatus::kOk); }

  void send_sensors() {
    hal::CanFrame f;
    if (send_heading) {
      n2k::VesselHeading h;
      h.heading_rad = heading_rad;
      h.reference =
          magnetic_heading ? n2k::DirectionReference::kMagnetic : n2k::DirectionReference::kTrue;
      ASSERT_EQ(n2k::encode(h, board->sources.heading.address[0], f), n2k::EncodeStatus::kOk);
      send_frame(f);
    }
    if (send_rate) {
      n2k::RateOfTurn r;
      r.rate_radps = r_radps;
      ASSERT_EQ(n2k::encode(r, board->sources.rate_of_turn.address[0], f), n2k::EncodeStatus::kOk);
      send_frame(f);
    }
    if (send_position) {
      control::GeodeticPoint g;
      ASSERT_EQ(control::local_to_geodetic(datum, x_m, y_m, g), control::GeodesyStatus::kOk);
      n2k::PositionRapid p;
      p.latitude_deg = control::rad_to_deg(g.lat_rad);
      p.longitude_deg = control::rad_to_deg(g.lon_rad);
      ASSERT_EQ(n2k::encode(p, board->sources.position.address[0], f), n2k::EncodeStatus::kOk);
      send_frame(f);
    }
    if (send_speed) {
      n2k::CogSogRapid c;
      c.cog_reference = n2k::DirectionReference::kTrue;
      c.cog_rad = heading_rad;
      c.sog_mps = speed_mps;
      ASSERT_EQ(n2k::encode(c, board->sources.cog_sog.address[0], f), n2k::EncodeStatus::kOk);
      send_frame(f);
    }
    if (send_rudder) {
      n2k::Rudder r;
      r.instance = board->rudder_instance;
      r.direction_order = n2k::RudderDirectionOrder::kNoOrder;
      r.position_rad = rudder_rad;
      ASSERT_EQ(n2k::encode(r, board->sources.rudder.address[0], f), n2k::EncodeStatus::kOk);
      send_frame(f);
    }
  }

  void command(n2k::AutopilotCommandKind k, std::optional<double> heading = std::nullopt,
               std::uint8_t source = 0) {
    n2k::AutopilotCommand c;
    c.command = k;
    c.sequence = cmd_seq_++;
    c.heading_rad = heading;
    hal::CanFrame f;
    const std::uint8_t sa = source != 0 ? source : board->sources.command.address[0];
    ASSERT_EQ(n2k::encode(c, cfg, sa, f), n2k::EncodeStatus::kOk);
    send_frame(f);
  }

  // One tick: sensors stamped now, 80 ms of vessel motion, then the autopilot's tick.
  void tick() {
    send_sensors();
    integrate(0.08);
    clock.advance_us(80000);
    ap->run_tick(clock.now_us());
    ++ticks;
    read_peer();
  }
  void run(int n) {
    for (int i = 0; i < n; ++i) tick();
  }
  // Room in the peer's records for a run of about n ticks, reserved before a test counts
  // heap use, so that no growth of the test's own vectors lands inside a counted scope.
  void reserve_records(std::size_t n) {
    rudder_orders.reserve(n);
    statuses.reserve(n);
    xtes.reserve(n);
    heading_track.reserve(n);
    all_sent.reserve(5 * n);
    everything.reserve(10 * n);
  }

  // --- what the peer saw ------------------------------------------------------------
  void read_peer() {
    hal::CanFrame f;
    while (peer.receive(f) == hal::CanStatus::kOk) {
      const n2k::CanId id = n2k::parse_id(f.id);
      everything.push_back({f, clock.now_us()});
      if (id.source != ap->address()) continue;
      all_sent.push_back({f, clock.now_us()});
      n2k::DecodeDiagnostics d;
      if (id.pgn == n2k::pgn::kRudder) {
        n2k::Rudder r;
        EXPECT_EQ(n2k::decode(f, r, d), n2k::DecodeStatus::kOk);
        ASSERT_TRUE(r.angle_order_rad.has_value());
        order_rad = *r.angle_order_rad;
        rudder_orders.push_back({order_rad, clock.now_us()});
      } else if (id.pgn == n2k::pgn::kPropAutopilotStatus) {
        n2k::AutopilotStatus s;
        EXPECT_EQ(n2k::decode(f, cfg, s, d), n2k::DecodeStatus::kOk);
        statuses.push_back(s);
      } else if (id.pgn == n2k::pgn::kIsoAddressClaim) {
        ++claims;
      } else if (id.pgn == n2k::pgn::kHeartbeat) {
        ++heartbeats;
      } else if (id.pgn == n2k::pgn::kCrossTrackError) {
        n2k::CrossTrackError x;
        EXPECT_EQ(n2k::decode(f, x, d), n2k::DecodeStatus::kOk);
        xtes.push_back(x);
      } else if (id.pgn == n2k::pgn::kHeadingTrackControl) {
        n2k::FastPacketMessage msg;
        if (fp_.accept(f, msg)) {
          n2k::HeadingTrackControl h;
          EXPECT_EQ(n2k::decode_payload(msg.data.data(), msg.len, h, d), n2k::DecodeStatus::kOk);
          heading_track.push_back(h);
        }
      }
    }
  }

  struct Order {
    double rad;
    std::uint64_t t_us;
  };

  hal::ManualClock clock;
  hal::LoopbackNetwork net;
  hal::LoopbackBus ap_bus;
  std::unique_ptr<LockstepBus> lockstep_bus;
  hal::LoopbackBus peer;
  RingLogger log;
  std::unique_ptr<BoardConfig> board;
  std::unique_ptr<MissionConfig> mission;
  std::unique_ptr<Autopilot> ap;
  n2k::ProprietaryConfig cfg;
  control::GeodeticDatum datum;
  std::vector<Order> rudder_orders;
  std::vector<n2k::AutopilotStatus> statuses;
  std::vector<n2k::CrossTrackError> xtes;
  std::vector<n2k::HeadingTrackControl> heading_track;
  std::vector<SentFrame> all_sent;    // from the autopilot's current address
  std::vector<SentFrame> everything;  // every frame the peer received, any source
  int claims = 0, heartbeats = 0, ticks = 0;

 private:
  struct FpAssembler {
    // Minimal independent reassembly of our own 3-frame 127237 (test-side, not the n2k
    // layer's reassembler, so both are checked against each other).
    bool accept(const hal::CanFrame& f, n2k::FastPacketMessage& out) {
      const std::uint8_t idx = f.data[0] & 0x1F;
      if (idx == 0) {
        total = f.data[1];
        got = 0;
        for (int i = 2; i < 8; ++i) buf[got++] = f.data[static_cast<std::size_t>(i)];
      } else {
        for (int i = 1; i < 8 && got < sizeof buf; ++i)
          buf[got++] = f.data[static_cast<std::size_t>(i)];
      }
      if (total != 0 && got >= total) {
        out.len = total;
        std::memcpy(out.data.data(), buf, total);
        total = 0;
        return true;
      }
      return false;
    }
    std::uint8_t buf[64] = {};
    std::size_t got = 0;
    std::size_t total = 0;
  } fp_;
  std::uint8_t cmd_seq_ = 1;
};

}  // namespace usv::fw::test
