#pragma once
// The acceptance-filter contract: every place a CanBus meets frames (the loopback
// network, SocketCAN on a real kernel vcan, the replay's bus over a log) lets exactly the
// frames through that the brute-force reference (can_test_frames.hpp) accepts for the
// set given to set_filters(), once each and in order, and refuses an invalid set while
// keeping the previous one. A backend is a fixture-owned struct B with:
//   bool setup(std::string& why)    make rx() ready (false: fail with why)
//   CanBus& rx()                     the bus whose filters are under test
//   std::vector<CanFrame> carry(const std::vector<CanFrame>& frames)
//                                    put frames on the bus as another node would, in
//                                    order (any number up to 1000, without loss), and
//                                    return everything rx() then receives
// Expectations come from the reference and from the sequence numbers in the frames.
// Not part of the contract: which filters apply to frames already queued when the set
// changes (the loopback and the kernel filter on arrival and keep what was queued; the
// replay's bus filters as it reads the log). Every test here drains before it changes
// the set; the firmware sets its filters once, before it receives.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "can_test_frames.hpp"
#include "usv/hal/can_bus.hpp"

namespace usv::hal::test {

template <class B>
class CanFilterContract : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    ASSERT_TRUE(b.setup(why)) << why;
  }

  // A frame of 8 bytes carrying the next sequence number (unique over the whole test, so
  // a frame left over from an earlier step cannot pass for a new one).
  CanFrame frame(std::uint32_t id, bool extended) {
    return make_frame(extended ? id & CanFrame::kExtIdMask : id & CanFrame::kStdIdMask, extended, 8,
                      next_seq_++);
  }

  // Carries frames to rx() and checks that exactly those the reference accepts for
  // filters arrived, in order, unaltered.
  void expect_passes(const std::vector<CanFilter>& filters, const std::vector<CanFrame>& frames,
                     const std::string& what) {
    std::vector<std::uint32_t> want;
    for (const CanFrame& f : frames) {
      if (reference_accepts(filters, f)) want.push_back(seq_of(f));
    }
    const std::vector<CanFrame> got = b.carry(frames);
    std::vector<std::uint32_t> have;
    for (const CanFrame& g : got) {
      have.push_back(seq_of(g));
      bool same = false;
      for (const CanFrame& f : frames) {
        if (seq_of(f) == seq_of(g)) same = f.id == g.id && f.extended == g.extended;
      }
      EXPECT_TRUE(same) << what << ": frame seq " << seq_of(g) << " id " << std::hex << g.id
                        << " is not the one sent";
    }
    EXPECT_EQ(have, want) << what << " (" << filters.size() << " filters)";
    if (have != want) {
      for (const CanFrame& f : frames) {
        const bool wanted = reference_accepts(filters, f);
        bool arrived = false;
        for (const CanFrame& g : got) arrived = arrived || seq_of(g) == seq_of(f);
        if (wanted != arrived) {
          ADD_FAILURE() << what << ": id " << std::hex << f.id << (f.extended ? " ext" : " std")
                        << (wanted ? " should pass, did not" : " should not pass, did");
        }
      }
    }
  }

  void install(const std::vector<CanFilter>& filters) {
    ASSERT_EQ(b.rx().set_filters(filters.data(), filters.size()), CanStatus::kOk);
  }

  B b;
  std::uint32_t next_seq_ = 1;
};

TYPED_TEST_SUITE_P(CanFilterContract);

TYPED_TEST_P(CanFilterContract, EmptySetAcceptsEveryFrame) {
  std::vector<CanFrame> frames;
  std::mt19937 gen(7);
  for (int i = 0; i < 20; ++i) {
    frames.push_back(this->frame(static_cast<std::uint32_t>(gen()), true));
    frames.push_back(this->frame(static_cast<std::uint32_t>(gen()), false));
  }
  for (const std::uint32_t id : {0u, CanFrame::kStdIdMask, CanFrame::kExtIdMask}) {
    frames.push_back(this->frame(id, true));
    frames.push_back(this->frame(id, false));
  }
  ASSERT_EQ(this->b.rx().set_filters(nullptr, 0), CanStatus::kOk);
  this->expect_passes({}, frames, "nullptr, 0");
  // A count of zero means accept all whatever the pointer says.
  const CanFilter unused{0x123u, CanFrame::kExtIdMask, true};
  ASSERT_EQ(this->b.rx().set_filters(&unused, 0), CanStatus::kOk);
  for (CanFrame& f : frames) f = this->frame(f.id, f.extended);
  this->expect_passes({}, frames, "pointer, 0");
}

