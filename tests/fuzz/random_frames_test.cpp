// A million random frames through the firmware: the Autopilot on the loopback bus of the
// autopilot tests' harness (tests/firmware/autopilot/harness.hpp), its vessel and sensors
// sending valid frames, and beside them a hostile node sending random, corrupted and
// spoofed frames, floods, claims and requests, while the bus goes down now and then.
//
// Invariants, checked on every tick:
// - every rudder order (127245 on the wire, and the command the tick computed) is finite
//   and within the board's limit, sent from the address the autopilot holds;
// - at most one order per tick, at the tick's time, ticks on the 80 ms grid;
// - no silence: with the bus up and the address held for the whole tick, the tick sends
//   its order (so while the trusted sensors are fresh and the mode is TRACK the orders
//   keep coming); otherwise the order not sent is counted as held back or failed.
// And over the run, that the run went where it should (TRACK, failsafes, rejections,
// commands, floods, address moves), so the invariants were not checked on an idle
// autopilot.
//
// Reproducible: USV_RANDOM_FRAMES (default 1,000,000) and USV_RANDOM_FRAMES_SEED
// (default 1) in the environment; a failure prints both with the episode and tick.
#include <gtest/gtest.h>

#include <cinttypes>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "harness.hpp"

namespace usv::fw::test {
namespace {

using n2k::AutopilotCommandKind;

std::uint64_t env_or(const char* name, std::uint64_t fallback) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return fallback;
  char* end = nullptr;
  const unsigned long long n = std::strtoull(v, &end, 10);
  return (end != nullptr && *end == '\0') ? n : fallback;
}

// mt19937_64 is specified bit for bit by the standard; the distributions are not, so
// the test draws its numbers itself and gives the same run on every library.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : g_(seed) {}
  std::uint64_t bits() { return g_(); }
  std::uint32_t below(std::uint32_t n) { return static_cast<std::uint32_t>(g_() % n); }
  std::uint8_t byte() { return static_cast<std::uint8_t>(g_() & 0xFFu); }
  bool chance(double p) { return unit() < p; }
  double unit() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * unit(); }

 private:
  std::mt19937_64 g_;
};

struct Totals {
  std::uint64_t hostile_frames = 0;  // sent by the hostile node
  std::uint64_t delivered = 0;       // taken from the bus by the autopilot (all senders)
  std::uint64_t ticks = 0;
  std::uint64_t orders = 0;
  std::uint64_t ticks_track = 0;
  std::uint64_t ticks_track_fresh_held = 0;  // TRACK, sensors fresh, address held
  std::uint64_t ticks_held_address = 0;
  std::uint64_t ticks_bus_down = 0;
  std::uint64_t rejected = 0, untrusted = 0, own_address = 0, deferred_ticks = 0;
  std::uint64_t commands_accepted = 0, heading_failsafes = 0, fallbacks = 0;
  std::uint64_t address_changes = 0, cannot_claim = 0, bus_faults = 0, clamped = 0;
  std::uint64_t mode_changes = 0;
  std::uint64_t ticks_in[4] = {};  // by Mode
};

// One autopilot's life: start-up, then `frames` hostile frames over as many ticks as
// they take.
class Episode {
 public:
  Episode(std::uint64_t seed, std::uint64_t frames, Totals& totals)
      : rng_(seed), frames_(frames), t_(totals) {}

  void run() {
    ASSERT_NE(h_.ap, nullptr);
    limit_rad_ = h_.board->rudder_limit_rad;
    grid0_us_ = h_.clock.now_us();  // start(): the grid's origin
    for (int i = 0; i < 4; ++i) ASSERT_NO_FATAL_FAILURE(quiet_tick());
    h_.command(AutopilotCommandKind::kTrack);
    while (sent_ < frames_) {
      ASSERT_NO_FATAL_FAILURE(tick());
      if (::testing::Test::HasFatalFailure()) return;
    }
    const FirmwareDiagnostics& d = h_.ap->diagnostics();
    t_.delivered += d.frames_received;
    t_.rejected += d.frames_rejected;
    t_.untrusted += d.frames_untrusted;
    t_.own_address += d.frames_own_address;
    t_.deferred_ticks += d.frames_deferred_ticks;
    t_.commands_accepted += d.commands_accepted;
    t_.heading_failsafes += d.heading_failsafe_entries;
    t_.fallbacks += d.position_fallbacks;
    t_.address_changes += d.address_changes;
    t_.cannot_claim += d.address_cannot_claim;
    t_.bus_faults += d.bus_fault_entries;
    t_.clamped += d.command_clamped;
    t_.mode_changes += d.mode_changes;
    t_.hostile_frames += sent_;
  }

