#include "run_checks.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace usv::sim::test {
namespace {

constexpr const char* kHeader =
    "t_s,x_m,y_m,heading_deg,yaw_rate_dps,xte_m,heading_error_deg,rudder_cmd_deg,rudder_deg,mode";

struct Row {
  double t, x, y, hdg, r, xte, herr, cmd, rud;
  std::string mode;
};

struct Obs {
  double x, y, radius, lambda0, vx, vy;
};

struct Fault {
  std::string kind;
  double start, end;
};

double num(const toml::node* n, double def) {
  if (n == nullptr) return def;
  if (auto v = n->value<double>()) return *v;
  return def;
}

// Unsigned distance to the polyline and the along-route distance of the foot point. The
// first and last segments extend beyond their ends (the vessel starts before the route
// and runs on past the goal in ARRIVED, holding the last leg's course).
void polyline(const std::vector<std::pair<double, double>>& w, double x, double y, double& dist,
              double& along) {
  dist = 1e18;
  along = 0;
  double acc = 0;
  for (std::size_t i = 0; i + 1 < w.size(); ++i) {
    const double ax = w[i].first, ay = w[i].second;
    const double bx = w[i + 1].first, by = w[i + 1].second;
    const double L = std::hypot(bx - ax, by - ay);
    double s = ((x - ax) * (bx - ax) + (y - ay) * (by - ay)) / L;
    if (i > 0) s = std::max(0.0, s);
    if (i + 2 < w.size()) s = std::min(L, s);
    const double fx = ax + (bx - ax) * s / L, fy = ay + (by - ay) * s / L;
    const double d = std::hypot(x - fx, y - fy);
    if (d < dist) {
      dist = d;
      along = acc + s;
    }
    acc += L;
  }
}

std::map<std::string, std::string> flat_json(const std::string& path) {
  std::map<std::string, std::string> kv;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const auto q1 = line.find('"');
    if (q1 == std::string::npos) continue;
    const auto q2 = line.find('"', q1 + 1);
    const auto colon = line.find(':', q2);
    if (q2 == std::string::npos || colon == std::string::npos) continue;
    std::string v = line.substr(colon + 1);
    while (!v.empty() && (v.back() == ',' || v.back() == ' ')) v.pop_back();
    while (!v.empty() && v.front() == ' ') v.erase(0, 1);
    kv[line.substr(q1 + 1, q2 - q1 - 1)] = v;
  }
  return kv;
}

}  // namespace

