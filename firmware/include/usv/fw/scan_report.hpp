#pragma once
// The report of usv-autopilot --scan (bus_scan.hpp): pure functions of what a BusScan
// collected, the board file (which roles trust each device) and, when the scan asked the
// devices itself, who asked (ScanAsker). Lines go to a Logger; no heap, nothing fails.
#include <cstddef>
#include <cstdint>

#include "usv/fw/address_claim.hpp"
#include "usv/fw/board_config.hpp"
#include "usv/fw/scan_devices.hpp"
#include "usv/fw/telemetry.hpp"

namespace usv::fw {

// The scan's own node, for the report: its NAME, how its claim went, the address it asked
// from and the requests it sent (ScanSession::asker()).
struct ScanAsker {
  std::uint64_t name = 0;
  ClaimState claim = ClaimState::kIdle;
  std::uint8_t address = 0;
  std::uint64_t requests_sent = 0;
};

// Writes the report through `log`: a header, one line per device (address, NAME, its
// fields, the roles of `board` that trust it and how) followed by its product line (model
// ID, software version, model version, serial code, certification level, load
// equivalency, NMEA 2000 version, product code; or why there is none) and its
// configuration line when it sent one; then one line per address that sent product
// information without a claim seen, one line per trusted address or NAME that no claim
// matched, a summary line, then the AIS summary, one line per ranked target and one line
// per vessel in the table (when AIS frames were seen). Call sort() first for address order. `asker`
// (when not null) names the scan's own claimer, shown in the summary. Returns the number of trusted
// entries nobody answered for. Cannot fail.
std::size_t report_scan(const BusScan& scan, const BoardConfig& board, Logger& log,
                        const ScanAsker* asker = nullptr) noexcept;

// "heading (address), rate_of_turn (NAME)": the roles of `board` that trust device `d`, and
// how ("-" for none), into buf (NUL-terminated, truncated to len > 0). O(roles x sources).
void roles_trusting(const BoardConfig& board, const ScannedDevice& d, char* buf,
                    std::size_t len) noexcept;

}  // namespace usv::fw
