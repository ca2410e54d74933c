#pragma once
// Alarms and the pure failsafe building blocks: sensor freshness, rudder-jam and
// limit detectors with hysteresis. No I/O; the Autopilot owns one of each and logs
// every alarm transition.
#include <array>
#include <cstddef>
#include <cstdint>

namespace usv::fw {

// One bit each; the proprietary status frame carries the low 16 bits as fault flags.
enum class Alarm : std::uint8_t {
  kHeadingLost = 0,       // heading stale: safe rudder action
  kRateLost = 1,          // rate of turn stale: safe rudder action
  kPositionLost = 2,      // position stale in TRACK: dead-reckoning
  kPositionFallback = 3,  // dead-reckoning limit passed: TRACK -> HEADING_HOLD
  kSpeedLost = 4,         // COG/SOG stale: nominal speed used
  kRudderFeedbackLost = 5,
  kRudderJam = 6,        // rudder feedback not following the command
  kOffTrack = 7,         // |cross-track error| beyond the limit
  kOffHeading = 8,       // |heading error| beyond the limit
  kBusFault = 9,         // CAN down / bus-off / send failing
  kSolverFallback = 10,  // MPC solve not certified: feasible fallback command used
  kControlFault = 11,    // controller rejected its input / non-finite output blocked
  kOverrun = 12,         // a tick finished after the next tick's deadline (latched 5 s)
  kAddressLost = 13,     // ISO address claim lost with no address left: nothing is sent
  kNoTrueHeading = 14,   // magnetic heading, no variation known: TRACK unavailable
  // Plausibility gates (plausibility.hpp), both latched for a stated time:
  kImplausibleSample = 15,  // a fix, heading or rate a boat cannot produce was refused
  kNavReinitialised = 16,   // a persistent offset (a source switch) accepted as a new start
  // Another NAME took our address (a move or "cannot claim"); cleared when the preferred
  // address is ours again. A rudder unit that listens to that address hears us no more.
  kAddressDisplaced = 17,
  // Two trusted heading sources, both fresh, differ by more than [alarms]
  // heading_disagreement_deg: one of them is wrong and nothing tells which. The first
  // listed keeps steering.
  kSourceDisagreement = 18,
  // A COLREG decision whose course does not clear its target: no alteration searched passes
  // it at the clearance (the course steered is the largest one, or the stand-on vessel's
  // last resort). Cleared when every decision clears again (or the encounter ends).
  kColregInsufficient = 19,
  kCount = 20,
};

inline constexpr std::size_t kAlarmCount = static_cast<std::size_t>(Alarm::kCount);

[[nodiscard]] constexpr const char* to_string(Alarm a) noexcept {
  switch (a) {
    case Alarm::kHeadingLost:
      return "heading-lost";
    case Alarm::kRateLost:
      return "rate-lost";
    case Alarm::kPositionLost:
      return "position-lost-dead-reckoning";
    case Alarm::kPositionFallback:
      return "position-lost-heading-hold";
    case Alarm::kSpeedLost:
      return "speed-lost";
    case Alarm::kRudderFeedbackLost:
      return "rudder-feedback-lost";
    case Alarm::kRudderJam:
      return "rudder-jam";
    case Alarm::kOffTrack:
      return "off-track";
    case Alarm::kOffHeading:
      return "off-heading";
    case Alarm::kBusFault:
      return "bus-fault";
    case Alarm::kSolverFallback:
      return "solver-fallback";
    case Alarm::kControlFault:
      return "control-fault";
    case Alarm::kOverrun:
      return "overrun";
    case Alarm::kAddressLost:
      return "address-cannot-claim";
    case Alarm::kNoTrueHeading:
      return "no-true-heading";
    case Alarm::kImplausibleSample:
      return "implausible-sample";
    case Alarm::kNavReinitialised:
      return "nav-reinitialised";
    case Alarm::kAddressDisplaced:
      return "address-displaced";
    case Alarm::kSourceDisagreement:
      return "source-disagreement";
    case Alarm::kColregInsufficient:
      return "colreg-insufficient";
    case Alarm::kCount:
      break;
  }
  return "?";
}

[[nodiscard]] constexpr std::uint32_t alarm_bit(Alarm a) noexcept {
  return 1u << static_cast<unsigned>(a);
}

// The set of active alarms. set() reports whether the state changed so the caller logs
// exactly one line per transition. raised_count only grows. O(1), no heap, cannot fail.
class AlarmSet {
 public:
  // Returns true when the alarm changed state (raised or cleared).
  bool set(Alarm a, bool active) noexcept {
    const std::uint32_t bit = alarm_bit(a);
    const bool was = (bits_ & bit) != 0;
    if (was == active) return false;
    if (active) {
      bits_ |= bit;
      ++raised_[static_cast<std::size_t>(a)];
    } else {
      bits_ &= ~bit;
    }
    return true;
  }
  [[nodiscard]] bool active(Alarm a) const noexcept { return (bits_ & alarm_bit(a)) != 0; }
  [[nodiscard]] std::uint32_t bits() const noexcept { return bits_; }
  [[nodiscard]] std::uint64_t raised_count(Alarm a) const noexcept {
    return raised_[static_cast<std::size_t>(a)];
  }

