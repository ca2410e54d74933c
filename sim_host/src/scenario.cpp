#include "usv/sim/scenario.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <initializer_list>
#include <optional>
#include <sstream>

#include "usv/fw/bounded_file.hpp"

namespace usv::sim {

const char* to_string(FaultKind k) noexcept {
  switch (k) {
    case FaultKind::kHeadingStop:
      return "heading_stop";
    case FaultKind::kHeadingFreeze:
      return "heading_freeze";
    case FaultKind::kRateStop:
      return "rate_stop";
    case FaultKind::kRateFreeze:
      return "rate_freeze";
    case FaultKind::kPositionStop:
      return "position_stop";
    case FaultKind::kPositionFreeze:
      return "position_freeze";
    case FaultKind::kCogSogStop:
      return "cogsog_stop";
    case FaultKind::kRudderFeedbackStop:
      return "rudder_feedback_stop";
    case FaultKind::kRudderJam:
      return "rudder_jam";
    case FaultKind::kObstacleSensorStop:
      return "obstacle_sensor_stop";
  }
  return "?";
}

const char* to_string(ScenarioStatus s) noexcept {
  switch (s) {
    case ScenarioStatus::kOk:
      return "ok";
    case ScenarioStatus::kFileError:
      return "file-error";
    case ScenarioStatus::kParseError:
      return "parse-error";
    case ScenarioStatus::kMissingKey:
      return "missing-key";
    case ScenarioStatus::kWrongType:
      return "wrong-type";
    case ScenarioStatus::kOutOfRange:
      return "out-of-range";
    case ScenarioStatus::kUnknownValue:
      return "unknown-value";
    case ScenarioStatus::kUnknownKey:
      return "unknown-key";
  }
  return "?";
}

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// Collects the first error; every getter becomes a no-op once one is recorded, so the
// loader reads straight through without an if after every key.
class Reader {
 public:
  Reader(std::string file, ScenarioError& err) : file_(std::move(file)), err_(err) {}

  [[nodiscard]] bool ok() const { return err_.status == ScenarioStatus::kOk; }

  void fail(ScenarioStatus s, const std::string& key, const toml::node* where,
            const std::string& what) {
    if (!ok()) return;
    err_.status = s;
    err_.key = key;
    std::ostringstream m;
    m << file_;
    if (where != nullptr && where->source().begin.line > 0) {
      m << ':' << where->source().begin.line;
    }
    m << ": " << key << ": " << what;
    err_.message = m.str();
  }

  // A number (integer or float), finite and within [lo, hi]. Missing: the default if one
  // is given, else an error.
  double number(const toml::node* n, const std::string& key, double lo, double hi,
                std::optional<double> def, const toml::node* parent) {
    if (!ok()) return 0.0;
    if (n == nullptr) {
      if (def) return *def;
      fail(ScenarioStatus::kMissingKey, key, parent, "required key is missing");
      return 0.0;
    }
    std::optional<double> v;
    if (const auto* f = n->as_floating_point()) v = f->get();
    if (const auto* i = n->as_integer()) v = static_cast<double>(i->get());
    if (!v) {
      fail(ScenarioStatus::kWrongType, key, n, "expected a number");
      return 0.0;
    }
    if (!std::isfinite(*v) || *v < lo || *v > hi) {
      std::ostringstream m;
      m << "value " << *v << " out of range [" << lo << ", " << hi << "]";
      fail(ScenarioStatus::kOutOfRange, key, n, m.str());
      return 0.0;
    }
    return *v;
  }

  // An integer within [lo, hi]; a float (even 1.0) is a wrong type, not truncated.
  std::int64_t integer(const toml::node* n, const std::string& key, std::int64_t lo,
                       std::int64_t hi, std::optional<std::int64_t> def, const toml::node* parent) {
    if (!ok()) return 0;
    if (n == nullptr) {
      if (def) return *def;
      fail(ScenarioStatus::kMissingKey, key, parent, "required key is missing");
      return 0;
    }
    const auto* i = n->as_integer();
    if (i == nullptr) {
      fail(ScenarioStatus::kWrongType, key, n,
           "expected an integer from " + std::to_string(lo) + " to " + std::to_string(hi));
      return 0;
    }
    if (i->get() < lo || i->get() > hi) {
      fail(ScenarioStatus::kOutOfRange, key, n,
           "value " + std::to_string(i->get()) + " out of range [" + std::to_string(lo) + ", " +
               std::to_string(hi) + "]");
      return 0;
    }
    return i->get();
  }

