#include "usv/fw/traffic.hpp"

#include <cmath>
#include <cstdio>

#include "usv/control/angles.hpp"
#include "usv/fw/ais_risk.hpp"
#include "usv/n2k/ais.hpp"
#include "usv/n2k/pgns.hpp"

namespace usv::fw {
namespace {

constexpr const char* kTrackedLine = "ais target tracked";
constexpr const char* kEncounterLine = "colreg encounter";
constexpr const char* kInsufficientLine = "colreg insufficient";

double deg(double rad) { return rad * 180.0 / control::kPi; }

const char* side_name(int side) { return side > 0 ? "starboard" : (side < 0 ? "port" : "hold"); }

}  // namespace

Traffic::Traffic(const AisTargetConfig& table, const control::ColregParams& colreg) noexcept
    : table_(table), tracker_(colreg) {}

void Traffic::frame(const hal::CanFrame& f, std::uint64_t rx_us,
                    FirmwareDiagnostics& diag) noexcept {
  ++diag_.frames;
  // The assembler's timeout runs on the frame's time; a lock-step frame carries none.
  hal::CanFrame g = f;
  g.timestamp_us = rx_us;
  switch (fp_.accept(g, msg_)) {
    case n2k::FastPacketStatus::kInProgress:
      return;
    case n2k::FastPacketStatus::kDropped:
      ++diag_.fast_packet_drops;
      ++diag.fast_packet_dropped;
      return;
    case n2k::FastPacketStatus::kComplete:
      break;
  }
  ++diag_.messages;
  ingest(msg_, diag);
}

void Traffic::ingest(const n2k::FastPacketMessage& m, FirmwareDiagnostics& diag) noexcept {
  n2k::DecodeStatus s = n2k::DecodeStatus::kWrongPgn;
  const std::uint64_t t = m.timestamp_us;
  switch (m.pgn) {
    case n2k::pgn::kAisClassAPosition:
    case n2k::pgn::kAisClassBPosition: {
      n2k::AisPositionReport r;
      s = n2k::decode(m, r, diag.decode);
      if (s == n2k::DecodeStatus::kOk) (void)table_.ingest(r, datum_, own_, t);
      break;
    }
    case n2k::pgn::kAisClassAStatic: {
      n2k::AisClassAStatic r;
      s = n2k::decode(m, r, diag.decode);
      if (s == n2k::DecodeStatus::kOk) (void)table_.ingest(r, t);
      break;
    }
    case n2k::pgn::kAisClassBStaticA: {
      n2k::AisClassBStaticA r;
      s = n2k::decode(m, r, diag.decode);
      if (s == n2k::DecodeStatus::kOk) (void)table_.ingest(r, t);
      break;
    }
    case n2k::pgn::kAisClassBStaticB: {
      n2k::AisClassBStaticB r;
      s = n2k::decode(m, r, diag.decode);
      if (s == n2k::DecodeStatus::kOk) (void)table_.ingest(r, t);
      break;
    }
    default:
      break;
  }
  if (s != n2k::DecodeStatus::kOk) {
    ++diag_.decode_rejected;
    ++diag.frames_rejected;
  }
}

void Traffic::tick(std::uint64_t now_us, const OwnShip& own, double own_heading_rad, Logger& log,
                   double resume_course_rad) noexcept {
  own_ = own;
  if (!ticked_) {
    ticked_ = true;
    first_tick_us_ = now_us;
  }
  table_.expire(now_us);
  n_ = table_.select(now_us, own, ranked_.data(), kMaxTracked);
  for (std::size_t i = 0; i < n_; ++i) {
    const RankedTarget& r = ranked_[i];
    control::TrafficTarget& in = inputs_[i];
    in.id = r.mmsi;
    in.motion = r.motion;
    in.heading_rad = static_cast<control::Scalar>(r.heading_rad);
    in.clearance_m = static_cast<control::Scalar>(r.domain_radius_m);
    in.privileged = r.privileged;
    // The ranking's CPA is compute_cpa of this motion against our own point of this tick
    // (select() evaluates every target it hands on, at now_us, against own_point(own), as
    // `me.motion` below is): the tracker takes it instead of computing it again.
    cpas_[i] = r.cpa;
  }
  control::OwnVessel me;
  me.motion = ais::own_point(own);  // the point select() ranked against
  me.heading_rad = static_cast<control::Scalar>(own_heading_rad);
  // Seconds from the first tick: a float Scalar keeps millisecond resolution for hours.
  const auto now_s =
      static_cast<control::Scalar>(static_cast<double>(now_us - first_tick_us_) * 1e-6);
  tracker_.step(now_s, me, inputs_.data(), cpas_.data(), static_cast<int>(n_), decisions_.data(),
                static_cast<control::Scalar>(resume_course_rad));
  int first = -1;
  for (std::size_t i = 0; i < n_ && first < 0; ++i) {
    const control::ColregRole r = decisions_[i].role;
    if (r == control::ColregRole::kGiveWay || r == control::ColregRole::kStandOnActing)
      first = static_cast<int>(i);
  }
  // The course steered last tick while several encounters were engaged or the course was
  // not the decision's own (control::joint_avoidance_course keeps it where the decision's
  // course does not clear every vessel engaged and it does). A single encounter throughout
  // steers its decision's course, as the tracker decides it.
  const bool was_several = avoiding_ && (several_ || joint_);
  const bool was_joint = avoiding_ && joint_;
  const control::Scalar held =
      was_several ? avoid_course_rad_ : std::numeric_limits<control::Scalar>::quiet_NaN();
  std::size_t engaged = 0;
  for (std::size_t i = 0; i < n_; ++i)
    engaged += decisions_[i].encounter != control::Encounter::kNone ? 1u : 0u;
  several_ = engaged >= 2;
  avoiding_ = first >= 0;
  if (!avoiding_) {
    joint_ = false;
  } else {
    // With several encounters the course steered is judged against all of them every tick,
    // the decision's own first unless a course judged against all of them is held; the
    // decision's own again, and the search for one that clears them all when neither does,
    // when the encounter asking first changes and every 2 s between (a pass over every
    // engaged vessel costs about 1.5 k instructions a tick with the AIS table full, a search
    // up to 150 k where nothing clears them all: every tick it was 650 k a tick).
    const control::ColregDecision& d0 = decisions_[static_cast<std::size_t>(first)];
    const bool due =
        !was_several || d0.id != joint_first_id_ || ticks_since_search_ >= kJointSearchTicks;
    bool all_clear = true;
    avoid_course_rad_ = control::joint_avoidance_course(
        me, inputs_.data(), decisions_.data(), static_cast<int>(n_), first, held, due || !joint_,
        due, tracker_.params(), all_clear);
    joint_first_id_ = d0.id;
    ticks_since_search_ = due ? 0 : ticks_since_search_ + 1;
    joint_ = !control::same_bits(avoid_course_rad_, d0.course_rad);
    // Once each time such a course is taken up: what is steered instead of the decision's.
    if (joint_ && !was_joint && encounter_lines_.admit(kEncounterLine, log, now_us)) {
      log_event(log, now_us,
                "colreg: steering %.0fdeg judged against %zu vessels engaged (mmsi=%u's own "
                "%.0fdeg)%s",
                deg(static_cast<double>(avoid_course_rad_)), engaged, d0.id,
                deg(static_cast<double>(d0.course_rad)),
                all_clear ? "" : ", no course clears them all");
    }
  }
  log_changes(now_us, log);
  tracked_lines_.flush(kTrackedLine, log, now_us);
  encounter_lines_.flush(kEncounterLine, log, now_us);
  insufficient_lines_.flush(kInsufficientLine, log, now_us);
}

void Traffic::log_changes(std::uint64_t now_us, Logger& log) noexcept {
  char line[kLogLineMax];
  // Bit k: last tick's k-th target is ranked now (found below; both lists hold an MMSI once).
  static_assert(kMaxTracked <= 32, "one bit a rank");
  std::uint32_t still_ranked = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    const std::uint32_t mmsi = ranked_[i].mmsi;
    const control::Encounter e = decisions_[i].encounter;
    bool known = false;
    bool was_short = false;
    control::Encounter before = control::Encounter::kNone;
    // An MMSI is ranked once (one table slot each): the first match is the only one. The
    // same rank as last tick first (the ranking changes little from tick to tick).
    std::size_t k = 0;
    if (i < prev_n_ && prev_mmsi_[i] == mmsi) {
      k = i;
    } else {
      while (k < prev_n_ && prev_mmsi_[k] != mmsi) ++k;
    }
    if (k < prev_n_) {
      still_ranked |= 1u << k;
      known = true;
      before = prev_encounter_[k];
      was_short = prev_short_[k];
    }
    if (!known && tracked_lines_.admit(kTrackedLine, log, now_us)) {
      (void)format_target(line, sizeof line, ranked_[i], own_, nullptr);
      log_event(log, now_us, "ais target %s", line);
    }
    // A decision that stops clearing its target, once each time it does (a new encounter's
    // too): what is steered, the CPA there, and that no alteration searched does better.
    const bool short_now = e != control::Encounter::kNone && !decisions_[i].alteration_sufficient;
    if (short_now && !was_short && insufficient_lines_.admit(kInsufficientLine, log, now_us)) {
      log_insufficient(now_us, i, log);
    }
    if (e != before && encounter_lines_.admit(kEncounterLine, log, now_us)) {
      if (e == control::Encounter::kNone) {
        log_event(log, now_us, "colreg mmsi=%u %s released", mmsi, control::to_string(before));
      } else {
        (void)format_target(line, sizeof line, ranked_[i], own_, &decisions_[i]);
        log_event(log, now_us, "colreg %s", line);
      }
    }
  }
  // A target no longer ranked ends its encounter (the tracker forgets it).
  for (std::size_t k = 0; k < prev_n_; ++k) {
    if (prev_encounter_[k] == control::Encounter::kNone || (still_ranked >> k & 1u) != 0) continue;
    if (encounter_lines_.admit(kEncounterLine, log, now_us)) {
      log_event(log, now_us, "colreg mmsi=%u %s released (no longer tracked)", prev_mmsi_[k],
                control::to_string(prev_encounter_[k]));
    }
  }
  for (std::size_t i = 0; i < n_; ++i) {
    prev_mmsi_[i] = ranked_[i].mmsi;
    prev_encounter_[i] = decisions_[i].encounter;
    prev_short_[i] = decisions_[i].encounter != control::Encounter::kNone &&
                     !decisions_[i].alteration_sufficient;
  }
  prev_n_ = n_;
}

