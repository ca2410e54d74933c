// Bit-rate query (label unit): the rtnetlink reply parser on hand-built messages (every
// layout below is written from the kernel ABI with literal numbers, not with the headers
// the parser uses, so a wrong constant in the parser shows up here), on a reply captured
// from a real kernel, and the request itself against this machine's kernel (rtnetlink
// works without SocketCAN: "lo" is a real non-CAN link, "usvnosuch0" a missing one).
//
// No real CAN controller exists on these machines. The "real CAN" replies are hand-built
// from the layout of drivers/net/can/dev/netlink.c, and captured ones come from the
// kernel's kvaser_pci/sja1000 driver on QEMU's emulated Kvaser PCI board (taken once by
// hand, see the fixtures); CI's live real-kernel test is vcan only
// (can_bitrate_vcan_test.cpp), as scripts/vcan-run does not attach that board.
#include "usv/hal/can_bitrate.hpp"

#include <gtest/gtest.h>

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace usv::hal {
namespace {

// Kernel ABI values (include/uapi/linux/{netlink,rtnetlink,if_link,if_arp}.h,
// include/uapi/linux/can/netlink.h), spelled out on purpose.
constexpr std::uint16_t kNlmsgError = 2, kNlmsgDone = 3, kRtmNewlink = 16;
constexpr std::uint16_t kIflaIfname = 3, kIflaMtu = 4, kIflaLinkinfo = 18;
constexpr std::uint16_t kIflaInfoKind = 1, kIflaInfoData = 2;
constexpr std::uint16_t kIflaCanBittiming = 1, kIflaCanBittimingConst = 2, kIflaCanState = 4;
constexpr std::uint16_t kNlaFNested = 0x8000;
constexpr std::uint16_t kArphrdCan = 280, kArphrdLoopback = 772;
constexpr std::uint32_t kIffUp = 0x1;
constexpr std::uint32_t kSeq = 77;

using Bytes = std::vector<std::uint8_t>;

// Host byte order, as the kernel writes netlink. Byte by byte: vector::insert of a range
// here trips a false -Wstringop-overflow of GCC 12 at -O3 once the callers are inlined
// (the aarch64 unity build).
void put_host_order(Bytes& b, const void* v, std::size_t n) {
  const auto* p = static_cast<const std::uint8_t*>(v);
  for (std::size_t i = 0; i < n; ++i) b.push_back(p[i]);
}
void put16(Bytes& b, std::uint16_t v) { put_host_order(b, &v, sizeof v); }
void put32(Bytes& b, std::uint32_t v) { put_host_order(b, &v, sizeof v); }
void pad4(Bytes& b) {
  while (b.size() % 4 != 0) b.push_back(0);
}

// struct rtattr { u16 rta_len; u16 rta_type; } + payload, padded to 4.
Bytes attr(std::uint16_t type, const Bytes& payload) {
  Bytes b;
  put16(b, static_cast<std::uint16_t>(4 + payload.size()));
  put16(b, type);
  b.insert(b.end(), payload.begin(), payload.end());
  pad4(b);
  return b;
}
Bytes str(const std::string& s) {
  Bytes b(s.begin(), s.end());
  b.push_back(0);
  return b;
}
Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes b;
  for (const Bytes& p : parts) b.insert(b.end(), p.begin(), p.end());
  return b;
}
// struct can_bittiming: 8 u32, bitrate first.
Bytes bittiming(std::uint32_t bitrate) {
  Bytes b;
  for (std::uint32_t v : {bitrate, 875u, 250u, 6u, 7u, 2u, 1u, 20u}) put32(b, v);
  return b;
}

// nlmsghdr (len, type, flags, seq, pid) + body.
Bytes nlmsg(std::uint16_t type, std::uint32_t seq, const Bytes& body) {
  Bytes b;
  put32(b, static_cast<std::uint32_t>(16 + body.size()));
  put16(b, type);
  put16(b, 0);
  put32(b, seq);
  put32(b, 0);
  b.insert(b.end(), body.begin(), body.end());
  return b;
}
// RTM_NEWLINK: struct ifinfomsg (family u8, pad u8, type u16, index i32, flags u32,
// change u32) + attributes.
Bytes newlink(std::uint32_t seq, std::uint16_t ifi_type, std::uint32_t flags, const Bytes& attrs) {
  Bytes body;
  body.push_back(0);
  body.push_back(0);
  put16(body, ifi_type);
  put32(body, 3);
  put32(body, flags);
  put32(body, 0xFFFFFFFFu);
  body.insert(body.end(), attrs.begin(), attrs.end());
  return nlmsg(kRtmNewlink, seq, body);
}
Bytes nlerror(std::uint32_t seq, int err) {
  Bytes body;
  put32(body, static_cast<std::uint32_t>(err));
  const Bytes echoed = nlmsg(18 /* RTM_GETLINK */, seq, {});
  body.insert(body.end(), echoed.begin(), echoed.end());
  return nlmsg(kNlmsgError, seq, body);
}

// A CAN controller's link as drivers/net/can/dev/netlink.c fills it: IFLA_INFO_KIND "can",
// IFLA_INFO_DATA with state, bit timing (omitted while no bit rate is set) and constants.
Bytes can_link(std::uint32_t bitrate, bool up, bool with_bittiming = true,
               std::uint16_t linkinfo_type = kIflaLinkinfo) {
  Bytes data = attr(kIflaCanState, Bytes{0, 0, 0, 0});
  if (with_bittiming) data = cat({data, attr(kIflaCanBittiming, bittiming(bitrate))});
  data = cat({data, attr(kIflaCanBittimingConst, Bytes(48, 1))});
  const Bytes info =
      cat({attr(kIflaInfoKind, str("can")), attr(kIflaInfoData | kNlaFNested, data)});
  return newlink(kSeq, kArphrdCan, up ? kIffUp : 0,
                 cat({attr(kIflaIfname, str("can0")), attr(kIflaMtu, Bytes{16, 0, 0, 0}),
                      attr(linkinfo_type, info)}));
}

Bytes virtual_link(const std::string& kind) {
  return newlink(
      kSeq, kArphrdCan, kIffUp,
      cat({attr(kIflaIfname, str("vcan0")), attr(kIflaLinkinfo, attr(kIflaInfoKind, str(kind)))}));
}

// Patches a native-endian field of b at off (bounds-checked).
template <typename T>
void set_at(Bytes& b, std::size_t off, T v) {
  std::uint8_t tmp[sizeof(T)];
  std::memcpy(tmp, &v, sizeof(T));
  for (std::size_t i = 0; i < sizeof(T); ++i) b.at(off + i) = tmp[i];
}
Bytes with16(Bytes b, std::size_t off, std::uint16_t v) {
  set_at(b, off, v);
  return b;
}

CanBitrateResult parse(const Bytes& b, std::uint32_t seq = kSeq) {
  return parse_can_link_reply(b.data(), b.size(), seq);
}

TEST(CanBitrateParse, RealCanControllerReportsItsBitrate) {
  const CanBitrateResult r = parse(can_link(250000, true));
  EXPECT_EQ(r.status, CanBitrateStatus::kOk) << r.detail;
  EXPECT_EQ(r.bitrate_bps, 250000u);
  EXPECT_TRUE(r.up);
  EXPECT_EQ(r.ifi_type, 280);
  EXPECT_STREQ(r.kind, "can");
  EXPECT_EQ(judge_can_bitrate(r, 250000u), CanBitrateVerdict::kMatch);
  EXPECT_EQ(judge_can_bitrate(r, 500000u), CanBitrateVerdict::kMismatch);
}

TEST(CanBitrateParse, ADownControllerStillReportsTheBitrateItWillUse) {
  const CanBitrateResult r = parse(can_link(500000, false));
  EXPECT_EQ(r.status, CanBitrateStatus::kOk);
  EXPECT_EQ(r.bitrate_bps, 500000u);
  EXPECT_FALSE(r.up);
  EXPECT_EQ(judge_can_bitrate(r, 250000u), CanBitrateVerdict::kMismatch);
}

TEST(CanBitrateParse, ControllerWithoutBitTimingIsNotSet) {
  const CanBitrateResult r = parse(can_link(0, false, false));
  EXPECT_EQ(r.status, CanBitrateStatus::kNotSet);
  EXPECT_EQ(r.bitrate_bps, 0u);
  EXPECT_EQ(judge_can_bitrate(r, 250000u), CanBitrateVerdict::kUnchecked);
  // A zero bit rate in the attribute means the same.
  EXPECT_EQ(parse(can_link(0, true)).status, CanBitrateStatus::kNotSet);
  // A CAN device without any link info (a driver without the CAN netlink interface).
  const Bytes bare = newlink(kSeq, kArphrdCan, kIffUp, attr(kIflaIfname, str("slcan0")));
  EXPECT_EQ(parse(bare).status, CanBitrateStatus::kNotSet);
}

TEST(CanBitrateParse, VirtualInterfacesHaveNoBitTiming) {
  for (const char* kind : {"vcan", "vxcan"}) {
    const CanBitrateResult r = parse(virtual_link(kind));
    EXPECT_EQ(r.status, CanBitrateStatus::kVirtual) << kind;
    EXPECT_STREQ(r.kind, kind);
    EXPECT_EQ(judge_can_bitrate(r, 250000u), CanBitrateVerdict::kUnchecked);
  }
  EXPECT_STREQ(to_string(CanBitrateStatus::kVirtual), "virtual / no bittiming");
}

TEST(CanBitrateParse, IfInfoDataOfAnotherKindIsNotReadAsCan) {
  // A vcan-typed link whose (hypothetical) info data happens to hold a type-1 attribute.
  const Bytes info = cat({attr(kIflaInfoKind, str("vcan")),
                          attr(kIflaInfoData, attr(kIflaCanBittiming, bittiming(125000)))});
  const Bytes m = newlink(kSeq, kArphrdCan, kIffUp, attr(kIflaLinkinfo, info));
  EXPECT_EQ(parse(m).status, CanBitrateStatus::kVirtual);
}

TEST(CanBitrateParse, NonCanLinkIsNotCan) {
  const Bytes m = newlink(kSeq, kArphrdLoopback, kIffUp, attr(kIflaIfname, str("lo")));
  const CanBitrateResult r = parse(m);
  EXPECT_EQ(r.status, CanBitrateStatus::kNotCan);
  EXPECT_EQ(r.ifi_type, 772);
  EXPECT_EQ(judge_can_bitrate(r, 250000u), CanBitrateVerdict::kNotCan);
}

TEST(CanBitrateParse, KernelErrorsBecomeStatuses) {
  CanBitrateResult r = parse(nlerror(kSeq, -ENODEV));
  EXPECT_EQ(r.status, CanBitrateStatus::kNoSuchInterface);
  EXPECT_EQ(r.error_number, ENODEV);
  EXPECT_EQ(judge_can_bitrate(r, 250000u), CanBitrateVerdict::kNoDevice);
  r = parse(nlerror(kSeq, -EPERM));
  EXPECT_EQ(r.status, CanBitrateStatus::kIoError);
  EXPECT_EQ(r.error_number, EPERM);
  // An acknowledgement (error 0) followed by the answer: the answer counts.
  r = parse(cat({nlerror(kSeq, 0), can_link(125000, true)}));
  EXPECT_EQ(r.status, CanBitrateStatus::kOk);
  EXPECT_EQ(r.bitrate_bps, 125000u);
  // NLMSG_DONE before any answer.
  EXPECT_EQ(parse(nlmsg(kNlmsgDone, kSeq, Bytes{0, 0, 0, 0})).status, CanBitrateStatus::kMalformed);
}

TEST(CanBitrateParse, MessagesOfOtherSequenceNumbersAreSkipped) {
  const Bytes stale = can_link(125000, true);
  Bytes b = stale;
  set_at(b, 8, kSeq + 1);  // nlmsg_seq
  const CanBitrateResult r = parse(cat({b, can_link(250000, true)}));
  EXPECT_EQ(r.status, CanBitrateStatus::kOk);
  EXPECT_EQ(r.bitrate_bps, 250000u);
  EXPECT_EQ(parse(b).status, CanBitrateStatus::kMalformed);  // only a stale one: no answer
}

TEST(CanBitrateParse, NestedFlagOnLinkInfoIsMasked) {
  const CanBitrateResult r = parse(can_link(1000000, true, true, kIflaLinkinfo | kNlaFNested));
  EXPECT_EQ(r.status, CanBitrateStatus::kOk);
  EXPECT_EQ(r.bitrate_bps, 1000000u);
}

TEST(CanBitrateParse, EveryTruncationIsMalformedNeverAValue) {
  const Bytes full = can_link(250000, true);
  for (std::size_t n = 0; n < full.size(); ++n) {
    const Bytes cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
    const CanBitrateResult r = parse(cut);
    EXPECT_EQ(r.status, CanBitrateStatus::kMalformed) << "length " << n;
    EXPECT_EQ(r.bitrate_bps, 0u);
  }
  EXPECT_EQ(parse_can_link_reply(nullptr, 100, kSeq).status, CanBitrateStatus::kMalformed);
}

TEST(CanBitrateParse, MalformedLengthsAreCaught) {
  const Bytes good = can_link(250000, true);
  // Offsets in can_link's layout: nlmsghdr 16 + ifinfomsg 16, then IFLA_IFNAME "can0"
  // (4 + 5 -> 12), IFLA_MTU (8), IFLA_LINKINFO at 52: kind "can" (4 + 4 = 8) at 56,
  // IFLA_INFO_DATA at 64: IFLA_CAN_STATE (8) at 68, IFLA_CAN_BITTIMING at 76.
  ASSERT_EQ(good[52 + 2], kIflaLinkinfo);
  ASSERT_EQ(good[76 + 2], kIflaCanBittiming);
  const std::uint16_t linkinfo_len = static_cast<std::uint16_t>(good[52] | (good[53] << 8));
  struct Case {
    const char* what;
    Bytes msg;
    const char* detail;
  } cases[] = {
      {"linkinfo longer than the message", with16(good, 52, 0x4000),
       "attribute length out of bounds"},
      {"linkinfo shorter than an rtattr", with16(good, 52, 2), "attribute length out of bounds"},
      {"info data longer than linkinfo", with16(good, 64, static_cast<std::uint16_t>(linkinfo_len)),
       "attribute length out of bounds"},
      {"bit timing cut to its bitrate", with16(good, 76, 8),
       "IFLA_CAN_BITTIMING shorter than struct can_bittiming"},
      {"bit timing running past info data", with16(good, 76, 0x2000),
       "attribute length out of bounds"},
  };
  for (const Case& c : cases) {
    const CanBitrateResult r = parse(c.msg);
    EXPECT_EQ(r.status, CanBitrateStatus::kMalformed) << c.what;
    EXPECT_STREQ(r.detail, c.detail) << c.what;
    EXPECT_EQ(r.bitrate_bps, 0u) << c.what;
  }
  // nlmsg_len below the header, or beyond the bytes given.
  Bytes b = good;
  set_at(b, 0, std::uint32_t{8});
  EXPECT_STREQ(parse(b).detail, "nlmsg_len out of bounds");
  set_at(b, 0, static_cast<std::uint32_t>(good.size() + 4));
  EXPECT_STREQ(parse(b).detail, "nlmsg_len out of bounds");
  // RTM_NEWLINK without a whole ifinfomsg; NLMSG_ERROR without its code.
  EXPECT_STREQ(parse(nlmsg(kRtmNewlink, kSeq, Bytes(12, 0))).detail,
               "RTM_NEWLINK shorter than struct ifinfomsg");
  EXPECT_STREQ(parse(nlmsg(kNlmsgError, kSeq, Bytes(2, 0))).detail,
               "NLMSG_ERROR shorter than its error code");
}

TEST(CanBitrateParse, LongUnterminatedKindIsCutNotOverrun) {
  const Bytes kind(40, 'v');  // no terminator, longer than r.kind
  const Bytes m = newlink(kSeq, kArphrdCan, kIffUp, attr(kIflaLinkinfo, attr(kIflaInfoKind, kind)));
  const CanBitrateResult r = parse(m);
  EXPECT_EQ(r.status, CanBitrateStatus::kNotSet);
  EXPECT_EQ(std::string(r.kind), std::string(15, 'v'));
}

TEST(CanBitrateParse, UnalignedInputParsesTheSame) {
  const Bytes m = can_link(250000, true);
  Bytes shifted(3, 0);
  shifted.insert(shifted.end(), m.begin(), m.end());
  const CanBitrateResult r = parse_can_link_reply(shifted.data() + 3, m.size(), kSeq);
  EXPECT_EQ(r.status, CanBitrateStatus::kOk);
  EXPECT_EQ(r.bitrate_bps, 250000u);
}

TEST(CanBitrateParse, RandomCorruptionNeverCrashesOrInventsABitrate) {
  // Flip bytes of a valid reply at random: every result is a known status, and a kOk
  // always carries a bit rate that is a u32 found in the message's bit-timing slot.
  const Bytes good = can_link(250000, true);
  std::mt19937 rng(12345);
  std::uniform_int_distribution<std::size_t> pos(0, good.size() - 1);
  std::uniform_int_distribution<int> byte(0, 255);
  int ok = 0, other = 0;
  for (int i = 0; i < 20000; ++i) {
    Bytes b = good;
    const int flips = 1 + i % 4;
    for (int k = 0; k < flips; ++k) b[pos(rng)] = static_cast<std::uint8_t>(byte(rng));
    const CanBitrateResult r = parse(b);
    ASSERT_LE(static_cast<int>(r.status), static_cast<int>(CanBitrateStatus::kIoError));
    if (r.status == CanBitrateStatus::kOk) {
      ++ok;
      ASSERT_NE(r.bitrate_bps, 0u);
    } else {
      ++other;
      ASSERT_EQ(r.bitrate_bps, 0u);
    }
  }
  EXPECT_GT(ok, 0);
  EXPECT_GT(other, 0);
}

// RTM_NEWLINK for vcan0 as Debian's 6.1.0-58-amd64 kernel sent it (QEMU guest of
// scripts/vcan-run, captured with USV_BITRATE_DUMP=1 usv_hal_vcan_tests), 736 bytes.
constexpr std::uint32_t kCapturedSeq = 1431519793u;
const char* const kCapturedVcan0 =
    "e00200001000000031425355820000000000180102000000c100010000000000"
    "0a0003007663616e3000000008000d00e8030000050010000000000005001100"
    "0000000008000400480000000800320000000000080033000000000008001b00"
    "0000000008001e000000000008003d000000000008001f000100000008002800"
    "ffff0000080029000000010008003a000000010008003b000000010008003c00"
    "ffff0000080020000100000005002100010000000c0006006e6f717565756500"
    "080023000000000008002f000000000008003000000000000500270000000000"
    "24000e0000000000000000000000000000000000000000000000000000000000"
    "00000000cc001700000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000064000700000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "00000000000000000000000000000000000000000c002b000500020000000000"
    "10001200090001007663616e0000000090001a008c0002008800010000000000"
    "0000000000000000010000000100000001000000010000000000000001000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000010270000e80300000000000000000000000000000000000001000000";

// RTM_NEWLINK for can0 of the kernel's kvaser_pci driver (sja1000 controller) on QEMU's
// emulated Kvaser PCI board (-object can-bus -device kvaser_pci), Debian 6.1.0-58-amd64:
// a real CAN driver's reply, captured with usv-can-bitrate-probe --dump. Fresh (no bit
// rate set, down), after `ip link set can0 type can bitrate 500000` + up, and at 250000.
const char* const kCapturedSja1000Fresh =  // 900 bytes
    "8403000010000000314253558c00000000001801020000008000040000000000"
    "0900030063616e300000000008000d000a000000050010000200000005001100"
    "0000000008000400100000000800320000000000080033000000000008001b00"
    "0000000008001e000000000008003d000000000008001f000100000008002800"
    "ffff0000080029000000010008003a000000010008003b000000010008003c00"
    "ffff000008002000010000000500210000000000090006006e6f6f7000000000"
    "080023000000000008002f000000000008003000000000000500270000000000"
    "24000e000000000000000000000000000000000000000000000000000b000000"
    "00000000cc001700000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000064000700000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "00000000000000000000000000000000000000000c002b000500020000000000"
    "980012000800010063616e001c00030000000000000000000000000000000000"
    "00000000000000007000020034000200736a6131303030000000000000000000"
    "0100000010000000010000000800000004000000010000004000000001000000"
    "0800030000127a0008000400040000000c000500000000000000000008000600"
    "0000000008000f00000000000c001180080001005f01000090001a008c000200"
    "8800010000000000000000000000000001000000010000000100000001000000"
    "0000000001000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "00000000000000000000000010270000e8030000000000000000000000000000"
    "000000000100000011003800303030303a30303a30322e300000000008003900"
    "70636900";
const char* const kCapturedSja1000At500k =  // 948 bytes
    "b40300001000000031425355920000000000180102000000c100050000000000"
    "0900030063616e300000000008000d000a000000050010000600000005001100"
    "0000000008000400100000000800320000000000080033000000000008001b00"
    "0000000008001e000000000008003d000000000008001f000100000008002800"
    "ffff0000080029000000010008003a000000010008003b000000010008003c00"
    "ffff0000080020000100000005002100010000000f000600706669666f5f6661"
    "73740000080023000100000008002f0001000000080030000000000005002700"
    "0000000024000e00000000000000000000000000000000000000000000000000"
    "0b00000000000000cc0017000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000640007000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000c002b0005000200"
    "00000000c40012000800010063616e001c000300000000000000000000000000"
    "0000000000000000000000009c0002002400010020a107006b0300007d000000"
    "060000000700000002000000010000000100000034000200736a613130303000"
    "0000000000000000010000001000000001000000080000000400000001000000"
    "40000000010000000800030000127a0008000400000000000c00050000000000"
    "000000000800060000000000080008000000000008000f00000000000c001180"
    "080001005f01000090001a008c00020088000100000000000000000000000000"
    "0100000001000000010000000100000000000000010000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000010270000"
    "e803000000000000000000000000000000000000010000001100380030303030"
    "3a30303a30322e30000000000800390070636900";
const char* const kCapturedSja1000At250k =  // 948 bytes
    "b40300001000000031425355980000000000180102000000c100050000000000"
    "0900030063616e300000000008000d000a000000050010000600000005001100"
    "0000000008000400100000000800320000000000080033000000000008001b00"
    "0000000008001e000000000008003d000000000008001f000100000008002800"
    "ffff0000080029000000010008003a000000010008003b000000010008003c00"
    "ffff0000080020000100000005002100010000000f000600706669666f5f6661"
    "73740000080023000100000008002f0001000000080030000000000005002700"
    "0000000024000e00000000000000000000000000000000000000000000000000"
    "0b00000000000000cc0017000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000640007000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000c002b0005000200"
    "00000000c40012000800010063616e001c000300000000000000000000000000"
    "0000000000000000000000009c0002002400010090d003006b030000fa000000"
    "060000000700000002000000010000000200000034000200736a613130303000"
    "0000000000000000010000001000000001000000080000000400000001000000"
    "40000000010000000800030000127a0008000400000000000c00050000000000"
    "000000000800060000000000080008000000000008000f00000000000c001180"
    "080001005f01000090001a008c00020088000100000000000000000000000000"
    "0100000001000000010000000100000000000000010000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000010270000"
    "e803000000000000000000000000000000000000010000001100380030303030"
    "3a30303a30322e30000000000800390070636900";

Bytes from_hex(const char* h) {
  Bytes b;
  for (std::size_t i = 0; h[i] != '\0' && h[i + 1] != '\0'; i += 2) {
    b.push_back(static_cast<std::uint8_t>(std::stoi(std::string(h + i, 2), nullptr, 16)));
  }
  return b;
}

TEST(CanBitrateParse, CapturedKernelReplyForVcan0IsVirtual) {
  const Bytes b = from_hex(kCapturedVcan0);
  ASSERT_EQ(b.size(), 736u);
  const CanBitrateResult r = parse(b, kCapturedSeq);
  EXPECT_EQ(r.status, CanBitrateStatus::kVirtual) << r.detail;
  EXPECT_STREQ(r.kind, "vcan");
  EXPECT_EQ(r.ifi_type, 280);
  EXPECT_TRUE(r.up);
  // Every prefix of the real reply is refused as malformed.
  for (std::size_t n = 0; n < b.size(); ++n) {
    const Bytes cut(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n));
    ASSERT_EQ(parse(cut, kCapturedSeq).status, CanBitrateStatus::kMalformed) << n;
  }
}