std::vector<std::string> check_run(const std::string& scenario_path, const std::string& out_dir,
                                   CheckSummary* summary) {
  std::vector<std::string> fail;
  auto F = [&](const std::string& s) { fail.push_back(s); };
  toml::parse_result pr = toml::parse_file(scenario_path);
  if (!pr) {
    F(scenario_path + ": does not parse");
    return fail;
  }
  const toml::table& t = pr.table();
  std::vector<std::pair<double, double>> wps;
  if (const toml::array* a = t["route"]["waypoints_m"].as_array()) {
    for (const auto& p : *a) {
      const toml::array* q = p.as_array();
      wps.emplace_back(num(q->get(0), 0), num(q->get(1), 0));
    }
  }
  const double accept = num(t["route"]["acceptance_radius_m"].node(), 3.0);
  const double limit_deg = num(t["vessel"]["rudder_limit_deg"].node(), 30.0);
  std::vector<Obs> obs;
  if (const toml::array* a = t["obstacle"].as_array()) {
    for (const auto& o : *a) {
      const toml::table& ot = *o.as_table();
      obs.push_back({num(ot.get("x_m"), 0), num(ot.get("y_m"), 0),
                     0.5 * num(ot.get("diameter_m"), 0), num(ot.get("safety_factor"), 0),
                     num(ot.get("vx_mps"), 0), num(ot.get("vy_mps"), 0)});
    }
  }
  std::vector<Fault> faults;
  if (const toml::array* a = t["fault"].as_array()) {
    for (const auto& o : *a) {
      const toml::table& ft = *o.as_table();
      faults.push_back({ft.get("kind")->value_or(std::string()), num(ft.get("start_s"), 0),
                        num(ft.get("end_s"), 0)});
    }
  }

  std::ifstream csv(out_dir + "/trajectory.csv");
  std::string line;
  if (!std::getline(csv, line) || line != kHeader) {
    F("trajectory.csv header is not the documented one: " + line);
    return fail;
  }
  std::vector<Row> rows;
  while (std::getline(csv, line)) {
    std::stringstream ss(line);
    Row r{};
    char c;
    ss >> r.t >> c >> r.x >> c >> r.y >> c >> r.hdg >> c >> r.r >> c >> r.xte >> c >> r.herr >> c >>
        r.cmd >> c >> r.rud >> c;
    std::getline(ss, r.mode);
    if (!ss && !ss.eof()) {
      F("bad CSV row: " + line);
      return fail;
    }
    rows.push_back(r);
  }
  if (rows.size() < 10) {
    F("trajectory.csv has only " + std::to_string(rows.size()) + " rows");
    return fail;
  }
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (std::fabs(rows[i].t - rows[i - 1].t - 0.08) > 1e-6) {
      F("rows are not one per 0.08 s tick at t=" + std::to_string(rows[i].t));
      break;
    }
  }

  // Clearance (rows only: 0.16 m of travel between rows at 2 m/s).
  double min_clear = 1e9;
  for (const Row& r : rows) {
    for (const Obs& o : obs) {
      min_clear = std::min(
          min_clear, std::hypot(r.x - (o.x + o.vx * r.t), r.y - (o.y + o.vy * r.t)) - o.radius);
    }
  }
  if (!obs.empty() && min_clear < 1.0) {
    F("minimum clearance " + std::to_string(min_clear) + " m < 1.0 m");
  }
  // Back on the path after the last obstacle: once past it (along the route), the vessel
  // comes within 0.5 m of the path; over the last 10 s its RMS distance is <= 0.5 m and,
  // without sensor noise or waves, it stays within 0.5 m for the last 5 s.
  double last_obstacle_along = -1e18;
  for (const Obs& o : obs) {
    double d, al;
    polyline(wps, o.x, o.y, d, al);
    last_obstacle_along = std::max(last_obstacle_along, al);
  }
  const bool noisy = num(t["environment"]["heading_noise_deg"].node(), 0) > 0 ||
                     num(t["environment"]["position_noise_m"].node(), 0) > 0 ||
                     num(t["environment"]["velocity_noise_mps"].node(), 0) > 0 ||
                     num(t["environment"]["wave_yaw_rate_dps"].node(), 0) > 0;
  const double t_end = rows.back().t;
  double returned_t = -1.0, sum_sq = 0, worst_last5 = 0;
  std::size_t n_last10 = 0;
  for (const Row& r : rows) {
    double d, al;
    polyline(wps, r.x, r.y, d, al);
    if (returned_t < 0 && al > last_obstacle_along && d <= 0.5) returned_t = r.t;
    if (r.t >= t_end - 10.0) {
      sum_sq += d * d;
      ++n_last10;
    }
    if (r.t >= t_end - 5.0) worst_last5 = std::max(worst_last5, d);
  }
  const double rms_last10 =
      std::sqrt(sum_sq / static_cast<double>(std::max<std::size_t>(n_last10, 1)));
  if (returned_t < 0) F("never back within 0.5 m of the path after the last obstacle");
  if (rms_last10 > 0.5)
    F("RMS distance to the path over the last 10 s " + std::to_string(rms_last10) + " m > 0.5 m");
  if (!noisy && worst_last5 > 0.5) {
    F("distance to the path in the last 5 s up to " + std::to_string(worst_last5) + " m > 0.5 m");
  }
  // Rudder wear under sensor noise: a noisy run reverses the commanded rudder at most 30
  // times a minute (a reversal: the order turns back by more than 0.5 deg from its last
  // extreme), recounted here from the rows, and, outside an identification manoeuvre
  // (whose zig-zag and the return from it are the run's second half), tracks within 0.3 m
  // RMS over the second half.
  const bool sensor_noise = num(t["environment"]["heading_noise_deg"].node(), 0) > 0 ||
                            num(t["environment"]["rate_noise_dps"].node(), 0) > 0 ||
                            num(t["environment"]["position_noise_m"].node(), 0) > 0 ||
                            num(t["environment"]["velocity_noise_mps"].node(), 0) > 0;
  if (sensor_noise && rows.size() > 1) {
    constexpr double kHysteresisDeg = 0.5;
    constexpr double kMaxReversalsPerMin = 30.0;
    // Before a direction is taken the order may wander either way: the first move beyond
    // the hysteresis from the lowest (highest) angle so far sets it, and is no reversal.
    int direction = 0;
    double lo = rows.front().cmd, hi = rows.front().cmd, extreme = rows.front().cmd;
    std::size_t reversals = 0;
    for (const Row& r : rows) {
      const double a = r.cmd;
      if (direction == 0) {
        lo = std::min(lo, a);
        hi = std::max(hi, a);
        if (a > lo + kHysteresisDeg) direction = 1;
        if (a < hi - kHysteresisDeg) direction = -1;
        extreme = a;
      } else if (direction * (a - extreme) > 0) {
        extreme = a;
      } else if (std::fabs(a - extreme) > kHysteresisDeg) {
        ++reversals;
        direction = -direction;
        extreme = a;
      }
    }
    const double minutes = (rows.back().t - rows.front().t) / 60.0;
    const double per_min = static_cast<double>(reversals) / minutes;
    std::printf("rudder reversals %.1f/min (recounted from the rows)\n", per_min);
    if (per_min > kMaxReversalsPerMin)
      F("rudder reversals " + std::to_string(per_min) + "/min under noise, more than " +
        std::to_string(kMaxReversalsPerMin));
    if (t["identify"].as_table() == nullptr) {
      double sq = 0;
      std::size_t n = 0;
      for (const Row& r : rows) {
        if (r.t < 0.5 * t_end) continue;
        sq += r.xte * r.xte;
        ++n;
      }
      const double rms2 = std::sqrt(sq / static_cast<double>(std::max<std::size_t>(n, 1)));
      std::printf("second-half RMS xte %.3f m\n", rms2);
      if (rms2 > 0.3) F("second-half RMS xte " + std::to_string(rms2) + " m > 0.3 m under noise");
    }
  }
  // An identification run steers the route with a model the manoeuvre has just shown to be
  // wrong (the identified one is only reported, never used): it must still settle after the
  // manoeuvre, not hunt. Over the run's second half (the return from the zig-zag and the
  // track after it): the order at its limit for at most 2 s at a stretch, and RMS xte at most
  // 0.5 m (looser than the 0.3 m of a noisy run, whose second half holds no manoeuvre).
  if (t["identify"].as_table() != nullptr) {
    constexpr double kMaxSaturatedStretch_s = 2.0;
    constexpr double kMaxSettledRmsXte_m = 0.5;
    double stretch_from = -1, longest = 0, sq = 0;
    std::size_t n = 0;
    for (const Row& r : rows) {
      if (r.t < 0.5 * t_end) continue;
      sq += r.xte * r.xte;
      ++n;
      if (std::fabs(r.cmd) >= limit_deg - 0.01) {
        if (stretch_from < 0) stretch_from = r.t;
        longest = std::max(longest, r.t - stretch_from + 0.08);
      } else {
        stretch_from = -1;
      }
    }
    const double rms2 = std::sqrt(sq / static_cast<double>(std::max<std::size_t>(n, 1)));
    std::printf(
        "after the manoeuvre: second-half RMS xte %.3f m, longest saturated stretch %.2f s\n", rms2,
        longest);
    if (longest > kMaxSaturatedStretch_s)
      F("rudder order at its limit for " + std::to_string(longest) +
        " s at a stretch in the second half of an identification run (hunting)");
    if (rms2 > kMaxSettledRmsXte_m)
      F("second-half RMS xte " + std::to_string(rms2) +
        " m > 0.5 m after the identification manoeuvre (not settled)");
  }
  // Goal.
  double goal_t = -1;
  for (const Row& r : rows) {
    if (std::hypot(r.x - wps.back().first, r.y - wps.back().second) <= accept) {
      goal_t = r.t;
      break;
    }
  }
  if (goal_t < 0) F("goal not reached");
  // Rudder limits.
  double max_rud = 0;
  for (const Row& r : rows) {
    max_rud = std::max(max_rud, std::fabs(r.rud));
    if (std::fabs(r.rud) > limit_deg + 1e-3 || std::fabs(r.cmd) > limit_deg + 0.01) {
      F("rudder beyond the limit at t=" + std::to_string(r.t));
      break;
    }
    if (!std::isfinite(r.cmd)) {
      F("non-finite rudder command");
      break;
    }
  }
  // metrics.json agrees with the recomputation.
  const auto m = flat_json(out_dir + "/metrics.json");
  static const char* const kKeys[] = {"collided",           "min_clearance_m",
                                      "max_abs_xte_m",      "rms_xte_m",
                                      "final_xte_m",        "goal_reached",
                                      "time_to_goal_s",     "rudder_saturation_fraction",
                                      "max_abs_rudder_deg", "rudder_reversals_per_min",
                                      "qp_iterations_max",  "qp_fallbacks",
                                      "tick_overruns",      "failsafe_entries",
                                      "frames_rejected"};
  for (const char* k : kKeys) {
    if (m.find(k) == m.end()) F(std::string("metrics.json lacks ") + k);
  }
  if (m.count("collided") && m.at("collided") != "false") F("metrics.json says collided");
  if (m.count("goal_reached") && m.at("goal_reached") != "true")
    F("metrics.json: goal not reached");
  if (!obs.empty() && m.count("min_clearance_m")) {
    const double j = std::atof(m.at("min_clearance_m").c_str());
    // metrics.json is at integration-step resolution: never larger than the row minimum.
    if (j > min_clear + 1e-3 || j < min_clear - 0.2) {
      F("metrics.json min_clearance_m " + m.at("min_clearance_m") + " vs recomputed " +
        std::to_string(min_clear));
    }
  }
  if (m.count("max_abs_rudder_deg") &&
      std::fabs(std::atof(m.at("max_abs_rudder_deg").c_str()) - max_rud) > 0.01) {
    F("metrics.json max_abs_rudder_deg disagrees");
  }
  // [identify]: the firmware's identification against the plant the scenario describes
  // (the plant's own K, T and nozzle offset): K within 10 %, T within 15 %, the offset
  // within 0.5 deg, the speed within 0.05 m/s.
  // A 3-DOF hull, or the second-order Nomoto plant (a zero and a second pole the first-order
  // fit averages at the zig-zag's frequencies), has no true first-order K and T: the
  // manoeuvre must end identified at the scenario's speed with positive K and T, and every
  // scenario beside it that steers the same plant (model, speed and, when given, K and T)
  // with a [controller] model must carry what was identified (within 1 %), so that model
  // cannot drift from what IDENTIFY measures.
  const std::string plant_model = t["vessel"]["model"].value_or(std::string());
  const bool no_first_order_truth = plant_model == "maneuvering3dof" || plant_model == "nomoto2";
  if (t["identify"].as_table() != nullptr && no_first_order_truth) {
    double iK = 0, iT = 0, iU = 0;
    const auto get_val = [&m](const char* k, double& v) {
      if (!m.count(k) || m.at(k) == "null") return false;
      v = std::atof(m.at(k).c_str());
      return true;
    };
    const double U = num(t["vessel"]["speed_mps"].node(), 0);
    if (!m.count("outcome") || m.at("outcome") != "\"identified\"") {
      F("metrics.json: identified.outcome is " +
        (m.count("outcome") ? m.at("outcome") : std::string("missing")));
    } else if (!get_val("K", iK) || !get_val("T", iT) || !get_val("speed_mps", iU) || !(iK > 0) ||
               !(iT > 0)) {
      F("metrics.json: identified lacks a positive K, T or the speed");
    } else {
      std::printf("identified on the %s plant: K=%.4f T=%.4f speed=%.2f m/s\n", plant_model.c_str(),
                  iK, iT, iU);
      if (std::fabs(iU - U) > 0.05) F("identified speed " + std::to_string(iU));
      std::error_code ec;
      const auto dir = std::filesystem::path(scenario_path).parent_path();
      int steered_with_it = 0;
      for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
        if (e.path().extension() != ".toml" || e.path() == std::filesystem::path(scenario_path))
          continue;
        toml::parse_result other = toml::parse_file(e.path().string());
        if (!other) continue;
        const toml::table& o = other.table();
        if (o["vessel"]["model"].value_or(std::string()) != plant_model ||
            o["controller"].as_table() == nullptr || num(o["vessel"]["speed_mps"].node(), 0) != U ||
            num(o["vessel"]["K"].node(), 0) != num(t["vessel"]["K"].node(), 0) ||
            num(o["vessel"]["T"].node(), 0) != num(t["vessel"]["T"].node(), 0))
          continue;
        ++steered_with_it;
        const double cK = num(o["controller"]["K"].node(), 0);
        const double cT = num(o["controller"]["T"].node(), 0);
        if (std::fabs(cK - iK) > 0.01 * iK || std::fabs(cT - iT) > 0.01 * iT) {
          F(e.path().filename().string() + ": [controller] K=" + std::to_string(cK) +
            " T=" + std::to_string(cT) + " is not what IDENTIFY measured");
        }
      }
      std::printf("%d scenario(s) steer this plant with the identified model\n", steered_with_it);
      if (steered_with_it == 0)
        F("no scenario beside it steers this plant with the identified model");
    }
  } else if (t["identify"].as_table() != nullptr) {
    const double K = num(t["vessel"]["K"].node(), 0), T = num(t["vessel"]["T"].node(), 0);
    const double off = num(t["vessel"]["rudder_offset_deg"].node(), 0);
    const double U = num(t["vessel"]["speed_mps"].node(), 0);
    const auto get_num = [&m](const char* k, double& v) {
      if (!m.count(k) || m.at(k) == "null") return false;
      v = std::atof(m.at(k).c_str());
      return true;
    };
    double iK = 0, iT = 0, ioff = 0, iU = 0, rms = 0;
    if (!m.count("outcome") || m.at("outcome") != "\"identified\"") {
      F("metrics.json: identified.outcome is " +
        (m.count("outcome") ? m.at("outcome") : std::string("missing")));
    } else if (!get_num("K", iK) || !get_num("T", iT) || !get_num("rudder_offset_deg", ioff) ||
               !get_num("speed_mps", iU) || !get_num("fit_rms_degps", rms)) {
      F("metrics.json: identified lacks K, T, rudder_offset_deg, speed_mps or fit_rms_degps");
    } else {
      std::printf(
          "identified: K=%.4f (plant %.4f) T=%.4f (%.4f) offset=%+.2f deg (%+.2f) "
          "speed=%.2f m/s residual=%.3f deg/s\n",
          iK, K, iT, T, ioff, off, iU, rms);
      if (std::fabs(iK - K) > 0.10 * K)
        F("identified K " + std::to_string(iK) + " vs " + std::to_string(K));
      if (std::fabs(iT - T) > 0.15 * T)
        F("identified T " + std::to_string(iT) + " vs " + std::to_string(T));
      if (std::fabs(ioff - off) > 0.5) {
        F("identified offset " + std::to_string(ioff) + " deg vs " + std::to_string(off));
      }
      if (std::fabs(iU - U) > 0.05) F("identified speed " + std::to_string(iU));
    }
  }
  // Fault scenarios.
  for (const Fault& f : faults) {
    if (f.kind == "heading_stop") {
      if (!m.count("failsafe_entries") || std::atoi(m.at("failsafe_entries").c_str()) < 1) {
        F("heading dropout: no failsafe entry reported");
      }
      if (m.count("alarm_flags_seen") &&
          m.at("alarm_flags_seen").find("heading_stale") == std::string::npos) {
        F("heading dropout: heading_stale alarm never seen");
      }
      // The window really had no heading frames (PGN 127250 = 0x1F112) on the bus.
      std::ifstream dump(out_dir + "/candump.log");
      std::string l;
      std::size_t in_window = 0, total = 0;
      while (std::getline(dump, l)) {
        if (l.size() < 30 || l[0] != '(') continue;
        const double ts = std::atof(l.c_str() + 1);
        const auto sp = l.find(' ', l.find(')') + 2);
        const std::string id = l.substr(sp + 1, 8);
        if (id.substr(2, 4) == "F112") {
          ++total;
          if (ts > f.start + 1e-6 && ts < f.end - 1e-6) ++in_window;
        }
      }
      if (total == 0 || in_window != 0) F("candump.log: heading frames inside the dropout window");
      // Recovery: TRACK again after the window.
      bool recovered = false;
      for (const Row& r : rows) {
        if (r.t > f.end + 1.0 && r.mode == "TRACK") recovered = true;
      }
      if (!recovered) F("heading dropout: not back in TRACK after the window");
    }
    if (f.kind == "rudder_jam") {
      if (!m.count("alarm_flags_seen") ||
          m.at("alarm_flags_seen").find("rudder_jam") == std::string::npos) {
        F("jammed rudder: no rudder_jam alarm reported");
      }
      double held = 1e9;
      for (const Row& r : rows) {
        if (r.t > f.start + 0.02 && r.t < f.end - 0.02) {
          if (held > 1e8) held = r.rud;
          if (std::fabs(r.rud - held) > 1e-6) {
            F("jammed rudder moved at t=" + std::to_string(r.t));
            break;
          }
        }
      }
    }
  }
  if (summary != nullptr) {
    summary->min_clearance_m = min_clear;
    summary->return_time_s = returned_t;
    summary->goal_time_s = goal_t;
    summary->max_abs_rudder_deg = max_rud;
    summary->rows = rows.size();
  }
  return fail;
}

