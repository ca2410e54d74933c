#pragma once
// The deterministic side rule for passing obstacles (a potential field gives no sideways
// push for an obstacle dead on the path: without a rule the vessel stalls in front of it).
// The side sigma (+1 = vessel passes with the obstacle to port, i.e.
// alters to starboard; -1 = to port) is chosen ONCE when an obstacle enters the horizon:
// starboard when the obstacle's centre is within `deadband_m` of the path (marine practice),
// else away from the obstacle. It is then held (hysteresis: released only after the
// obstacle has been out of 1.2 x its influence band for `release_ticks` consecutive ticks,
// or when its id disappears), so a noisy lateral offset cannot flip the side mid-manoeuvre.
// An obstacle with a side hint (Obstacle::side_hint: the COLREG side of another vessel) is
// passed on that side instead, from engagement on, whatever its offset.
#include <array>
#include <cstddef>
#include <cstdint>

#include "usv/control/obstacle.hpp"
#include "usv/control/scalar.hpp"

namespace usv::control {

// sigma for an obstacle whose centre is `lateral_offset_m` from the path (+ = starboard of
// the path). Cost: trivial.
[[nodiscard]] inline int choose_side(Scalar lateral_offset_m, Scalar deadband_m) noexcept {
  if (lateral_offset_m <= deadband_m && lateral_offset_m >= -deadband_m) return +1;
  return lateral_offset_m > Scalar(0) ? -1 : +1;
}

struct SideRuleDiagnostics {
  std::uint32_t engagements = 0;  // times an obstacle entered the horizon (side chosen)
  std::uint32_t releases = 0;     // times a side was released (obstacle passed or gone)
};

class SideRule {
 public:
  struct Slot {
    std::uint32_t id = 0;
    bool used = false;
    bool engaged = false;
    bool seen = false;
    int sigma = +1;
    int quiet_ticks = 0;
  };

  // Start of a tick: every slot is marked unseen. Cost: O(kMaxObstacles).
  void begin_tick() noexcept {
    for (Slot& s : slots_) s.seen = false;
  }

  // The slot of obstacle `id`, allocated if new (a free slot always exists when at most
  // kMaxObstacles distinct ids are seen per tick; nullptr otherwise). Cost: O(kMaxObstacles).
  [[nodiscard]] Slot* find_or_add(std::uint32_t id) noexcept {
    Slot* free_slot = nullptr;
    for (Slot& s : slots_) {
      if (s.used && s.id == id) {
        s.seen = true;
        return &s;
      }
      if (!s.used && free_slot == nullptr) free_slot = &s;
    }
    if (free_slot != nullptr) {
      *free_slot = Slot{};
      free_slot->id = id;
      free_slot->used = true;
      free_slot->seen = true;
    }
    return free_slot;
  }

  // The same, looking first in slot `hint` (where the caller found this obstacle at the
  // last tick; any value outside 0..kMaxObstacles-1 is no hint): the ids of the used slots
  // are distinct, so a match there is the slot the search would find. Cost: O(1) where the
  // hint holds, else O(kMaxObstacles).
  [[nodiscard]] Slot* find_or_add(std::uint32_t id, int hint) noexcept {
    if (hint >= 0 && hint < kMaxObstacles) {
      Slot& s = slots_[static_cast<std::size_t>(hint)];
      if (s.used && s.id == id) {
        s.seen = true;
        return &s;
      }
    }
    return find_or_add(id);
  }

  // The index of slot s (one of slots()). Cost: trivial.
  [[nodiscard]] int index_of(const Slot& s) const noexcept {
    return static_cast<int>(&s - slots_.data());
  }

  // Updates the side memory of one obstacle for this tick. `in_band` = the predicted motion
  // enters the influence region (gap <= d0) somewhere on the horizon; `in_release_band` = it
  // enters 1.2 d0; `lateral_offset_m` = obstacle offset from the path at its closest predicted
  // approach; `side_hint` = the obstacle's forced side (0: none, see Obstacle::side_hint).
  // Returns true while engaged. Cost: trivial.
  bool update(Slot& s, bool in_band, bool in_release_band, Scalar lateral_offset_m,
              Scalar deadband_m, int release_ticks, int side_hint = 0) noexcept {
    if (!s.engaged) {
      if (in_band) {
        s.engaged = true;
        s.sigma = choose_side(lateral_offset_m, deadband_m);
        if (side_hint != 0) s.sigma = side_hint > 0 ? +1 : -1;
        s.quiet_ticks = 0;
        ++diag_.engagements;
      }
      return s.engaged;
    }
    if (side_hint != 0) s.sigma = side_hint > 0 ? +1 : -1;
    if (in_release_band) {
      s.quiet_ticks = 0;
    } else if (++s.quiet_ticks >= release_ticks) {
      s.engaged = false;
      s.quiet_ticks = 0;
      ++diag_.releases;
    }
    return s.engaged;
  }

  // End of a tick: slots of obstacles that were not reported are freed (side forgotten).
  void end_tick() noexcept {
    for (Slot& s : slots_) {
      if (s.used && !s.seen) {
        if (s.engaged) ++diag_.releases;
        s = Slot{};
      }
    }
  }

  void reset() noexcept {
    for (Slot& s : slots_) s = Slot{};
  }

  [[nodiscard]] const SideRuleDiagnostics& diagnostics() const noexcept { return diag_; }
  [[nodiscard]] const std::array<Slot, kMaxObstacles>& slots() const noexcept { return slots_; }

 private:
  std::array<Slot, kMaxObstacles> slots_{};
  SideRuleDiagnostics diag_{};
};

}  // namespace usv::control