TYPED_TEST_P(CanFilterContract, RandomSetsMatchTheBruteForceReference) {
  std::mt19937 gen(20261220);
  auto rng = [&gen] { return static_cast<std::uint32_t>(gen()); };
  auto random_mask = [&](bool extended) -> std::uint32_t {
    switch (rng() % 7) {
      case 0:
        return 0;
      case 1:
        return CanFrame::kExtIdMask;
      case 2:
        return CanFrame::kStdIdMask;
      case 3:
        return 0x3FF0000u;  // NMEA 2000 PDU1: data page + PDU format
      case 4:
        return 0x3FFFF00u;  // NMEA 2000 PDU2: data page + PDU format + specific
      case 5: {             // a few scattered bits: many frames match
        // Three draws in a stated order (the operands of & are unsequenced).
        const std::uint32_t r1 = rng(), r2 = rng(), r3 = rng();
        return (r1 & r2 & r3) & (extended ? CanFrame::kExtIdMask : CanFrame::kStdIdMask);
      }
      default:  // any 29 bits, for standard filters too (bits above 10 included)
        return rng() & CanFrame::kExtIdMask;
    }
  };
  for (int round = 0; round < 60; ++round) {
    std::size_t count = rng() % (kMaxCanFilters + 1);
    if (round == 0) count = 1;
    if (round == 1) count = kMaxCanFilters;
    std::vector<CanFilter> filters(count);
    for (CanFilter& f : filters) {
      f.extended = rng() % 4 != 0;
      f.mask = random_mask(f.extended);
      // Standard filters mostly with an 11-bit id, sometimes with higher bits set.
      f.id = rng() & (f.extended || rng() % 4 == 0 ? CanFrame::kExtIdMask : CanFrame::kStdIdMask);
    }
    this->install(filters);
    std::vector<CanFrame> frames;
    for (int i = 0; i < 64; ++i) {
      const std::uint32_t kind = rng() % 4;
      if (kind < 3 && !filters.empty()) {
        // Near a filter: its id with bits it does not care about changed (a match when the
        // format agrees), and sometimes one bit it does care about flipped (a near miss).
        const CanFilter& f = filters[rng() % filters.size()];
        std::uint32_t id = (f.id & f.mask) | (rng() & ~f.mask);
        if (kind == 1 && f.mask != 0) {
          std::uint32_t bit = 0;
          do bit = 1u << (rng() % 29);
          while ((f.mask & bit) == 0);
          id ^= bit;
        }
        const bool extended = kind == 2 ? rng() % 2 == 0 : f.extended;
        frames.push_back(this->frame(id, extended));
      } else {
        frames.push_back(this->frame(rng(), rng() % 3 != 0));
      }
    }
    this->expect_passes(filters, frames, "round " + std::to_string(round));
    if (this->HasFailure()) return;
  }
}

