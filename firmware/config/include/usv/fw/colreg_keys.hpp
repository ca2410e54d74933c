#pragma once
// The [colreg] keys of a board or a mission file (docs/configuration.md), in the file's units
// (m, s, deg). The board's keys replace control::ColregParams' defaults; a mission's then
// replace the board's, key by key.
#include <optional>

#include "usv/control/angles.hpp"  // kPi
#include "usv/control/colreg.hpp"

namespace usv::fw {

struct ColregKeys {
  std::optional<double> min_cpa_m;
  std::optional<double> engage_tcpa_s;
  std::optional<double> engage_cpa_factor;
  std::optional<double> head_on_sector_deg;
  std::optional<double> overtaking_sector_deg;
  std::optional<double> min_alteration_deg;
  std::optional<double> max_alteration_deg;
  std::optional<double> stand_on_act_tcpa_s;
  std::optional<double> clear_range_factor;
  std::optional<double> clear_hold_s;
};

// `p` with the keys given replaced. Cost: trivial. Does not validate (control::validate).
[[nodiscard]] inline control::ColregParams with_keys(control::ColregParams p,
                                                     const ColregKeys& k) noexcept {
  using S = control::Scalar;
  const auto plain = [](const std::optional<double>& v, S& out) {
    if (v) out = static_cast<S>(*v);
  };
  const auto angle = [](const std::optional<double>& v, S& out) {
    if (v) out = static_cast<S>(*v * (control::kPi / 180.0));
  };
  plain(k.min_cpa_m, p.min_cpa_m);
  plain(k.engage_tcpa_s, p.engage_tcpa_s);
  plain(k.engage_cpa_factor, p.engage_cpa_factor);
  angle(k.head_on_sector_deg, p.head_on_sector_rad);
  angle(k.overtaking_sector_deg, p.overtaking_sector_rad);
  angle(k.min_alteration_deg, p.min_alteration_rad);
  angle(k.max_alteration_deg, p.max_alteration_rad);
  plain(k.stand_on_act_tcpa_s, p.stand_on_act_tcpa_s);
  plain(k.clear_range_factor, p.clear_range_factor);
  plain(k.clear_hold_s, p.clear_hold_s);
  return p;
}

}  // namespace usv::fw
