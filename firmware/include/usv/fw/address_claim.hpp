#pragma once
// ISO 11783-5 / NMEA 2000 address claim (PGN 60928) as a pure state machine: events in
// (start, a claim seen on the bus, an ISO request for 60928, time passing), the claim to
// send and the state out. No I/O, no heap, no clock: the caller encodes and sends the
// claim it is told to send and asks may_transmit() before any other frame.
//
//   AddressClaimer ac(pack_iso_name(board.iso_name), board.preferred_address);
//   send(ac.start(now));                             // claim from the preferred address
//   send(ac.on_claim(sa, their_name, now));          // every 60928 received
//   send(ac.on_request(destination, now));           // every 59904 asking for 60928
//   ac.update(now);                                  // once per tick
//   if (ac.request_due(now)) { send_request_from_254(); ac.request_sent(now); }
//   send(ac.retry(now));                             // cannot claim: try again
//   if (ac.may_transmit(now)) send_everything_else();
//
// Rules implemented (ISO 11783-5 section 4.4, as NMEA 2000 uses them):
// - After every claim that takes an address (start-up, a move to another address, a
//   re-claim after the bus came back) nothing else is sent for kClaimHoldOffUs (250 ms):
//   a device with a lower NAME that already holds the address has that long to contest.
//   Answers to requests and defending claims repeat an address we hold and do not
//   restart the hold-off.
// - A claim for our address from another NAME: the numerically lower 64-bit NAME wins.
//   Winner: claim again (defend). Loser: if our NAME is arbitrary-address capable, claim
//   the next address not seen claimed by another NAME (upwards from ours, wrapping, over
//   0..kMaxClaimable); otherwise, or when every address is taken, "cannot claim": one
//   claim from the null address 254 and nothing else is sent.
// - Claims from other NAMEs for other addresses are remembered (one NAME per address;
//   a NAME seen at a new address frees its old one) so a move picks a free address, and
//   so the firmware can trust a sensor by its NAME (name_at). A cannot-claim from the
//   null address frees the address that NAME held.
// - A request for 60928 to the global address or to ours is answered with our claim (or,
//   in "cannot claim", with the cannot-claim frame from 254 after a pseudo-random delay of
//   0 to 153 ms, so several devices that cannot claim do not answer at the same instant
//   with the same identifier; requests addressed to a specific address are not ours then).
// - The table cannot be exhausted for good: every global request for 60928 we send (from
//   the null address; request_sent) opens an audit, and the entries of devices that have
//   not claimed again kClaimAnswerWindowUs (1.25 s) after it are dropped. A device on the
//   bus answers such a request at once (a cannot-claim device within 153 ms); one that
//   stays silent is gone, or was never there (claims forged by a faulty or hostile node).
//   A request is due when a claim leaves no address free for a move (the table is full;
//   at most once per kCannotClaimRetryUs) and when we enter "cannot claim".
// - "Cannot claim" is not for ever: once the audit after the loss is over, the preferred
//   address (an arbitrary-address capable NAME: else the next free one) is claimed again
//   if no live device holds it; if none is free, the request and the audit are repeated
//   every kCannotClaimRetryUs (5 s). A device with a lower NAME that still holds the
//   address contests the new claim inside the hold-off, so nothing but the claim is sent
//   from an address that is not ours.
// The request sent at start-up and after a bus recovery is the caller's too; it opens an
// audit like any other.
// Not implemented: commanded address (PGN 65240; it comes over the transport protocol).
#include <array>
#include <cstdint>

