#pragma once
// Sensor inputs, the first stage of the tick: a table of sensor roles (heading, rate of
// turn, position, COG/SOG, rudder feedback, magnetic variation). Every frame of a role's PGN goes
// through one path: trust (the sender is in the role's [sources] list, by address or by the ISO
// NAME the address claims seen put there), priority and failover among the role's sources
// (SourcePriority: the first in the board file's order that delivers), decode, store,
// mark the role fresh. The stage owns the values, their freshness and the geodetic datum
// positions are placed with.
//
//   SensorInputs in(board, claimer);
//   in.set_datum(datum);                       // start-up, when the mission gives one
//   SensorRole r;
//   if (SensorInputs::role_of(pgn, r)) in.take(r, frame, sa, rx_us, true, diag, log);
//   in.settle(now_us);                         // each tick, before the values are read
//   if (in.fresh(SensorRole::kHeading, now_us)) use(in.values().heading_rad);
//
// Freshness: a frame taken with fresh_at_rx is fresh from its receive time rx_us; one taken
// without (its receive time is not on the tick's clock) is fresh from the next tick:
// settle(now_us) marks the roles it updated fresh at now_us.
// Cost: O(sources of the role) per frame, O(roles) per settle; no heap; nothing fails
// (refusals are counted in FirmwareDiagnostics).
#include <array>
#include <cstddef>
#include <cstdint>

#include "usv/control/geodesy.hpp"
#include "usv/fw/address_claim.hpp"
#include "usv/fw/alarms.hpp"
#include "usv/fw/board_config.hpp"
#include "usv/fw/diagnostics.hpp"
#include "usv/fw/log_limiter.hpp"
#include "usv/fw/magnetic_variation.hpp"
#include "usv/fw/plausibility.hpp"
#include "usv/fw/telemetry.hpp"
#include "usv/hal/can_frame.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/pgns.hpp"

namespace usv::fw {

enum class SensorRole : std::uint8_t {
  kHeading,
  kRateOfTurn,
  kPosition,
  kCogSog,
  kRudder,
  kVariation,  // 127258, optional: makes magnetic headings true (magnetic_variation.hpp)
};
inline constexpr std::size_t kSensorRoleCount = 6;

// What the plausibility gates (plausibility.hpp) did, for the supervisor's alarms.
struct PlausibilityState {
  bool rejected_any = false;  // a sample was refused at least once
  std::uint64_t last_rejected_us = 0;
  bool reinitialised_any = false;  // a persistent offset was accepted at least once
  std::uint64_t last_reinit_us = 0;
};

// What the last frame taken for each role said.
struct SensorValues {
  double heading_rad = 0;    // 127250, true (magnetic when !heading_true)
  bool heading_true = true;  // false: magnetic, no variation known
  double variation_rad = 0;  // added to the last magnetic heading (0: none / true)
  VariationSource variation_source = VariationSource::kNone;
  double rate_radps = 0;            // 127251, + = to starboard
  double cog_rad = 0;               // 129026, true; NaN when none (or magnetic, no variation)
  double sog_mps = 0;               // 129026
  double rudder_fb_rad = 0;         // 127245 of our rudder instance
  double fix_x_m = 0, fix_y_m = 0;  // 129025 in the local frame (east, north)
  std::uint32_t fix_seq = 0;        // fixes taken so far (a new value: a new fix)
  double bus_variation_rad = 0;     // 127258 from the variation role, + = east
  bool heading_reference_unknown = false;  // 127250's reference "not available" (not true)
};

// The rank (board file order) of the first entry of `list` that trusts source address
// `sa`: listed by address, or held by a listed NAME as far as the claims in `claims` tell;
// -1 when none does. O(entries), cannot fail.
// Inline: it runs for every frame.
[[nodiscard]] inline int trust_rank(const SourceList& list, std::uint8_t sa,
                                    const AddressClaimer& claims) noexcept {
  int rank = -1;
  for (std::uint8_t i = 0; i < list.count; ++i) {
    if (list.address[i] == sa) rank = list.address_rank[i];
  }
  std::uint64_t name = 0;
  if (list.name_count != 0 && claims.name_at(sa, name)) {
    for (std::uint8_t i = 0; i < list.name_count; ++i) {
      if (list.name[i] == name && (rank < 0 || list.name_rank[i] < rank)) rank = list.name_rank[i];
    }
  }
  return rank;
}
[[nodiscard]] inline bool trusts(const SourceList& list, std::uint8_t sa,
                                 const AddressClaimer& claims) noexcept {
  return trust_rank(list, sa, claims) >= 0;
}

class SensorInputs {
 public:
  // Keeps references: both must outlive the stage. O(roles).
  SensorInputs(const BoardConfig& board, const AddressClaimer& claims) noexcept;

