#pragma once
// Magnetic variation: the one place a compass heading becomes true. A 127250 heading sent
// as true is used as sent; a magnetic one becomes
//   true = magnetic + deviation (when the frame carries it) + variation,
// the variation (declination, + = east, docs/conventions.md) taken, in this order, from
// the frame's own variation field, PGN 127258 from a trusted [sources] variation (fresh by
// [timeouts] variation_s; the caller passes it), the board's [compass]
// magnetic_variation_deg, the World Magnetic Model (control/geomag.hpp) at the last
// position fix and the date in use. With
// none of them the heading stays magnetic and says so (HeadingSample::is_true false).
//
//   MagneticVariation mv(board);
//   mv.set_decimal_year(y);                  // start-up (the build date, see below)
//   mv.position(lat_rad, lon_rad, rx_us);    // each fix: the WMM, at most once a second
//   HeadingSample h = mv.to_true(heading_frame, fresh_127258 ? &its_rad : nullptr);
//
// The WMM is evaluated at most once a second of receive time (and at the first fix): the
// declination changes by well under 0.1 deg per km away from the magnetic poles and a
// boat covers a few metres in a second, so this loses nothing and bounds the cost (a
// degree-12 spherical-harmonic sum, ~3000 flops, no heap) to once a second.
// Cost: to_true O(1); position O(1) or one WMM evaluation. No heap; nothing fails.
#include <cstdint>

#include "usv/fw/board_config.hpp"
#include "usv/n2k/messages.hpp"

namespace usv::fw {

// Where the variation in use came from.
// (The numbers are what ticks.csv and the log show; the order of use is kFrame, k127258,
// kBoard, kWmm.)
enum class VariationSource : std::uint8_t {
  kNone = 0,
  kFrame = 1,
  kBoard = 2,
  kWmm = 3,
  k127258 = 4,  // PGN 127258 from a trusted [sources] variation
};

[[nodiscard]] constexpr const char* to_string(VariationSource s) noexcept {
  switch (s) {
    case VariationSource::kNone:
      return "none";
    case VariationSource::kFrame:
      return "frame";
    case VariationSource::kBoard:
      return "board";
    case VariationSource::kWmm:
      return "wmm";
    case VariationSource::k127258:
      return "127258";
  }
  return "?";
}

// Where the date the WMM is evaluated at came from.
enum class DateSource : std::uint8_t {
  kBuild = 0,   // the firmware's build date (start-up)
  k126992 = 1,  // System Time from a trusted source
  k129029 = 2,  // GNSS Position Data from a trusted source
};

[[nodiscard]] constexpr const char* to_string(DateSource s) noexcept {
  switch (s) {
    case DateSource::kBuild:
      return "build date";
    case DateSource::k126992:
      return "126992 System Time";
    case DateSource::k129029:
      return "129029 GNSS Position Data";
  }
  return "?";
}

// A heading as the autopilot uses it.
struct HeadingSample {
  double heading_rad = 0;  // [0, 2*pi): true when is_true, else magnetic (+ deviation)
  bool is_true = true;
  double variation_rad = 0;  // added to the magnetic heading (0 for a true heading)
  VariationSource source = VariationSource::kNone;
  bool reference_unknown = false;  // the frame's reference "not available" (is_true false)
};

// The decimal year of a __DATE__ string ("Mmm dd yyyy", as the compiler writes it), false
// when it does not parse. O(1), no heap.
[[nodiscard]] bool decimal_year_from_build_date(const char* date, double& year) noexcept;

class MagneticVariation {
 public:
  explicit MagneticVariation(const BoardConfig& board) noexcept : board_(board) {}

  // The date the WMM is evaluated at (a decimal year); NaN or out of the models' range:
  // the WMM gives nothing. After a fix, the model is evaluated again at once at the last
  // fix for the new date (a date that arrives in TRACK must not leave the heading
  // magnetic-only until the next fix): one WMM evaluation.
  void set_decimal_year(double year) noexcept;
  [[nodiscard]] double decimal_year() const noexcept { return year_; }

  // A position fix (geodetic, radians) received at rx_us.
  void position(double lat_rad, double lon_rad, std::uint64_t rx_us) noexcept;
  [[nodiscard]] bool have_wmm() const noexcept { return wmm_ok_; }
  [[nodiscard]] double wmm_declination_rad() const noexcept { return wmm_rad_; }
  // WMM evaluations so far (tests: the once-a-second bound).
  [[nodiscard]] std::uint32_t wmm_evaluations() const noexcept { return wmm_evaluations_; }

  // The heading of a decoded 127250 (heading_rad present). A reference the frame gives as
  // "not available" is neither taken as true nor made true (is_true false, no variation,
  // reference_unknown set): nearly every compass on a real bus is magnetic, so taking it as
  // true would be off by the local variation, and adding a variation to a heading that may
  // be true would make the same error the other way. Heading hold, which holds what the
  // compass reads, works on it; TRACK and dead reckoning need a true heading. "error"
  // never gets here (the decoder refuses it, counted in error_indicated).
  // A course over ground sent as magnetic (129026, which has no variation field): made
  // true with the same sources after the frame's field; is_true false when none is known.
  [[nodiscard]] HeadingSample course_to_true(double magnetic_rad,
                                             const double* bus_variation_rad) const noexcept;

  // bus_variation_rad: the variation of a fresh 127258 from a trusted source, or null.
  [[nodiscard]] HeadingSample to_true(const n2k::VesselHeading& m,
                                      const double* bus_variation_rad = nullptr) const noexcept;

 private:
  const BoardConfig& board_;
  double year_ = 0;
  bool year_ok_ = false;
  bool wmm_ok_ = false;
  double wmm_rad_ = 0;
  std::uint64_t wmm_at_us_ = 0;
  std::uint32_t wmm_evaluations_ = 0;
  bool have_fix_ = false;  // the last fix, for a new date
  double fix_lat_rad_ = 0;
  double fix_lon_rad_ = 0;
  // The WMM at the last fix for the date in use.
  void evaluate() noexcept;
};

}  // namespace usv::fw
