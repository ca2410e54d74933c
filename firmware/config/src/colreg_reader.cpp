#include "colreg_reader.hpp"

#include <optional>

namespace usv::fw::detail {
namespace {

ConfigStatus key(Reader& rd, const toml::table* t, const char* name, const Range& r,
                 std::optional<double>& out) {
  if (get(t, name) == nullptr) return ConfigStatus::kOk;
  double d = 0;
  USV_TRY(rd.number(t, "colreg", name, r, true, d));
  out = d;
  return ConfigStatus::kOk;
}

}  // namespace

ConfigStatus read_colreg_keys(Reader& rd, const toml::table& root, ColregKeys& out,
                              const toml::table*& table) {
  out = ColregKeys{};
  table = nullptr;
  USV_TRY(rd.table(root, "", "colreg", false, table));
  if (table == nullptr) return ConfigStatus::kOk;
  const toml::table* t = table;
  USV_TRY(rd.check_keys(*t, "colreg",
                        {"min_cpa_m", "engage_tcpa_s", "engage_cpa_factor", "head_on_sector_deg",
                         "overtaking_sector_deg", "min_alteration_deg", "max_alteration_deg",
                         "stand_on_act_tcpa_s", "clear_range_factor", "clear_hold_s"}));
  USV_TRY(key(rd, t, "min_cpa_m", Range{1.0, 2000.0, "m"}, out.min_cpa_m));
  USV_TRY(key(rd, t, "engage_tcpa_s", Range{5.0, 1800.0, "s"}, out.engage_tcpa_s));
  USV_TRY(key(rd, t, "engage_cpa_factor", Range{1.0, 10.0, ""}, out.engage_cpa_factor));
  USV_TRY(key(rd, t, "head_on_sector_deg", Range{1.0, 45.0, "deg"}, out.head_on_sector_deg));
  USV_TRY(key(rd, t, "overtaking_sector_deg", Range{90.0, 180.0, "deg", true, true},
              out.overtaking_sector_deg));
  USV_TRY(key(rd, t, "min_alteration_deg", Range{5.0, 90.0, "deg"}, out.min_alteration_deg));
  USV_TRY(key(rd, t, "max_alteration_deg", Range{5.0, 180.0, "deg"}, out.max_alteration_deg));
  USV_TRY(key(rd, t, "stand_on_act_tcpa_s", Range{1.0, 600.0, "s"}, out.stand_on_act_tcpa_s));
  USV_TRY(key(rd, t, "clear_range_factor", Range{1.0, 10.0, ""}, out.clear_range_factor));
  USV_TRY(key(rd, t, "clear_hold_s", Range{0.0, 300.0, "s"}, out.clear_hold_s));
  return ConfigStatus::kOk;
}

ConfigStatus check_colreg(Reader& rd, const toml::table& root, const toml::table* table,
                          const control::ColregParams& p) {
  const control::ColregParamStatus v = control::validate(p);
  if (v == control::ColregParamStatus::kAlterationInvalid) {
    return rd.fail(ConfigStatus::kInconsistent, "colreg.max_alteration_deg",
                   get(table, "max_alteration_deg") != nullptr ? get(table, "max_alteration_deg")
                                                               : get(table, "min_alteration_deg"),
                   "must be at least colreg.min_alteration_deg");
  }
  if (v != control::ColregParamStatus::kOk) {
    return rd.fail(ConfigStatus::kInconsistent, "colreg", root.get("colreg"),
                   control::to_string(v));
  }
  return ConfigStatus::kOk;
}

}  // namespace usv::fw::detail
