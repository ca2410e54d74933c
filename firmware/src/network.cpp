#include "usv/fw/network.hpp"

#include <cassert>

#include "usv/n2k/can_id.hpp"
#include "usv/n2k/pgns.hpp"

namespace usv::fw {
namespace {

static_assert(kMaxClaimable == kMaxClaimableAddress, "one claimable range");

// The first role of `s` that lists this address / this NAME, or nullptr. O(roles).
const char* role_of_address(const TrustedSources& s, std::uint8_t sa) noexcept {
  for (const auto& [role, list] : trusted_roles(s)) {
    if (list->contains(sa)) return role;
  }
  return nullptr;
}

const char* role_of_name(const TrustedSources& s, std::uint64_t name) noexcept {
  for (const auto& [role, list] : trusted_roles(s)) {
    if (list->has_name(name)) return role;
  }
  return nullptr;
}

}  // namespace

void Network::configure() noexcept {
  n2k::AddressClaim& c = claim_msg_;
  c.unique_number = board_.iso_name.unique_number;
  c.manufacturer_code = board_.iso_name.manufacturer_code;
  c.device_instance_lower = board_.iso_name.device_instance_lower;
  c.device_instance_upper = board_.iso_name.device_instance_upper;
  c.device_function = board_.iso_name.device_function;
  c.device_class = board_.iso_name.device_class;
  c.system_instance = board_.iso_name.system_instance;
  c.industry_group = board_.iso_name.industry_group;
  c.arbitrary_address_capable = board_.iso_name.arbitrary_address_capable;
  claimer_ = AddressClaimer(n2k::name_of(c), board_.preferred_address);
}

void Network::start(BusPort& port, std::uint64_t now_us) noexcept {
  // Every device answers a global request for 60928 with its claim: that fills the table
  // of who holds which address, which a move after a contention and the sources trusted
  // by NAME need (devices already on the bus do not claim again by themselves).
  send_claim_request(port, now_us);
  send_claim(claimer_.start(now_us), port, now_us);
}

void Network::on_claim_request(std::uint8_t destination, BusPort& port,
                               std::uint64_t now_us) noexcept {
  // Answered in every state (from 254 in "cannot claim").
  const ClaimTx tx = claimer_.on_request(destination, now_us);
  if (tx.event == ClaimEvent::kRequestAnswered) ++diag_.iso_requests_answered;
  send_claim(tx, port, now_us);
}

void Network::not_provided(n2k::Pgn requested, std::uint8_t requester, BusPort& port,
                           std::uint64_t now_us) noexcept {
  n2k::IsoAcknowledgement a;
  a.control = n2k::IsoControl::kNack;
  a.pgn = requested;
  hal::CanFrame f;
  // A request from the null address (254) cannot be answered to its sender: it is sent to
  // all, as ISO 11783-5 answers a claim request from there.
  const std::uint8_t to = requester > kMaxClaimableAddress ? n2k::kGlobalAddress : requester;
  if (n2k::encode(a, claimer_.address(), to, f) != n2k::EncodeStatus::kOk) {
    ++diag_.encode_failed;
    return;
  }
  ++diag_.iso_nacks_sent;
  port.send(f, now_us);
}

void Network::publish(BusPort& port, AlarmLog& alarms, std::uint64_t now_us) noexcept {
  if (port.take_reclaim()) {
    // Back from a bus fault: claims made meanwhile (a trusted device that moved, another
    // that took its address) were missed, so ask for everyone's again, then claim.
    send_claim_request(port, now_us);
    send_claim(claimer_.reclaim(now_us), port, now_us);
  }
  const std::uint64_t aged = claimer_.entries_aged_out();
  claimer_.update(now_us);  // hold-off over; an audit over: silent devices dropped
  if (claimer_.entries_aged_out() != aged) {
    diag_.claim_entries_aged_out += claimer_.entries_aged_out() - aged;
    if (limit_.admit(kAuditLines, log_, now_us)) {
      log_event(log_, now_us, "address claims: %llu device(s) did not answer the request, dropped",
                static_cast<unsigned long long>(claimer_.entries_aged_out() - aged));
    }
  }
  if (claimer_.request_due(now_us)) send_claim_request(port, now_us);
  const ClaimTx retried = claimer_.retry(now_us);
  if (retried.send) {
    ++diag_.address_retries;
    if (limit_.admit(kContestLines, log_, now_us)) {
      log_event(log_, now_us, "address %u free after the request for claims: claiming it",
                retried.source);
    }
  }
  send_claim(retried, port, now_us);
  const ClaimTx deferred = claimer_.due(now_us);  // a cannot-claim answer, after its delay
  if (deferred.send) ++diag_.iso_requests_answered;
  send_claim(deferred, port, now_us);
  if (claimer_.state() == ClaimState::kClaimed) {
    alarms.set(Alarm::kAddressLost, false, now_us);
    if (claimer_.address() == claimer_.preferred()) {
      alarms.set(Alarm::kAddressDisplaced, false, now_us);
    }
  }
  limit_.flush(log_, now_us);
}

void Network::note_trusted_claim(std::uint8_t sa, std::uint64_t their, bool had_owner,
                                 std::uint64_t previous, bool had_address,
                                 std::uint8_t previous_address, std::uint64_t now_us) noexcept {
  // Counted always; logged within the rate limit (a node forging claims for a trusted
  // address would otherwise write a line per frame).
  const auto say = [&]() { return limit_.admit(kTrustedLines, log_, now_us); };
  const auto name = static_cast<unsigned long long>(their);
  if (had_owner && previous != their) {
    if (const char* role = role_of_name(board_.sources, previous); role != nullptr) {
      ++diag_.trusted_name_moves;
      if (say())
        log_event(log_, now_us, "trusted NAME %016llx (%s) lost address %u to NAME %016llx",
                  static_cast<unsigned long long>(previous), role, sa, name);
    }
  }
  if (const char* role = role_of_name(board_.sources, their); role != nullptr) {
    if (sa > kMaxClaimableAddress) {
      ++diag_.trusted_name_moves;
      if (say())
        log_event(log_, now_us, "trusted NAME %016llx (%s) cannot claim: its frames are not used",
                  name, role);
    } else if (!had_address) {
      if (say()) log_event(log_, now_us, "trusted NAME %016llx (%s) at address %u", name, role, sa);
    } else if (previous_address != sa) {
      ++diag_.trusted_name_moves;
      if (say())
        log_event(log_, now_us, "trusted NAME %016llx (%s) moved from address %u to %u", name, role,
                  previous_address, sa);
    }
  }
  if (sa > kMaxClaimableAddress) return;
  if (const char* role = role_of_address(board_.sources, sa); role != nullptr) {
    if (had_owner && previous != their) {
      // Trusted by address: whoever holds it now is believed. Say so loudly.
      ++diag_.trusted_address_owner_changes;
      if (say())
        log_event(log_, now_us,
                  "WARNING trusted address %u (%s) now claimed by NAME %016llx, was %016llx: "
                  "its frames are trusted (list the NAME in [sources] to follow the device)",
                  sa, role, name, static_cast<unsigned long long>(previous));
    } else if (!had_owner) {
      if (say())
        log_event(log_, now_us, "trusted address %u (%s) held by NAME %016llx", sa, role, name);
    }
  }
}

void Network::send_claim_request(BusPort& port, std::uint64_t now_us) noexcept {
  n2k::IsoRequest r;
  r.requested_pgn = n2k::pgn::kIsoAddressClaim;
  hal::CanFrame f;
  if (n2k::encode(r, kNullAddress, n2k::kGlobalAddress, f) != n2k::EncodeStatus::kOk) {
    ++diag_.encode_failed;
    return;
  }
  ++diag_.iso_requests_sent;
  port.transmit(f, now_us);
  claimer_.request_sent(now_us);  // the answers to it decide which entries stay
}

void Network::on_claim(const hal::CanFrame& f, BusPort& port, AlarmLog& alarms,
                       std::uint64_t now_us) noexcept {
  n2k::AddressClaim other;
  if (n2k::decode(f, other, diag_.decode) != n2k::DecodeStatus::kOk) {
    ++diag_.frames_rejected;
    return;
  }
  const std::uint8_t old = claimer_.address();
  const std::uint64_t their = n2k::name_of(other);
  const std::uint8_t sa = n2k::parse_id(f.id).source;
  // Who held this address, and where this NAME was, before the claim is taken in.
  std::uint64_t previous = 0;
  const bool had_owner = claimer_.name_at(sa, previous);
  bool had_address = false;
  std::uint8_t previous_address = 0;
  for (unsigned a = 0; a <= kMaxClaimableAddress && !had_address; ++a) {
    std::uint64_t n = 0;
    if (claimer_.name_at(static_cast<std::uint8_t>(a), n) && n == their) {
      had_address = true;
      previous_address = static_cast<std::uint8_t>(a);
    }
  }
  const ClaimTx tx = claimer_.on_claim(sa, their, now_us);
  if (their != claimer_.name()) {
    note_trusted_claim(sa, their, had_owner, previous, had_address, previous_address, now_us);
  }
  const auto name = static_cast<unsigned long long>(their);
  switch (tx.event) {
    case ClaimEvent::kDefended:
      ++diag_.address_conflicts;
      ++diag_.address_defended;
      if (limit_.admit(kContestLines, log_, now_us)) {
        log_event(log_, now_us, "address %u contested by NAME %016llx: defended", old, name);
      }
      break;
    case ClaimEvent::kMoved:
      ++diag_.address_conflicts;
      ++diag_.address_changes;
      if (limit_.admit(kContestLines, log_, now_us)) {
        log_event(log_, now_us, "address %u lost to NAME %016llx: claiming %u", old, name,
                  tx.source);
      }
      alarms.set(Alarm::kAddressDisplaced, true, now_us);
      break;
    case ClaimEvent::kCannotClaim:
      ++diag_.address_conflicts;
      ++diag_.address_cannot_claim;
      if (limit_.admit(kContestLines, log_, now_us)) {
        log_event(log_, now_us,
                  "address %u lost to NAME %016llx: cannot claim (%s), not sending; asking "
                  "who is there, again every %.0f s",
                  old, name,
                  name_arbitrary_capable(claimer_.name()) ? "no free address" : "fixed address",
                  static_cast<double>(kCannotClaimRetryUs) * 1e-6);
      }
      alarms.set(Alarm::kAddressDisplaced, true, now_us);
      alarms.set(Alarm::kAddressLost, true, now_us);
      break;
    default:
      break;
  }
  send_claim(tx, port, now_us);
}

void Network::send_claim(const ClaimTx& tx, BusPort& port, std::uint64_t now_us) noexcept {
  if (!tx.send) return;
  hal::CanFrame f;
  if (n2k::encode(claim_msg_, tx.source, n2k::kGlobalAddress, f) != n2k::EncodeStatus::kOk) {
    ++diag_.encode_failed;
    return;
  }
  ++diag_.address_claims_sent;
  port.transmit(f, now_us);
}

}  // namespace usv::fw
