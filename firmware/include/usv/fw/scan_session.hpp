#pragma once
// The scan's own node (bus_scan.hpp): ScanSession asks the bus who is there and what each
// device is, as a device of its own would, and run_scan drives it over a bus and a clock.
#include <array>
#include <cstddef>
#include <cstdint>

#include "usv/fw/address_claim.hpp"
#include "usv/fw/board_config.hpp"
#include "usv/fw/scan_devices.hpp"
#include "usv/fw/scan_report.hpp"
#include "usv/fw/telemetry.hpp"
#include "usv/hal/can_bus.hpp"
#include "usv/hal/clock.hpp"
#include "usv/n2k/pgns.hpp"

namespace usv::fw {

// After the request for the claims, how long their answers are collected before an
// address is chosen and claimed: every device answers at once, a cannot-claim one within
// 153 ms (address_claim.hpp); 1.25 s leaves room for a loaded bus.
inline constexpr std::uint64_t kScanClaimDelayUs = kClaimAnswerWindowUs;
// Devices asked at once: a 126996 takes 20 frames, and replies from many devices at once
// would interleave beyond the reassembly's slots (8) and crowd the bus.
inline constexpr std::size_t kQueriesInFlight = 4;

// The scan as a state machine: frames in (on_frame), time passing (poll), frames to send
// out (take). No I/O, no clock, no heap. Keeps a reference to `scan`.
//
//   ScanSession s(scan, ScanSession::scan_name(board.iso_name), board.preferred_address);
//   s.start(now);
//   loop: s.on_frame(f, now) for every frame; s.poll(now); send every frame s.take() gives;
//         until now >= the listening's end and s.queries_done()
class ScanSession {
 public:
  // The scan's NAME: the board's, as device class 10 (System tools), function 130
  // (Diagnostic), arbitrary-address capable: never the NAME of the autopilot running
  // from the same board file, and free to move. O(1).
  [[nodiscard]] static std::uint64_t scan_name(const IsoName& board_name) noexcept;

  // preferred: the address to claim when no device holds it (else the next free one).
  ScanSession(BusScan& scan, std::uint64_t name, std::uint8_t preferred) noexcept;

  // Queues the global request for 60928 from 254; the claim follows kScanClaimDelayUs
  // later (poll). O(1).
  void start(std::uint64_t now_us) noexcept;
  // Every frame received: to the BusScan, and to the claimer (claims, requests for 60928);
  // a NACK addressed to us for 126996 / 126998 ends that query; another request addressed
  // to us is answered with a NACK. O(devices).
  void on_frame(const hal::CanFrame& f, std::uint64_t now_us) noexcept;
  // The claim when its time comes, the claimer's timers, then the queries: timeouts,
  // repeats, new requests while the address is ours and the hold-off is over. O(254).
  void poll(std::uint64_t now_us) noexcept;
  // Frames to send, oldest first, up to `capacity`; returns how many. O(n).
  std::size_t take(hal::CanFrame* out, std::size_t capacity) noexcept;

  // True once every device found with an address has its 126996 and 126998 settled
  // (answered, not provided, no answer or skipped), or when we hold no address and cannot
  // ask (cannot claim). O(254).
  [[nodiscard]] bool queries_done() const noexcept;
  [[nodiscard]] const AddressClaimer& claimer() const noexcept { return claimer_; }
  [[nodiscard]] bool claimed() const noexcept { return started_claim_; }
  // Requests for 126996 / 126998 sent, and frames that could not be queued (the queue
  // was full: a send the caller did not take in time).
  [[nodiscard]] std::uint64_t requests_sent() const noexcept { return requests_sent_; }
  [[nodiscard]] std::uint64_t queue_overflows() const noexcept { return overflows_; }
  [[nodiscard]] BusScan& scan() noexcept { return scan_; }
  [[nodiscard]] std::uint64_t name() const noexcept { return name_; }
  // Who asked, for report_scan. O(1).
  [[nodiscard]] ScanAsker asker() const noexcept {
    return ScanAsker{name_, claimer_.state(), claimer_.address(), requests_sent_};
  }

 private:
  void push(const hal::CanFrame& f) noexcept;
  void send_claim(const ClaimTx& tx) noexcept;
  void request(std::uint8_t destination, n2k::Pgn pgn) noexcept;
  void handle_request(const hal::CanFrame& f, std::uint8_t source, std::uint8_t destination,
                      std::uint64_t now_us) noexcept;
  void handle_ack(const hal::CanFrame& f, std::uint8_t source, std::uint8_t destination) noexcept;
  [[nodiscard]] bool queryable(std::uint8_t address) const noexcept;
  void run_queries(std::uint64_t now_us) noexcept;

  BusScan& scan_;
  std::uint64_t name_;
  std::uint8_t preferred_;
  AddressClaimer claimer_;
  bool started_ = false;
  bool started_claim_ = false;
  std::uint64_t claim_at_us_ = 0;
  static constexpr std::size_t kQueue = 64;
  std::array<hal::CanFrame, kQueue> queue_{};
  std::size_t head_ = 0, size_ = 0;
  std::uint64_t requests_sent_ = 0;
  std::uint64_t overflows_ = 0;
};

// The whole scan over `bus`, driving `session` (started here): for at least listen_us
// (measured on `clock`), and on until its queries are settled, but never longer than
// listen_us + max_extra_us; then the BusScan's finish(). Returns the status of the first
// send (the request for the claims; kOk when it went out); frames are read until the time
// is up, whatever the sends did. O(frames x devices), no heap.
[[nodiscard]] hal::CanStatus run_scan(hal::CanBus& bus, hal::MonotonicClock& clock,
                                      std::uint64_t listen_us, ScanSession& session,
                                      std::uint64_t max_extra_us = 60000000) noexcept;

// report_scan with the session that asked (null: listening only). Cannot fail.
inline std::size_t report_scan(const BusScan& scan, const BoardConfig& board, Logger& log,
                               const ScanSession* own) noexcept {
  if (own == nullptr) return report_scan(scan, board, log);
  const ScanAsker asker = own->asker();
  return report_scan(scan, board, log, &asker);
}

}  // namespace usv::fw
