// SocketCAN open errors on whatever kernel runs the unit tests (label unit). On a
// kernel without CAN (these CI machines) the message must point at scripts/vcan-run.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "usv/hal/socketcan_bus.hpp"

namespace usv::hal {
namespace {

constexpr int kPfCan = 29;  // PF_CAN; the test does not include <linux/can.h>

bool kernel_has_socketcan() {
  const int fd = socket(kPfCan, SOCK_RAW, 1 /* CAN_RAW */);
  if (fd >= 0) {
    close(fd);
    return true;
  }
  return errno != EAFNOSUPPORT;
}

TEST(SocketCanOpen, ExplainsAMissingSocketCanOrAMissingInterface) {
  SocketCanBus bus;
  const SocketCanOpenResult r = bus.open("usvnosuch0");
  EXPECT_FALSE(bus.is_open());
  EXPECT_NE(r.status, CanStatus::kOk);
  if (!kernel_has_socketcan()) {
    EXPECT_EQ(r.error_number, EAFNOSUPPORT);
    EXPECT_EQ(r.status, CanStatus::kIoError);
    EXPECT_NE(std::string(r.message).find("no SocketCAN: use scripts/vcan-run"), std::string::npos)
        << r.message;
  } else {
    EXPECT_EQ(r.error_number, ENODEV);
    EXPECT_EQ(r.status, CanStatus::kDown);
    EXPECT_NE(std::string(r.message).find("usvnosuch0"), std::string::npos) << r.message;
  }
  EXPECT_EQ(bus.counters().last_errno, r.error_number);
}

TEST(SocketCanOpen, RejectsBadNames) {
  SocketCanBus bus;
  EXPECT_EQ(bus.open("").status, CanStatus::kInvalidArgument);
  EXPECT_EQ(bus.open("a-name-of-16-chr").status, CanStatus::kInvalidArgument);
  EXPECT_EQ(bus.open(nullptr).status, CanStatus::kInvalidArgument);
}

TEST(SocketCanOpen, AClosedBusRefusesEverythingWithoutCrashing) {
  SocketCanBus bus;
  CanFrame f;
  f.len = 1;
  EXPECT_EQ(bus.send(f), CanStatus::kIoError);
  EXPECT_EQ(bus.receive(f), CanStatus::kIoError);
  EXPECT_EQ(bus.wait_readable(1000), CanStatus::kIoError);
  const std::uint8_t data[8] = {};
  EXPECT_EQ(bus.inject_error_frame(CanErrorClass::kBusOff, data), CanStatus::kIoError);
  EXPECT_EQ(bus.counters().tx_errors, 2u);
  EXPECT_EQ(bus.counters().tx_frames, 0u);
  // Filters given before open are kept (and validated now).
  const CanFilter ok{0x100u, 0x7FFu, false};
  EXPECT_EQ(bus.set_filters(&ok, 1), CanStatus::kOk);
  const CanFilter bad{0x100u, 0xFFFFFFFFu, false};
  EXPECT_EQ(bus.set_filters(&bad, 1), CanStatus::kInvalidArgument);
}

}  // namespace
}  // namespace usv::hal