namespace usv::fw {

inline constexpr std::uint64_t kClaimHoldOffUs = 250000;
inline constexpr std::uint8_t kNullAddress = 254;
inline constexpr std::uint8_t kGlobalDestination = 255;
// Source addresses 0..251 can be claimed.
inline constexpr std::uint8_t kMaxClaimable = 251;
// After our request for 60928: how long the claims that answer it are waited for before
// the entries of silent devices are dropped. Answers come at once (a cannot-claim device
// delays its answer by up to 153 ms); 1.25 s leaves room for a loaded bus.
inline constexpr std::uint64_t kClaimAnswerWindowUs = 1250000;
// In "cannot claim", the period of the request and the claim that follows it; also the
// shortest interval between two requests for a full table (so a node that keeps filling
// it cannot make us flood the bus with requests). A request makes every device answer
// with one frame: at 5 s that is a small fraction of the bus even with 250 devices.
inline constexpr std::uint64_t kCannotClaimRetryUs = 5000000;

enum class ClaimState : std::uint8_t {
  kIdle,         // not started
  kClaiming,     // claim sent, hold-off running: nothing else may be sent
  kClaimed,      // address ours
  kCannotClaim,  // lost arbitration with no address left (or not arbitrary-capable)
};

[[nodiscard]] const char* to_string(ClaimState s) noexcept;

// What happened to our address on an event (for counters and the log).
enum class ClaimEvent : std::uint8_t {
  kNone,         // nothing for us (echo of our own claim, another address, not started)
  kNoted,        // another NAME's claim for another address: remembered
  kDefended,     // our address contested by a higher NAME: we claimed it again
  kMoved,        // contested by a lower NAME: we claim another address now
  kCannotClaim,  // contested by a lower NAME and nowhere to go: cannot claim
  kRequestAnswered,
  kRequestDeferred,  // in "cannot claim": answered after the pseudo-random delay (due())
  kRequestNotOurs,   // a request addressed to another device
  kRetried,          // "cannot claim" left: an address was free after an audit, claimed
};

[[nodiscard]] const char* to_string(ClaimEvent e) noexcept;

// The claim to send (if send): the 60928 frame with our NAME from source `source`.
struct ClaimTx {
  bool send = false;
  std::uint8_t source = 0;
  ClaimEvent event = ClaimEvent::kNone;
};

// The 64-bit NAME's arbitrary-address-capable bit (bit 63).
[[nodiscard]] constexpr bool name_arbitrary_capable(std::uint64_t name) noexcept {
  return (name >> 63) != 0;
}

class AddressClaimer {
 public:
  // name: our 64-bit NAME as sent in 60928; preferred: the address to claim first
  // (clamped to 0..kMaxClaimable). O(1).
  AddressClaimer(std::uint64_t name, std::uint8_t preferred) noexcept;

  // Start-up claim from the preferred address (always: a holder with a higher NAME has to
  // move, one with a lower NAME contests and we move then). Starts the hold-off. O(1).
  [[nodiscard]] ClaimTx start(std::uint64_t now_us) noexcept;

  // A 60928 seen on the bus from source `source` carrying `their_name`. O(addresses).
  // A claim from the null address (another device's cannot-claim) only frees the address
  // that NAME held.
  [[nodiscard]] ClaimTx on_claim(std::uint8_t source, std::uint64_t their_name,
                                 std::uint64_t now_us) noexcept;

  // A 59904 asking for 60928, addressed to `destination`, at now_us. O(1). In "cannot
  // claim" the answer is not sent now but by due() after the pseudo-random delay (one
  // answer pending at a time: requests meanwhile share it).
  [[nodiscard]] ClaimTx on_request(std::uint8_t destination, std::uint64_t now_us) noexcept;

  // The deferred cannot-claim answer once its time has come (send = true once), else
  // nothing. Call every tick: the delay is then rounded up to the tick. O(1).
  [[nodiscard]] ClaimTx due(std::uint64_t now_us) noexcept;

  // The delay of the next deferred answer: 0.6 ms x a pseudo-random byte (0 to 153 ms),
  // from a generator seeded by our NAME, so two devices draw different sequences. O(1).
  [[nodiscard]] std::uint64_t next_answer_delay_us() noexcept;

  // Claim the current address again and restart the hold-off (after the bus came back:
  // others may have taken it meanwhile). Nothing in "cannot claim" or before start. O(1).
  [[nodiscard]] ClaimTx reclaim(std::uint64_t now_us) noexcept;

  // Ends the hold-off when its time has come; ends an audit whose answer window is over,
  // dropping the entries of devices that did not claim again during it. O(addresses)
  // when an audit ends, else O(1).
  void update(std::uint64_t now_us) noexcept;

