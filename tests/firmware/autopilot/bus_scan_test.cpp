// usv-autopilot --scan: the claims collected (one entry per NAME, newest address, a
// cannot-claim shown without address, other frames ignored, a malformed claim counted),
// the request it sends (59904 for 60928, global, from the null address), and the report
// (every device with its NAME and fields, the roles that trust it and how, the trusted
// sources nobody answered for).
#include "usv/fw/bus_scan.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "harness.hpp"
#include "usv/hal/loopback_bus.hpp"
#include "usv/hal/posix_clock.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/messages.hpp"

namespace usv::fw::test {
namespace {

class Lines final : public Logger {
 public:
  void line(const char* text) noexcept override { lines.emplace_back(text); }
  [[nodiscard]] int count(const std::string& needle) const {
    int n = 0;
    for (const auto& l : lines) n += l.find(needle) != std::string::npos ? 1 : 0;
    return n;
  }
  std::vector<std::string> lines;
};

n2k::AddressClaim device(std::uint32_t unique, std::uint8_t function, std::uint8_t cls) {
  n2k::AddressClaim c;
  c.unique_number = unique;
  c.manufacturer_code = 1857;
  c.device_function = function;
  c.device_class = cls;
  c.industry_group = 4;
  c.arbitrary_address_capable = true;
  return c;
}

hal::CanFrame claim_frame(const n2k::AddressClaim& c, std::uint8_t sa) {
  hal::CanFrame f;
  EXPECT_EQ(n2k::encode(c, sa, n2k::kGlobalAddress, f), n2k::EncodeStatus::kOk);
  return f;
}

TEST(BusScan, OneEntryPerNameAtItsNewestAddress) {
  BusScan s;
  const n2k::AddressClaim compass = device(77, 140, 60), gnss = device(78, 145, 60),
                          lost = device(79, 130, 25);
  EXPECT_TRUE(s.feed(claim_frame(compass, 12)));
  EXPECT_TRUE(s.feed(claim_frame(gnss, 20)));
  EXPECT_TRUE(s.feed(claim_frame(compass, 11)));  // moved
  EXPECT_TRUE(s.feed(claim_frame(lost, n2k::kNullAddress)));
  n2k::VesselHeading h;
  h.heading_rad = 1.0;
  hal::CanFrame other;
  ASSERT_EQ(n2k::encode(h, 11, other), n2k::EncodeStatus::kOk);
  EXPECT_FALSE(s.feed(other));
  hal::CanFrame bad = claim_frame(gnss, 21);
  bad.len = 5;
  EXPECT_FALSE(s.feed(bad));
  EXPECT_EQ(s.rejected(), 1u);
  EXPECT_EQ(s.frames(), 6u);
  ASSERT_EQ(s.count(), 3u);
  s.sort();
  EXPECT_EQ(s.device(0).address, 11);
  EXPECT_EQ(s.device(0).name, n2k::name_of(compass));
  EXPECT_EQ(s.device(1).address, 20);
  EXPECT_EQ(s.device(1).name, n2k::name_of(gnss));
  EXPECT_EQ(s.device(2).address, n2k::kNullAddress);
}

// Over a loopback bus: the request goes out from 254, the claims queued by the other node
// are collected within the listening time, and the report names every device, the roles
// that trust it and the trusted entries that nobody answered for.
TEST(BusScan, RequestsListensAndReports) {
  hal::PosixMonotonicClock clock;
  hal::LoopbackNetwork net(clock);
  hal::LoopbackBus scanner(net, 64), others(net, 64);
  BoardConfig board;
  MissionConfig mission;
  load_configs(board, mission);  // host-sim: heading/rate 10, position/cog 20, rudder 30 ...
  const n2k::AddressClaim ahrs = device(1, 140, 60), gnss = device(2, 145, 60);
  board.sources.rudder = SourceList{};
  board.sources.rudder.name[0] = n2k::name_of(device(3, 155, 40));  // a rudder sensor by NAME
  board.sources.rudder.name_count = 1;
  board.sources.position.name[0] = n2k::name_of(gnss);  // and the GNSS by both
  board.sources.position.name_count = 1;
  ASSERT_EQ(others.send(claim_frame(ahrs, 10)), hal::CanStatus::kOk);
  ASSERT_EQ(others.send(claim_frame(gnss, 20)), hal::CanStatus::kOk);
  ASSERT_EQ(others.send(claim_frame(device(4, 130, 25), 99)), hal::CanStatus::kOk);

  BusScan s;
  const std::uint64_t t0 = clock.now_us();
  ASSERT_EQ(run_scan(scanner, clock, 100000, s), hal::CanStatus::kOk);
  EXPECT_GE(clock.now_us() - t0, 100000u);
  hal::CanFrame req;
  ASSERT_EQ(others.receive(req), hal::CanStatus::kOk);
  const n2k::CanId id = n2k::parse_id(req.id);
  EXPECT_EQ(id.pgn, n2k::pgn::kIsoRequest);
  EXPECT_EQ(id.source, n2k::kNullAddress);
  EXPECT_EQ(id.destination, n2k::kGlobalAddress);
  n2k::IsoRequest r;
  n2k::DecodeDiagnostics d;
  ASSERT_EQ(n2k::decode(req, r, d), n2k::DecodeStatus::kOk);
  EXPECT_EQ(r.requested_pgn, n2k::pgn::kIsoAddressClaim);
  EXPECT_NE(others.receive(req), hal::CanStatus::kOk);  // nothing else was sent

  ASSERT_EQ(s.count(), 3u);
  s.sort();
  Lines out;
  const std::size_t missing = report_scan(s, board, out);
  for (const auto& l : out.lines) std::printf("  | %s\n", l.c_str());  // what a user sees
  ASSERT_EQ(out.lines.size(), 1u + 3u + missing + 1u);
  // One line per device, in address order, with its NAME and fields.
  char ahrs_hex[17];
  std::snprintf(ahrs_hex, sizeof ahrs_hex, "%016llx",
                static_cast<unsigned long long>(n2k::name_of(ahrs)));
  EXPECT_EQ(out.lines[1].rfind("10 ", 0), 0u) << out.lines[1];
  EXPECT_NE(out.lines[1].find(ahrs_hex), std::string::npos) << out.lines[1];
  EXPECT_NE(out.lines[1].find("1857"), std::string::npos) << out.lines[1];
  EXPECT_NE(out.lines[1].find("heading (address), rate_of_turn (address)"), std::string::npos)
      << out.lines[1];
  EXPECT_NE(out.lines[2].find("position (NAME), cog_sog (address)"), std::string::npos)
      << out.lines[2];
  EXPECT_EQ(out.lines[3].rfind("99 ", 0), 0u) << out.lines[3];
  EXPECT_NE(out.lines[3].find(" -"), std::string::npos) << out.lines[3];
  // Not seen: the rudder's NAME, the perception node (40), the command station (50) and
  // the AIS transponder (60).
  EXPECT_EQ(missing, 4u);
  EXPECT_EQ(out.count("not seen: sources.ais address 60"), 1);
  EXPECT_EQ(out.count("not seen: sources.rudder NAME"), 1);
  EXPECT_EQ(out.count("not seen: sources.perception address 40"), 1);
  EXPECT_EQ(out.count("not seen: sources.command address 50"), 1);
  EXPECT_EQ(out.count("3 device(s) answered; 4 trusted source(s) not seen"), 1);
}

}  // namespace
}  // namespace usv::fw::test
