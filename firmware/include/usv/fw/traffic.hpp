#pragma once
// The other vessels, a stage of the tick: AIS frames from the trusted transponder
// ([sources] ais) are reassembled (fast packet), decoded (usv/n2k/ais.hpp) and entered in the
// target table (ais_targets.hpp); each tick, after the navigation estimate, the stale targets
// are dropped, the most relevant (at most AisTargetTable::kMaxSelected) are ranked with our
// own position and velocity, and the COLREG unit (control/colreg.hpp) decides each encounter,
// holding its decision while the encounter lasts. The stage owns the table, the assembler,
// the COLREG tracker and the log lines of targets and encounters.
//
//   Traffic traffic(AisTargetConfig{}, control::ColregParams{});
//   traffic.set_datum(datum);                    // start-up: where reports are placed
//   traffic.frame(frame, rx_us, diag);           // per trusted AIS frame (FrameRouter)
//   traffic.tick(now_us, own, heading, log);     // once per tick, after NavEstimate
//   for (i < traffic.count()) use(traffic.target(i), traffic.decision(i));
//
// Trust is checked by the caller (FrameRouter): only frames from sources.ais reach frame().
// Without a datum every position report is refused (counted out_of_area by the table);
// without our own position (own.valid false) targets are kept but none is ranked or decided.
// Cost: frame() O(kCapacity) (the table's lookup), tick() O(kCapacity x kMaxSelected) plus
// the tracker's (control/colreg.hpp). No heap, no OS calls; nothing fails (bad frames and
// reports are counted: FirmwareDiagnostics, AisTargetDiagnostics, ColregDiagnostics).
// Context: one thread.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "usv/control/colreg.hpp"
#include "usv/control/geodesy.hpp"
#include "usv/fw/ais_targets.hpp"
#include "usv/fw/diagnostics.hpp"
#include "usv/fw/log_limiter.hpp"
#include "usv/fw/telemetry.hpp"
#include "usv/hal/can_frame.hpp"
#include "usv/n2k/fast_packet.hpp"

namespace usv::fw {

// Counters only grow.
struct TrafficDiagnostics {
  std::uint64_t frames = 0;             // trusted AIS frames offered
  std::uint64_t messages = 0;           // reassembled messages
  std::uint64_t decode_rejected = 0;    // messages that did not decode (reason: diag.decode)
  std::uint64_t fast_packet_drops = 0;  // frames the assembler dropped (gap, orphan, ...)
};

class Traffic {
 public:
  static constexpr std::size_t kMaxTracked = AisTargetTable::kMaxSelected;
  // Senders reassembled at once: a transponder and a receiver or two, each interleaving
  // the five PGNs (a class A report and a static message can overlap).
  static constexpr std::size_t kAssemblerSlots = n2k::FastPacketAssembler::kMaxSlots;
  using Tracker = control::ColregTracker<static_cast<int>(kMaxTracked) * 2>;

  // `colreg` must be valid (control::validate); the loaders check it. O(kCapacity).
  explicit Traffic(const AisTargetConfig& table = AisTargetConfig{},
                   const control::ColregParams& colreg = control::ColregParams{}) noexcept;

  void set_datum(const control::GeodeticDatum& datum) noexcept { datum_ = datum; }

  // One frame of an AIS PGN from a trusted sender, received at rx_us (the time the
  // assembler's timeout and the report's dead reckoning run from). A failed decode is
  // counted in diag (frames_rejected, decode), a dropped fast-packet frame in
  // diag.fast_packet_dropped. O(kCapacity).
  void frame(const hal::CanFrame& f, std::uint64_t rx_us, FirmwareDiagnostics& diag) noexcept;

  // Once per tick after the navigation estimate: expire, rank against `own`, decide the
  // encounters (own_heading_rad: compass, true; resume_course_rad: the course steered once
  // no encounter asks for an alteration, Steering::rejoin_course_rad, judged before an
  // alteration is released; NaN: the course we had when the encounter began). Logs a line
  // when a target starts being tracked and when an encounter is engaged or released
  // (rate-limited), and when a decision stops clearing its target ("colreg: no alteration
  // clears mmsi=... cpa=...m ...", rate-limited). O(kCapacity x kMaxTracked) plus the tracker.
  void tick(std::uint64_t now_us, const OwnShip& own, double own_heading_rad, Logger& log,
            double resume_course_rad = std::numeric_limits<double>::quiet_NaN()) noexcept;