  [[nodiscard]] std::uint64_t tick_index() const { return ticks_; }

 private:
  // --- the honest side: sensors with dropouts, and the operator's commands -----------
  struct Dropout {
    int left = 0;
  };

  void choose_sensors() {
    bool* flags[] = {&h_.send_heading, &h_.send_rate, &h_.send_position, &h_.send_speed,
                     &h_.send_rudder};
    for (std::size_t i = 0; i < 5; ++i) {
      Dropout& d = dropout_[i];
      if (d.left > 0) {
        --d.left;
      } else if (rng_.chance(0.004)) {
        d.left = 1 + static_cast<int>(rng_.below(40));  // up to 3.2 s: past every timeout
      }
      *flags[i] = d.left == 0;
    }
  }

  // The operator: re-engages TRACK a few seconds after the autopilot left it (after an
  // arrival through STANDBY: the route starts again), and now and then changes mode.
  void maybe_command() {
    const Mode m = h_.ap->mode();
    if (m != Mode::kTrack && rng_.chance(0.03)) {
      if (m == Mode::kArrived) h_.command(AutopilotCommandKind::kStandby);
      h_.command(AutopilotCommandKind::kTrack);
      return;
    }
    if (!rng_.chance(0.004)) return;
    const std::uint32_t k = rng_.below(3);
    if (k == 0) {
      h_.command(AutopilotCommandKind::kResume);
    } else if (k == 1) {
      h_.command(AutopilotCommandKind::kHeadingHold, rng_.uniform(0.0, 6.28));
    } else {
      h_.command(AutopilotCommandKind::kStandby);
    }
  }

  // --- the hostile node ------------------------------------------------------------
  static constexpr n2k::Pgn kRead[] = {n2k::pgn::kVesselHeading,
                                       n2k::pgn::kRateOfTurn,
                                       n2k::pgn::kPositionRapid,
                                       n2k::pgn::kCogSogRapid,
                                       n2k::pgn::kRudder,
                                       n2k::pgn::kPropObstacle,
                                       n2k::pgn::kPropObstacleVelocity,
                                       n2k::pgn::kPropAutopilotCommand,
                                       n2k::pgn::kIsoRequest,
                                       n2k::pgn::kMagneticVariation,
                                       n2k::pgn::kHeadingTrackControl,
                                       n2k::pgn::kProductInformation};

  std::uint8_t source() {
    const std::uint32_t k = rng_.below(20);
    if (k < 10) {
      static constexpr std::uint8_t kTrusted[] = {10, 20, 30, 40, 50};
      return kTrusted[rng_.below(5)];
    }
    if (k < 12) return h_.ap->address();  // spoofing the autopilot itself
    return static_cast<std::uint8_t>(rng_.below(256));
  }

  std::uint32_t id_for(n2k::Pgn pgn, std::uint8_t src, std::uint8_t prio) {
    // Built by hand, not with compose_id, so that source 255 (invalid) goes out too.
    std::uint32_t id = (std::uint32_t{prio} << 26) | ((pgn & 0x1FFFFu) << 8) | src;
    if (n2k::is_pdu1(pgn)) id = (id & ~0xFF00u) | (std::uint32_t{rng_.byte()} << 8);
    return id & hal::CanFrame::kExtIdMask;
  }

  void random_payload(hal::CanFrame& f) {
    f.len = rng_.chance(0.85) ? 8 : static_cast<std::uint8_t>(rng_.below(9));
    for (auto& b : f.data) b = rng_.byte();
  }