std::vector<std::string> compare_trajectories(const std::string& a, const std::string& b) {
  std::vector<std::string> fail;
  std::ifstream fa(a), fb(b);
  if (!fa || !fb) {
    fail.push_back("cannot open " + (fa ? b : a));
    return fail;
  }
  std::string la, lb;
  std::size_t n = 0;
  for (;;) {
    const bool ga = static_cast<bool>(std::getline(fa, la));
    const bool gb = static_cast<bool>(std::getline(fb, lb));
    if (!ga && !gb) break;
    ++n;
    if (ga != gb) {
      fail.push_back("different number of rows (line " + std::to_string(n) + ")");
      break;
    }
    if (la != lb) {
      fail.push_back("line " + std::to_string(n) + " differs:\n  " + la + "\n  " + lb);
      break;
    }
  }
  if (n < 10) fail.emplace_back("trajectories too short to compare");
  return fail;
}

namespace {
// x, y and xte of each row (after the documented header); false when unreadable.
bool read_xy_xte(const std::string& path, std::vector<std::array<double, 3>>& out) {
  std::ifstream f(path);
  std::string line;
  if (!f || !std::getline(f, line) || line != kHeader) return false;
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    double t = 0, x = 0, y = 0, hdg = 0, r = 0, xte = 0;
    char c = 0;
    ss >> t >> c >> x >> c >> y >> c >> hdg >> c >> r >> c >> xte;
    if (!ss) return false;
    out.push_back({x, y, xte});
  }
  return true;
}