  // Every key of `t` must be one of `allowed`; `prefix` is t's dotted path with its dot
  // ("" at the top level).
  void keys(const toml::table* t, const std::string& prefix,
            std::initializer_list<const char*> allowed) {
    if (!ok() || t == nullptr) return;
    for (auto&& [k, v] : *t) {
      bool known = false;
      for (const char* a : allowed) known = known || k.str() == a;
      if (known) continue;
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      const toml::node* where = &v;
      if (!ok()) return;
      err_.status = ScenarioStatus::kUnknownKey;
      err_.key = prefix + std::string(k.str());
      std::ostringstream m;
      m << file_;
      const std::uint32_t line =
          k.source().begin.line != 0 ? k.source().begin.line : where->source().begin.line;
      if (line > 0) m << ':' << line;
      m << ": " << err_.key << ": unknown key (accepted in "
        << (prefix.empty() ? std::string("the top level") : prefix.substr(0, prefix.size() - 1))
        << ": " << list << ")";
      err_.message = m.str();
      return;
    }
  }

  std::string string(const toml::node* n, const std::string& key, std::optional<std::string> def,
                     const toml::node* parent) {
    if (!ok()) return {};
    if (n == nullptr) {
      if (def) return *def;
      fail(ScenarioStatus::kMissingKey, key, parent, "required key is missing");
      return {};
    }
    const auto* s = n->as_string();
    if (s == nullptr) {
      fail(ScenarioStatus::kWrongType, key, n, "expected a string");
      return {};
    }
    return s->get();
  }

  // true or false; anything else (1, "yes") is a wrong type.
  bool boolean(const toml::node* n, const std::string& key, bool def) {
    if (!ok() || n == nullptr) return def;
    const auto* b = n->as_boolean();
    if (b == nullptr) {
      fail(ScenarioStatus::kWrongType, key, n, "expected true or false");
      return def;
    }
    return b->get();
  }

  const toml::table* table(const toml::table& root, const std::string& key, bool required) {
    if (!ok()) return nullptr;
    const toml::node* n = root.get(key);
    if (n == nullptr) {
      if (required) fail(ScenarioStatus::kMissingKey, key, &root, "required table is missing");
      return nullptr;
    }
    const auto* t = n->as_table();
    if (t == nullptr) fail(ScenarioStatus::kWrongType, key, n, "expected a table");
    return t;
  }

  // An array of tables ([[name]]); absent = empty.
  const toml::array* table_array(const toml::table& root, const std::string& key) {
    if (!ok()) return nullptr;
    const toml::node* n = root.get(key);
    if (n == nullptr) return nullptr;
    const auto* a = n->as_array();
    if (a == nullptr || !a->is_array_of_tables()) {
      fail(ScenarioStatus::kWrongType, key, n, "expected an array of tables ([[" + key + "]])");
      return nullptr;
    }
    return a;
  }

