#include "usv/sim/plant.hpp"

#include <cmath>

namespace usv::sim {

const char* to_string(PlantModel m) noexcept {
  switch (m) {
    case PlantModel::kNomoto1:
      return "nomoto1";
    case PlantModel::kNomoto2:
      return "nomoto2";
  }
  return "?";
}

PlantParams make_plant_params(PlantModel model, double K_per_s, double T_s,
                              double speed_mps) noexcept {
  PlantParams p;
  p.model = model;
  p.K_per_s = K_per_s;
  p.T_s = T_s;
  p.speed_mps = speed_mps;
  if (model == PlantModel::kNomoto2) {
    p.T1_s = 1.5 * T_s;
    p.T2_s = 0.25 * T_s;
    p.T3_s = 0.75 * T_s;
    p.sway_per_yaw_m = 0.1;
  }
  return p;
}

double sway_mps(const PlantParams& p, const PlantState& x) noexcept {
  return p.model == PlantModel::kNomoto2 ? -p.sway_per_yaw_m * x[kR] : 0.0;
}

PlantState plant_derivative(const PlantParams& p, const PlantState& x,
                            const PlantInput& u) noexcept {
  PlantState d{};
  const double psi = x[kPsi];
  const double v = sway_mps(p, x);
  const double s = std::sin(psi);
  const double c = std::cos(psi);
  d[kX] = p.speed_mps * s + v * c + u.current_east_mps;
  d[kY] = p.speed_mps * c - v * s + u.current_north_mps;
  d[kPsi] = x[kR];
  if (p.model == PlantModel::kNomoto1) {
    d[kR] = (p.K_per_s * (u.rudder_rad + p.rudder_offset_rad) + u.yaw_disturbance_radps - x[kR]) /
            p.T_s;
    d[kRdot] = 0.0;
  } else {
    d[kR] = x[kRdot];
    const double forcing =
        p.K_per_s * (u.rudder_rad + p.rudder_offset_rad + p.T3_s * u.rudder_rate_radps) +
        u.yaw_disturbance_radps;
    d[kRdot] = (forcing - x[kR] - (p.T1_s + p.T2_s) * x[kRdot]) / (p.T1_s * p.T2_s);
  }
  return d;
}

PlantState plant_step(const PlantParams& p, const PlantState& x, const PlantInput& u,
                      double dt_s) noexcept {
  return rk4_step(x, dt_s, [&](const PlantState& s) { return plant_derivative(p, s, u); });
}

}  // namespace usv::sim