  // The datum positions are placed with. Without one every position frame is refused.
  void set_datum(const control::GeodeticDatum& datum) noexcept;
  [[nodiscard]] bool datum_ok() const noexcept { return datum_ok_; }

  // The date the World Magnetic Model is evaluated at (decimal year), for magnetic
  // headings (magnetic_variation.hpp). Start-up.
  void set_decimal_year(double year) noexcept { variation_.set_decimal_year(year); }
  [[nodiscard]] const MagneticVariation& variation() const noexcept { return variation_; }

  // The bus's date for the World Magnetic Model: 126992 System Time or 129029 GNSS Position
  // Data (its first fast-packet frame, which holds the date) from a source trusted as
  // `position` or `variation` (the GNSS receivers and chartplotters that send these; a
  // date from anyone else could move the variation). Used when its decimal year is in the
  // models' range (a GNSS week roll-over or an unset clock is not) and differs from the
  // date in use by a day or more (so the model is evaluated again at most once a day of
  // bus time). Refusals are counted: untrusted in frames_untrusted, a date not available
  // or a malformed frame in frames_rejected, out of range in dates_out_of_model_range.
  // O(sources); one WMM evaluation when the date is taken. No heap.
  [[nodiscard]] static bool is_date_pgn(n2k::Pgn pgn) noexcept {
    return pgn == n2k::pgn::kSystemTime || pgn == n2k::pgn::kGnssPositionData;
  }
  void take_date(n2k::Pgn pgn, const hal::CanFrame& f, std::uint8_t source, std::uint64_t rx_us,
                 FirmwareDiagnostics& diag, Logger& log) noexcept;
  [[nodiscard]] DateSource date_source() const noexcept { return date_source_; }

  // The largest difference (rad, [0, pi]) between the headings of two trusted heading
  // sources both fresh at now_us: every trusted 127250 is decoded and made true for this,
  // the standby sources' too (only the source in use steers). 0 with fewer than two fresh
  // sources. O(sources^2), no heap.
  [[nodiscard]] double heading_disagreement_rad(std::uint64_t now_us) const noexcept;

  // The role whose PGN this is; false for any other PGN. O(1) (inline: every frame asks).
  [[nodiscard]] static bool role_of(n2k::Pgn pgn, SensorRole& role) noexcept {
    switch (pgn) {
      case n2k::pgn::kVesselHeading:
        role = SensorRole::kHeading;
        return true;
      case n2k::pgn::kRateOfTurn:
        role = SensorRole::kRateOfTurn;
        return true;
      case n2k::pgn::kPositionRapid:
        role = SensorRole::kPosition;
        return true;
      case n2k::pgn::kCogSogRapid:
        role = SensorRole::kCogSog;
        return true;
      case n2k::pgn::kRudder:
        role = SensorRole::kRudder;
        return true;
      case n2k::pgn::kMagneticVariation:
        role = SensorRole::kVariation;
        return true;
      default:
        return false;
    }
  }

  // One frame of `role` from source address `source`, received at rx_us (the time the
  // failover windows are measured on), fresh from rx_us or from the next settle() (see
  // the file comment). Untrusted, standby-source and undecodable frames are
  // counted in diag and change nothing; a rudder frame of another instance is ignored.
  void take(SensorRole role, const hal::CanFrame& f, std::uint8_t source, std::uint64_t rx_us,
            bool fresh_at_rx, FirmwareDiagnostics& diag, Logger& log) noexcept;

  // Start of a tick: the roles updated by frames without a receive time are fresh from
  // now_us. O(roles).
  void settle(std::uint64_t now_us) noexcept;

