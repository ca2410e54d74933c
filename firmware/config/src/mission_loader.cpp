// Mission file loader. The accepted schema is the firmware's part of the simulator's
// scenario schema (docs/scenarios.md): [route], [[obstacle]], [controller]. The simulator's
// own tables are recognised and skipped (and reported), everything else is an error.
#include <cmath>
#include <cstdint>
#include <string>

#include "colreg_reader.hpp"
#include "route_reader.hpp"
#include "toml_reader.hpp"
#include "usv/control/geodesy.hpp"
#include "usv/control/horizons.hpp"
#include "usv/fw/board_config.hpp"
#include "usv/fw/mission_config.hpp"

namespace usv::fw {
namespace {

using detail::get;
using detail::Range;
using detail::Reader;

using detail::kMaxLocal_m;
// The widest repulsion band an obstacle may have: beyond a kilometre it would push a
// small boat's whole route, far outside any horizon the controller looks over.
constexpr double kMaxInfluence_m = 1000.0;

// The documented defaults of ControllerConfig are the control core's.
static_assert(ControllerConfig{}.Np == control::kDefaultNp, "default Np drifted from horizons.hpp");
static_assert(ControllerConfig{}.Nc == control::kDefaultNc, "default Nc drifted from horizons.hpp");
static_assert(control::is_compiled_horizon(control::kDefaultNp, control::kDefaultNc),
              "the default horizons must be compiled");

std::string compiled_pairs_text() {
  std::string s;
  for (const control::HorizonPair& p : control::kCompiledHorizons) {
    if (!s.empty()) s += ", ";
    s += "(" + std::to_string(p.np) + ", " + std::to_string(p.nc) + ")";
  }
  return s;
}

ConfigStatus read_obstacles(Reader& rd, const toml::table& root, MissionConfig& m) {
  const toml::node* n = root.get("obstacle");
  m.obstacle_count = 0;
  if (n == nullptr) return ConfigStatus::kOk;
  const toml::array* a = n->as_array();
  if (a == nullptr || !a->is_array_of_tables()) {
    return rd.fail(
        ConfigStatus::kWrongType, "obstacle", n,
        std::string("wrong type: expected [[obstacle]] tables, got ") + detail::type_name(*n));
  }
  if (a->size() > kMaxObstacles) {
    return rd.fail(ConfigStatus::kTooMany, "obstacle", n,
                   std::to_string(a->size()) + " obstacles (accepted: at most " +
                       std::to_string(kMaxObstacles) + ")");
  }
  const Range xy{-kMaxLocal_m, kMaxLocal_m, "m"};
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::table* t = a->get(i)->as_table();
    const std::string k = "obstacle[" + std::to_string(i) + "]";
    USV_TRY(rd.check_keys(
        *t, k, {"x_m", "y_m", "diameter_m", "safety_factor", "eta", "xi", "vx_mps", "vy_mps"}));
    MissionObstacle o{};
    USV_TRY(rd.number(t, k, "x_m", xy, true, o.x_m));
    USV_TRY(rd.number(t, k, "y_m", xy, true, o.y_m));
    USV_TRY(rd.number(t, k, "diameter_m", Range{0.0, 500.0, "m", true}, true, o.diameter_m));
    USV_TRY(rd.number(t, k, "safety_factor", Range{1.0, 50.0, ""}, true, o.safety_factor));
    USV_TRY(rd.number(t, k, "eta", Range{0.0, 1e6, ""}, true, o.eta));
    USV_TRY(rd.number(t, k, "xi", Range{0.0, 10.0, ""}, true, o.xi));
    USV_TRY(rd.number(t, k, "vx_mps", Range{-10.0, 10.0, "m/s"}, false, o.vx_mps));
    USV_TRY(rd.number(t, k, "vy_mps", Range{-10.0, 10.0, "m/s"}, false, o.vy_mps));
    const double radius_m = o.diameter_m / 2.0;
    const double d0_m = o.safety_factor * radius_m;
    if (!(d0_m <= kMaxInfluence_m)) {
      return rd.fail(
          ConfigStatus::kInconsistent, k + ".safety_factor", get(t, "safety_factor"),
          "influence distance d0 = safety_factor * diameter_m / 2 = " + detail::number_text(d0_m) +
              " m (accepted: at most " + detail::number_text(kMaxInfluence_m) +
              " m, or the repulsion acts over the whole route)");
    }
    // A fixed obstacle over a waypoint makes the route impossible: the boat would have to
    // start inside it or enter it to arrive. A moving one may have left by then.
    if (o.vx_mps == 0.0 && o.vy_mps == 0.0) {
      for (std::size_t w = 0; w < m.waypoint_count; ++w) {
        const double d = std::hypot(m.waypoints[w].x_m - o.x_m, m.waypoints[w].y_m - o.y_m);
        if (d < radius_m) {
          const std::string which = w == 0                      ? " (the start)"
                                    : w + 1 == m.waypoint_count ? " (the goal)"
                                                                : "";
          return rd.fail(ConfigStatus::kInconsistent, k, a->get(i),
                         "covers waypoint " + std::to_string(w) + which + ": it is " +
                             detail::number_text(d) + " m from the obstacle's centre, inside its " +
                             detail::number_text(radius_m) +
                             " m radius (accepted: every waypoint outside every fixed obstacle)");
        }
      }
    }
    m.obstacles[i] = o;
  }
  m.obstacle_count = a->size();
  return ConfigStatus::kOk;
}

ConfigStatus read_controller(Reader& rd, const toml::table& root, MissionConfig& m) {
  const toml::table* t = nullptr;
  USV_TRY(rd.table(root, "", "controller", false, t));
  ControllerConfig& c = m.controller;
  c = ControllerConfig{};
  if (t == nullptr) return ConfigStatus::kOk;
  USV_TRY(rd.check_keys(
      *t, "controller",
      {"Np", "Nc", "Ts_s", "Q", "R", "H", "K", "T", "risk_gain", "xi", "discretisation"}));
  std::int64_t np = c.Np;
  std::int64_t nc = c.Nc;
  USV_TRY(rd.integer(t, "controller", "Np", 1, 200, false, np));
  USV_TRY(rd.integer(t, "controller", "Nc", 1, 200, false, nc));
  if (nc > np) {
    return rd.fail(ConfigStatus::kInconsistent, "controller.Nc", get(t, "Nc"),
                   "Nc = " + std::to_string(nc) + " exceeds Np = " + std::to_string(np) +
                       " (accepted: Nc <= Np)");
  }
  if (!control::is_compiled_horizon(static_cast<int>(np), static_cast<int>(nc))) {
    const toml::node* where = get(t, "Np") != nullptr ? get(t, "Np") : get(t, "Nc");
    return rd.fail(ConfigStatus::kOutOfRange,
                   get(t, "Np") != nullptr ? "controller.Np" : "controller.Nc", where,
                   "(Np, Nc) = (" + std::to_string(np) + ", " + std::to_string(nc) +
                       ") is not compiled into this firmware (accepted (Np, Nc) pairs: " +
                       compiled_pairs_text() + ")");
  }
  c.Np = static_cast<int>(np);
  c.Nc = static_cast<int>(nc);
  USV_TRY(rd.number(t, "controller", "Ts_s", Range{0.001, 10.0, "s"}, false, c.Ts_s));
  if (std::fabs(c.Ts_s - control::tuning::kTs_s) > 1e-9) {
    return rd.fail(ConfigStatus::kOutOfRange, "controller.Ts_s", get(t, "Ts_s"),
                   "unsupported sample period " + detail::number_text(c.Ts_s) +
                       " s (accepted: only " + detail::number_text(control::tuning::kTs_s) +
                       " s, the firmware tick)");
  }
  c.Ts_s = control::tuning::kTs_s;
  if (const toml::node* q = get(t, "Q"); q != nullptr) {
    const toml::array* a = q->as_array();
    const Range qr{0.0, 1e6, ""};
    const std::string accepted =
        "an array of 3 numbers [q_r, q_psi, q_e], each " + detail::range_text(qr);
    if (a == nullptr || a->size() != 3) {
      return rd.fail(ConfigStatus::kWrongType, "controller.Q", q,
                     "wrong type: expected " + accepted + ", got " +
                         (a == nullptr ? std::string(detail::type_name(*q))
                                       : "an array of " + std::to_string(a->size())));
    }
    USV_TRY(rd.number_node(*a->get(0), "controller.Q[0]", qr, c.q_r));
    USV_TRY(rd.number_node(*a->get(1), "controller.Q[1]", qr, c.q_psi));
    USV_TRY(rd.number_node(*a->get(2), "controller.Q[2]", qr, c.q_e));
    if (c.q_r + c.q_psi + c.q_e <= 0.0) {
      return rd.fail(ConfigStatus::kOutOfRange, "controller.Q", q,
                     "all weights are zero: nothing would be tracked (accepted: " + accepted +
                         ", not all zero)");
    }
  }
  // R is the Hessian's diagonal: a subnormal or tiny R leaves the QP without curvature
  // where the rudder is unconstrained (its condition number grows as 1/R).
  USV_TRY(rd.number(t, "controller", "R", Range{1e-6, 1e6, ""}, false, c.R));
  USV_TRY(rd.number(t, "controller", "H", Range{0.0, 1e6, ""}, false, c.H));
  if (get(t, "K") != nullptr) {
    double k = 0.0;
    USV_TRY(rd.number(t, "controller", "K", Range{0.0, 10.0, "1/s", true}, true, k));
    c.K_per_s = k;
  }
  if (get(t, "T") != nullptr) {
    double tt = 0.0;
    USV_TRY(rd.number(t, "controller", "T", Range{0.0, 100.0, "s", true}, true, tt));
    c.T_s = tt;
  }
  USV_TRY(rd.number(t, "controller", "risk_gain", Range{0.0, 100.0, ""}, false, c.risk_gain));
  USV_TRY(rd.number(t, "controller", "xi", Range{0.0, 10.0, "1/s"}, false, c.xi_per_s));
  std::size_t w = c.discretisation == Discretisation::kEuler ? 0 : 1;
  USV_TRY(rd.word(t, "controller", "discretisation", {"euler", "zoh"}, false, w));
  c.discretisation = w == 0 ? Discretisation::kEuler : Discretisation::kZoh;
  return ConfigStatus::kOk;
}

template <std::size_t N>
ConfigStatus fixed(Reader& rd, const toml::table* t, std::string_view key, FixedString<N>& out) {
  std::string v;
  USV_TRY(rd.string(t, "", key, 1, FixedString<N>::kCapacity, true, v));
  if (!out.assign(v)) {
    return rd.fail(ConfigStatus::kTooLong, key, get(t, key), "does not fit its storage");
  }
  return ConfigStatus::kOk;
}

// [colreg]: the board's keys this mission replaces, each in the board's range. Only the two
// alteration limits given together can be checked against each other here; with the board's
// keys they are checked when the autopilot starts (Autopilot::init).
ConfigStatus read_colreg(Reader& rd, const toml::table& root, MissionConfig& m) {
  const toml::table* t = nullptr;
  USV_TRY(detail::read_colreg_keys(rd, root, m.colreg, t));
  const ColregKeys& k = m.colreg;
  if (k.min_alteration_deg && k.max_alteration_deg &&
      *k.max_alteration_deg < *k.min_alteration_deg) {
    return rd.fail(ConfigStatus::kInconsistent, "colreg.max_alteration_deg",
                   t->get("max_alteration_deg"), "must be at least colreg.min_alteration_deg");
  }
  return ConfigStatus::kOk;
}

ConfigStatus load(Reader& rd, const toml::table& root, MissionConfig& m) {
  m = MissionConfig{};
  if (root.get("board") != nullptr && root.get("route") == nullptr) {
    return rd.fail(ConfigStatus::kUnknownKey, "board", root.get("board"),
                   "a [board] table in a mission file: is this a board file? (usv-autopilot "
                   "--board BOARD.toml --mission MISSION.toml)");
  }
  USV_TRY(rd.check_keys(root, "",
                        {"name", "route", "obstacle", "controller", "duration_s", "seed", "vessel",
                         "start", "environment", "fault", "identify", "traffic", "colreg"}));
  USV_TRY(fixed(rd, &root, "name", m.name));
  USV_TRY(detail::read_route(rd, root, m));
  USV_TRY(read_obstacles(rd, root, m));
  USV_TRY(read_controller(rd, root, m));
  USV_TRY(read_colreg(rd, root, m));
  // The simulator validates its own tables; the firmware only notes that they were there.
  const std::pair<const char*, std::uint32_t> sim_only[] = {
      {"duration_s", kSimDurationS},    {"seed", kSimSeed},
      {"vessel", kSimVessel},           {"start", kSimStart},
      {"environment", kSimEnvironment}, {"fault", kSimFault},
      {"identify", kSimIdentify},       {"traffic", kSimTraffic}};
  for (const auto& [key, flag] : sim_only) {
    if (root.get(key) != nullptr) m.simulator_only |= flag;
  }
  return ConfigStatus::kOk;
}

}  // namespace