double rms_xte(const std::vector<std::array<double, 3>>& rows) {
  double s = 0;
  for (const auto& r : rows) s += r[2] * r[2];
  return rows.empty() ? 0.0 : std::sqrt(s / static_cast<double>(rows.size()));
}
}  // namespace

std::vector<std::string> compare_alike(const std::string& a, const std::string& b,
                                       const Likeness& tol, double* max_dpos_m, double* rms_a_m,
                                       double* rms_b_m) {
  std::vector<std::string> fail;
  std::vector<std::array<double, 3>> ra, rb;
  if (!read_xy_xte(a, ra) || !read_xy_xte(b, rb)) {
    fail.push_back("cannot read " + a + " or " + b);
    return fail;
  }
  if (ra.size() < 10 || rb.size() < 10) fail.emplace_back("trajectories too short to compare");
  const std::size_t diff = ra.size() > rb.size() ? ra.size() - rb.size() : rb.size() - ra.size();
  if (diff > tol.rows_diff) {
    fail.push_back("row counts " + std::to_string(ra.size()) + " and " + std::to_string(rb.size()) +
                   " differ by more than " + std::to_string(tol.rows_diff));
  }
  double dmax = 0;
  for (std::size_t i = 0; i < std::min(ra.size(), rb.size()); ++i) {
    dmax = std::max(dmax, std::hypot(ra[i][0] - rb[i][0], ra[i][1] - rb[i][1]));
  }
  if (dmax > tol.position_m) {
    fail.push_back("positions of one tick up to " + std::to_string(dmax) + " m apart (> " +
                   std::to_string(tol.position_m) + " m)");
  }
  const double qa = rms_xte(ra), qb = rms_xte(rb);
  if (std::fabs(qa - qb) > tol.rms_xte_m) {
    fail.push_back("cross-track RMS " + std::to_string(qa) + " m against " + std::to_string(qb) +
                   " m (> " + std::to_string(tol.rms_xte_m) + " m apart)");
  }
  if (max_dpos_m != nullptr) *max_dpos_m = dmax;
  if (rms_a_m != nullptr) *rms_a_m = qa;
  if (rms_b_m != nullptr) *rms_b_m = qb;
  return fail;
}

