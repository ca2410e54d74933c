#include "usv/fw/address_claim.hpp"

namespace usv::fw {

const char* to_string(ClaimState s) noexcept {
  switch (s) {
    case ClaimState::kIdle:
      return "idle";
    case ClaimState::kClaiming:
      return "claiming";
    case ClaimState::kClaimed:
      return "claimed";
    case ClaimState::kCannotClaim:
      return "cannot-claim";
  }
  return "?";
}

const char* to_string(ClaimEvent e) noexcept {
  switch (e) {
    case ClaimEvent::kNone:
      return "none";
    case ClaimEvent::kNoted:
      return "noted";
    case ClaimEvent::kDefended:
      return "defended";
    case ClaimEvent::kMoved:
      return "moved";
    case ClaimEvent::kCannotClaim:
      return "cannot-claim";
    case ClaimEvent::kRequestAnswered:
      return "request-answered";
    case ClaimEvent::kRequestDeferred:
      return "request-deferred";
    case ClaimEvent::kRequestNotOurs:
      return "request-not-ours";
    case ClaimEvent::kRetried:
      return "retried";
  }
  return "?";
}

AddressClaimer::AddressClaimer(std::uint64_t name, std::uint8_t preferred) noexcept
    : name_(name),
      preferred_(preferred > kMaxClaimable ? kMaxClaimable : preferred),
      address_(preferred_),
      rng_(static_cast<std::uint32_t>(name ^ (name >> 32)) | 1u) {}

std::uint64_t AddressClaimer::next_answer_delay_us() noexcept {
  rng_ ^= rng_ << 13;
  rng_ ^= rng_ >> 17;
  rng_ ^= rng_ << 5;
  return 600u * (rng_ >> 24);  // ISO 11783-5: 0.6 ms x (0..255)
}

void AddressClaimer::claim(std::uint8_t addr, std::uint64_t now_us) noexcept {
  address_ = addr;
  state_ = ClaimState::kClaiming;
  hold_off_end_us_ = now_us + kClaimHoldOffUs;
}

void AddressClaimer::forget(std::uint64_t their_name) noexcept {
  for (std::size_t a = 0; a < taken_.size(); ++a) {
    if (taken_[a] && owner_[a] == their_name) taken_[a] = false;
  }
}

void AddressClaimer::note(std::uint8_t addr, std::uint64_t their_name) noexcept {
  // One address per NAME: a device that moved leaves its old address free.
  forget(their_name);
  taken_[addr] = true;
  owner_[addr] = their_name;
  seen_after_[addr] = requests_;
}

bool AddressClaimer::retry_address(std::uint8_t& out) const noexcept {
  if (!taken_[preferred_]) {
    out = preferred_;
    return true;
  }
  return name_arbitrary_capable(name_) && next_free(preferred_, out);
}

void AddressClaimer::schedule_request(std::uint64_t now_us) noexcept {
  if (request_pending_) return;
  request_pending_ = true;
  request_at_us_ = requested_ever_ && now_us < last_request_us_ + kCannotClaimRetryUs
                       ? last_request_us_ + kCannotClaimRetryUs
                       : now_us;
}

void AddressClaimer::request_sent(std::uint64_t now_us) noexcept {
  request_pending_ = false;
  requested_ever_ = true;
  last_request_us_ = now_us;
  ++requests_;
  audit_open_ = true;
  audit_start_us_ = now_us;
}

ClaimTx AddressClaimer::retry(std::uint64_t now_us) noexcept {
  if (state_ != ClaimState::kCannotClaim || !audit_done_) return ClaimTx{};
  audit_done_ = false;
  std::uint8_t a = 0;
  if (retry_address(a)) {
    claim(a, now_us);
    return ClaimTx{true, address_, ClaimEvent::kRetried};
  }
  // Still nowhere to go: ask again after the retry period.
  request_pending_ = true;
  request_at_us_ = last_request_us_ + kCannotClaimRetryUs;
  return ClaimTx{};
}

bool AddressClaimer::next_free(std::uint8_t from, std::uint8_t& out) const noexcept {
  for (unsigned i = 1; i <= kMaxClaimable + 1u; ++i) {
    const auto a = static_cast<std::uint8_t>((from + i) % (kMaxClaimable + 1u));
    if (!taken_[a]) {
      out = a;
      return true;
    }
  }
  return false;
}

ClaimTx AddressClaimer::start(std::uint64_t now_us) noexcept {
  claim(preferred_, now_us);
  return ClaimTx{true, address_, ClaimEvent::kNone};
}

ClaimTx AddressClaimer::on_claim(std::uint8_t source, std::uint64_t their_name,
                                 std::uint64_t now_us) noexcept {
  // Our own claim looped back (TX echo, a replayed log of this device).
  if (their_name == name_) return ClaimTx{};
  // Another device's cannot-claim: it holds no address now.
  if (source > kMaxClaimable) {
    forget(their_name);
    return ClaimTx{};
  }
  note(source, their_name);
  const bool holding = state_ == ClaimState::kClaiming || state_ == ClaimState::kClaimed;
  if (!holding || source != address_) {
    // No address left for a move: find out which of the holders are still there.
    std::uint8_t free = 0;
    if (holding && (!next_free(address_, free) || free == address_)) schedule_request(now_us);
    return ClaimTx{false, 0, ClaimEvent::kNoted};
  }
  if (name_ < their_name) return ClaimTx{true, address_, ClaimEvent::kDefended};
  std::uint8_t next = 0;
  if (name_arbitrary_capable(name_) && next_free(address_, next)) {
    claim(next, now_us);
    return ClaimTx{true, address_, ClaimEvent::kMoved};
  }
  state_ = ClaimState::kCannotClaim;
  // Ask at once who is still there; retry() claims again after the answers (a request
  // sent before this loss does not count: the winner has to answer one after it).
  audit_done_ = false;
  audit_open_ = false;
  request_pending_ = true;
  request_at_us_ = now_us;
  return ClaimTx{true, kNullAddress, ClaimEvent::kCannotClaim};
}

ClaimTx AddressClaimer::on_request(std::uint8_t destination, std::uint64_t now_us) noexcept {
  switch (state_) {
    case ClaimState::kIdle:
      return ClaimTx{};
    case ClaimState::kClaiming:
    case ClaimState::kClaimed:
      if (destination != kGlobalDestination && destination != address_) {
        return ClaimTx{false, 0, ClaimEvent::kRequestNotOurs};
      }
      return ClaimTx{true, address_, ClaimEvent::kRequestAnswered};
    case ClaimState::kCannotClaim:
      if (destination != kGlobalDestination) return ClaimTx{false, 0, ClaimEvent::kRequestNotOurs};
      if (!answer_pending_) {
        answer_pending_ = true;
        answer_at_us_ = now_us + next_answer_delay_us();
      }
      return ClaimTx{false, kNullAddress, ClaimEvent::kRequestDeferred};
  }
  return ClaimTx{};
}

ClaimTx AddressClaimer::due(std::uint64_t now_us) noexcept {
  if (!answer_pending_ || now_us < answer_at_us_) return ClaimTx{};
  answer_pending_ = false;
  if (state_ != ClaimState::kCannotClaim) return ClaimTx{};
  return ClaimTx{true, kNullAddress, ClaimEvent::kRequestAnswered};
}

ClaimTx AddressClaimer::reclaim(std::uint64_t now_us) noexcept {
  if (state_ != ClaimState::kClaiming && state_ != ClaimState::kClaimed) return ClaimTx{};
  claim(address_, now_us);
  return ClaimTx{true, address_, ClaimEvent::kNone};
}

void AddressClaimer::update(std::uint64_t now_us) noexcept {
  if (state_ == ClaimState::kClaiming && now_us >= hold_off_end_us_) state_ = ClaimState::kClaimed;
  if (audit_open_ && now_us >= audit_start_us_ + kClaimAnswerWindowUs) {
    // Devices that did not claim since our request are gone (or were never there).
    for (std::size_t a = 0; a < taken_.size(); ++a) {
      if (taken_[a] && seen_after_[a] < requests_) {
        taken_[a] = false;
        ++aged_out_;
      }
    }
    audit_open_ = false;
    audit_done_ = true;
  }
}

bool AddressClaimer::may_transmit(std::uint64_t now_us) const noexcept {
  return state_ == ClaimState::kClaimed ||
         (state_ == ClaimState::kClaiming && now_us >= hold_off_end_us_);
}

}  // namespace usv::fw
