// CanFilterSet (label unit): matching against the bit-by-bit brute-force reference
// (can_test_frames.hpp), exhaustively over the 11-bit id space and on random 29-bit
// frames near random filters; validation statuses, their order, and that a refused set
// leaves the set as it was; no heap.
#include "usv/hal/can_filter_set.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "can_test_frames.hpp"
#include "usv/hal/can_bus.hpp"

namespace usv::hal::test {
namespace {

CanFrame bare(std::uint32_t id, bool extended) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  return f;
}

std::vector<CanFilter> contents(const CanFilterSet& s) {
  return std::vector<CanFilter>(s.begin(), s.end());
}

bool same(const std::vector<CanFilter>& a, const std::vector<CanFilter>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].id != b[i].id || a[i].mask != b[i].mask || a[i].extended != b[i].extended) {
      return false;
    }
  }
  return true;
}

// Random valid filters of both formats: masks from "nothing" through NMEA 2000 PGN masks to
// any 29 bits; standard ones sometimes with id bits above bit 10.
std::vector<CanFilter> random_filters(std::mt19937& gen, std::size_t count) {
  auto rng = [&gen] { return static_cast<std::uint32_t>(gen()); };
  std::vector<CanFilter> out(count);
  for (CanFilter& f : out) {
    f.extended = rng() % 2 == 0;
    const std::uint32_t width = f.extended ? CanFrame::kExtIdMask : CanFrame::kStdIdMask;
    switch (rng() % 6) {
      case 0:
        f.mask = 0;
        break;
      case 1:
        f.mask = width;
        break;
      case 2:
        f.mask = f.extended ? 0x3FFFF00u : 0x7F0u;
        break;
      case 3: {
        // Two draws in a stated order (the operands of & are unsequenced).
        const std::uint32_t a = rng(), b = rng();
        f.mask = a & b & width;
      } break;
      default:
        f.mask = rng() & CanFrame::kExtIdMask;
        break;
    }
    f.id = rng() & (rng() % 4 == 0 ? CanFrame::kExtIdMask : width);
  }
  return out;
}

TEST(CanFilterSet, EmptyAcceptsEveryFrame) {
  const CanFilterSet s;
  EXPECT_TRUE(s.empty());
  EXPECT_EQ(s.size(), 0u);
  EXPECT_EQ(s.begin(), s.end());
  for (const std::uint32_t id : {0u, 1u, 0x7FFu, 0x123456u, CanFrame::kExtIdMask}) {
    EXPECT_TRUE(s.matches(bare(id, true)));
    EXPECT_TRUE(s.matches(bare(id & CanFrame::kStdIdMask, false)));
  }
}

TEST(CanFilterSet, EveryStandardAndExtendedElevenBitIdAgreesWithTheReference) {
  std::mt19937 gen(11);
  std::uint64_t accepted = 0, checked = 0;
  for (int round = 0; round < 40; ++round) {
    const std::size_t count = round < 2 ? (round == 0 ? 1 : kMaxCanFilters)
                                        : 1 + static_cast<std::size_t>(gen() % kMaxCanFilters);
    const std::vector<CanFilter> filters = random_filters(gen, count);
    CanFilterSet s;
    ASSERT_EQ(s.assign(filters.data(), filters.size()), CanFilterSetStatus::kOk);
    for (std::uint32_t id = 0; id <= CanFrame::kStdIdMask; ++id) {
      for (const bool extended : {false, true}) {
        const CanFrame f = bare(id, extended);
        const bool want = reference_accepts(filters, f);
        ASSERT_EQ(s.matches(f), want)
            << "round " << round << " id " << std::hex << id << (extended ? " ext" : " std");
        if (want) ++accepted;
        ++checked;
      }
    }
  }
  // Both answers occur often enough for the comparison to mean something.
  EXPECT_GT(accepted, checked / 20);
  EXPECT_LT(accepted, checked - checked / 20);
}