  // A frame that decodes: a real message with arbitrary values from a trusted sender,
  // then (half of the time) a few bits flipped.
  hal::CanFrame plausible() {
    hal::CanFrame f;
    const std::uint8_t src = source();
    const std::uint8_t sa = src > 253 ? 10 : src;
    bool ok = true;
    // Commands rarely: a spoofed command every few ticks would leave no time in a mode.
    const std::uint32_t kind = rng_.chance(0.02) ? 7 : rng_.below(7);
    switch (kind) {
      case 0: {
        n2k::VesselHeading m;
        m.heading_rad = rng_.uniform(0.0, 6.28);
        if (rng_.chance(0.3)) m.variation_rad = rng_.uniform(-3.0, 3.0);
        m.reference =
            rng_.chance(0.7) ? n2k::DirectionReference::kTrue : n2k::DirectionReference::kMagnetic;
        ok = n2k::encode(m, sa, f) == n2k::EncodeStatus::kOk;
        break;
      }
      case 1: {
        n2k::RateOfTurn m;
        m.rate_radps = rng_.uniform(-3.0, 3.0);
        ok = n2k::encode(m, sa, f) == n2k::EncodeStatus::kOk;
        break;
      }
      case 2: {
        n2k::PositionRapid m;
        // Mostly within ~100 m of the route, sometimes anywhere on earth.
        const bool near = rng_.chance(0.9);
        m.latitude_deg = near ? h_.mission->datum_lat_deg + rng_.uniform(-0.001, 0.002)
                              : rng_.uniform(-90.0, 90.0);
        m.longitude_deg = near ? h_.mission->datum_lon_deg + rng_.uniform(-0.001, 0.002)
                               : rng_.uniform(-180.0, 180.0);
        ok = n2k::encode(m, sa, f) == n2k::EncodeStatus::kOk;
        break;
      }
      case 3: {
        n2k::CogSogRapid m;
        m.cog_reference = n2k::DirectionReference::kTrue;
        m.cog_rad = rng_.uniform(0.0, 6.28);
        m.sog_mps = rng_.uniform(0.0, 60.0);
        ok = n2k::encode(m, sa, f) == n2k::EncodeStatus::kOk;
        break;
      }
      case 4: {
        n2k::Rudder m;
        m.instance = h_.board->rudder_instance;
        m.direction_order = n2k::RudderDirectionOrder::kNoOrder;
        m.position_rad = rng_.uniform(-1.5, 1.5);
        ok = n2k::encode(m, sa, f) == n2k::EncodeStatus::kOk;
        break;
      }
      case 5: {
        n2k::ObstacleDetection m;
        m.obstacle_id = static_cast<std::uint8_t>(rng_.below(253));
        m.range_m = rng_.uniform(0.0, 655.0);
        m.bearing_rad = rng_.uniform(0.0, 6.28);
        m.radius_m = rng_.uniform(0.0, 25.0);
        ok = n2k::encode(m, h_.cfg, sa, f) == n2k::EncodeStatus::kOk;
        break;
      }
      case 6: {
        n2k::ObstacleVelocity m;
        m.obstacle_id = static_cast<std::uint8_t>(rng_.below(253));
        m.velocity_east_mps = rng_.uniform(-300.0, 300.0);
        m.velocity_north_mps = rng_.uniform(-300.0, 300.0);
        ok = n2k::encode(m, h_.cfg, sa, f) == n2k::EncodeStatus::kOk;
        break;
      }
      default: {
        n2k::AutopilotCommand m;
        m.command = static_cast<AutopilotCommandKind>(rng_.below(4));
        m.sequence = static_cast<std::uint8_t>(rng_.below(253));
        if (m.command == AutopilotCommandKind::kHeadingHold) m.heading_rad = rng_.uniform(0, 6.28);
        ok = n2k::encode(m, h_.cfg, sa, f) == n2k::EncodeStatus::kOk;
        break;
      }
    }
    EXPECT_TRUE(ok) << "test bug: a plausible frame did not encode";
    if (rng_.chance(0.5)) {
      const std::uint32_t flips = 1 + rng_.below(3);
      for (std::uint32_t i = 0; i < flips; ++i) {
        const std::uint32_t bit = rng_.below(64);
        f.data[bit / 8] = static_cast<std::uint8_t>(f.data[bit / 8] ^ (1u << (bit % 8)));
      }
    }
    return f;
  }