  // Fresh at now_us by the role's timeout in the board file. O(1).
  [[nodiscard]] bool fresh(SensorRole role, std::uint64_t now_us) const noexcept {
    const Role& r = roles_[index(role)];
    return r.fresh.fresh(now_us, r.timeout_us);
  }
  [[nodiscard]] const Freshness& freshness(SensorRole role) const noexcept {
    return roles_[index(role)].fresh;
  }
  // Seconds from the role's last fresh frame to now_us (0 when not before now_us).
  [[nodiscard]] double age_s(SensorRole role, std::uint64_t now_us) const noexcept {
    const std::uint64_t last = roles_[index(role)].fresh.last_us();
    return now_us > last ? static_cast<double>(now_us - last) * 1e-6 : 0.0;
  }
  [[nodiscard]] const SensorValues& values() const noexcept { return values_; }
  [[nodiscard]] const PlausibilityState& plausibility() const noexcept { return plausibility_; }
  [[nodiscard]] const PlausibilityLimits& plausibility_limits() const noexcept { return limits_; }

 private:
  enum class Take : std::uint8_t {
    kFresh,        // stored: the role is fresh from this frame's time
    kRejected,     // undecodable, or a field it needs is missing or unusable
    kIgnored,      // not for us (another rudder instance): not counted, not fresh
    kImplausible,  // decoded, but refused by a plausibility gate: counted, not fresh
    kOutOfFrame,   // a fix beyond the local frame's range from the datum: counted, logged
  };
  struct Role {
    const SourceList* trusted = nullptr;
    std::uint64_t timeout_us = 0;  // also sets the failover window (SourcePriority)
    const char* name = "";         // the key in [sources], for the log
    SourcePriority<kMaxTrustedSources> priority{};
    Freshness fresh{};
    bool fresh_at_tick = false;  // taken without a receive time: fresh at the next settle()
  };
  static constexpr std::size_t index(SensorRole r) noexcept { return static_cast<std::size_t>(r); }
  // Decodes the frame as the role's message and stores what it carries.
  Take decode_and_store(SensorRole role, const hal::CanFrame& f, std::uint64_t rx_us,
                        n2k::DecodeDiagnostics& diag) noexcept;
  // The role's plausibility gate on a decoded sample; sets reinit_ on a re-initialisation.
  [[nodiscard]] bool plausible(SensorRole role, double a, double b, std::uint64_t rx_us) noexcept;
  // One log line when the variation's source changes or its value by more than 0.1 deg.
  void log_variation(std::uint64_t rx_us, Logger& log) noexcept;

  const BoardConfig& board_;
  const AddressClaimer& claims_;
  std::array<Role, kSensorRoleCount> roles_{};
  SensorValues values_{};
  control::GeodeticDatum datum_{};
  bool datum_ok_ = false;
  MagneticVariation variation_;
  PlausibilityLimits limits_;
  ContinuityGate position_gate_{};
  ContinuityGate heading_gate_{};
  bool reinit_ = false;           // the sample just decoded re-initialised its gate
  bool cog_unconverted_ = false;  // the 129026 just decoded: magnetic, no variation known
  PlausibilityState plausibility_{};
  bool variation_logged_ = false;
  // Fixes beyond the local frame: logged (why TRACK says refused:no-position), rate-limited.
  LineBudget out_of_frame_log_{};
  double out_of_frame_km_ = 0.0;
  bool logged_true_ = true;
  VariationSource logged_source_ = VariationSource::kNone;
  double logged_variation_rad_ = 0;
  DateSource date_source_ = DateSource::kBuild;
  bool date_range_logged_ = false;          // one log line for dates out of the models' range
  bool heading_reference_unknown_ = false;  // the 127250 just decoded: reference n/a
  bool logged_reference_unknown_ = false;
  // The last heading of each trusted heading source (by rank), for the disagreement check.
  struct SourceHeading {
    double heading_rad = 0;
    Freshness fresh{};
  };
  std::array<SourceHeading, kMaxTrustedSources> source_headings_{};
  void note_source_heading(std::size_t rank, const hal::CanFrame& f, std::uint64_t rx_us) noexcept;
};

}  // namespace usv::fw