TEST(CanFilterSet, RandomExtendedFramesNearRandomFiltersAgreeWithTheReference) {
  std::mt19937 gen(29);
  auto rng = [&gen] { return static_cast<std::uint32_t>(gen()); };
  std::uint64_t accepted = 0, checked = 0;
  for (int round = 0; round < 300; ++round) {
    const std::size_t count = rng() % (kMaxCanFilters + 1);
    const std::vector<CanFilter> filters = random_filters(gen, count);
    CanFilterSet s;
    ASSERT_EQ(s.assign(filters.data(), filters.size()), CanFilterSetStatus::kOk);
    for (int i = 0; i < 300; ++i) {
      std::uint32_t id = rng();
      if (!filters.empty() && i % 3 != 0) {
        const CanFilter& f = filters[rng() % filters.size()];
        id = (f.id & f.mask) | (rng() & ~f.mask);
        if (i % 3 == 1) id ^= 1u << (rng() % 29);  // sometimes a near miss
      }
      const bool extended = rng() % 4 != 0;
      const CanFrame f =
          bare(id & (extended ? CanFrame::kExtIdMask : CanFrame::kStdIdMask), extended);
      const bool want = reference_accepts(filters, f);
      ASSERT_EQ(s.matches(f), want) << "round " << round << " id " << std::hex << f.id;
      if (want) ++accepted;
      ++checked;
    }
  }
  EXPECT_GT(accepted, checked / 10);
  EXPECT_LT(accepted, checked - checked / 10);
}

TEST(CanFilterSet, ValidationStatusesInTheirDocumentedOrder) {
  const CanFilter ok{0x100u, 0x7FFu, false};
  const CanFilter wide_id{0x20000000u, 0, true};
  const CanFilter wide_mask{0, 0x80000000u, true};
  const CanFilter both_wide{0xFFFFFFFFu, 0xFFFFFFFFu, true};
  std::vector<CanFilter> v(kMaxCanFilters + 1, ok);
  EXPECT_EQ(check_filters(v.data(), kMaxCanFilters), CanFilterSetStatus::kOk);
  EXPECT_EQ(check_filters(v.data(), v.size()), CanFilterSetStatus::kTooMany);
  EXPECT_EQ(check_filters(nullptr, v.size()), CanFilterSetStatus::kTooMany);  // count first
  EXPECT_EQ(check_filters(nullptr, 1), CanFilterSetStatus::kNullFilters);
  EXPECT_EQ(check_filters(nullptr, 0), CanFilterSetStatus::kOk);
  EXPECT_EQ(check_filters(&wide_id, 1), CanFilterSetStatus::kIdTooWide);
  EXPECT_EQ(check_filters(&wide_mask, 1), CanFilterSetStatus::kMaskTooWide);
  EXPECT_EQ(check_filters(&both_wide, 1), CanFilterSetStatus::kIdTooWide);  // id before mask
  const CanFilter mask_then_id[] = {ok, wide_mask, wide_id};
  EXPECT_EQ(check_filters(mask_then_id, 3), CanFilterSetStatus::kMaskTooWide);  // index order
  EXPECT_EQ(check_filters(mask_then_id, 1), CanFilterSetStatus::kOk);  // only count are read
  // Every 29-bit value is valid; each bit above is refused, in id and in mask.
  const CanFilter widest{CanFrame::kExtIdMask, CanFrame::kExtIdMask, false};
  EXPECT_EQ(check_filters(&widest, 1), CanFilterSetStatus::kOk);
  EXPECT_TRUE(filter_is_valid(widest));
  for (unsigned bit = 29; bit < 32; ++bit) {
    const CanFilter i{1u << bit, 0, true};
    const CanFilter m{0, 1u << bit, true};
    EXPECT_EQ(check_filters(&i, 1), CanFilterSetStatus::kIdTooWide) << bit;
    EXPECT_EQ(check_filters(&m, 1), CanFilterSetStatus::kMaskTooWide) << bit;
    EXPECT_FALSE(filter_is_valid(i));
    EXPECT_FALSE(filter_is_valid(m));
  }
  std::set<std::string> names;
  for (const CanFilterSetStatus s :
       {CanFilterSetStatus::kOk, CanFilterSetStatus::kTooMany, CanFilterSetStatus::kNullFilters,
        CanFilterSetStatus::kIdTooWide, CanFilterSetStatus::kMaskTooWide}) {
    names.insert(to_string(s));
    EXPECT_EQ(to_can_status(s),
              s == CanFilterSetStatus::kOk ? CanStatus::kOk : CanStatus::kInvalidArgument);
  }
  EXPECT_EQ(names.size(), 5u);
  EXPECT_EQ(names.count("?"), 0u);
}