void Traffic::log_insufficient(std::uint64_t now_us, std::size_t i, Logger& log) const noexcept {
  const control::ColregDecision& d = decisions_[i];
  // The CPA on the course steered, at our present speed (the decision's own is on our
  // present velocity, before the turn): the decision's course, or the one judged against
  // several vessels while that is steered.
  const double speed = std::hypot(own_.vx_mps, own_.vy_mps);
  const double course = static_cast<double>(joint_course() ? avoid_course_rad_ : d.course_rad);
  control::MovingPoint m;
  m.x_m = static_cast<control::Scalar>(own_.x_m);
  m.y_m = static_cast<control::Scalar>(own_.y_m);
  m.vx_mps = static_cast<control::Scalar>(speed * std::sin(course));
  m.vy_mps = static_cast<control::Scalar>(speed * std::cos(course));
  const control::Cpa c = control::compute_cpa(m, ranked_[i].motion);
  log_event(log, now_us,
            "colreg: no alteration clears mmsi=%u %s cpa=%.0fm tcpa=%.0fs: steering %.0fdeg "
            "(%s %.0fdeg), alarm colreg-insufficient",
            ranked_[i].mmsi, control::to_string(d.encounter), static_cast<double>(c.dcpa_m),
            static_cast<double>(c.tcpa_s), deg(course), side_name(d.side),
            deg(static_cast<double>(d.alteration_rad)));
}