TYPED_TEST_P(CanFilterContract, NmeaPgnSetAsTheFirmwareBuildsIt) {
  // PGN filters written as the autopilot writes them (PDU1: data page + PDU format, any
  // destination; PDU2: the whole PGN), checked here against a PGN-level reference too.
  // The autopilot's receive list: heading, rate of turn, position, COG/SOG, rudder, the
  // proprietary obstacle / obstacle velocity / command / lock-step clock, ISO request and
  // ISO address claim.
  const std::uint32_t pgns[] = {127250u, 127251u, 129025u, 129026u, 127245u, 65400u,
                                65401u,  65402u,  65404u,  59904u,  60928u};
  auto is_pdu1 = [](std::uint32_t pgn) { return ((pgn >> 8) & 0xFFu) < 240u; };
  std::vector<CanFilter> filters;
  for (const std::uint32_t p : pgns) {
    filters.push_back(is_pdu1(p) ? CanFilter{(p & 0x3FF00u) << 8, 0x3FF0000u, true}
                                 : CanFilter{(p & 0x3FFFFu) << 8, 0x3FFFF00u, true});
  }
  this->install(filters);
  auto pgn_of = [&](std::uint32_t id) {
    const std::uint32_t pgn = (id >> 8) & 0x3FFFFu;
    return is_pdu1(pgn) ? pgn & 0x3FF00u : pgn;  // PDU1: the PS byte is a destination
  };
  std::mt19937 gen(59904);
  auto rng = [&gen] { return static_cast<std::uint32_t>(gen()); };
  std::vector<CanFrame> frames;
  for (int i = 0; i < 400; ++i) {
    std::uint32_t pgn = pgns[rng() % (sizeof pgns / sizeof pgns[0])];
    if (rng() % 3 == 0) pgn += rng() % 2 ? 1u : 0x10000u;        // a neighbour, or the other DP
    if (is_pdu1(pgn)) pgn = (pgn & 0x3FF00u) | (rng() & 0xFFu);  // any destination
    const std::uint32_t id = (rng() % 8) << 26 | (pgn & 0x3FFFFu) << 8 | (rng() & 0xFFu);
    frames.push_back(this->frame(id, rng() % 8 != 0));
  }
  for (const CanFrame& f : frames) {
    bool listed = false;
    for (const std::uint32_t p : pgns) listed = listed || pgn_of(f.id) == p;
    ASSERT_EQ(reference_accepts(filters, f), f.extended && listed) << std::hex << f.id;
  }
  this->expect_passes(filters, frames, "PGN set");
}

TYPED_TEST_P(CanFilterContract, FrameFormatMustMatch) {
  std::vector<CanFrame> frames;
  for (const std::uint32_t id : {0x123u, 0x0u, 0x7FFu, 0x923u, 0x09F11223u}) {
    frames.push_back(this->frame(id, true));
    frames.push_back(this->frame(id, false));
  }
  auto refresh = [&] {
    for (CanFrame& f : frames) f = this->frame(f.id, f.extended);
  };
  const std::vector<CanFilter> any_extended = {{0, 0, true}};
  this->install(any_extended);
  this->expect_passes(any_extended, frames, "mask 0, extended");
  const std::vector<CanFilter> any_standard = {{0, 0, false}};
  this->install(any_standard);
  refresh();
  this->expect_passes(any_standard, frames, "mask 0, standard");
  // A standard filter compares the 11-bit id: an id bit above bit 10 under the mask can
  // never be matched, and the same id with those bits out of the mask matches 0x123.
  // (The kernel would cut the mask to 11 bits and accept 0x123: SocketCanBus has to keep
  // such a filter from it.)
  const std::vector<CanFilter> high_bits_cared = {{0x923u, CanFrame::kExtIdMask, false}};
  this->install(high_bits_cared);
  refresh();
  this->expect_passes(high_bits_cared, frames, "standard, id bits above 10 in the mask");
  const std::vector<CanFilter> mixed = {{0x923u, 0xFFFu, false}, {0x123u, 0x7FFu, true}};
  this->install(mixed);
  refresh();
  this->expect_passes(mixed, frames, "a standard filter that matches nothing, and another");
  const std::vector<CanFilter> high_bits_free = {{0x923u, CanFrame::kStdIdMask, false}};
  this->install(high_bits_free);
  refresh();
  this->expect_passes(high_bits_free, frames, "standard, 11-bit mask");
  // Make sure the reference says what the comments say (so the checks above can fail).
  EXPECT_FALSE(reference_accepts(high_bits_cared, make_frame(0x123u, false, 8, 0)));
  EXPECT_TRUE(reference_accepts(high_bits_free, make_frame(0x123u, false, 8, 0)));
  EXPECT_FALSE(reference_accepts(any_extended, make_frame(0x123u, false, 8, 0)));
}