  hal::CanFrame hostile() {
    hal::CanFrame f;
    const std::uint32_t k = rng_.below(1000);
    if (k < 450) {  // a PGN the autopilot reads (or nearly), from anyone, random payload
      f.id = id_for(kRead[rng_.below(sizeof kRead / sizeof kRead[0])], source(),
                    static_cast<std::uint8_t>(rng_.below(8)));
      random_payload(f);
    } else if (k < 700) {
      f = plausible();
    } else if (k < 900) {  // any 29-bit identifier
      f.id = static_cast<std::uint32_t>(rng_.bits()) & hal::CanFrame::kExtIdMask;
      random_payload(f);
    } else if (k < 950) {  // 11-bit frames
      f.extended = false;
      f.id = rng_.below(0x800);
      random_payload(f);
    } else if (k < 998) {  // ISO requests, for what we answer and for what we do not
      static constexpr n2k::Pgn kAsked[] = {
          n2k::pgn::kIsoAddressClaim,          n2k::pgn::kHeartbeat,
          n2k::pgn::kProductInformation,       n2k::pgn::kPgnList,
          n2k::pgn::kConfigurationInformation, 130000};
      const n2k::Pgn asked = kAsked[rng_.below(6)];
      f.id = id_for(n2k::pgn::kIsoRequest, source(), 6);
      if (rng_.chance(0.5)) f.id = (f.id & ~0xFF00u) | (std::uint32_t{h_.ap->address()} << 8);
      f.len = 3;
      f.data = {static_cast<std::uint8_t>(asked & 0xFF),
                static_cast<std::uint8_t>(asked >> 8),
                static_cast<std::uint8_t>(asked >> 16),
                0xFF,
                0xFF,
                0xFF,
                0xFF,
                0xFF};
    } else {  // an address claim with a random NAME (rare: a bus has few devices)
      f.id = id_for(n2k::pgn::kIsoAddressClaim, static_cast<std::uint8_t>(rng_.below(254)), 6);
      f.id = f.id | 0xFF00u;
      f.len = 8;
      for (auto& b : f.data) b = rng_.byte();
    }
    return f;
  }

  std::uint32_t burst() {
    const std::uint32_t k = rng_.below(100);
    if (k < 70) return 16 + rng_.below(33);
    if (k < 95) return rng_.below(9);
    return 400 + rng_.below(1101);  // a flood: past the per-tick drain cap and the RX ring
  }

  void bus_events() {
    if (down_left_ > 0) {
      if (--down_left_ == 0) h_.ap_bus.set_down(false);
    } else if (rng_.chance(0.0008)) {
      down_left_ = 1 + static_cast<int>(rng_.below(30));
      h_.ap_bus.set_down(true);
    } else if (rng_.chance(0.0005)) {
      h_.ap_bus.inject_bus_off();
      bus_off_now_ = true;
    }
  }

  // --- the tick and its checks -----------------------------------------------------
  void quiet_tick() {
    h_.send_sensors();
    step();
  }

  void tick() {
    bus_off_now_ = false;
    const bool down_before = down_left_ > 0;
    bus_events();
    const bool bus_up = !down_before && down_left_ == 0 && !bus_off_now_;
    choose_sensors();
    h_.send_sensors();
    maybe_command();
    // Now and then the hostile node pauses, so the sensor dropouts alone decide freshness
    // (its spoofed sensor frames would otherwise keep every role fresh).
    if (pause_left_ > 0) {
      --pause_left_;
    } else if (rng_.chance(0.003)) {
      pause_left_ = 150 + static_cast<int>(rng_.below(150));
      // Half of the pauses hide a GNSS outage past the position timeout plus the
      // dead-reckoning limit (2 s + 10 s: 150 ticks on the host-sim board).
      if (rng_.chance(0.5)) {
        pause_left_ = 220;
        dropout_[2].left = 170 + static_cast<int>(rng_.below(40));
      }
    }
    const std::uint32_t n = pause_left_ > 0 ? 0 : burst();
    for (std::uint32_t i = 0; i < n && sent_ < frames_; ++i) {
      const hal::CanFrame f = hostile();
      // In a flood the autopilot's full receive ring drops and counts the frame, as a
      // socket buffer would; the sender still sees kOk.
      ASSERT_EQ(h_.peer.send(f), hal::CanStatus::kOk);
      ++sent_;
    }
    if (!bus_up) ++t_.ticks_bus_down;
    step(bus_up);
  }

