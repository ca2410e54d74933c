// usv-can-bitrate-probe IFACE [EXPECTED_STATUS [EXPECTED_BPS]] [--dump]
// Prints what query_can_bitrate() reads from the kernel for IFACE (status, bit rate, up,
// link type, kind); with --dump also the raw RTM_NEWLINK reply in hex (how the captured
// fixtures of can_bitrate_test.cpp were taken). With EXPECTED_STATUS (ok, virtual,
// not-set, not-can, no-such-interface) and EXPECTED_BPS it checks them and exits 1 on a
// difference. Used for the real-controller check (QEMU's emulated Kvaser PCI board, or
// the boat's can0); the CI vcan tests are in can_bitrate_vcan_test.cpp.
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "usv/hal/can_bitrate.hpp"

namespace {

const char* short_name(usv::hal::CanBitrateStatus s) {
  using S = usv::hal::CanBitrateStatus;
  switch (s) {
    case S::kOk:
      return "ok";
    case S::kVirtual:
      return "virtual";
    case S::kNotSet:
      return "not-set";
    case S::kNotCan:
      return "not-can";
    case S::kNoSuchInterface:
      return "no-such-interface";
    case S::kMalformed:
      return "malformed";
    case S::kIoError:
      return "io-error";
  }
  return "?";
}

}  // namespace

int main(int argc, char** argv) {
  using namespace usv::hal;
  const char* iface = nullptr;
  const char* want_status = nullptr;
  const char* want_bps = nullptr;
  bool dump = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--dump") == 0) {
      dump = true;
    } else if (iface == nullptr) {
      iface = argv[i];
    } else if (want_status == nullptr) {
      want_status = argv[i];
    } else {
      want_bps = argv[i];
    }
  }
  if (iface == nullptr) {
    std::fprintf(stderr, "usage: %s IFACE [EXPECTED_STATUS [EXPECTED_BPS]] [--dump]\n", argv[0]);
    return 2;
  }
  const CanBitrateResult r = query_can_bitrate(iface);
  std::printf("%s: %s (%s) bitrate=%u up=%d ifi_type=%d kind=\"%s\" errno=%d detail=\"%s\"\n",
              iface, short_name(r.status), to_string(r.status),
              static_cast<unsigned>(r.bitrate_bps), r.up ? 1 : 0, r.ifi_type, r.kind,
              r.error_number, r.detail);
  if (dump) {
    static unsigned char buf[16384];
    std::size_t len = 0;
    std::uint32_t seq = 0;
    const char* call = "";
    const int rc = request_link_reply(iface, buf, sizeof buf, &len, &seq, &call);
    std::printf("USV-BITRATE-DUMP rc=%d seq=%u len=%zu\n", rc, seq, len);
    for (std::size_t i = 0; i < len; ++i) std::printf("%02x%s", buf[i], i % 32 == 31 ? "\n" : "");
    std::printf("\n");
  }
  int fails = 0;
  if (want_status != nullptr && std::strcmp(want_status, short_name(r.status)) != 0) {
    std::printf("FAIL: status %s, expected %s\n", short_name(r.status), want_status);
    ++fails;
  }
  if (want_bps != nullptr && std::strtoul(want_bps, nullptr, 10) != r.bitrate_bps) {
    std::printf("FAIL: bitrate %u, expected %s\n", static_cast<unsigned>(r.bitrate_bps), want_bps);
    ++fails;
  }
  return fails == 0 ? 0 : 1;
}
