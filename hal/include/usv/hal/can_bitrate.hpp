#pragma once
// Bit rate of a SocketCAN interface, from the kernel over rtnetlink (RTM_GETLINK ->
// IFLA_LINKINFO -> IFLA_INFO_DATA -> IFLA_CAN_BITTIMING, struct can_bittiming.bitrate).
// The OS configures the bit rate (`ip link set can0 type can bitrate 250000`); the
// firmware only checks that it is the one the board file expects, before sending.
//
// Linux only (rtnetlink), part of usv_hal_socketcan, but no SocketCAN socket is needed: it
// works on a kernel without CAN. SocketCanBus uses it to keep a reconfigured controller
// out of service (SocketCanOptions::expected_bitrate_bps); start-up calls it directly.
// No OS headers here.
#include <cstddef>
#include <cstdint>

namespace usv::hal {

enum class CanBitrateStatus : std::uint8_t {
  kOk,               // a CAN controller with bit timing set: bitrate_bps is valid
  kVirtual,          // vcan / vxcan: no bit timing exists on a virtual bus
  kNotSet,           // a CAN device that reports no bit timing (never configured, or a
                     // driver without the CAN netlink interface)
  kNotCan,           // the interface exists but is not a CAN device (ARPHRD_CAN)
  kNoSuchInterface,  // the kernel has no interface of that name (ENODEV)
  kMalformed,        // the kernel's reply did not parse (detail says where)
  kIoError,          // the netlink request failed (error_number)
};

[[nodiscard]] const char* to_string(CanBitrateStatus s) noexcept;

struct CanBitrateResult {
  CanBitrateStatus status = CanBitrateStatus::kIoError;
  std::uint32_t bitrate_bps = 0;  // kOk only
  bool up = false;                // IFF_UP, when the interface was found
  int ifi_type = -1;              // ARPHRD_* of the interface (280 = CAN), -1 unknown
  char kind[16] = {};             // IFLA_INFO_KIND ("can", "vcan", ...), "" when absent
  int error_number = 0;           // errno for kIoError / kNoSuchInterface, else 0
  const char* detail = "";        // static text: the failing call or the malformed part
};

// Asks the kernel for ifname's link attributes over a NETLINK_ROUTE socket and parses
// the answer with parse_can_link_reply(). Cost: one socket, one sendto, one recv (1 s
// receive timeout, so a kernel that never answers cannot hang start-up), 16 KiB of
// stack; no heap. Works on kernels without SocketCAN (then vcan0 is kNoSuchInterface).
// Failures are values: kNoSuchInterface, kIoError (+errno), kMalformed; a name longer
// than 15 characters is kIoError with EINVAL.
[[nodiscard]] CanBitrateResult query_can_bitrate(const char* ifname) noexcept;

// The exchange under query_can_bitrate(), for tests that keep the kernel's bytes: sends
// RTM_GETLINK for ifname with sequence number *seq (set here) and stores the reply
// datagram in buf[0, *len). Returns 0, or the errno of the failing call (EMSGSIZE: the
// reply did not fit cap; EAGAIN: no answer within 1 s; EINVAL: bad name), with *call
// naming it. Same cost as query_can_bitrate() minus the parse.
[[nodiscard]] int request_link_reply(const char* ifname, void* buf, std::size_t cap,
                                     std::size_t* len, std::uint32_t* seq,
                                     const char** call) noexcept;

// Parses one rtnetlink reply datagram (one or more nlmsghdr-framed messages) to an
// RTM_GETLINK request sent with sequence number seq; messages of other sequence
// numbers are skipped. Every length (message, ifinfomsg, each attribute, the nested
// IFLA_LINKINFO and IFLA_INFO_DATA, struct can_bittiming) is bounds-checked against the
// bytes actually given; the input needs no alignment. NLMSG_ERROR -ENODEV ->
// kNoSuchInterface, any other error -> kIoError. Linear in len, no heap.
[[nodiscard]] CanBitrateResult parse_can_link_reply(const void* data, std::size_t len,
                                                    std::uint32_t seq) noexcept;

// What start-up should do with a query result, given the bit rate the board expects.
enum class CanBitrateVerdict : std::uint8_t {
  kMatch,      // kOk and equal: go on
  kMismatch,   // kOk and different: refuse to start (a wrong bit rate disturbs the bus)
  kUnchecked,  // kVirtual, kNotSet, kMalformed, kIoError: warn once, go on
  kNotCan,     // kNotCan: refuse to start (bind would fail with a vaguer message)
  kNoDevice,   // kNoSuchInterface: leave it to SocketCanBus::open to report, as before
};
[[nodiscard]] CanBitrateVerdict judge_can_bitrate(const CanBitrateResult& r,
                                                  std::uint32_t expected_bps) noexcept;

}  // namespace usv::hal
