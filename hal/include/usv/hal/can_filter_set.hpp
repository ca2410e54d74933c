#pragma once
// Acceptance filters: the one representation, validity rule and matching rule that every
// CanBus backend applies (LoopbackBus on delivery, SocketCanBus by translating the set
// to CAN_RAW_FILTER for the kernel, the replay's bus on receive), so a frame passes or
// not the same way on all of them. tests/hal/can_filter_contract.hpp checks each backend
// against a brute-force reference; tests/hal/can_filter_set_test.cpp checks this type.
//
//   CanFilterSet set;                                   // empty: accepts every frame
//   if (set.assign(filters, n) != CanFilterSetStatus::kOk) { ... }  // set unchanged
//   if (set.matches(frame)) deliver(frame);
//
// Memory: fixed capacity (kMaxCanFilters filters, 12 bytes each, plus a count), held by
// value; no heap, ever. Everything here is constexpr and noexcept. No OS headers.
#include <array>
#include <cstddef>
#include <cstdint>

#include "usv/hal/can_frame.hpp"

namespace usv::hal {

// One acceptance filter: a frame passes when the extended flag matches and
// (frame.id & mask) == (id & mask), as CAN_RAW_FILTER does with CAN_EFF_FLAG in both id
// and mask. A standard-format filter compares the frame's 11-bit id, so mask bits above
// bit 10 that are set in id too make it match nothing (the kernel would cut such a mask
// to 11 bits instead; SocketCanBus keeps that filter from it).
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool extended = true;
};

// The most filters a set (and so CanBus::set_filters) takes: bounds the per-frame
// matching cost and the set's size, with room to spare for the autopilot's receive list.
inline constexpr std::size_t kMaxCanFilters = 32;

// Filters hold 29-bit values (id and mask): a wider one would put the kernel's can_id
// flag bits (EFF, RTR, ERR) under the caller's control. O(1).
[[nodiscard]] constexpr bool fits_29_bits(std::uint32_t v) noexcept {
  return (v & ~CanFrame::kExtIdMask) == 0;
}
[[nodiscard]] constexpr bool filter_is_valid(const CanFilter& filter) noexcept {
  return fits_29_bits(filter.id) && fits_29_bits(filter.mask);
}

// The acceptance rule of one filter. O(1).
[[nodiscard]] constexpr bool filter_accepts(const CanFilter& filter,
                                            const CanFrame& frame) noexcept {
  return filter.extended == frame.extended && (frame.id & filter.mask) == (filter.id & filter.mask);
}

enum class CanFilterSetStatus : std::uint8_t {
  kOk,
  kTooMany,      // count > kMaxCanFilters
  kNullFilters,  // count > 0 with a null pointer
  kIdTooWide,    // a filter's id has bits above the 29-bit identifier
  kMaskTooWide,  // a filter's mask has bits above the 29-bit identifier
};

[[nodiscard]] constexpr const char* to_string(CanFilterSetStatus s) noexcept {
  switch (s) {
    case CanFilterSetStatus::kOk:
      return "ok";
    case CanFilterSetStatus::kTooMany:
      return "too many filters";
    case CanFilterSetStatus::kNullFilters:
      return "null filter array";
    case CanFilterSetStatus::kIdTooWide:
      return "filter id wider than 29 bits";
    case CanFilterSetStatus::kMaskTooWide:
      return "filter mask wider than 29 bits";
  }
  return "?";
}

// Whether filters[0, count) can be a set, and if not the first reason, checked in this
// order: count, pointer, then each filter in index order (id before mask). count == 0
// is valid with any pointer (it means accept every frame). O(count), no heap.
[[nodiscard]] constexpr CanFilterSetStatus check_filters(const CanFilter* filters,
                                                         std::size_t count) noexcept {
  if (count > kMaxCanFilters) return CanFilterSetStatus::kTooMany;
  if (count > 0 && filters == nullptr) return CanFilterSetStatus::kNullFilters;
  for (std::size_t i = 0; i < count; ++i) {
    if (!fits_29_bits(filters[i].id)) return CanFilterSetStatus::kIdTooWide;
    if (!fits_29_bits(filters[i].mask)) return CanFilterSetStatus::kMaskTooWide;
  }
  return CanFilterSetStatus::kOk;
}

class CanFilterSet {
 public:
  static constexpr std::size_t kCapacity = kMaxCanFilters;

  constexpr CanFilterSet() noexcept = default;  // empty: accepts every frame

  // Replaces the set with a copy of filters[0, count) when check_filters() gives kOk;
  // otherwise returns its status and leaves the set as it was (all or nothing, so a
  // refused set_filters() keeps the previous filters working). O(count), no heap.
  [[nodiscard]] constexpr CanFilterSetStatus assign(const CanFilter* filters,
                                                    std::size_t count) noexcept {
    const CanFilterSetStatus s = check_filters(filters, count);
    if (s != CanFilterSetStatus::kOk) return s;
    for (std::size_t i = 0; i < count; ++i) filters_[i] = filters[i];
    count_ = count;
    return CanFilterSetStatus::kOk;
  }

  // Whether frame passes: always for the empty set, otherwise when any filter accepts
  // it (filter_accepts). A frame accepted by several filters is still one frame: every
  // backend delivers it once, as the kernel does. O(size()) comparisons, at most
  // kMaxCanFilters; no heap.
  [[nodiscard]] constexpr bool matches(const CanFrame& frame) const noexcept {
    if (count_ == 0) return true;
    for (std::size_t i = 0; i < count_; ++i) {
      if (filter_accepts(filters_[i], frame)) return true;
    }
    return false;
  }

  [[nodiscard]] constexpr std::size_t size() const noexcept { return count_; }
  [[nodiscard]] constexpr bool empty() const noexcept { return count_ == 0; }
  // The filters in the order given to assign(); valid until the next assign().
  [[nodiscard]] constexpr const CanFilter* begin() const noexcept { return filters_.data(); }
  [[nodiscard]] constexpr const CanFilter* end() const noexcept { return filters_.data() + count_; }

 private:
  std::array<CanFilter, kCapacity> filters_{};
  std::size_t count_ = 0;
};

}  // namespace usv::hal
