#include "usv/fw/supervisor.hpp"

#include "usv/control/angles.hpp"

namespace usv::fw {

void Supervisor::sensors(std::uint64_t now_us, const SensorInputs& in, bool steering,
                         bool needs_true_heading) noexcept {
  const bool heading_fresh = in.fresh(SensorRole::kHeading, now_us);
  const bool rate_ok = in.fresh(SensorRole::kRateOfTurn, now_us);
  const bool is_true = in.values().heading_true;
  const bool was_failsafe = failsafe();
  // A steering mode that has used a true heading (TRACK always does: its bearings are true)
  // cannot go on with a magnetic one: the error would be the local variation, up to tens of
  // degrees, with nothing to show it. That is a heading loss like a silent compass. A hold
  // engaged on a magnetic heading keeps holding in magnetic.
  if (!steering) {
    steered_true_ = false;
  } else if (heading_fresh && is_true) {
    steered_true_ = true;
  }
  const bool reference_lost =
      steering && heading_fresh && !is_true && (steered_true_ || needs_true_heading);
  if (reference_lost && !reference_lost_) ++diag_.heading_reference_losses;
  reference_lost_ = reference_lost;
  const bool heading_ok = heading_fresh && !reference_lost;
  // Heading/rate alarms matter while steering; in STANDBY they are reported only once a
  // sensor that was seen goes quiet (an unplugged compass is worth knowing about).
  alarms_.set(Alarm::kHeadingLost,
              !heading_ok && (steering || in.freshness(SensorRole::kHeading).ever()), now_us);
  alarms_.set(Alarm::kRateLost,
              !rate_ok && (steering || in.freshness(SensorRole::kRateOfTurn).ever()), now_us);
  if (failsafe() && !was_failsafe && steering) ++diag_.heading_failsafe_entries;
  alarms_.set(Alarm::kSpeedLost, !in.fresh(SensorRole::kCogSog, now_us) && steering, now_us);
  alarms_.set(Alarm::kNoTrueHeading, heading_fresh && !is_true, now_us);
  // Latched so one refused sample is seen, not just a one-tick blip.
  const PlausibilityState& pl = in.plausibility();
  const auto within = [now_us](bool any, std::uint64_t at_us, std::uint64_t hold_us) {
    return any && (now_us < at_us || now_us - at_us < hold_us);
  };
  alarms_.set(Alarm::kImplausibleSample,
              within(pl.rejected_any, pl.last_rejected_us, kImplausibleAlarmHoldUs), now_us);
  alarms_.set(Alarm::kNavReinitialised,
              within(pl.reinitialised_any, pl.last_reinit_us, kReinitAlarmHoldUs), now_us);
  const bool disagree = in.heading_disagreement_rad(now_us) > board_.heading_disagreement_rad;
  if (disagree && !alarms_.active(Alarm::kSourceDisagreement)) ++diag_.source_disagreements;
  alarms_.set(Alarm::kSourceDisagreement, disagree, now_us);
  alarms_.set(Alarm::kRudderFeedbackLost,
              in.freshness(SensorRole::kRudder).ever() && !in.fresh(SensorRole::kRudder, now_us),
              now_us);
}

bool Supervisor::dead_reckoning_expired(std::uint64_t now_us, const SensorInputs& in,
                                        bool tracking) noexcept {
  const bool fix = fix_ok(now_us, in);
  const bool dr = !fix && tracking;
  if (dr && !dead_reckoning_) {
    dr_since_us_ = now_us;
    ++diag_.position_dead_reckoning_entries;
  } else if (!dr && dead_reckoning_ && fix) {
    log_event(log_, now_us, "position fix back after %.1f s dead reckoning",
              static_cast<double>(now_us - dr_since_us_) * 1e-6);
  }
  dead_reckoning_ = dr;
  return dead_reckoning_ && now_us - dr_since_us_ > board_.dead_reckoning_limit_us;
}

void Supervisor::fallen_back(std::uint64_t now_us) noexcept {
  ++diag_.position_fallbacks;
  alarms_.set(Alarm::kPositionFallback, true, now_us);
  dead_reckoning_ = false;
}

void Supervisor::position_alarms(std::uint64_t now_us, const SensorInputs& in) noexcept {
  alarms_.set(Alarm::kPositionLost, dead_reckoning_, now_us);
  if (alarms_.active(Alarm::kPositionFallback) && fix_ok(now_us, in)) {
    alarms_.set(Alarm::kPositionFallback, false, now_us);
  }
}

void Supervisor::outputs(std::uint64_t now_us, const SensorInputs& in,
                         const TickOutcome& out) noexcept {
  const bool jam = jam_.update(now_us, out.rudder_cmd_rad, in.values().rudder_fb_rad,
                               in.fresh(SensorRole::kRudder, now_us));
  if (jam && !alarms_.active(Alarm::kRudderJam)) ++diag_.jam_alarms;
  alarms_.set(Alarm::kRudderJam, jam, now_us);
  bool off_track = false;
  bool off_heading = false;
  if (out.controller_ran) {
    if (out.tracking) {
      off_track = off_track_.update(static_cast<double>(out.track.xte_m));
    } else {
      off_track_.reset();
    }
    const double he =
        control::wrap_pi(in.values().heading_rad - static_cast<double>(out.track.psi_path_rad));
    off_heading = off_heading_.update(he);
  } else {
    off_track_.reset();
    off_heading_.reset();
  }
  if (off_track && !alarms_.active(Alarm::kOffTrack)) ++diag_.off_track_alarms;
  if (off_heading && !alarms_.active(Alarm::kOffHeading)) ++diag_.off_heading_alarms;
  alarms_.set(Alarm::kOffTrack, off_track, now_us);
  alarms_.set(Alarm::kOffHeading, off_heading, now_us);
  // Overrun alarm latched for 5 s after the last overrun, so one late tick is visible.
  if (out.timing.overruns > diag_.overruns) last_overrun_us_ = now_us;
  diag_.overruns = out.timing.overruns;
  alarms_.set(Alarm::kOverrun, diag_.overruns > 0 && now_us - last_overrun_us_ < 5000000u, now_us);
}

}  // namespace usv::fw