std::string file_fnv1a64(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::uint64_t h = 1469598103934665603ull;
  char buf[1 << 14];
  while (in) {
    in.read(buf, sizeof buf);
    const std::streamsize n = in.gcount();
    for (std::streamsize i = 0; i < n; ++i) {
      h ^= static_cast<unsigned char>(buf[i]);
      h *= 1099511628211ull;
    }
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

std::string golden_line(const GoldenRun& run) {
  return run.key + " " + run.trajectory_hash + " " + run.candump_hash;
}

std::vector<std::string> compare_golden(const std::string& golden_path, const GoldenRun& run) {
  std::vector<std::string> fail;
  if (run.trajectory_hash.empty() || run.candump_hash.empty()) {
    fail.push_back(run.key + ": trajectory.csv or candump.log missing");
    return fail;
  }
  std::ifstream in(golden_path);
  if (!in) {
    fail.push_back("cannot open golden file " + golden_path);
    return fail;
  }
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    GoldenRun g;
    ls >> g.key >> g.trajectory_hash >> g.candump_hash;
    if (g.key != run.key) continue;
    if (g.trajectory_hash != run.trajectory_hash || g.candump_hash != run.candump_hash) {
      fail.push_back(run.key + ": behaviour changed: golden " + golden_line(g) + ", this run " +
                     golden_line(run) + " (if intended, record the new line in " + golden_path +
                     " and say why in the commit)");
    }
    return fail;
  }
  fail.push_back(run.key + ": no entry in " + golden_path + "; record: " + golden_line(run));
  return fail;
}

}  // namespace usv::sim::test
