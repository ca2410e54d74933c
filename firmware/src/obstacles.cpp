#include "usv/fw/obstacles.hpp"

#include <cassert>
#include <cmath>

namespace usv::fw {

using control::Scalar;

void ObstacleTracks::detected(const n2k::ObstacleDetection& o, double x_m, double y_m,
                              std::uint64_t rx_us, FirmwareDiagnostics& diag) noexcept {
  // The track of this id (the last, were there several), else the first free one.
  Track* same = nullptr;
  Track* free = nullptr;
  for (auto& tr : tracks_) {
    if (tr.used) {
      if (tr.id == o.obstacle_id) same = &tr;
    } else if (free == nullptr) {
      free = &tr;
    }
  }
  Track* const slot = same != nullptr ? same : free;
  if (slot == nullptr) {
    ++diag.obstacles_dropped_full;
    return;
  }
  if (!slot->used || slot->id != o.obstacle_id) {
    *slot = Track{};
    slot->id = o.obstacle_id;
  }
  slot->used = true;
  slot->rx_us = rx_us;
  slot->x_m = x_m + o.range_m * std::sin(o.bearing_rad);
  slot->y_m = y_m + o.range_m * std::cos(o.bearing_rad);
  slot->radius_m = o.radius_m;
}

void ObstacleTracks::velocity(const n2k::ObstacleVelocity& v) noexcept {
  for (auto& tr : tracks_) {
    if (tr.used && tr.id == v.obstacle_id) {
      tr.vx_mps = v.velocity_east_mps;
      tr.vy_mps = v.velocity_north_mps;
      tr.have_velocity = true;
    }
  }
}

void ObstacleTracks::expire(std::uint64_t now_us) noexcept {
  for (auto& tr : tracks_) {
    if (tr.used && now_us > tr.rx_us && now_us - tr.rx_us > board_.obstacle_timeout_us) {
      tr.used = false;
    }
  }
}

int ObstacleTracks::fill(std::uint64_t now_us, std::uint64_t start_us, control::NavInput& nav,
                         const Traffic* traffic) const noexcept {
  constexpr auto kCap = static_cast<std::size_t>(control::kMaxObstacles);
  std::size_t n = 0;
  for (std::size_t i = 0; i < mission_.obstacle_count && n < kCap; ++i) {
    const MissionObstacle& m = mission_.obstacles[i];
    control::Obstacle& o = nav.obstacles[n++];
    const double age_s = now_us > start_us ? static_cast<double>(now_us - start_us) * 1e-6 : 0.0;
    o.x_m = static_cast<Scalar>(m.x_m + m.vx_mps * age_s);
    o.y_m = static_cast<Scalar>(m.y_m + m.vy_mps * age_s);
    o.radius_m = static_cast<Scalar>(0.5 * m.diameter_m);
    o.vx_mps = static_cast<Scalar>(m.vx_mps);
    o.vy_mps = static_cast<Scalar>(m.vy_mps);
    o.lambda0 = static_cast<Scalar>(m.safety_factor);
    o.eta = static_cast<Scalar>(m.eta);
    o.side_hint = 0;
    o.id = static_cast<std::uint32_t>(i);
  }
  for (const auto& tr : tracks_) {
    if (!tr.used || n >= kCap) continue;
    control::Obstacle& o = nav.obstacles[n++];
    const double age_s = now_us > tr.rx_us ? static_cast<double>(now_us - tr.rx_us) * 1e-6 : 0.0;
    o.x_m = static_cast<Scalar>(tr.x_m + tr.vx_mps * age_s);
    o.y_m = static_cast<Scalar>(tr.y_m + tr.vy_mps * age_s);
    o.radius_m = static_cast<Scalar>(tr.radius_m);
    o.vx_mps = static_cast<Scalar>(tr.vx_mps);
    o.vy_mps = static_cast<Scalar>(tr.vy_mps);
    o.lambda0 = static_cast<Scalar>(board_.perception_safety_factor);
    o.eta = static_cast<Scalar>(board_.perception_eta);
    o.side_hint = 0;
    o.id = kDetectionIdBase + tr.id;
  }
  const std::size_t targets = traffic != nullptr ? traffic->count() : 0;
  for (std::size_t i = 0; i < targets && n < kCap; ++i) {
    const RankedTarget& t = traffic->target(i);
    const control::ColregDecision& d = traffic->decision(i);
    // A vessel we give way to repels the MPC from the start. One we stand on for does not,
    // nor one we act for as the stand-on vessel: that action is the avoidance leg's COLREG
    // course, which already clears it on straight lines; against a crossing vessel of our
    // speed that course runs nearly parallel to it, and the domain's repulsion swung us back
    // towards it until the hulls closed (1.4 m). Inside its domain every vessel repels.
    const bool gives_way = d.role == control::ColregRole::kGiveWay;
    const bool acts = gives_way || d.role == control::ColregRole::kStandOnActing;
    if (!gives_way && !(static_cast<double>(t.cpa.range_m) < t.domain_radius_m)) continue;
    control::Obstacle& o = nav.obstacles[n++];
    o.x_m = t.motion.x_m;
    o.y_m = t.motion.y_m;
    o.vx_mps = t.motion.vx_mps;
    o.vy_mps = t.motion.vy_mps;
    o.radius_m = static_cast<Scalar>(t.domain_radius_m);
    o.lambda0 = static_cast<Scalar>(kAisLambda0);
    o.eta = static_cast<Scalar>(board_.perception_eta);
    // A course judged against several vessels may pass this one on the other side from
    // its own decision's: the side rule then chooses.
    o.side_hint = static_cast<std::int8_t>(acts && !traffic->joint_course() ? d.side : 0);
    o.id = kAisIdBase | t.mmsi;
  }
  assert(n <= kCap && "the controller's obstacle list is never overfilled");
  nav.obstacle_count = static_cast<int>(n);
  return static_cast<int>(n);
}

}  // namespace usv::fw