  void step(bool bus_up = true) {
    const ClaimState before = h_.ap->claim_state();
    const std::uint8_t addr_before = h_.ap->address();
    const std::uint64_t held_before = h_.ap->diagnostics().rudder_commands_held;
    const std::uint64_t failed_before = h_.ap->diagnostics().tx_failed;
    h_.integrate(0.08);
    h_.clock.advance_us(80000);
    const std::uint64_t now = h_.clock.now_us();
    h_.ap->run_tick(now);
    ++ticks_;
    ++t_.ticks;

    const ClaimState after = h_.ap->claim_state();
    const std::uint8_t addr = h_.ap->address();
    const FirmwareDiagnostics& d = h_.ap->diagnostics();
    const std::uint64_t held = d.rudder_commands_held - held_before;
    const std::uint64_t failed = d.tx_failed - failed_before;
    const TickRecord& rec = h_.ap->last_tick();

    ASSERT_EQ((now - grid0_us_) % 80000u, 0u);
    ASSERT_EQ(rec.now_us, now);
    ASSERT_TRUE(std::isfinite(rec.rudder_cmd_rad));
    ASSERT_LE(std::fabs(rec.rudder_cmd_rad), limit_rad_) << "the tick's command";
    ASSERT_TRUE(std::isfinite(h_.ap->last_rudder_command_rad()));
    ASSERT_LE(std::fabs(h_.ap->last_rudder_command_rad()), limit_rad_);

    int orders = 0;
    hal::CanFrame f;
    while (h_.peer.receive(f) == hal::CanStatus::kOk) {
      const n2k::CanId id = n2k::parse_id(f.id);
      if (id.pgn != n2k::pgn::kRudder) continue;
      ++orders;
      ASSERT_TRUE(id.source == addr || id.source == addr_before)
          << "order from " << int(id.source) << ", address " << int(addr);
      ASSERT_EQ(f.timestamp_us, now) << "an order off the tick's time";
      n2k::Rudder r;
      n2k::DecodeDiagnostics dd;
      ASSERT_EQ(n2k::decode(f, r, dd), n2k::DecodeStatus::kOk);
      ASSERT_TRUE(r.angle_order_rad.has_value());
      ASSERT_TRUE(std::isfinite(*r.angle_order_rad));
      ASSERT_LE(std::fabs(*r.angle_order_rad), limit_rad_ + kWireSlack_rad)
          << "order " << *r.angle_order_rad << " rad, limit " << limit_rad_;
      h_.order_rad = *r.angle_order_rad;
    }
    ASSERT_LE(orders, 1) << "more than one order in one tick";
    t_.orders += static_cast<std::uint64_t>(orders);
    const bool held_address = before == ClaimState::kClaimed && after == ClaimState::kClaimed;
    if (held_address) ++t_.ticks_held_address;
    if (bus_up) {
      // Every tick's order is either on the wire or counted as held back.
      ASSERT_EQ(static_cast<std::uint64_t>(orders) + held, 1u)
          << "claim " << to_string(before) << " -> " << to_string(after);
      if (held_address) {
        ASSERT_EQ(orders, 1) << "silence while the bus is up and the address held";
        ASSERT_EQ(failed, 0u);
      }
    } else {
      ASSERT_LE(static_cast<std::uint64_t>(orders) + held, 1u);
    }
    ++t_.ticks_in[static_cast<std::size_t>(h_.ap->mode()) & 3u];
    if (h_.ap->mode() == Mode::kTrack) {
      ++t_.ticks_track;
      const AlarmSet& a = h_.ap->alarms();
      if (held_address && bus_up && !a.active(Alarm::kHeadingLost) && !a.active(Alarm::kRateLost)) {
        ++t_.ticks_track_fresh_held;
      }
    }
  }

