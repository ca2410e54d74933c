#include "usv/fw/scan_session.hpp"

#include "usv/n2k/can_id.hpp"
#include "usv/n2k/messages.hpp"

namespace usv::fw {

std::uint64_t ScanSession::scan_name(const IsoName& board_name) noexcept {
  n2k::AddressClaim c;
  c.unique_number = board_name.unique_number;
  c.manufacturer_code = board_name.manufacturer_code;
  c.device_instance_lower = board_name.device_instance_lower;
  c.device_instance_upper = board_name.device_instance_upper;
  c.device_function = 130;  // Diagnostic (in class 10)
  c.device_class = 10;      // System tools
  c.system_instance = board_name.system_instance;
  c.industry_group = board_name.industry_group;
  c.arbitrary_address_capable = true;
  return n2k::name_of(c);
}

ScanSession::ScanSession(BusScan& scan, std::uint64_t name, std::uint8_t preferred) noexcept
    : scan_(scan),
      name_(name),
      preferred_(preferred > kMaxClaimable ? kMaxClaimable : preferred),
      claimer_(name, preferred_) {}

void ScanSession::push(const hal::CanFrame& f) noexcept {
  if (size_ == queue_.size()) {
    ++overflows_;
    return;
  }
  queue_[(head_ + size_) % queue_.size()] = f;
  ++size_;
}

std::size_t ScanSession::take(hal::CanFrame* out, std::size_t capacity) noexcept {
  std::size_t n = 0;
  while (n < capacity && size_ > 0) {
    out[n++] = queue_[head_];
    head_ = (head_ + 1) % queue_.size();
    --size_;
  }
  return n;
}

void ScanSession::send_claim(const ClaimTx& tx) noexcept {
  if (!tx.send) return;
  hal::CanFrame f;
  if (n2k::encode(n2k::address_claim_of(name_), tx.source, n2k::kGlobalAddress, f) ==
      n2k::EncodeStatus::kOk) {
    push(f);
  }
}

void ScanSession::request(std::uint8_t destination, n2k::Pgn pgn) noexcept {
  n2k::IsoRequest r;
  r.requested_pgn = pgn;
  hal::CanFrame f;
  const std::uint8_t from = pgn == n2k::pgn::kIsoAddressClaim && destination == kGlobalDestination
                                ? kNullAddress
                                : claimer_.address();
  if (n2k::encode(r, from, destination, f) == n2k::EncodeStatus::kOk) {
    push(f);
    if (pgn != n2k::pgn::kIsoAddressClaim) ++requests_sent_;
  }
}

void ScanSession::start(std::uint64_t now_us) noexcept {
  started_ = true;
  claim_at_us_ = now_us + kScanClaimDelayUs;
  request(kGlobalDestination, n2k::pgn::kIsoAddressClaim);
}

void ScanSession::handle_request(const hal::CanFrame& f, std::uint8_t source,
                                 std::uint8_t destination, std::uint64_t now_us) noexcept {
  n2k::IsoRequest r;
  n2k::DecodeDiagnostics d;
  if (!started_claim_ || n2k::decode(f, r, d) != n2k::DecodeStatus::kOk) return;
  if (r.requested_pgn == n2k::pgn::kIsoAddressClaim) {
    send_claim(claimer_.on_request(destination, now_us));
    return;
  }
  // Addressed to us for anything else: this tool provides nothing else (ISO 11783-3: a
  // NACK, not silence, so the requester need not wait).
  if (destination != claimer_.address() || !claimer_.may_transmit(now_us) ||
      source > kMaxClaimable) {
    return;
  }
  n2k::IsoAcknowledgement a;
  a.control = n2k::IsoControl::kNack;
  a.pgn = r.requested_pgn;
  hal::CanFrame out;
  if (n2k::encode(a, claimer_.address(), source, out) == n2k::EncodeStatus::kOk) push(out);
}

void ScanSession::handle_ack(const hal::CanFrame& f, std::uint8_t source,
                             std::uint8_t destination) noexcept {
  n2k::IsoAcknowledgement a;
  n2k::DecodeDiagnostics d;
  if (!started_claim_ || destination != claimer_.address() || source > kMaxClaimable ||
      n2k::decode(f, a, d) != n2k::DecodeStatus::kOk) {
    return;
  }
  // Address busy means "ask again later": left to the timeout and the repeat.
  if (a.control != n2k::IsoControl::kNack && a.control != n2k::IsoControl::kAccessDenied) return;
  DeviceInfo& info = scan_.info(source);
  if (a.pgn == n2k::pgn::kProductInformation && info.product_state == QueryState::kAsked) {
    info.product_state = QueryState::kNotProvided;
  } else if (a.pgn == n2k::pgn::kConfigurationInformation &&
             info.config_state == QueryState::kAsked) {
    info.config_state = QueryState::kNotProvided;
  }
}

void ScanSession::on_frame(const hal::CanFrame& f, std::uint64_t now_us) noexcept {
  (void)scan_.feed(f, now_us);
  if (!f.extended) return;
  const n2k::CanId id = n2k::parse_id(f.id);
  if (id.pgn == n2k::pgn::kIsoAddressClaim) {
    n2k::AddressClaim c;
    n2k::DecodeDiagnostics d;
    if (n2k::decode(f, c, d) == n2k::DecodeStatus::kOk) {
      // Before our claim this only fills the claimer's table (it claims nothing yet).
      send_claim(claimer_.on_claim(id.source, n2k::name_of(c), now_us));
    }
  } else if (id.pgn == n2k::pgn::kIsoRequest) {
    handle_request(f, id.source, id.destination, now_us);
  } else if (id.pgn == n2k::pgn::kIsoAcknowledgement) {
    handle_ack(f, id.source, id.destination);
  }
}

bool ScanSession::queryable(std::uint8_t address) const noexcept {
  if (address > kMaxClaimable || address == claimer_.address()) return false;
  const std::uint64_t name = scan_.info(address).name;
  return name != 0 && name != name_;
}

void ScanSession::run_queries(std::uint64_t now_us) noexcept {
  std::size_t in_flight = 0;
  for (unsigned a = 0; a <= kMaxClaimable; ++a) {
    DeviceInfo& d = scan_.info(static_cast<std::uint8_t>(a));
    const bool timed_out = now_us >= d.asked_us + kQueryTimeoutUs;
    if (d.product_state == QueryState::kAsked && timed_out) {
      if (d.product_requests < kQueryAttempts) {
        d.product_state = QueryState::kNotAsked;  // asked again below
      } else {
        d.product_state = QueryState::kNoAnswer;
        if (d.config_state == QueryState::kNotAsked) d.config_state = QueryState::kSkipped;
      }
    }
    if (d.config_state == QueryState::kAsked && timed_out) {
      d.config_state =
          d.config_requests < kQueryAttempts ? QueryState::kNotAsked : QueryState::kNoAnswer;
    }
    if (d.product_state == QueryState::kAsked || d.config_state == QueryState::kAsked) {
      ++in_flight;
    }
  }
  if (!claimer_.may_transmit(now_us)) return;
  for (unsigned a = 0; a <= kMaxClaimable && in_flight < kQueriesInFlight; ++a) {
    const auto address = static_cast<std::uint8_t>(a);
    if (!queryable(address)) continue;
    DeviceInfo& d = scan_.info(address);
    if (d.product_state == QueryState::kAsked || d.config_state == QueryState::kAsked) continue;
    if (d.product_state == QueryState::kNotAsked) {
      request(address, n2k::pgn::kProductInformation);
      d.product_state = QueryState::kAsked;
      ++d.product_requests;
    } else if (d.config_state == QueryState::kNotAsked &&
               d.product_state != QueryState::kNoAnswer) {
      request(address, n2k::pgn::kConfigurationInformation);
      d.config_state = QueryState::kAsked;
      ++d.config_requests;
    } else {
      continue;
    }
    d.asked_us = now_us;
    ++in_flight;
  }
}

void ScanSession::poll(std::uint64_t now_us) noexcept {
  if (!started_) return;
  if (!started_claim_) {
    if (now_us < claim_at_us_) return;
    // An address nobody was seen claiming: ours (the board's) when free, else the next.
    // The table of the claims seen so far goes into the new claimer.
    std::uint8_t address = preferred_;
    for (unsigned i = 0; i <= kMaxClaimable; ++i) {
      const auto a = static_cast<std::uint8_t>((preferred_ + i) % (kMaxClaimable + 1u));
      if (!claimer_.taken_by_other(a)) {
        address = a;
        break;
      }
    }
    AddressClaimer fresh(name_, address);
    for (unsigned a = 0; a <= kMaxClaimable; ++a) {
      std::uint64_t holder = 0;
      if (claimer_.name_at(static_cast<std::uint8_t>(a), holder)) {
        (void)fresh.on_claim(static_cast<std::uint8_t>(a), holder, now_us);
      }
    }
    claimer_ = fresh;
    started_claim_ = true;
    send_claim(claimer_.start(now_us));
    return;
  }
  claimer_.update(now_us);
  send_claim(claimer_.due(now_us));
  if (claimer_.request_due(now_us)) {
    request(kGlobalDestination, n2k::pgn::kIsoAddressClaim);
    claimer_.request_sent(now_us);
  }
  send_claim(claimer_.retry(now_us));
  run_queries(now_us);
}

bool ScanSession::queries_done() const noexcept {
  if (!started_claim_) return false;
  if (claimer_.state() == ClaimState::kCannotClaim) return true;
  for (unsigned a = 0; a <= kMaxClaimable; ++a) {
    const auto address = static_cast<std::uint8_t>(a);
    if (!queryable(address)) continue;
    const DeviceInfo& d = scan_.info(address);
    for (const QueryState q : {d.product_state, d.config_state}) {
      if (q == QueryState::kNotAsked || q == QueryState::kAsked) return false;
    }
  }
  return true;
}

hal::CanStatus run_scan(hal::CanBus& bus, hal::MonotonicClock& clock, std::uint64_t listen_us,
                        ScanSession& session, std::uint64_t max_extra_us) noexcept {
  const std::uint64_t t0 = clock.now_us();
  session.start(t0);
  const std::uint64_t deadline = t0 + listen_us;
  const std::uint64_t hard_end = deadline + max_extra_us;
  hal::CanStatus first = hal::CanStatus::kInvalidArgument;
  bool sent_any = false;
  for (;;) {
    hal::CanFrame f;
    while (bus.receive(f) == hal::CanStatus::kOk) session.on_frame(f, clock.now_us());
    const std::uint64_t now = clock.now_us();
    session.poll(now);
    std::array<hal::CanFrame, 8> tx{};
    for (std::size_t n = session.take(tx.data(), tx.size()); n > 0;
         n = session.take(tx.data(), tx.size())) {
      for (std::size_t i = 0; i < n; ++i) {
        const hal::CanStatus st = bus.send(tx[i]);
        if (!sent_any) first = st;
        sent_any = true;
      }
    }
    if ((now >= deadline && session.queries_done()) || now >= hard_end) {
      session.scan().finish(now);
      break;
    }
    // Short waits: the claim's hold-off and the queries' timeouts run on this loop.
    const std::uint64_t left = (now < deadline ? deadline : hard_end) - now;
    const auto wait = static_cast<std::uint32_t>(left < 10000u ? left : 10000u);
    // An in-process bus answers at once: sleep instead of spinning.
    if (bus.wait_readable(wait) != hal::CanStatus::kOk) clock.sleep_until_us(now + wait);
  }
  return first;
}

}  // namespace usv::fw