 private:
  std::uint32_t bits_ = 0;
  std::array<std::uint64_t, kAlarmCount> raised_{};
};

// Freshness of one sensor quantity: fresh while the last accepted frame's receive time
// is within the timeout. Never received = stale. O(1), cannot fail.
class Freshness {
 public:
  void accept(std::uint64_t rx_us) noexcept {
    // Receive stamps may arrive a little out of order across sources; keep the newest.
    if (!ever_ || rx_us > last_us_) last_us_ = rx_us;
    ever_ = true;
  }
  [[nodiscard]] bool fresh(std::uint64_t now_us, std::uint64_t timeout_us) const noexcept {
    if (!ever_) return false;
    if (now_us < last_us_) return true;  // stamped after now (clock granularity): fresh
    return now_us - last_us_ <= timeout_us;
  }
  [[nodiscard]] bool ever() const noexcept { return ever_; }
  [[nodiscard]] std::uint64_t last_us() const noexcept { return last_us_; }
  // Age in microseconds (UINT64_MAX when never received).
  [[nodiscard]] std::uint64_t age_us(std::uint64_t now_us) const noexcept {
    if (!ever_) return UINT64_MAX;
    return now_us > last_us_ ? now_us - last_us_ : 0;
  }

 private:
  std::uint64_t last_us_ = 0;
  bool ever_ = false;
};

// Which of a role's N trusted sources is used (ranks 0..N-1: the board file's order). A
// frame from a source is used unless an earlier one delivered within its failover window,
// so the first source steers, a later one takes over only while every earlier one is
// silent (failover), and the earlier one takes over again with its next frame. Two sensors
// that both deliver are never mixed: their biases would alternate into the filter as
// noise. The window of a source is twice its own last frame interval (so ordinary gaps and
// jitter never let a standby in), kept within half the role's timeout (fail over before
// the role goes stale) and the whole timeout (never later than that).
template <std::size_t N>
class SourcePriority {
 public:
  // May a frame from `rank` at rx_us be used, the role's timeout being timeout_us?
  // O(rank), cannot fail (rank >= N: no).
  [[nodiscard]] bool admit(std::size_t rank, std::uint64_t rx_us,
                           std::uint64_t timeout_us) const noexcept {
    if (rank >= N) return false;
    for (std::size_t r = 0; r < rank; ++r) {
      if (fresh_[r].fresh(rx_us, window_us(r, timeout_us))) return false;
    }
    return true;
  }
  // The failover window of source `rank`. O(1).
  [[nodiscard]] std::uint64_t window_us(std::size_t rank, std::uint64_t timeout_us) const noexcept {
    const std::uint64_t lo = timeout_us / 2;
    const std::uint64_t w = rank < N ? 2 * gap_us_[rank] : 0;
    return w < lo ? lo : (w > timeout_us ? timeout_us : w);
  }
  // A frame from `rank` was used (decoded, valid). Returns true when the source in use
  // changed from another one (not on the first use). O(1).
  bool used(std::size_t rank, std::uint64_t rx_us) noexcept {
    if (rank >= N) return false;
    // The interval between two frames; a longer silence (an outage) is not an interval.
    if (fresh_[rank].ever() && rx_us > fresh_[rank].last_us()) {
      const std::uint64_t gap = rx_us - fresh_[rank].last_us();
      if (gap <= kMaxIntervalUs) gap_us_[rank] = gap;
    }
    fresh_[rank].accept(rx_us);
    const bool changed = active_ >= 0 && static_cast<std::size_t>(active_) != rank;
    active_ = static_cast<int>(rank);
    return changed;
  }
  // The rank in use, -1 before the first frame. O(1).
  [[nodiscard]] int active() const noexcept { return active_; }

 private:
  // Intervals longer than this are outages, not a sending rate (no NMEA 2000 sensor the
  // roles use sends slower than 1 Hz).
  static constexpr std::uint64_t kMaxIntervalUs = 2000000;
  std::array<Freshness, N> fresh_{};
  std::array<std::uint64_t, N> gap_us_{};
  int active_ = -1;
};

// Rudder jam: feedback further than error_rad from the command for longer than
// hold_us, while feedback is fresh. The rudder's own rate limit makes large steps lag,
// so the board's time threshold must exceed limit/rate (checked by the config loader).
// Cleared once the error is back under half the threshold. O(1), cannot fail.
class JamDetector {
 public:
  JamDetector() = default;
  JamDetector(double error_rad, std::uint64_t hold_us) noexcept
      : error_rad_(error_rad), hold_us_(hold_us) {}

  // Returns the jam state after this sample. feedback_fresh=false suspends the
  // detector (the feedback-lost alarm covers that case) and resets its timer.
  bool update(std::uint64_t now_us, double command_rad, double feedback_rad,
              bool feedback_fresh) noexcept;
  [[nodiscard]] bool jammed() const noexcept { return jammed_; }

 private:
  double error_rad_ = 0.0;
  std::uint64_t hold_us_ = 0;
  bool timing_ = false;
  std::uint64_t since_us_ = 0;
  bool jammed_ = false;
};

// |value| beyond limit raises, below clear_fraction*limit clears (hysteresis so a value
// hovering at the limit does not flood the log). O(1), cannot fail; NaN raises.
class LimitMonitor {
 public:
  LimitMonitor() = default;
  explicit LimitMonitor(double limit, double clear_fraction = 0.8) noexcept
      : limit_(limit), clear_(limit * clear_fraction) {}
  bool update(double value) noexcept;
  void reset() noexcept { over_ = false; }
  [[nodiscard]] bool over() const noexcept { return over_; }

 private:
  double limit_ = 0.0;
  double clear_ = 0.0;
  bool over_ = false;
};

}  // namespace usv::fw