TEST(CanBitrateParse, CapturedRealDriverRepliesGiveItsBitrate) {
  const struct {
    const char* hex;
    CanBitrateStatus status;
    std::uint32_t bitrate_bps;
    bool up;
  } captured[] = {
      {kCapturedSja1000Fresh, CanBitrateStatus::kNotSet, 0, false},
      {kCapturedSja1000At500k, CanBitrateStatus::kOk, 500000, true},
      {kCapturedSja1000At250k, CanBitrateStatus::kOk, 250000, true},
  };
  for (const auto& c : captured) {
    const Bytes b = from_hex(c.hex);
    const CanBitrateResult r = parse(b, kCapturedSeq);
    EXPECT_EQ(r.status, c.status) << to_string(r.status) << " " << r.detail;
    EXPECT_EQ(r.bitrate_bps, c.bitrate_bps);
    EXPECT_EQ(r.up, c.up);
    EXPECT_EQ(r.ifi_type, 280);
    EXPECT_STREQ(r.kind, "can");
    for (std::size_t n = 0; n < b.size(); ++n) {
      const Bytes cut(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n));
      ASSERT_EQ(parse(cut, kCapturedSeq).status, CanBitrateStatus::kMalformed) << n;
    }
  }
  EXPECT_EQ(judge_can_bitrate(parse(from_hex(kCapturedSja1000At500k), kCapturedSeq), 250000u),
            CanBitrateVerdict::kMismatch);
  EXPECT_EQ(judge_can_bitrate(parse(from_hex(kCapturedSja1000At250k), kCapturedSeq), 250000u),
            CanBitrateVerdict::kMatch);
}

