#include "usv/fw/traffic_watch.hpp"

#include <cmath>
#include <cstdio>

#include "usv/control/angles.hpp"

namespace usv::fw {

OwnShipNow own_ship(std::uint64_t now_us, const SensorInputs& in,
                    const NavEstimate& estimate) noexcept {
  const SensorValues& v = in.values();
  OwnShipNow s;
  s.own.valid = in.datum_ok() && in.freshness(SensorRole::kPosition).ever();
  s.own.x_m = estimate.x_m();
  s.own.y_m = estimate.y_m();
  const bool cog_ok = in.fresh(SensorRole::kCogSog, now_us) && std::isfinite(v.cog_rad);
  const double course = cog_ok ? v.cog_rad : v.heading_rad;
  const double speed = cog_ok ? v.sog_mps : estimate.speed_mps();
  s.own.vx_mps = speed * std::sin(course);
  s.own.vy_mps = speed * std::cos(course);
  s.heading_rad = in.fresh(SensorRole::kHeading, now_us) && v.heading_true ? v.heading_rad : course;
  return s;
}

AisTargetConfig ais_config(const BoardConfig& board, const control::ColregParams& colreg) noexcept {
  AisTargetConfig c;
  c.domain.min_clearance_m = colreg.min_cpa_m;
  c.own_mmsi = board.own_mmsi;
  return c;
}

TrafficWatch::TrafficWatch(const BoardConfig& board, const MissionConfig& mission,
                           FirmwareDiagnostics& diag, Logger& log, AlarmLog& alarms) noexcept
    : colreg_(with_keys(board.colreg, mission.colreg)),
      traffic_(ais_config(board, colreg_), colreg_),
      diag_(diag),
      log_(log),
      alarms_(alarms) {}

bool TrafficWatch::check(char* why, std::size_t why_len) const noexcept {
  const control::ColregParamStatus s = control::validate(colreg_);
  if (s == control::ColregParamStatus::kOk) return true;
  if (why != nullptr && why_len > 0) {
    std::snprintf(why, why_len,
                  "colreg: the mission's [colreg] with the board's (min_alteration_deg %.1f, "
                  "max_alteration_deg %.1f): %s",
                  control::rad_to_deg(static_cast<double>(colreg_.min_alteration_rad)),
                  control::rad_to_deg(static_cast<double>(colreg_.max_alteration_rad)),
                  control::to_string(s));
  }
  return false;
}

void TrafficWatch::tick(std::uint64_t now_us, const SensorInputs& in, const NavEstimate& estimate,
                        double resume_course_rad) noexcept {
  const OwnShipNow s = own_ship(now_us, in, estimate);
  traffic_.tick(now_us, s.own, s.heading_rad, log_, resume_course_rad);
  diag_.ais = traffic_.table().diagnostics();
  diag_.colreg = traffic_.colreg_diagnostics();
  alarms_.set(Alarm::kColregInsufficient, diag_.colreg.insufficient_now > 0, now_us);
}

}  // namespace usv::fw