  // No slack: the 127245 encoding rounds an order at the limit toward zero, so the wire
  // value (1e-4 rad steps) never exceeds the limit either.
  static constexpr double kWireSlack_rad = 0.0;

  Harness h_;
  Rng rng_;
  std::uint64_t frames_;
  Totals& t_;
  double limit_rad_ = 0;
  std::uint64_t grid0_us_ = 0;
  std::uint64_t sent_ = 0;
  std::uint64_t ticks_ = 0;
  Dropout dropout_[5];
  int down_left_ = 0;
  int pause_left_ = 0;
  bool bus_off_now_ = false;
};

TEST(RandomFrames, FirmwareKeepsItsInvariants) {
  const std::uint64_t frames = env_or("USV_RANDOM_FRAMES", 1000000);
  const std::uint64_t seed = env_or("USV_RANDOM_FRAMES_SEED", 1);
  // Several lives, so start-up, claims and the early modes are hit more than once.
  constexpr std::uint64_t kEpisodes = 20;
  std::printf("random frames: %" PRIu64 " frames, seed %" PRIu64 ", %" PRIu64 " episodes\n", frames,
              seed, kEpisodes);
  Totals t;
  for (std::uint64_t e = 0; e < kEpisodes; ++e) {
    Episode ep(seed * 1000003u + e, frames / kEpisodes, t);
    ep.run();
    if (::testing::Test::HasFailure()) {
      ADD_FAILURE() << "reproduce: USV_RANDOM_FRAMES=" << frames
                    << " USV_RANDOM_FRAMES_SEED=" << seed << " (episode " << e << ", tick "
                    << ep.tick_index() << ")";
      return;
    }
  }
  std::printf("ticks %" PRIu64 " (TRACK %" PRIu64 ", of which fresh and held %" PRIu64
              "; address held %" PRIu64 "; bus down %" PRIu64 "), orders %" PRIu64
              "\n"
              "hostile frames %" PRIu64 ", frames taken %" PRIu64 ", rejected %" PRIu64
              ", untrusted %" PRIu64 ", own address %" PRIu64 ", deferred ticks %" PRIu64
              "\n"
              "commands accepted %" PRIu64 ", mode changes %" PRIu64 ", heading failsafes %" PRIu64
              ", position fallbacks %" PRIu64 ", address moves %" PRIu64 ", cannot claim %" PRIu64
              ", bus faults %" PRIu64 ", clamped %" PRIu64
              "\n"
              "ticks in STANDBY %" PRIu64 ", HEADING_HOLD %" PRIu64 ", TRACK %" PRIu64
              ", ARRIVED %" PRIu64 "\n",
              t.ticks, t.ticks_track, t.ticks_track_fresh_held, t.ticks_held_address,
              t.ticks_bus_down, t.orders, t.hostile_frames, t.delivered, t.rejected, t.untrusted,
              t.own_address, t.deferred_ticks, t.commands_accepted, t.mode_changes,
              t.heading_failsafes, t.fallbacks, t.address_changes, t.cannot_claim, t.bus_faults,
              t.clamped, t.ticks_in[0], t.ticks_in[1], t.ticks_in[2], t.ticks_in[3]);
  // The run reached what it is meant to test (each bound well below what seed 1 gives).
  EXPECT_GE(t.hostile_frames, frames - frames % kEpisodes);
  EXPECT_GE(t.delivered * 2, t.hostile_frames) << "most frames must pass the acceptance filters";
  EXPECT_GE(t.ticks_track_fresh_held * 5, t.ticks) << "TRACK with fresh sensors too rare";
  EXPECT_GE(t.ticks_held_address * 10, t.ticks * 8) << "address held too rarely";
  EXPECT_GT(t.rejected, 0u);
  EXPECT_GT(t.untrusted, 0u);
  EXPECT_GT(t.own_address, 0u);
  EXPECT_GT(t.commands_accepted, kEpisodes);
  EXPECT_GT(t.heading_failsafes, 0u);
  EXPECT_GT(t.fallbacks, 0u);
  EXPECT_GT(t.deferred_ticks, 0u);
  EXPECT_GT(t.bus_faults, 0u);
}

}  // namespace
}  // namespace usv::fw::test