  // True when a global request for 60928 should be sent now (from the null address).
  // O(1).
  [[nodiscard]] bool request_due(std::uint64_t now_us) const noexcept {
    return request_pending_ && now_us >= request_at_us_;
  }
  // Our global request for 60928 was sent at now_us (start-up, bus recovery, or because
  // request_due said so): opens an audit of the table. O(1).
  void request_sent(std::uint64_t now_us) noexcept;
  // In "cannot claim", once the audit after the loss (or the last retry) is over: the
  // claim of a free address (event kRetried, hold-off restarted), or nothing and the next
  // request scheduled kCannotClaimRetryUs after the last. Nothing in other states. Call
  // every tick after update(). O(addresses).
  [[nodiscard]] ClaimTx retry(std::uint64_t now_us) noexcept;

  // True when frames other than the claim may be sent from address(): claimed and the
  // hold-off over. O(1).
  [[nodiscard]] bool may_transmit(std::uint64_t now_us) const noexcept;

  [[nodiscard]] ClaimState state() const noexcept { return state_; }
  // The address we hold or are claiming; kNullAddress in "cannot claim".
  [[nodiscard]] std::uint8_t address() const noexcept {
    return state_ == ClaimState::kCannotClaim ? kNullAddress : address_;
  }
  [[nodiscard]] std::uint64_t name() const noexcept { return name_; }
  // The address claimed first, and again after "cannot claim" when it is free.
  [[nodiscard]] std::uint8_t preferred() const noexcept { return preferred_; }
  // Table entries dropped because their device did not answer a request (only grows).
  [[nodiscard]] std::uint64_t entries_aged_out() const noexcept { return aged_out_; }
  // True while an audit's answer window is open.
  [[nodiscard]] bool auditing() const noexcept { return audit_open_; }
  // True when another NAME was last seen claiming `addr`. O(1).
  [[nodiscard]] bool taken_by_other(std::uint8_t addr) const noexcept {
    return addr <= kMaxClaimable && taken_[addr];
  }
  // The NAME last seen claiming `addr` (another device's), into `out`; false when none
  // holds it as far as the claims seen tell. O(1).
  [[nodiscard]] bool name_at(std::uint8_t addr, std::uint64_t& out) const noexcept {
    if (!taken_by_other(addr)) return false;
    out = owner_[addr];
    return true;
  }

 private:
  void claim(std::uint8_t addr, std::uint64_t now_us) noexcept;
  void note(std::uint8_t addr, std::uint64_t their_name) noexcept;
  void forget(std::uint64_t their_name) noexcept;
  // Next address not taken by another NAME, upwards from after `from`, wrapping;
  // returns false when none is free.
  [[nodiscard]] bool next_free(std::uint8_t from, std::uint8_t& out) const noexcept;
  // The address to claim on leaving "cannot claim": the preferred one when free, else
  // (capable NAME only) the next free one. False when none.
  [[nodiscard]] bool retry_address(std::uint8_t& out) const noexcept;
  // A request at now_us or, when the last was sent less than kCannotClaimRetryUs ago, at
  // that interval after it (unless one is already pending sooner).
  void schedule_request(std::uint64_t now_us) noexcept;

  std::uint64_t name_;
  std::uint8_t preferred_;
  std::uint8_t address_;
  ClaimState state_ = ClaimState::kIdle;
  std::uint64_t hold_off_end_us_ = 0;
  bool answer_pending_ = false;
  std::uint64_t answer_at_us_ = 0;
  std::uint32_t rng_ = 1;  // xorshift32 state, never 0
  std::array<bool, kMaxClaimable + 1> taken_{};
  std::array<std::uint64_t, kMaxClaimable + 1> owner_{};
  // The request (numbered from 1) after which each entry's claim was last seen: an audit
  // keeps the entries that claimed after its request, not just in the same tick.
  std::array<std::uint32_t, kMaxClaimable + 1> seen_after_{};
  std::uint32_t requests_ = 0;
  bool request_pending_ = false;
  std::uint64_t request_at_us_ = 0;
  bool requested_ever_ = false;
  std::uint64_t last_request_us_ = 0;
  bool audit_open_ = false;
  std::uint64_t audit_start_us_ = 0;
  bool audit_done_ = false;  // an audit ended since the last retry() in "cannot claim"
  std::uint64_t aged_out_ = 0;
};

}  // namespace usv::fw