TYPED_TEST_P(CanFilterContract, OverlappingFiltersDeliverAFrameOnce) {
  const std::uint32_t id = 0x09F11223u;
  const std::vector<CanFilter> filters = {{id, CanFrame::kExtIdMask, true},
                                          {id & ~0xFFu, 0x1FFFFF00u, true},
                                          {0, 0, true},
                                          {id, CanFrame::kExtIdMask, true}};
  this->install(filters);
  const std::vector<CanFrame> frames = {this->frame(id, true), this->frame(id + 1, true),
                                        this->frame(0x123u, false), this->frame(id, true)};
  const std::vector<CanFrame> got = this->b.carry(frames);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(seq_of(got[0]), seq_of(frames[0]));
  EXPECT_EQ(seq_of(got[1]), seq_of(frames[1]));
  EXPECT_EQ(seq_of(got[2]), seq_of(frames[3]));
}

TYPED_TEST_P(CanFilterContract, AFullSetUsesEveryFilter) {
  std::vector<CanFilter> filters;
  std::vector<CanFrame> frames;
  for (std::uint32_t i = 0; i < kMaxCanFilters; ++i) {
    const std::uint32_t id = 0x0CF00400u + 0x100u * i;
    filters.push_back({id, CanFrame::kExtIdMask, true});
  }
  this->install(filters);
  for (std::uint32_t i = kMaxCanFilters; i-- > 0;) {  // the last filter's frame first
    frames.push_back(this->frame(filters[i].id, true));
    frames.push_back(this->frame(filters[i].id ^ 1u, true));
  }
  this->expect_passes(filters, frames, "32 exact ids");
  EXPECT_EQ(this->b.carry({this->frame(filters.back().id, true)}).size(), 1u);
}

TYPED_TEST_P(CanFilterContract, RefusedSetsKeepThePreviousFilters) {
  CanBus& rx = this->b.rx();
  const std::vector<CanFilter> kept = {{0x00F11200u, 0x00FFFF00u, true}};  // PGN 127250
  this->install(kept);
  // Every refused set would accept more than `kept` if it were (even partly) installed.
  std::vector<CanFilter> too_many(kMaxCanFilters + 1, CanFilter{0, 0, true});
  EXPECT_EQ(rx.set_filters(too_many.data(), too_many.size()), CanStatus::kInvalidArgument);
  EXPECT_EQ(rx.set_filters(nullptr, 2), CanStatus::kInvalidArgument);
  std::vector<CanFilter> wide_id_last(kMaxCanFilters, CanFilter{0, 0, true});
  wide_id_last.back() = {0x20000000u, 0, true};
  EXPECT_EQ(rx.set_filters(wide_id_last.data(), wide_id_last.size()), CanStatus::kInvalidArgument);
  const CanFilter wide_mask_first[] = {{0, 0x40000000u, false}, {0, 0, true}};
  EXPECT_EQ(rx.set_filters(wide_mask_first, 2), CanStatus::kInvalidArgument);
  const CanFilter all_ones{0x123u, 0xFFFFFFFFu, false};
  EXPECT_EQ(rx.set_filters(&all_ones, 1), CanStatus::kInvalidArgument);

  std::vector<CanFrame> frames;
  std::mt19937 gen(127250);
  for (int i = 0; i < 60; ++i) {
    const std::uint32_t r = static_cast<std::uint32_t>(gen());
    frames.push_back(this->frame(i % 2 ? (r & 0x1C0000FFu) | 0x00F11200u : r, i % 5 != 0));
  }
  this->expect_passes(kept, frames, "after refused sets");
}

REGISTER_TYPED_TEST_SUITE_P(CanFilterContract, EmptySetAcceptsEveryFrame,
                            RandomSetsMatchTheBruteForceReference, NmeaPgnSetAsTheFirmwareBuildsIt,
                            FrameFormatMustMatch, OverlappingFiltersDeliverAFrameOnce,
                            AFullSetUsesEveryFilter, RefusedSetsKeepThePreviousFilters);

}  // namespace usv::hal::test