 private:
  std::string file_;
  ScenarioError& err_;
};

const toml::node* get(const toml::table* t, const char* key) {
  return t == nullptr ? nullptr : t->get(key);
}

void load_vessel(Reader& rd, const toml::table& root, VesselSpec& v) {
  const toml::table* t = rd.table(root, "vessel", true);
  if (t == nullptr) return;
  rd.keys(t, "vessel.",
          {"K", "T", "speed_mps", "model", "rudder_limit_deg", "rudder_rate_dps",
           "rudder_deadband_deg", "rudder_offset_deg", "length_m"});
  const std::string model = rd.string(get(t, "model"), "vessel.model", "nomoto1", t);
  if (rd.ok()) {
    if (model == "nomoto1") {
      v.model = PlantModel::kNomoto1;
    } else if (model == "nomoto2") {
      v.model = PlantModel::kNomoto2;
    } else if (model == "maneuvering3dof") {
      v.model = PlantModel::kManeuvering3dof;
    } else {
      rd.fail(ScenarioStatus::kUnknownValue, "vessel.model", get(t, "model"),
              "unknown model \"" + model +
                  "\" (accepted: \"nomoto1\", \"nomoto2\", \"maneuvering3dof\")");
    }
  }
  // The 3-DOF hull has its own dynamics: K and T are optional there (K is not used, T only
  // sets the yaw disturbance's scale), required for the Nomoto models.
  const bool hull = v.model == PlantModel::kManeuvering3dof;
  v.K_per_s = rd.number(get(t, "K"), "vessel.K", 0.01, 10.0,
                        hull ? std::optional<double>(v.K_per_s) : std::nullopt, t);
  v.T_s = rd.number(get(t, "T"), "vessel.T", 0.01, 100.0,
                    hull ? std::optional<double>(v.T_s) : std::nullopt, t);
  v.speed_mps = rd.number(get(t, "speed_mps"), "vessel.speed_mps", 0.1, 5.0, std::nullopt, t);
  v.length_m = rd.number(get(t, "length_m"), "vessel.length_m", 0.3, 20.0, 1.05, t);
  v.rudder_limit_rad =
      rd.number(get(t, "rudder_limit_deg"), "vessel.rudder_limit_deg", 1.0, 45.0, 30.0, t) *
      kDegToRad;
  v.rudder_rate_radps =
      rd.number(get(t, "rudder_rate_dps"), "vessel.rudder_rate_dps", 1.0, 500.0, 40.0, t) *
      kDegToRad;
  v.rudder_deadband_rad =
      rd.number(get(t, "rudder_deadband_deg"), "vessel.rudder_deadband_deg", 0.0, 5.0, 0.0, t) *
      kDegToRad;
  v.rudder_offset_rad =
      rd.number(get(t, "rudder_offset_deg"), "vessel.rudder_offset_deg", -10.0, 10.0, 0.0, t) *
      kDegToRad;
}

void load_identify(Reader& rd, const toml::table& root, double duration_s, IdentifySpec& s) {
  const toml::table* t = rd.table(root, "identify", false);
  if (t == nullptr) return;
  rd.keys(t, "identify.", {"start_s"});
  s.enabled = true;
  s.start_s = rd.number(get(t, "start_s"), "identify.start_s", 0.0, duration_s, std::nullopt, t);
}

void load_start(Reader& rd, const toml::table& root, StartSpec& s) {
  const toml::table* t = rd.table(root, "start", true);
  if (t == nullptr) return;
  rd.keys(t, "start.", {"x_m", "y_m", "heading_deg", "yaw_rate_dps"});
  s.x_m = rd.number(get(t, "x_m"), "start.x_m", -1e5, 1e5, std::nullopt, t);
  s.y_m = rd.number(get(t, "y_m"), "start.y_m", -1e5, 1e5, std::nullopt, t);
  s.heading_rad =
      rd.number(get(t, "heading_deg"), "start.heading_deg", 0.0, 360.0, std::nullopt, t) *
      kDegToRad;
  s.yaw_rate_radps =
      rd.number(get(t, "yaw_rate_dps"), "start.yaw_rate_dps", -90.0, 90.0, 0.0, t) * kDegToRad;
}

void load_route(Reader& rd, const toml::table& root, RouteSpec& r) {
  const toml::table* t = rd.table(root, "route", true);
  if (t == nullptr) return;
  rd.keys(t, "route.", {"waypoints_m", "datum_lat_deg", "datum_lon_deg", "acceptance_radius_m"});
  const toml::node* wn = get(t, "waypoints_m");
  if (wn == nullptr) {
    rd.fail(ScenarioStatus::kMissingKey, "route.waypoints_m", t, "required key is missing");
    return;
  }
  const toml::array* wa = wn->as_array();
  if (wa == nullptr) {
    rd.fail(ScenarioStatus::kWrongType, "route.waypoints_m", wn,
            "expected an array of [x_m, y_m] pairs");
    return;
  }
  if (wa->size() < 2 || wa->size() > 64) {
    rd.fail(ScenarioStatus::kOutOfRange, "route.waypoints_m", wn,
            "needs 2 to 64 waypoints, got " + std::to_string(wa->size()));
    return;
  }
  for (std::size_t i = 0; i < wa->size() && rd.ok(); ++i) {
    const std::string key = "route.waypoints_m[" + std::to_string(i) + "]";
    const toml::array* p = (*wa)[i].as_array();
    if (p == nullptr || p->size() != 2) {
      rd.fail(ScenarioStatus::kWrongType, key, &(*wa)[i], "expected a pair [x_m, y_m]");
      return;
    }
    Waypoint w;
    w.x_m = rd.number(p->get(0), key + "[0]", -1e5, 1e5, std::nullopt, p);
    w.y_m = rd.number(p->get(1), key + "[1]", -1e5, 1e5, std::nullopt, p);
    if (!r.waypoints.empty() && rd.ok()) {
      const Waypoint& q = r.waypoints.back();
      if (std::hypot(w.x_m - q.x_m, w.y_m - q.y_m) < 1.0) {
        rd.fail(ScenarioStatus::kOutOfRange, key, p,
                "waypoint closer than 1 m to the previous one");
      }
    }
    r.waypoints.push_back(w);
  }
  r.datum_lat_deg =
      rd.number(get(t, "datum_lat_deg"), "route.datum_lat_deg", -85.0, 85.0, std::nullopt, t);
  r.datum_lon_deg =
      rd.number(get(t, "datum_lon_deg"), "route.datum_lon_deg", -180.0, 180.0, std::nullopt, t);
  r.acceptance_radius_m =
      rd.number(get(t, "acceptance_radius_m"), "route.acceptance_radius_m", 0.5, 50.0, 3.0, t);
}

void load_obstacles(Reader& rd, const toml::table& root, std::vector<ObstacleSpec>& obs) {
  const toml::array* a = rd.table_array(root, "obstacle");
  if (a == nullptr) return;
  if (a->size() > 16) {
    rd.fail(ScenarioStatus::kOutOfRange, "obstacle", a, "at most 16 obstacles");
    return;
  }
  for (std::size_t i = 0; i < a->size() && rd.ok(); ++i) {
    const toml::table* t = (*a)[i].as_table();
    const std::string k = "obstacle[" + std::to_string(i) + "].";
    rd.keys(t, k, {"x_m", "y_m", "diameter_m", "safety_factor", "eta", "xi", "vx_mps", "vy_mps"});
    ObstacleSpec o;
    o.x_m = rd.number(get(t, "x_m"), k + "x_m", -1e5, 1e5, std::nullopt, t);
    o.y_m = rd.number(get(t, "y_m"), k + "y_m", -1e5, 1e5, std::nullopt, t);
    o.diameter_m = rd.number(get(t, "diameter_m"), k + "diameter_m", 0.01, 500.0, std::nullopt, t);
    o.safety_factor =
        rd.number(get(t, "safety_factor"), k + "safety_factor", 1.0, 50.0, std::nullopt, t);
    o.eta = rd.number(get(t, "eta"), k + "eta", 0.0, 1e6, std::nullopt, t);
    o.xi = rd.number(get(t, "xi"), k + "xi", 0.0, 10.0, std::nullopt, t);
    o.vx_mps = rd.number(get(t, "vx_mps"), k + "vx_mps", -10.0, 10.0, 0.0, t);
    o.vy_mps = rd.number(get(t, "vy_mps"), k + "vy_mps", -10.0, 10.0, 0.0, t);
    obs.push_back(o);
  }
}

// The simulated compass's reference and the local variation it lives with (a magnetic
// compass sends true - variation), and who tells the autopilot that variation.
void load_compass(Reader& rd, const toml::table* t, const std::string& k, EnvironmentSpec& e) {
  const std::string ref =
      rd.string(get(t, "heading_reference"), k + "heading_reference", "true", t);
  if (rd.ok()) {
    if (ref == "true") {
      e.heading_magnetic = false;
    } else if (ref == "magnetic") {
      e.heading_magnetic = true;
    } else {
      rd.fail(ScenarioStatus::kUnknownValue, k + "heading_reference", get(t, "heading_reference"),
              "unknown reference \"" + ref + "\" (accepted: \"true\", \"magnetic\")");
    }
  }
  e.magnetic_variation_rad = rd.number(get(t, "magnetic_variation_deg"),
                                       k + "magnetic_variation_deg", -180.0, 180.0, 0.0, t) *
                             kDegToRad;
  e.variation_in_heading =
      rd.boolean(get(t, "variation_in_heading"), k + "variation_in_heading", false);
  e.variation_from_gnss =
      rd.boolean(get(t, "variation_from_gnss"), k + "variation_from_gnss", false);
  // A variation field on a true heading would be read by no one: a mistake in the file.
  if (rd.ok() && !e.heading_magnetic && e.variation_in_heading) {
    rd.fail(ScenarioStatus::kOutOfRange, k + "variation_in_heading", get(t, "variation_in_heading"),
            "needs heading_reference = \"magnetic\"");
  }
}

void load_environment(Reader& rd, const toml::table& root, EnvironmentSpec& e) {
  const toml::table* t = rd.table(root, "environment", false);
  const std::string k = "environment.";
  rd.keys(t, k,
          {"current_mps", "current_to_deg", "heading_noise_deg", "rate_noise_dps",
           "position_noise_m", "velocity_noise_mps", "wave_yaw_rate_dps", "wave_correlation_s",
           "sensor_latency_s", "obstacle_range_m", "heading_reference", "magnetic_variation_deg",
           "variation_in_heading", "variation_from_gnss"});
  e.current_mps = rd.number(get(t, "current_mps"), k + "current_mps", 0.0, 3.0, 0.0, t);
  e.current_to_rad =
      rd.number(get(t, "current_to_deg"), k + "current_to_deg", 0.0, 360.0, 0.0, t) * kDegToRad;
  e.heading_noise_rad =
      rd.number(get(t, "heading_noise_deg"), k + "heading_noise_deg", 0.0, 20.0, 0.0, t) *
      kDegToRad;
  e.rate_noise_radps =
      rd.number(get(t, "rate_noise_dps"), k + "rate_noise_dps", 0.0, 20.0, 0.0, t) * kDegToRad;
  e.position_noise_m =
      rd.number(get(t, "position_noise_m"), k + "position_noise_m", 0.0, 20.0, 0.0, t);
  e.velocity_noise_mps =
      rd.number(get(t, "velocity_noise_mps"), k + "velocity_noise_mps", 0.0, 5.0, 0.0, t);
  e.wave_yaw_rate_radps =
      rd.number(get(t, "wave_yaw_rate_dps"), k + "wave_yaw_rate_dps", 0.0, 30.0, 0.0, t) *
      kDegToRad;
  e.wave_correlation_s =
      rd.number(get(t, "wave_correlation_s"), k + "wave_correlation_s", 0.05, 60.0, 2.0, t);
  e.sensor_latency_s =
      rd.number(get(t, "sensor_latency_s"), k + "sensor_latency_s", 0.0, 1.0, 0.0, t);
  e.obstacle_range_m =
      rd.number(get(t, "obstacle_range_m"), k + "obstacle_range_m", 1.0, 1000.0, 60.0, t);
  load_compass(rd, t, k, e);
}

void load_faults(Reader& rd, const toml::table& root, double duration_s,
                 std::vector<FaultSpec>& faults) {
  const toml::array* a = rd.table_array(root, "fault");
  if (a == nullptr) return;
  for (std::size_t i = 0; i < a->size() && rd.ok(); ++i) {
    const toml::table* t = (*a)[i].as_table();
    const std::string k = "fault[" + std::to_string(i) + "].";
    rd.keys(t, k, {"kind", "start_s", "end_s"});
    FaultSpec f;
    const std::string kind = rd.string(get(t, "kind"), k + "kind", std::nullopt, t);
    if (!rd.ok()) return;
    bool found = false;
    for (std::size_t j = 0; j < kFaultKinds; ++j) {
      const auto fk = static_cast<FaultKind>(j);
      if (kind == to_string(fk)) {
        f.kind = fk;
        found = true;
      }
    }
    if (!found) {
      std::string accepted;
      for (std::size_t j = 0; j < kFaultKinds; ++j) {
        accepted += (j ? ", " : "") + std::string(to_string(static_cast<FaultKind>(j)));
      }
      rd.fail(ScenarioStatus::kUnknownValue, k + "kind", get(t, "kind"),
              "unknown fault kind \"" + kind + "\" (accepted: " + accepted + ")");
      return;
    }
    f.start_s = rd.number(get(t, "start_s"), k + "start_s", 0.0, duration_s, std::nullopt, t);
    f.end_s = rd.number(get(t, "end_s"), k + "end_s", 0.0, 1e6, std::nullopt, t);
    if (rd.ok() && f.end_s <= f.start_s) {
      rd.fail(ScenarioStatus::kOutOfRange, k + "end_s", get(t, "end_s"),
              "end_s must be greater than start_s");
    }
    faults.push_back(f);
  }
}

// [[traffic]]: other vessels, each with its AIS identity, hull and motion.
void load_traffic(Reader& rd, const toml::table& root, double duration_s,
                  std::vector<TrafficSpec>& out) {
  const toml::array* a = rd.table_array(root, "traffic");
  if (a == nullptr) return;
  if (a->size() > kMaxTraffic) {
    rd.fail(ScenarioStatus::kOutOfRange, "traffic", a,
            "at most " + std::to_string(kMaxTraffic) + " vessels");
    return;
  }
  for (std::size_t i = 0; i < a->size() && rd.ok(); ++i) {
    const toml::table* t = (*a)[i].as_table();
    const std::string k = "traffic[" + std::to_string(i) + "].";
    rd.keys(t, k,
            {"mmsi", "ais_class", "name", "length_m", "beam_m", "x_m", "y_m", "course_deg",
             "speed_mps", "legs", "nav_status", "ais"});
    TrafficSpec v;
    // MMSIs are nine digits; 0 is no station (the firmware ignores it).
    v.mmsi = static_cast<std::uint32_t>(
        rd.integer(get(t, "mmsi"), k + "mmsi", 1, 999999999, std::nullopt, t));
    for (std::size_t j = 0; j < out.size() && rd.ok(); ++j) {
      if (out[j].mmsi == v.mmsi) {
        rd.fail(ScenarioStatus::kOutOfRange, k + "mmsi", get(t, "mmsi"),
                "MMSI " + std::to_string(v.mmsi) + " already used by traffic[" + std::to_string(j) +
                    "]");
      }
    }
    const std::string cls = rd.string(get(t, "ais_class"), k + "ais_class", std::nullopt, t);
    if (rd.ok()) {
      if (cls == "A") {
        v.ais_class = AisClassSpec::kA;
      } else if (cls == "B") {
        v.ais_class = AisClassSpec::kB;
      } else {
        rd.fail(ScenarioStatus::kUnknownValue, k + "ais_class", get(t, "ais_class"),
                "unknown AIS class \"" + cls + "\" (accepted: \"A\", \"B\")");
      }
    }
    v.name = rd.string(get(t, "name"), k + "name", std::string{}, t);
    if (rd.ok()) {
      // AIS text is 6-bit ASCII: space to underscore, no lower case, 20 characters.
      bool printable = v.name.size() <= 20;
      for (const char c : v.name) printable = printable && c >= ' ' && c <= '_' && c != '@';
      if (!printable) {
        rd.fail(ScenarioStatus::kOutOfRange, k + "name", get(t, "name"),
                "\"" + v.name +
                    "\": up to 20 characters of AIS text (upper case A-Z, digits, space and "
                    "!\"#$%&'()*+,-./:;<=>?[\\]^_)");
      }
    }
    v.length_m = rd.number(get(t, "length_m"), k + "length_m", 1.0, 500.0, std::nullopt, t);
    v.beam_m = rd.number(get(t, "beam_m"), k + "beam_m", 0.5, 80.0, std::nullopt, t);
    v.x_m = rd.number(get(t, "x_m"), k + "x_m", -1e5, 1e5, std::nullopt, t);
    v.y_m = rd.number(get(t, "y_m"), k + "y_m", -1e5, 1e5, std::nullopt, t);
    v.course_rad =
        rd.number(get(t, "course_deg"), k + "course_deg", 0.0, 360.0, std::nullopt, t) * kDegToRad;
    v.speed_mps = rd.number(get(t, "speed_mps"), k + "speed_mps", 0.0, 25.0, std::nullopt, t);
    const std::string nav = rd.string(get(t, "nav_status"), k + "nav_status", "under_way", t);
    if (rd.ok()) {
      if (nav == "under_way") {
        v.nav_status = TrafficNavStatus::kUnderWay;
      } else if (nav == "at_anchor") {
        v.nav_status = TrafficNavStatus::kAtAnchor;
      } else if (nav == "moored") {
        v.nav_status = TrafficNavStatus::kMoored;
      } else {
        rd.fail(ScenarioStatus::kUnknownValue, k + "nav_status", get(t, "nav_status"),
                "unknown navigational status \"" + nav +
                    "\" (accepted: \"under_way\", \"at_anchor\", \"moored\")");
      }
    }
    if (const toml::node* an = get(t, "ais"); an != nullptr && rd.ok()) {
      if (const auto* b = an->as_boolean()) {
        v.ais = b->get();
      } else {
        rd.fail(ScenarioStatus::kWrongType, k + "ais", an, "expected true or false");
      }
    }
    if (const toml::node* ln = get(t, "legs"); ln != nullptr && rd.ok()) {
      const toml::array* la = ln->as_array();
      if (la == nullptr || la->size() > 16) {
        rd.fail(ScenarioStatus::kWrongType, k + "legs", ln,
                "expected up to 16 legs [t_s, course_deg, speed_mps]");
        return;
      }
      double last_t = 0.0;
      for (std::size_t j = 0; j < la->size() && rd.ok(); ++j) {
        const std::string lk = k + "legs[" + std::to_string(j) + "]";
        const toml::array* p = (*la)[j].as_array();
        if (p == nullptr || p->size() != 3) {
          rd.fail(ScenarioStatus::kWrongType, lk, &(*la)[j],
                  "expected a leg [t_s, course_deg, speed_mps]");
          return;
        }
        TrafficLeg leg;
        leg.t_s = rd.number(p->get(0), lk + "[0]", 0.0, duration_s, std::nullopt, p);
        leg.course_rad = rd.number(p->get(1), lk + "[1]", 0.0, 360.0, std::nullopt, p) * kDegToRad;
        leg.speed_mps = rd.number(p->get(2), lk + "[2]", 0.0, 25.0, std::nullopt, p);
        if (rd.ok() && leg.t_s <= last_t) {
          rd.fail(ScenarioStatus::kOutOfRange, lk + "[0]", p->get(0),
                  "a leg starts after the previous one (and after t = 0)");
        }
        last_t = leg.t_s;
        v.legs.push_back(leg);
      }
    }
    out.push_back(std::move(v));
  }
}

}  // namespace

