// The --scan report as a pure function of what was collected: a BusScan filled by hand
// (its tables through info()), a board, and who asked (ScanAsker) or nobody. The roles that
// trust a device and how, every product line state, the summary's counts, and a scan that
// could not claim. The scan over a bus, end to end: tests/firmware/autopilot/bus_scan_test.cpp.
#include "usv/fw/scan_report.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "capture_logger.hpp"
#include "scan_devices.hpp"
#include "usv/n2k/messages.hpp"

namespace usv::fw::test::scan_report_test {
namespace {

// A scan that heard one claim: `name` at `address`.
std::unique_ptr<BusScan> one_device(std::uint64_t name, std::uint8_t address) {
  auto scan = std::make_unique<BusScan>();
  hal::CanFrame f;
  EXPECT_EQ(n2k::encode(n2k::address_claim_of(name), address, n2k::kGlobalAddress, f),
            n2k::EncodeStatus::kOk);
  EXPECT_TRUE(scan->feed(f, 1000));
  return scan;
}

TEST(ScanReport, RolesTrustingByAddressAndByName) {
  BoardConfig board;
  const std::uint64_t name = name_of(77);
  board.sources.heading.address[0] = 10;
  board.sources.heading.count = 1;
  board.sources.rate_of_turn.name[0] = name;
  board.sources.rate_of_turn.name_count = 1;
  char buf[160];
  roles_trusting(board, ScannedDevice{name, 10}, buf, sizeof buf);
  EXPECT_STREQ(buf, "heading (address), rate_of_turn (NAME)");
  roles_trusting(board, ScannedDevice{name_of(78), 11}, buf, sizeof buf);
  EXPECT_STREQ(buf, "-");
  // A device that cannot claim (254) is trusted by NAME only, never by an address.
  roles_trusting(board, ScannedDevice{name, n2k::kNullAddress}, buf, sizeof buf);
  EXPECT_STREQ(buf, "rate_of_turn (NAME)");
}

TEST(ScanReport, ProductLinesAndTheSummaryOfWhoAsked) {
  const std::uint64_t name = name_of(77);
  std::unique_ptr<BusScan> scan = one_device(name, 35);
  DeviceInfo& d = scan->info(35);
  d.product_state = QueryState::kNoAnswer;
  d.product_requests = kQueryAttempts;
  d.config_state = QueryState::kSkipped;
  BoardConfig board;
  board.sources.heading.address[0] = 35;
  board.sources.heading.count = 1;
  board.sources.position.address[0] = 40;  // nobody there
  board.sources.position.count = 1;
  const ScanAsker asker{0x1234567890ABCDEFull, ClaimState::kClaimed, 200, 2};
  Lines out;
  EXPECT_EQ(report_scan(*scan, board, out, &asker), 1u);  // sources.position's 40
  EXPECT_EQ(out.count("product: no answer (2 request(s), 1.25 s each)"), 1) << out.lines[2];
  EXPECT_EQ(out.count("heading (address)"), 1);
  EXPECT_EQ(out.count("not seen: sources.position address 40"), 1);
  EXPECT_EQ(out.count("1 device(s) answered; 1 trusted source(s) not seen; 0 malformed"), 1);
  EXPECT_EQ(out.count("product information: 0 of 1 device(s) answered, 1 no answer, 0 not "
                      "provided; asked from address 200 as NAME 1234567890abcdef"),
            1);
  EXPECT_EQ(out.count("; 2 request(s)"), 1);
  EXPECT_EQ(out.count("ais:"), 0);  // no AIS frame heard: no AIS part
}

TEST(ScanReport, AnAnsweredProductAndConfiguration) {
  std::unique_ptr<BusScan> scan = one_device(name_of(77), 35);
  DeviceInfo& d = scan->info(35);
  d.product_state = QueryState::kAnswered;
  d.product.model_id[0] = 'G';
  d.product.model_id[1] = 'P';
  d.product.model_id[2] = 'S';
  d.product.certification_level = 1;
  d.product.load_equivalency = 2;
  d.config_state = QueryState::kAnswered;
  d.config.manufacturer[0] = 'X';
  Lines out;
  (void)report_scan(*scan, BoardConfig{}, out);  // a recording: nobody asked
  EXPECT_EQ(out.count("product: model \"GPS\""), 1);
  EXPECT_EQ(out.count("level B load 2 (100 mA) nmea2000 n/a code n/a"), 1);
  EXPECT_EQ(out.count("configuration: installation \"\" \"\" manufacturer \"X\""), 1);
  EXPECT_EQ(out.count("product information:"), 0);  // no asker: no summary of the asking
}

TEST(ScanReport, AScanThatCouldNotClaimAskedNobody) {
  std::unique_ptr<BusScan> scan = one_device(name_of(77), 35);
  const ScanAsker asker{name_of(1), ClaimState::kCannotClaim, 254, 0};
  Lines out;
  (void)report_scan(*scan, BoardConfig{}, out, &asker);
  EXPECT_EQ(out.count("product: not asked (the scan could not claim an address)"), 1);
  EXPECT_EQ(out.count("could not claim an address as NAME"), 1);
  Lines listening;
  (void)report_scan(*scan, BoardConfig{}, listening);
  EXPECT_EQ(listening.count("product: not asked (listening only)"), 1);
}

}  // namespace
}  // namespace usv::fw::test::scan_report_test
