#pragma once
// Network management (ISO 11783-5 as NMEA 2000 uses it): our address claim through the
// AddressClaimer (address_claim.hpp), the claims of others (who holds which address: the
// sources trusted by NAME follow from it), the requests for claims, and the log of what a
// claim did to a trusted source.
//
//   Network net(board, diag, log);
//   net.configure();                     // start-up: our NAME from the board file
//   net.start(port, now_us);             // ask for everyone's claims, claim ours
//   net.on_claim(frame, port, alarms, now_us);          // every 60928 received
//   net.on_claim_request(destination, port, now_us);    // every 59904 asking for 60928
//   net.not_provided(pgn, requester, port, now_us);     // an addressed 59904 we cannot answer
//   net.publish(port, alarms, now_us);   // each tick, before anything else is sent
//
// The claim table cannot be exhausted for good and "cannot claim" is left again when an
// address is free (AddressClaimer: requests for 60928, entries of silent devices aged
// out, a retry every 5 s); every loss of our address to another NAME raises
// address-displaced (cleared when the preferred address is ours again), "cannot claim"
// also address-cannot-claim (cleared once an address is held). The log lines of claims
// are rate limited (log_limiter.hpp): forged claims cannot flood the log.
// O(addresses) per claim, O(1) otherwise; no heap; nothing fails (counted in diag).
#include <cstdint>

#include "usv/fw/address_claim.hpp"
#include "usv/fw/alarm_log.hpp"
#include "usv/fw/board_config.hpp"
#include "usv/fw/bus_port.hpp"
#include "usv/fw/diagnostics.hpp"
#include "usv/fw/log_limiter.hpp"
#include "usv/fw/telemetry.hpp"
#include "usv/hal/can_frame.hpp"
#include "usv/n2k/messages.hpp"

namespace usv::fw {

class Network {
 public:
  // Keeps references: all must outlive the object.
  Network(const BoardConfig& board, FirmwareDiagnostics& diag, Logger& log) noexcept
      : board_(board), diag_(diag), log_(log), claimer_(0, board.preferred_address) {}

  void configure() noexcept;
  void start(BusPort& port, std::uint64_t now_us) noexcept;
  void on_claim(const hal::CanFrame& f, BusPort& port, AlarmLog& alarms,
                std::uint64_t now_us) noexcept;
  void on_claim_request(std::uint8_t destination, BusPort& port, std::uint64_t now_us) noexcept;
  // The answer to a request addressed to us for a PGN this device does not provide: an
  // ISO Acknowledgement (59392, NACK) to the requester (ISO 11783-3; a global request gets
  // none). Held back like every frame while the address is not ours.
  void not_provided(n2k::Pgn requested, std::uint8_t requester, BusPort& port,
                    std::uint64_t now_us) noexcept;
  // Each tick: re-claim after a bus recovery, the claimer's timers (hold-off, the audit
  // of the table, the retry from "cannot claim"), the deferred cannot-claim answer, the
  // address alarms' clearing and the log summaries.
  void publish(BusPort& port, AlarmLog& alarms, std::uint64_t now_us) noexcept;

  [[nodiscard]] const AddressClaimer& claimer() const noexcept { return claimer_; }
  // Claim log lines held back by the rate limit (only grows).
  [[nodiscard]] std::uint64_t log_lines_held() const noexcept { return limit_.held_total(); }

 private:
  // The global request for 60928 (from the null address).
  void send_claim_request(BusPort& port, std::uint64_t now_us) noexcept;
  void send_claim(const ClaimTx& tx, BusPort& port, std::uint64_t now_us) noexcept;
  // Logs and counts what a claim did to the trusted sources: a trusted NAME seen, moved,
  // displaced or gone; a trusted address taken by another NAME. O(roles).
  void note_trusted_claim(std::uint8_t sa, std::uint64_t their, bool had_owner,
                          std::uint64_t previous, bool had_address, std::uint8_t previous_address,
                          std::uint64_t now_us) noexcept;

  const BoardConfig& board_;
  FirmwareDiagnostics& diag_;
  Logger& log_;
  AddressClaimer claimer_;
  n2k::AddressClaim claim_msg_{};  // our NAME's fields, as 60928 carries them
  // The kinds of claim lines a node on the bus can make us write.
  static constexpr std::size_t kContestLines = 0;  // our address contested
  static constexpr std::size_t kTrustedLines = 1;  // what a claim did to a trusted source
  static constexpr std::size_t kAuditLines = 2;    // entries dropped after a request
  // Trusted-source lines: one per role and source at start-up, so more of them.
  LogLimiter<3> limit_{{"address contest", "trusted source claim", "claim table audit"},
                       {kLogBurstLines, 4 * kLogBurstLines, kLogBurstLines}};
};

}  // namespace usv::fw