ScenarioStatus load_scenario_from_string(const std::string& text, const std::string& source_name,
                                         Scenario& out, ScenarioError& err) {
  err = ScenarioError{};
  out = Scenario{};
  out.path = source_name;
  Reader rd(source_name, err);
  toml::parse_result parsed = toml::parse(text, source_name);
  if (!parsed) {
    const auto& e = parsed.error();
    err.status = ScenarioStatus::kParseError;
    err.key = "";
    std::ostringstream m;
    m << source_name << ':' << e.source().begin.line << ": not valid TOML: " << e.description();
    err.message = m.str();
    return err.status;
  }
  const toml::table& root = parsed.table();
  out.name = rd.string(root.get("name"), "name", std::nullopt, &root);
  if (rd.ok() && out.name.empty()) {
    rd.fail(ScenarioStatus::kOutOfRange, "name", root.get("name"), "must not be empty");
  }
  out.duration_s =
      rd.number(root.get("duration_s"), "duration_s", 0.1, 3600.0, std::nullopt, &root);
  // The firmware's mission loader reads route, obstacle, controller and colreg (and checks
  // the controller's and colreg's keys); the rest is the simulator's.
  rd.keys(&root, "",
          {"name", "duration_s", "seed", "vessel", "start", "route", "obstacle", "environment",
           "fault", "controller", "identify", "traffic", "colreg"});
  out.seed =
      static_cast<std::uint64_t>(rd.integer(root.get("seed"), "seed", 0, kMaxSeed, 1, &root));
  load_vessel(rd, root, out.vessel);
  load_start(rd, root, out.start);
  load_route(rd, root, out.route);
  load_obstacles(rd, root, out.obstacles);
  load_environment(rd, root, out.environment);
  load_faults(rd, root, out.duration_s, out.faults);
  load_identify(rd, root, out.duration_s, out.identify);
  load_traffic(rd, root, out.duration_s, out.traffic);
  if (rd.ok()) {
    for (const char* table : {"controller", "colreg"}) {
      if (const toml::node* c = root.get(table); c != nullptr && !c->is_table()) {
        rd.fail(ScenarioStatus::kWrongType, table, c, "expected a table");
      }
    }
  }
  return err.status;
}

ScenarioStatus load_scenario(const std::string& path, Scenario& out, ScenarioError& err) {
  std::string text;
  std::string why;
  if (fw::read_bounded_file(path, fw::InputKind::kScenario, text, why) != fw::FileReadStatus::kOk) {
    err = ScenarioError{};
    err.status = ScenarioStatus::kFileError;
    err.message = why;  // names the file, and the limit when it is too large
    return err.status;
  }
  return load_scenario_from_string(text, path, out, err);
}

}  // namespace usv::sim