ConfigStatus load_mission_from_string(std::string_view toml_text, std::string_view source_name,
                                      MissionConfig& out, ConfigError& err) {
  err = ConfigError{};
  Reader rd(source_name, err);
  toml::table root;
  USV_TRY(rd.parse_text(toml_text, root));
  return load(rd, root, out);
}

ConfigStatus load_mission(const std::string& path, MissionConfig& out, ConfigError& err) {
  err = ConfigError{};
  Reader rd(path, err);
  toml::table root;
  USV_TRY(rd.parse_file(path, InputKind::kMission, root));
  return load(rd, root, out);
}

std::string simulator_only_note(const MissionConfig& mission, std::string_view source_name) {
  if (mission.simulator_only == 0) return {};
  const std::pair<const char*, std::uint32_t> names[] = {
      {"duration_s", kSimDurationS},      {"seed", kSimSeed},
      {"[vessel]", kSimVessel},           {"[start]", kSimStart},
      {"[environment]", kSimEnvironment}, {"[[fault]]", kSimFault},
      {"[identify]", kSimIdentify},       {"[[traffic]]", kSimTraffic}};
  std::string list;
  for (const auto& [name, flag] : names) {
    if ((mission.simulator_only & flag) == 0) continue;
    if (!list.empty()) list += ", ";
    list += name;
  }
  return std::string(source_name) + ": simulator-only, ignored by the firmware: " + list;
}

}  // namespace usv::fw
