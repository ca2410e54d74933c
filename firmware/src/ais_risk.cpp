#include "usv/fw/ais_risk.hpp"

#include <cmath>

namespace usv::fw::ais {
namespace {
constexpr double kKnot_mps = 1852.0 / 3600.0;
}  // namespace

control::MovingPoint predict(const AisTarget& t, std::uint64_t now_us) noexcept {
  const double vx = t.sog_mps * std::sin(t.cog_rad), vy = t.sog_mps * std::cos(t.cog_rad);
  return predict(t, vx, vy, now_us);
}

double reporting_interval_s(const AisTarget& t) noexcept {
  if (!t.have_position) return 180.0;
  const double sog = t.sog_mps;
  if (t.ais_class == n2k::AisClass::kB) return sog <= 2.0 * kKnot_mps ? 180.0 : 30.0;
  const bool at_rest = t.nav_status && (*t.nav_status == n2k::AisNavStatus::kAtAnchor ||
                                        *t.nav_status == n2k::AisNavStatus::kMoored);
  if (at_rest && sog <= 3.0 * kKnot_mps) return 180.0;
  if (sog <= 14.0 * kKnot_mps) return 10.0;
  if (sog <= 23.0 * kKnot_mps) return 6.0;
  return 2.0;
}

double domain_radius_m(const AisTarget& t, const AisTargetConfig& cfg) noexcept {
  control::HullSize h;
  h.length_m = static_cast<control::Scalar>(t.size_known ? t.length_m : cfg.default_length_m);
  h.beam_m = static_cast<control::Scalar>(t.size_known ? t.beam_m : cfg.default_beam_m);
  h.have_offsets = t.size_known && t.have_offsets;
  h.ref_from_bow_m = static_cast<control::Scalar>(t.ref_from_bow_m);
  h.ref_from_starboard_m = static_cast<control::Scalar>(t.ref_from_starboard_m);
  return static_cast<double>(
      control::safety_domain_radius_m(h, static_cast<control::Scalar>(t.sog_mps), cfg.domain));
}

bool privileged(const std::optional<n2k::AisNavStatus>& s) noexcept {
  if (!s) return false;
  switch (*s) {
    case n2k::AisNavStatus::kNotUnderCommand:
    case n2k::AisNavStatus::kRestrictedManoeuvrability:
    case n2k::AisNavStatus::kConstrainedByDraught:
    case n2k::AisNavStatus::kEngagedInFishing:
    case n2k::AisNavStatus::kUnderWaySailing:
      return true;
    default:
      return false;
  }
}

double risk_of(const control::MovingPoint& us, const control::MovingPoint& m, double domain_m,
               double horizon_s, control::Cpa& cpa) noexcept {
  cpa = control::compute_cpa(us, m);
  return static_cast<double>(control::traffic_risk(cpa, static_cast<control::Scalar>(domain_m),
                                                   static_cast<control::Scalar>(horizon_s)));
}

double relevance(const AisTarget& t, const OwnShip& own, std::uint64_t now_us,
                 const AisTargetConfig& cfg) noexcept {
  if (!t.have_position || !own.valid) return -1.0;
  control::Cpa c;
  return risk_of(own_point(own), predict(t, now_us), domain_radius_m(t, cfg), cfg.risk_horizon_s,
                 c);
}

}  // namespace usv::fw::ais