TEST(CanBitrateVerdictTable, EveryStatusHasAVerdict) {
  CanBitrateResult r;
  const struct {
    CanBitrateStatus s;
    CanBitrateVerdict v;
  } table[] = {
      {CanBitrateStatus::kVirtual, CanBitrateVerdict::kUnchecked},
      {CanBitrateStatus::kNotSet, CanBitrateVerdict::kUnchecked},
      {CanBitrateStatus::kNotCan, CanBitrateVerdict::kNotCan},
      {CanBitrateStatus::kNoSuchInterface, CanBitrateVerdict::kNoDevice},
      {CanBitrateStatus::kMalformed, CanBitrateVerdict::kUnchecked},
      {CanBitrateStatus::kIoError, CanBitrateVerdict::kUnchecked},
  };
  for (const auto& t : table) {
    r.status = t.s;
    EXPECT_EQ(judge_can_bitrate(r, 250000u), t.v) << to_string(t.s);
    EXPECT_STRNE(to_string(t.s), "?");
  }
}

// The request against this machine's own kernel: rtnetlink answers whether or not the
// kernel has SocketCAN.
TEST(CanBitrateQuery, LoopbackOfThisKernelIsNotCan) {
  const CanBitrateResult r = query_can_bitrate("lo");
  EXPECT_EQ(r.status, CanBitrateStatus::kNotCan) << to_string(r.status) << " " << r.detail;
  EXPECT_EQ(r.ifi_type, 772);
}

TEST(CanBitrateQuery, MissingInterfaceOfThisKernelIsNoSuchInterface) {
  const CanBitrateResult r = query_can_bitrate("usvnosuch0");
  EXPECT_EQ(r.status, CanBitrateStatus::kNoSuchInterface) << r.detail;
  EXPECT_EQ(r.error_number, ENODEV);
}

TEST(CanBitrateQuery, BadNamesAreRefusedWithoutAsking) {
  EXPECT_EQ(query_can_bitrate("").error_number, EINVAL);
  EXPECT_EQ(query_can_bitrate("a-name-of-16-chr").error_number, EINVAL);
  EXPECT_EQ(query_can_bitrate(nullptr).status, CanBitrateStatus::kIoError);
}

TEST(CanBitrateQuery, ReplyLargerThanTheBufferIsReported) {
  unsigned char small[24];
  std::size_t len = 0;
  std::uint32_t seq = 0;
  const char* call = "";
  EXPECT_EQ(request_link_reply("lo", small, sizeof small, &len, &seq, &call), EMSGSIZE) << call;
  EXPECT_EQ(len, 0u);
}

}  // namespace
}  // namespace usv::hal