int format_target(char* buf, std::size_t len, const RankedTarget& t, const OwnShip& own,
                  const control::ColregDecision* d) noexcept {
  const double dx = static_cast<double>(t.motion.x_m) - own.x_m;
  const double dy = static_cast<double>(t.motion.y_m) - own.y_m;
  const double vx = static_cast<double>(t.motion.vx_mps);
  const double vy = static_cast<double>(t.motion.vy_mps);
  const double bearing = control::wrap_two_pi(std::atan2(dx, dy));
  const double cog = control::wrap_two_pi(std::atan2(vx, vy));
  const int w = std::snprintf(
      buf, len, "mmsi=%u range=%.0fm bearing=%.0fdeg cog=%.0fdeg sog=%.1fm/s cpa=%.0fm tcpa=%.0fs",
      t.mmsi, std::hypot(dx, dy), deg(bearing), deg(cog), std::hypot(vx, vy),
      static_cast<double>(t.cpa.dcpa_m), static_cast<double>(t.cpa.tcpa_s));
  if (d == nullptr || w < 0 || static_cast<std::size_t>(w) >= len) return w;
  if (d->encounter == control::Encounter::kNone) {
    const int w1 = std::snprintf(buf + w, len - static_cast<std::size_t>(w), " encounter=none");
    return w1 < 0 ? w : w + w1;
  }
  const int w2 = std::snprintf(buf + w, len - static_cast<std::size_t>(w),
                               " encounter=%s role=%s side=%s course=%.0fdeg",
                               control::to_string(d->encounter), to_string(d->role),
                               side_name(d->side), deg(static_cast<double>(d->course_rad)));
  return w2 < 0 ? w : w + w2;
}

}  // namespace usv::fw