TEST(CanFilterSet, ARefusedSetLeavesTheSetAsItWas) {
  std::mt19937 gen(5);
  const std::vector<CanFilter> first = random_filters(gen, 7);
  CanFilterSet s;
  ASSERT_EQ(s.assign(first.data(), first.size()), CanFilterSetStatus::kOk);
  ASSERT_TRUE(same(contents(s), first));
  std::vector<CanFilter> bad = random_filters(gen, kMaxCanFilters);
  bad.back().mask = 0xE0000000u;
  EXPECT_EQ(s.assign(bad.data(), bad.size()), CanFilterSetStatus::kMaskTooWide);
  EXPECT_TRUE(same(contents(s), first));
  EXPECT_EQ(s.assign(nullptr, 3), CanFilterSetStatus::kNullFilters);
  EXPECT_TRUE(same(contents(s), first));
  bad.resize(kMaxCanFilters + 1);
  EXPECT_EQ(s.assign(bad.data(), bad.size()), CanFilterSetStatus::kTooMany);
  EXPECT_TRUE(same(contents(s), first));
  // Shrinking and clearing work; a copy is independent of the original.
  ASSERT_EQ(s.assign(first.data(), 2), CanFilterSetStatus::kOk);
  EXPECT_TRUE(same(contents(s), std::vector<CanFilter>(first.begin(), first.begin() + 2)));
  const CanFilterSet copy = s;
  ASSERT_EQ(s.assign(nullptr, 0), CanFilterSetStatus::kOk);
  EXPECT_TRUE(s.empty());
  EXPECT_EQ(copy.size(), 2u);
}

// The size the header states (a set is 32 of these plus a count).
static_assert(sizeof(CanFilter) == 12);

// Usable in constant expressions (a board's filter table can be checked at compile time).
constexpr bool kConstexprWorks = [] {
  const CanFilter f[] = {{0x00F11200u, 0x00FFFF00u, true}};
  CanFilterSet s;
  if (s.assign(f, 1) != CanFilterSetStatus::kOk) return false;
  CanFrame heading;
  heading.id = 0x09F11223u;
  CanFrame other;
  other.id = 0x09F11323u;
  return s.matches(heading) && !s.matches(other) && s.size() == 1;
}();
static_assert(kConstexprWorks);

TEST(CanFilterSet, AssignAndMatchNeverAllocate) {
  std::mt19937 gen(3);
  const std::vector<CanFilter> filters = random_filters(gen, kMaxCanFilters);
  CanFilterSet s;
  std::uint64_t hits = 0;
  usv::test::AllocScope scope;
  for (std::uint32_t i = 0; i < 10000; ++i) {
    if (i % 1000 == 0) {
      if (s.assign(filters.data(), 1 + i / 1000) != CanFilterSetStatus::kOk) break;
    }
    if (s.matches(bare(i * 2654435761u & CanFrame::kExtIdMask, true))) ++hits;
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(s.size(), 10u);
  (void)hits;
}

}  // namespace
}  // namespace usv::hal::test
