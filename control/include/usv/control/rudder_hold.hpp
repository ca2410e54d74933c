#pragma once
// TurnBackHold: shapes the rudder order between the MPC and the servo so that sensor noise
// stops reversing the rudder, while a real correction still goes through.
//
// Where the noise enters: the MPC's first move is a linear gain on its state estimate
// (~0.7 rad of rudder per metre of cross-track error, ~3.4 per rad of heading error at
// 2 m/s), so the few millimetres to centimetres a tick that the position and heading
// filters still pass on become tenths of a degree of rudder every tick, in both directions.
// A real correction persists over many ticks; the noise turns back within a tick or two.
//
// The rule: a move that continues in the rudder's current direction is sent at once. A move
// that turns the rudder back (against the direction of its last move) by less than `band`
// is held (the previous order sent again) until the turn-back has been asked for on
// `confirm_ticks` consecutive ticks; a turn-back larger than the band is sent at once. The
// MPC sees the held order as its previous input (u_prev), so it is never misled about
// where the rudder is.
//
// Inside the band, a move in either direction is also scaled by `small_move_gain`: where
// the order's noise is, the rudder follows only a fraction of it (a move weight that acts
// on noise-sized moves alone); a move beyond the band goes through whole.
//
// Noise-aware band: the band is `band_per_jitter` times an estimate of the order's own
// tick-to-tick noise, the RMS of the raw order's second difference (exponentially weighted,
// time constant `jitter_tau_s`), bounded by `band_max_rad`. A clean run's order is smooth
// (second difference of micro-radians: band ~0, the hold does nothing), a noisy run's is
// not. The estimate is taken on the MPC's answer, so it covers every noise source at once
// (heading, rate, position, the drift estimate) with its real gain to the rudder.
//
// Why not a plain dead band: the controller sees the held order and asks again, and a held
// band makes a relay of the loop (clean runs limit-cycle); the confirmation turns a real,
// persistent turn-back into a delay of at most confirm_ticks ticks.
//
// Fixed-size, no heap, no exceptions; O(1) per tick.
#include <cmath>
#include <cstdint>

#include "usv/control/scalar.hpp"

namespace usv::control {

// Defaults measured with usv-sim over the noisy and the clean scenarios
// (docs/guidance-and-risk.md, section 6.1).
struct TurnBackHoldParams {
  Scalar Ts_s = Scalar(0.08);             // tick (0, 1]
  int confirm_ticks = 12;                 // >= 1 (1: no hold); 12 ticks = 0.96 s
  Scalar band_per_jitter = Scalar(10.0);  // band / RMS second difference of the order (>= 0)
  Scalar band_max_rad = Scalar(0.0524);   // (>= 0); 3 deg, about one tick's rate-limited move
  Scalar jitter_tau_s = Scalar(5.0);      // (> 0)
  Scalar small_move_gain = Scalar(0.15);  // a move inside the band is scaled by this, [0, 1]
};

enum class TurnBackHoldStatus : std::uint8_t { kOk = 0, kBadParams };

struct TurnBackHoldDiagnostics {
  std::uint32_t held_ticks = 0;    // ticks a turn-back was held
  std::uint32_t confirmed = 0;     // held turn-backs sent after confirm_ticks
  std::uint32_t passed_large = 0;  // turn-backs beyond the band, sent at once
};

class TurnBackHold {
 public:
  // Cost: one exp. Fails (params kept) on a parameter out of its range.
  [[nodiscard]] TurnBackHoldStatus configure(const TurnBackHoldParams& p) noexcept {
    if (!(p.Ts_s > Scalar(0)) || !(p.Ts_s <= Scalar(1)) || p.confirm_ticks < 1 ||
        !(p.band_per_jitter >= Scalar(0)) || !(p.band_max_rad >= Scalar(0)) ||
        !std::isfinite(p.band_per_jitter) || !std::isfinite(p.band_max_rad) ||
        !(p.jitter_tau_s > Scalar(0)) || !std::isfinite(p.jitter_tau_s) ||
        !(p.small_move_gain >= Scalar(0)) || !(p.small_move_gain <= Scalar(1)))
      return TurnBackHoldStatus::kBadParams;
    params_ = p;
    alpha_ = Scalar(1) - std::exp(-p.Ts_s / p.jitter_tau_s);
    reset();
    return TurnBackHoldStatus::kOk;
  }

  // Forgets the direction, the pending turn-back and the jitter estimate (a new engagement).
  void reset() noexcept {
    have_ = 0;
    sent_rad_ = 0;
    direction_ = 0;
    pending_ = 0;
    jitter_sq_ = 0;
    raw1_ = raw2_ = 0;
  }

  // One tick: the MPC's order in, the order to send out. A non-finite order is passed
  // through unchanged (the caller's guard refuses it) and changes no state. O(1).
  [[nodiscard]] Scalar step(Scalar order_rad) noexcept {
    if (!std::isfinite(order_rad)) return order_rad;
    // The band from the ticks before this one: a single turn-back must not widen its own.
    const Scalar band = band_rad();
    if (have_ >= 2) {
      const Scalar d2 = order_rad - Scalar(2) * raw1_ + raw2_;
      jitter_sq_ += alpha_ * (d2 * d2 - jitter_sq_);
    }
    raw2_ = raw1_;
    raw1_ = order_rad;
    if (have_ < 2) {
      ++have_;
      sent_rad_ = order_rad;
      return sent_rad_;
    }
    Scalar move = order_rad - sent_rad_;
    // The order itself when not scaled (sent + (order - sent) need not round to it).
    Scalar target = order_rad;
    if (std::fabs(move) < band) {
      move *= params_.small_move_gain;
      target = sent_rad_ + move;
    }
    const int sign = move > Scalar(0) ? 1 : (move < Scalar(0) ? -1 : 0);
    if (sign == 0) return sent_rad_;
    if (direction_ != 0 && sign != direction_) {
      // A turn-back: sent at once when larger than the band, else once confirmed.
      if (std::fabs(move) > band) {
        ++diag_.passed_large;
      } else if (++pending_ < params_.confirm_ticks) {
        ++diag_.held_ticks;
        return sent_rad_;
      } else {
        ++diag_.confirmed;
      }
    }
    pending_ = 0;
    direction_ = sign;
    sent_rad_ = target;
    return sent_rad_;
  }

  // The band the next tick will use (rad).
  [[nodiscard]] Scalar band_rad() const noexcept {
    const Scalar b = params_.band_per_jitter * std::sqrt(jitter_sq_);
    return b > params_.band_max_rad ? params_.band_max_rad : b;
  }
  [[nodiscard]] Scalar jitter_rms_rad() const noexcept { return std::sqrt(jitter_sq_); }
  [[nodiscard]] const TurnBackHoldDiagnostics& diagnostics() const noexcept { return diag_; }
  [[nodiscard]] const TurnBackHoldParams& params() const noexcept { return params_; }

 private:
  TurnBackHoldParams params_{};
  TurnBackHoldDiagnostics diag_{};
  Scalar alpha_ = Scalar(0.016);
  Scalar sent_rad_ = 0;
  Scalar jitter_sq_ = 0;
  Scalar raw1_ = 0, raw2_ = 0;
  int have_ = 0;
  int direction_ = 0;
  int pending_ = 0;
};

}  // namespace usv::control