  // The targets ranked by the last tick, highest risk first, and their decisions.
  [[nodiscard]] std::size_t count() const noexcept { return n_; }
  [[nodiscard]] const RankedTarget& target(std::size_t i) const noexcept { return ranked_[i]; }
  [[nodiscard]] const control::ColregDecision& decision(std::size_t i) const noexcept {
    return decisions_[i];
  }

  // The course of the avoidance leg (compass, true) while we give way to, or act for, a
  // ranked vessel: the COLREG course of the most relevant such one (rank order), or, where
  // that does not clear every vessel in an encounter, the course judged against all of them
  // (control::joint_avoidance_course; joint_course() says so). False when no encounter
  // asks us to alter (none, or only stand-on ones): the route leg is kept. O(1): decided
  // by tick().
  [[nodiscard]] bool avoidance_course(double& course_rad) const noexcept {
    if (!avoiding_) return false;
    course_rad = static_cast<double>(avoid_course_rad_);
    return true;
  }
  // The avoidance course is not the most relevant decision's own (several encounters:
  // the decisions' sides no longer tell the side each vessel is passed on).
  [[nodiscard]] bool joint_course() const noexcept { return avoiding_ && joint_; }

  [[nodiscard]] const AisTargetTable& table() const noexcept { return table_; }
  [[nodiscard]] const control::ColregDiagnostics& colreg_diagnostics() const noexcept {
    return tracker_.diagnostics();
  }
  [[nodiscard]] const n2k::FastPacketDiagnostics& fast_packet_diagnostics() const noexcept {
    return fp_.diagnostics();
  }
  [[nodiscard]] const TrafficDiagnostics& diagnostics() const noexcept { return diag_; }

 private:
  void ingest(const n2k::FastPacketMessage& m, FirmwareDiagnostics& diag) noexcept;
  void log_changes(std::uint64_t now_us, Logger& log) noexcept;
  void log_insufficient(std::uint64_t now_us, std::size_t i, Logger& log) const noexcept;

  AisTargetTable table_;
  Tracker tracker_;
  n2k::FastPacketAssembler fp_{kAssemblerSlots};
  n2k::FastPacketMessage msg_{};
  control::GeodeticDatum datum_{};
  OwnShip own_{};  // at the last tick: the own-position check of the reports until the next
  std::uint64_t first_tick_us_ = 0;
  bool ticked_ = false;
  std::array<RankedTarget, kMaxTracked> ranked_{};
  std::array<control::TrafficTarget, kMaxTracked> inputs_{};
  std::array<control::Cpa, kMaxTracked> cpas_{};  // the ranking's, for the tracker
  std::array<control::ColregDecision, kMaxTracked> decisions_{};
  std::size_t n_ = 0;
  // The last tick's targets and encounters, for the log lines of changes.
  std::array<std::uint32_t, kMaxTracked> prev_mmsi_{};
  std::array<control::Encounter, kMaxTracked> prev_encounter_{};
  std::array<bool, kMaxTracked> prev_short_{};  // its decision did not clear it
  std::size_t prev_n_ = 0;
  // The avoidance course decided by the last tick.
  bool avoiding_ = false;
  bool joint_ = false;    // judged against every encounter: not decisions_[first]'s own
  bool several_ = false;  // two or more encounters engaged
  // The joint course's judgement: ticks since it last ran, and the encounter first then.
  static constexpr int kJointSearchTicks = 25;
  int ticks_since_search_ = 0;
  std::uint32_t joint_first_id_ = 0;
  control::Scalar avoid_course_rad_ = 0;
  LineBudget tracked_lines_{10};
  LineBudget encounter_lines_{20};
  LineBudget insufficient_lines_{10};
  TrafficDiagnostics diag_{};
};

// "mmsi=257000001 range=152m bearing=12deg cog=180deg sog=2.0m/s cpa=3m tcpa=74s
// encounter=head-on role=give-way side=starboard course=42deg" for a log line or --scan
// (`d` may be null: no decision; with no encounter only "encounter=none"). Returns the characters
// written (as snprintf). O(1).
int format_target(char* buf, std::size_t len, const RankedTarget& t, const OwnShip& own,
                  const control::ColregDecision* d) noexcept;

[[nodiscard]] constexpr const char* to_string(control::ColregRole r) noexcept {
  switch (r) {
    case control::ColregRole::kNone:
      return "none";
    case control::ColregRole::kGiveWay:
      return "give-way";
    case control::ColregRole::kStandOn:
      return "stand-on";
    case control::ColregRole::kStandOnActing:
      return "stand-on-acting";
  }
  return "?";
}

}  // namespace usv::fw
