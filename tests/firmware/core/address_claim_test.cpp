// The ISO 11783-5 address-claim state machine, table-driven. NAMEs are written out as
// 64-bit literals here (bit 63 = arbitrary address capable, the top bit, so it dominates
// the comparison), independent of the n2k layer's NAME packing.
#include "usv/fw/address_claim.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdint>
#include <string>

namespace usv::fw {
namespace {

constexpr std::uint64_t kAac = 1ull << 63;
constexpr std::uint64_t kT0 = 1000000;

struct ContestCase {
  const char* what;
  std::uint64_t ours, theirs;
  std::uint8_t their_source;
  ClaimEvent event;
  bool send;
  std::uint8_t tx_source;
  ClaimState state;
  std::uint8_t address_after;
};

class Contest : public ::testing::TestWithParam<ContestCase> {};

TEST_P(Contest, LowerNameWins) {
  const ContestCase& c = GetParam();
  AddressClaimer ac(c.ours, 35);
  const ClaimTx s = ac.start(kT0);
  ASSERT_TRUE(s.send);
  ASSERT_EQ(s.source, 35);
  ac.update(kT0 + kClaimHoldOffUs);
  ASSERT_EQ(ac.state(), ClaimState::kClaimed);
  const ClaimTx tx = ac.on_claim(c.their_source, c.theirs, kT0 + 400000);
  EXPECT_EQ(tx.event, c.event) << to_string(tx.event);
  EXPECT_EQ(tx.send, c.send);
  if (c.send) {
    EXPECT_EQ(tx.source, c.tx_source);
  }
  EXPECT_EQ(ac.state(), c.state) << to_string(ac.state());
  EXPECT_EQ(ac.address(), c.address_after);
}

INSTANTIATE_TEST_SUITE_P(
    AddressClaim, Contest,
    ::testing::Values(
        // Same fields, the unique number's lowest bit decides: both directions.
        ContestCase{"ours lower by bit 0", kAac | 0x10, kAac | 0x11, 35, ClaimEvent::kDefended,
                    true, 35, ClaimState::kClaimed, 35},
        ContestCase{"ours higher by bit 0", kAac | 0x11, kAac | 0x10, 35, ClaimEvent::kMoved, true,
                    36, ClaimState::kClaiming, 36},
        // The capable bit is the top bit: a fixed-address NAME beats any capable one.
        ContestCase{"they are fixed-address (lower)", kAac | 0x01, 0xFFFFFFFFFFFFFFFFull >> 1, 35,
                    ClaimEvent::kMoved, true, 36, ClaimState::kClaiming, 36},
        ContestCase{"we are fixed-address (lower)", 0x7FFFFFFFFFFFFFFFull, kAac, 35,
                    ClaimEvent::kDefended, true, 35, ClaimState::kClaimed, 35},
        // Lost and not arbitrary-address capable: cannot claim, one claim from 254.
        ContestCase{"fixed-address loser", 0x20, 0x10, 35, ClaimEvent::kCannotClaim, true,
                    kNullAddress, ClaimState::kCannotClaim, kNullAddress},
        // Our own claim echoed back; another address; a cannot-claim from 254.
        ContestCase{"own echo", kAac | 0x10, kAac | 0x10, 35, ClaimEvent::kNone, false, 0,
                    ClaimState::kClaimed, 35},
        ContestCase{"other address", kAac | 0x11, kAac | 0x10, 40, ClaimEvent::kNoted, false, 0,
                    ClaimState::kClaimed, 35},
        ContestCase{"null source", kAac | 0x11, kAac | 0x10, kNullAddress, ClaimEvent::kNone, false,
                    0, ClaimState::kClaimed, 35}),
    [](const ::testing::TestParamInfo<ContestCase>& i) {
      std::string n = i.param.what;
      for (auto& ch : n) {
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      }
      return n;
    });

struct HoldOffCase {
  std::uint64_t after_us;
  bool may_transmit;
};

TEST(AddressClaim, HoldOffAfterStartUp) {
  const HoldOffCase cases[] = {{0, false},      {1, false},      {80000, false},
                               {240000, false}, {249999, false}, {250000, true},
                               {250001, true},  {320000, true},  {10000000, true}};
  for (const auto& c : cases) {
    AddressClaimer ac(kAac | 5, 35);
    EXPECT_FALSE(ac.may_transmit(kT0 + c.after_us)) << "before start";
    (void)ac.start(kT0);
    EXPECT_EQ(ac.may_transmit(kT0 + c.after_us), c.may_transmit) << c.after_us;
    ac.update(kT0 + c.after_us);
    EXPECT_EQ(ac.state(), c.may_transmit ? ClaimState::kClaimed : ClaimState::kClaiming)
        << c.after_us;
  }
}

TEST(AddressClaim, HoldOffRestartsOnMoveAndReclaimButNotOnDefenceOrRequest) {
  AddressClaimer ac(kAac | 0x50, 35);
  (void)ac.start(kT0);
  ac.update(kT0 + 300000);
  ASSERT_TRUE(ac.may_transmit(kT0 + 300000));
  // Defending and answering a request keep the address usable.
  EXPECT_EQ(ac.on_claim(35, kAac | 0x60, kT0 + 400000).event, ClaimEvent::kDefended);
  EXPECT_TRUE(ac.may_transmit(kT0 + 400000));
  EXPECT_EQ(ac.on_request(kGlobalDestination, kT0).event, ClaimEvent::kRequestAnswered);
  EXPECT_TRUE(ac.may_transmit(kT0 + 400000));
  // Losing: silent for 250 ms from the move, then the new address.
  const std::uint64_t t_move = kT0 + 500000;
  const ClaimTx m = ac.on_claim(35, kAac | 0x40, t_move);
  ASSERT_EQ(m.event, ClaimEvent::kMoved);
  EXPECT_FALSE(ac.may_transmit(t_move));
  EXPECT_FALSE(ac.may_transmit(t_move + kClaimHoldOffUs - 1));
  EXPECT_TRUE(ac.may_transmit(t_move + kClaimHoldOffUs));
  ac.update(t_move + kClaimHoldOffUs);
  EXPECT_EQ(ac.state(), ClaimState::kClaimed);
  // Bus came back: claim the same address again, hold-off again.
  const std::uint64_t t_back = kT0 + 2000000;
  const ClaimTx r = ac.reclaim(t_back);
  EXPECT_TRUE(r.send);
  EXPECT_EQ(r.source, 36);
  EXPECT_FALSE(ac.may_transmit(t_back + 100000));
  EXPECT_TRUE(ac.may_transmit(t_back + kClaimHoldOffUs));
}

TEST(AddressClaim, ContestDuringHoldOffMovesAgain) {
  AddressClaimer ac(kAac | 0x50, 35);
  (void)ac.start(kT0);
  const ClaimTx m = ac.on_claim(35, 0x01, kT0 + 100000);  // still in the hold-off
  ASSERT_EQ(m.event, ClaimEvent::kMoved);
  EXPECT_EQ(m.source, 36);
  EXPECT_FALSE(ac.may_transmit(kT0 + 300000));  // hold-off counted from the move
  EXPECT_TRUE(ac.may_transmit(kT0 + 350000));
}

TEST(AddressClaim, MoveSkipsAddressesClaimedByOthersAndWraps) {
  AddressClaimer ac(kAac | 0x50, 35);
  (void)ac.on_claim(36, kAac | 0x60, kT0);  // seen before start: remembered
  (void)ac.on_claim(37, kAac | 0x61, kT0);
  (void)ac.start(kT0);
  EXPECT_TRUE(ac.taken_by_other(36));
  EXPECT_FALSE(ac.taken_by_other(38));
  const ClaimTx m = ac.on_claim(35, 0x02, kT0 + 10);
  EXPECT_EQ(m.source, 38);
  EXPECT_EQ(ac.address(), 38);

  // From the top of the range the search wraps to 0.
  AddressClaimer top(kAac | 0x50, kMaxClaimable);
  (void)top.start(kT0);
  EXPECT_EQ(top.on_claim(kMaxClaimable, 0x02, kT0 + 10).source, 0);
  // A NAME seen at a new address frees its old one.
  AddressClaimer fr(kAac | 0x50, 10);
  (void)fr.on_claim(11, kAac | 0x60, kT0);
  (void)fr.on_claim(12, kAac | 0x60, kT0);
  EXPECT_FALSE(fr.taken_by_other(11));
  EXPECT_TRUE(fr.taken_by_other(12));
  (void)fr.start(kT0);
  EXPECT_EQ(fr.on_claim(10, 0x03, kT0 + 10).source, 11);
}

TEST(AddressClaim, ExhaustionGoesToCannotClaim) {
  AddressClaimer ac(kAac | 0xFFFF, 35);
  // Every other claimable address is held by a lower NAME.
  for (unsigned a = 0; a <= kMaxClaimable; ++a) {
    if (a != 35) (void)ac.on_claim(static_cast<std::uint8_t>(a), 0x1000 + a, kT0);
  }
  (void)ac.start(kT0);
  const ClaimTx t = ac.on_claim(35, 0x01, kT0 + 300000);
  EXPECT_EQ(t.event, ClaimEvent::kCannotClaim);
  EXPECT_TRUE(t.send);
  EXPECT_EQ(t.source, kNullAddress);
  EXPECT_EQ(ac.state(), ClaimState::kCannotClaim);
  EXPECT_EQ(ac.address(), kNullAddress);
  for (std::uint64_t dt : {0ull, 250000ull, 10000000ull}) {
    ac.update(kT0 + 300000 + dt);
    EXPECT_FALSE(ac.may_transmit(kT0 + 300000 + dt));
  }
  // A re-claim after a bus outage does nothing; the way back is the audit (below).
  EXPECT_FALSE(ac.reclaim(kT0 + 20000000).send);
  // One address short of exhaustion: the only free one is taken.
  AddressClaimer one(kAac | 0xFFFF, 35);
  for (unsigned a = 0; a <= kMaxClaimable; ++a) {
    if (a != 35 && a != 200) (void)one.on_claim(static_cast<std::uint8_t>(a), 0x1000 + a, kT0);
  }
  (void)one.start(kT0);
  EXPECT_EQ(one.on_claim(35, 0x01, kT0 + 10).source, 200);
}

// Fill every address but ours with NAMEs that never answer, then take ours with a lower
// NAME: cannot claim, a request is due at once, and after its answer window the silent
// entries are gone and the preferred address is claimed again (hold-off and all).
TEST(AddressClaim, FullTableOfSilentDevicesAgesOutAndTheAddressIsClaimedAgain) {
  AddressClaimer ac(kAac | 0xFFFF, 35);
  (void)ac.start(kT0);
  ac.request_sent(kT0);  // the start-up request
  ac.update(kT0 + kClaimHoldOffUs);
  const std::uint64_t t_fill = kT0 + 10000000;
  for (unsigned a = 0; a <= kMaxClaimable; ++a) {
    if (a != 35) (void)ac.on_claim(static_cast<std::uint8_t>(a), 0x1000 + a, t_fill);
  }
  // Full: a request is due (while we still hold our address).
  EXPECT_EQ(ac.state(), ClaimState::kClaimed);
  EXPECT_TRUE(ac.request_due(t_fill));
  const ClaimTx lost = ac.on_claim(35, 0x01, t_fill);
  ASSERT_EQ(lost.event, ClaimEvent::kCannotClaim);
  EXPECT_TRUE(ac.request_due(t_fill));
  ac.request_sent(t_fill);
  EXPECT_FALSE(ac.request_due(t_fill));
  EXPECT_TRUE(ac.auditing());
  // Two devices answer within the window; the rest (and the winner) stay silent.
  (void)ac.on_claim(36, 0x1000 + 36, t_fill + 100000);
  (void)ac.on_claim(200, 0x1000 + 200, t_fill + 1200000);
  // Nothing before the window is over.
  ac.update(t_fill + kClaimAnswerWindowUs - 1);
  EXPECT_FALSE(ac.retry(t_fill + kClaimAnswerWindowUs - 1).send);
  EXPECT_TRUE(ac.taken_by_other(37));
  const std::uint64_t t_end = t_fill + kClaimAnswerWindowUs;
  ac.update(t_end);
  EXPECT_FALSE(ac.auditing());
  EXPECT_TRUE(ac.taken_by_other(36));
  EXPECT_TRUE(ac.taken_by_other(200));
  EXPECT_FALSE(ac.taken_by_other(37));
  EXPECT_FALSE(ac.taken_by_other(35));
  EXPECT_EQ(ac.entries_aged_out(), 252u - 2u);  // 249 silent ones and the winner
  const ClaimTx back = ac.retry(t_end);
  EXPECT_EQ(back.event, ClaimEvent::kRetried);
  EXPECT_TRUE(back.send);
  EXPECT_EQ(back.source, 35);
  EXPECT_EQ(ac.state(), ClaimState::kClaiming);
  EXPECT_FALSE(ac.may_transmit(t_end + kClaimHoldOffUs - 1));
  EXPECT_TRUE(ac.may_transmit(t_end + kClaimHoldOffUs));
  EXPECT_FALSE(ac.retry(t_end + 1).send);  // once
}

// Claims seen before our request (even in the same tick, at the same time) do not count
// as answers to it; only claims after it keep their entries.
TEST(AddressClaim, OnlyClaimsAfterTheRequestKeepTheirEntries) {
  AddressClaimer ac(kAac | 0x50, 35);
  (void)ac.start(kT0);
  (void)ac.on_claim(10, kAac | 0x60, kT0 + 5);
  (void)ac.on_claim(11, kAac | 0x61, kT0 + 5);
  ac.request_sent(kT0 + 5);
  (void)ac.on_claim(11, kAac | 0x61, kT0 + 5);  // answers, same microsecond
  ac.update(kT0 + 5 + kClaimAnswerWindowUs);
  EXPECT_FALSE(ac.taken_by_other(10));
  EXPECT_TRUE(ac.taken_by_other(11));
  std::uint64_t n = 0;
  EXPECT_FALSE(ac.name_at(10, n));
  EXPECT_EQ(ac.entries_aged_out(), 1u);
}

struct RetryCase {
  const char* what;
  std::uint64_t ours;
  bool winner_answers;
  bool block_36;  // 36 held by a device that answers too
  bool claims;
  std::uint8_t address;
};

// After the loss: claim the preferred address when its holder is silent; a capable NAME
// takes the next free one when the holder answers; a fixed-address NAME waits and asks
// again kCannotClaimRetryUs after the last request.
TEST(AddressClaim, RetryFromCannotClaimByCase) {
  const RetryCase cases[] = {
      {"fixed, winner silent", 0x7000, false, false, true, 35},
      {"fixed, winner answers", 0x7000, true, false, false, kNullAddress},
      {"capable, winner silent", kAac | 0x7000, false, true, true, 35},
      {"capable, winner answers", kAac | 0x7000, true, true, true, 37},
  };
  for (const auto& c : cases) {
    AddressClaimer ac(c.ours, 35);
    // Every other address held, so that a capable NAME cannot move either.
    for (unsigned a = 0; a <= kMaxClaimable; ++a) {
      if (a != 35) (void)ac.on_claim(static_cast<std::uint8_t>(a), 0x1000 + a, kT0);
    }
    (void)ac.start(kT0);
    ac.update(kT0 + kClaimHoldOffUs);
    const std::uint64_t t = kT0 + 1000000;
    ASSERT_EQ(ac.on_claim(35, 0x01, t).event, ClaimEvent::kCannotClaim) << c.what;
    ASSERT_TRUE(ac.request_due(t)) << c.what;
    ac.request_sent(t);
    if (c.winner_answers) (void)ac.on_claim(35, 0x01, t + 50000);
    if (c.block_36) (void)ac.on_claim(36, 0x1000 + 36, t + 60000);
    ac.update(t + kClaimAnswerWindowUs);
    const ClaimTx r = ac.retry(t + kClaimAnswerWindowUs);
    EXPECT_EQ(r.send, c.claims) << c.what;
    EXPECT_EQ(ac.address(), c.address) << c.what;
    if (!c.claims) {
      EXPECT_EQ(ac.state(), ClaimState::kCannotClaim) << c.what;
      EXPECT_FALSE(ac.request_due(t + kCannotClaimRetryUs - 1)) << c.what;
      EXPECT_TRUE(ac.request_due(t + kCannotClaimRetryUs)) << c.what;
    }
  }
}

// A node that keeps filling the table cannot make us send more than one request per
// kCannotClaimRetryUs; a request we sent for another reason counts as the last one.
TEST(AddressClaim, FullTableRequestsAreSpacedByTheRetryPeriod) {
  AddressClaimer ac(kAac | 0xFFFF, 35);
  (void)ac.start(kT0);
  ac.update(kT0 + kClaimHoldOffUs);
  EXPECT_FALSE(ac.request_due(kT0 + kClaimHoldOffUs));
  const std::uint64_t t = kT0 + 2000000;
  for (unsigned a = 0; a <= kMaxClaimable; ++a) {
    if (a != 35 && a != 100) (void)ac.on_claim(static_cast<std::uint8_t>(a), 0x1000 + a, t);
  }
  EXPECT_FALSE(ac.request_due(t)) << "one address left: not full";
  (void)ac.on_claim(100, 0x1000 + 100, t);
  ASSERT_TRUE(ac.request_due(t));
  ac.request_sent(t);
  // Nobody answers: all dropped; refilled at once: the next request waits for the period.
  ac.update(t + kClaimAnswerWindowUs);
  EXPECT_EQ(ac.state(), ClaimState::kClaimed);
  EXPECT_FALSE(ac.taken_by_other(100));
  const std::uint64_t t2 = t + kClaimAnswerWindowUs + 1;
  for (unsigned a = 0; a <= kMaxClaimable; ++a) {
    if (a != 35) (void)ac.on_claim(static_cast<std::uint8_t>(a), 0x2000 + a, t2);
  }
  EXPECT_FALSE(ac.request_due(t2));
  EXPECT_FALSE(ac.request_due(t + kCannotClaimRetryUs - 1));
  EXPECT_TRUE(ac.request_due(t + kCannotClaimRetryUs));
}

struct RequestCase {
  const char* state;
  std::uint8_t destination;
  ClaimEvent event;
  bool send;
  std::uint8_t source;
};

TEST(AddressClaim, RequestAnsweredInEachState) {
  const auto make = [](const char* st, AddressClaimer& ac) {
    const std::string s = st;
    if (s == "idle") return;
    (void)ac.start(kT0);
    if (s == "claiming") return;
    ac.update(kT0 + kClaimHoldOffUs);
    if (s == "claimed") return;
    (void)ac.on_claim(35, 0x01, kT0 + 300000);  // "cannot": fixed-address NAME loses
  };
  const RequestCase cases[] = {
      {"idle", kGlobalDestination, ClaimEvent::kNone, false, 0},
      {"claiming", kGlobalDestination, ClaimEvent::kRequestAnswered, true, 35},
      {"claiming", 35, ClaimEvent::kRequestAnswered, true, 35},
      {"claiming", 36, ClaimEvent::kRequestNotOurs, false, 0},
      {"claimed", kGlobalDestination, ClaimEvent::kRequestAnswered, true, 35},
      {"claimed", 35, ClaimEvent::kRequestAnswered, true, 35},
      {"claimed", 34, ClaimEvent::kRequestNotOurs, false, 0},
      {"cannot", kGlobalDestination, ClaimEvent::kRequestDeferred, false, 0},
      {"cannot", 35, ClaimEvent::kRequestNotOurs, false, 0},
      {"cannot", kNullAddress, ClaimEvent::kRequestNotOurs, false, 0},
  };
  for (const auto& c : cases) {
    AddressClaimer ac(0x7000, 35);  // not arbitrary-address capable
    make(c.state, ac);
    const ClaimTx t = ac.on_request(c.destination, kT0 + 400000);
    EXPECT_EQ(t.event, c.event) << c.state << " dst " << int{c.destination};
    EXPECT_EQ(t.send, c.send) << c.state << " dst " << int{c.destination};
    if (c.send) {
      EXPECT_EQ(t.source, c.source) << c.state;
    }
  }
}

// In "cannot claim" a global request is answered from 254 after 0.6 ms x a pseudo-random
// byte: never before, once at its time, one answer for requests that come meanwhile.
TEST(AddressClaim, CannotClaimAnswersAfterThePseudoRandomDelay) {
  AddressClaimer ac(0x7000, 35);  // not arbitrary-address capable
  (void)ac.start(kT0);
  (void)ac.on_claim(35, 0x01, kT0 + 300000);  // loses: cannot claim
  ASSERT_EQ(ac.state(), ClaimState::kCannotClaim);
  const std::uint64_t t_req = kT0 + 400000;
  AddressClaimer twin(0x7000, 35);  // the same NAME draws the same delay
  const std::uint64_t delay = twin.next_answer_delay_us();
  ASSERT_LE(delay, 153000u);
  EXPECT_EQ(delay % 600u, 0u);
  EXPECT_EQ(ac.on_request(kGlobalDestination, t_req).event, ClaimEvent::kRequestDeferred);
  EXPECT_EQ(ac.on_request(kGlobalDestination, t_req + 1).event, ClaimEvent::kRequestDeferred);
  if (delay > 0) {
    EXPECT_FALSE(ac.due(t_req + delay - 1).send);
  }
  const ClaimTx tx = ac.due(t_req + delay);
  EXPECT_TRUE(tx.send);
  EXPECT_EQ(tx.source, kNullAddress);
  EXPECT_FALSE(ac.due(t_req + delay + 200000).send);  // one answer for both requests
  EXPECT_FALSE(ac.due(t_req + 1000000).send);
}

// The delays spread: 200 devices' first delays cover the range 0-153 ms, and one device's
// successive delays differ.
TEST(AddressClaim, AnswerDelaysArePseudoRandomPerName) {
  std::uint64_t lo = UINT64_MAX, hi = 0;
  int distinct = 0;
  std::array<bool, 256> seen{};
  for (std::uint64_t n = 0; n < 200; ++n) {
    AddressClaimer ac(0x10000 + n * 7919u, 35);
    const std::uint64_t d = ac.next_answer_delay_us();
    ASSERT_LE(d, 153000u);
    ASSERT_EQ(d % 600u, 0u);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
    if (!seen[d / 600u]) ++distinct;
    seen[d / 600u] = true;
  }
  EXPECT_LT(lo, 20000u);
  EXPECT_GT(hi, 130000u);
  EXPECT_GT(distinct, 80);
  AddressClaimer one(0x12345, 35);
  const std::uint64_t a = one.next_answer_delay_us(), b = one.next_answer_delay_us(),
                      c = one.next_answer_delay_us();
  EXPECT_FALSE(a == b && b == c);
}

// The table the firmware trusts NAMEs by: one address per NAME, the newest claim wins,
// a cannot-claim (from 254) frees the address, our own NAME is never in it.
TEST(AddressClaim, NameAtFollowsTheClaimsSeen) {
  AddressClaimer ac(kAac | 0x50, 35);
  (void)ac.start(kT0);
  std::uint64_t n = 0;
  EXPECT_FALSE(ac.name_at(10, n));
  const std::uint64_t compass = kAac | 0x200, other = kAac | 0x100;
  EXPECT_EQ(ac.on_claim(10, compass, kT0).event, ClaimEvent::kNoted);
  ASSERT_TRUE(ac.name_at(10, n));
  EXPECT_EQ(n, compass);
  // Another NAME takes address 10 (it wins there); the compass moves to 11.
  (void)ac.on_claim(10, other, kT0 + 1);
  ASSERT_TRUE(ac.name_at(10, n));
  EXPECT_EQ(n, other);
  (void)ac.on_claim(11, compass, kT0 + 2);
  ASSERT_TRUE(ac.name_at(11, n));
  EXPECT_EQ(n, compass);
  // Moving again frees 11.
  (void)ac.on_claim(12, compass, kT0 + 3);
  EXPECT_FALSE(ac.name_at(11, n));
  ASSERT_TRUE(ac.name_at(12, n));
  EXPECT_EQ(n, compass);
  // Cannot claim: it holds no address any more.
  EXPECT_EQ(ac.on_claim(kNullAddress, compass, kT0 + 4).event, ClaimEvent::kNone);
  EXPECT_FALSE(ac.name_at(12, n));
  ASSERT_TRUE(ac.name_at(10, n));
  EXPECT_EQ(n, other);
  // Our own claim echoed back is not another device's; out-of-range addresses hold none.
  (void)ac.on_claim(35, ac.name(), kT0 + 5);
  EXPECT_FALSE(ac.name_at(35, n));
  EXPECT_FALSE(ac.name_at(kNullAddress, n));
}

TEST(AddressClaim, PreferredAboveRangeIsClamped) {
  AddressClaimer ac(kAac, 253);
  EXPECT_EQ(ac.start(kT0).source, kMaxClaimable);
}

}  // namespace
}  // namespace usv::fw
