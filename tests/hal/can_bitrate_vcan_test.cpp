// Bit-rate query against a real kernel vcan (label vcan, through scripts/vcan-run): the
// kernel's own RTM_NEWLINK answer for vcan0 must parse as "virtual / no bittiming", up
// or down. There is no real CAN controller in the guest, so the kOk path (a bit rate
// read from IFLA_CAN_BITTIMING) is covered only by the hand-built replies of
// can_bitrate_test.cpp. USV_BITRATE_DUMP=1 prints the reply bytes (how the captured
// fixture in can_bitrate_test.cpp was taken).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "usv/hal/can_bitrate.hpp"
#include "usv/hal/posix_clock.hpp"
#include "usv/hal/socketcan_bus.hpp"

namespace usv::hal {
namespace {

bool sh(const std::string& cmd) { return std::system(cmd.c_str()) == 0; }

TEST(CanBitrateVcan, RealKernelVcanIsVirtualWithNoBitTiming) {
  const CanBitrateResult r = query_can_bitrate("vcan0");
  EXPECT_EQ(r.status, CanBitrateStatus::kVirtual) << to_string(r.status) << " " << r.detail;
  EXPECT_STREQ(to_string(r.status), "virtual / no bittiming");
  EXPECT_STREQ(r.kind, "vcan");
  EXPECT_EQ(r.ifi_type, 280);  // ARPHRD_CAN
  EXPECT_TRUE(r.up);
  EXPECT_EQ(r.bitrate_bps, 0u);
  EXPECT_EQ(judge_can_bitrate(r, 250000u), CanBitrateVerdict::kUnchecked);
}

TEST(CanBitrateVcan, DownVcanIsStillVirtualAndReportsDown) {
  ASSERT_TRUE(sh("ip link set dev vcan1 down"));
  const CanBitrateResult r = query_can_bitrate("vcan1");
  const bool restored = sh("ip link set dev vcan1 up");
  EXPECT_EQ(r.status, CanBitrateStatus::kVirtual) << r.detail;
  EXPECT_FALSE(r.up);
  ASSERT_TRUE(restored);
  EXPECT_TRUE(query_can_bitrate("vcan1").up);
}

TEST(CanBitrateVcan, MissingInterfaceIsNoSuchInterface) {
  const CanBitrateResult r = query_can_bitrate("vcan9");
  EXPECT_EQ(r.status, CanBitrateStatus::kNoSuchInterface) << r.detail;
  EXPECT_EQ(judge_can_bitrate(r, 250000u), CanBitrateVerdict::kNoDevice);
}

TEST(CanBitrateVcan, ExpectedBitrateDoesNotHoldBackAVirtualBus) {
  // The recovery probe asks the kernel for the bit rate; a vcan has none and must come
  // back as before. (A real controller at another bit rate stays down: run by hand on
  // QEMU's Kvaser PCI board, tests/hal/bitrate_startup_test.sh realcan.)
  SocketCanOptions o;
  o.recovery_retry_interval_us = 10000;
  o.expected_bitrate_bps = 250000;
  SocketCanBus a;
  ASSERT_EQ(a.open("vcan1", o).status, CanStatus::kOk);
  ASSERT_TRUE(sh("ip link set dev vcan1 down"));
  CanFrame f;
  f.id = 0x100u;
  f.len = 1;
  EXPECT_EQ(a.send(f), CanStatus::kDown);
  ASSERT_TRUE(sh("ip link set dev vcan1 up"));
  PosixMonotonicClock clock;
  bool sent = false;
  for (int i = 0; i < 100 && !sent; ++i) {
    sent = a.send(f) == CanStatus::kOk;
    if (!sent) clock.sleep_until_us(clock.now_us() + 10000);
  }
  EXPECT_TRUE(sent);
  EXPECT_EQ(a.bitrate_refusals(), 0u);
  EXPECT_GE(a.counters().recoveries, 1u);
}

TEST(CanBitrateVcan, RawReplyParsesLikeTheQuery) {
  unsigned char buf[16384];
  std::size_t len = 0;
  std::uint32_t seq = 0;
  const char* call = "";
  ASSERT_EQ(request_link_reply("vcan0", buf, sizeof buf, &len, &seq, &call), 0) << call;
  ASSERT_GT(len, 32u);
  EXPECT_EQ(parse_can_link_reply(buf, len, seq).status, CanBitrateStatus::kVirtual);
  EXPECT_EQ(parse_can_link_reply(buf, len, seq + 1).status, CanBitrateStatus::kMalformed);
  const char* dump = std::getenv("USV_BITRATE_DUMP");
  if (dump != nullptr && dump[0] == '1') {
    std::printf("USV-BITRATE-DUMP seq=%u len=%zu\n", seq, len);
    for (std::size_t i = 0; i < len; ++i) std::printf("%02x%s", buf[i], i % 32 == 31 ? "\n" : "");
    std::printf("\n");
  }
}

}  // namespace
}  // namespace usv::hal
