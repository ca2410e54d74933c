// The only file that includes the Linux SocketCAN headers (docs/conventions.md). The
// rtnetlink bit-rate query it uses on recovery is in can_bitrate.cpp.
#include "usv/hal/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <linux/sock_diag.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "usv/hal/posix_clock.hpp"

namespace usv::hal {

static_assert(CanErrorClass::kController == CAN_ERR_CRTL);
static_assert(CanErrorClass::kBusOff == CAN_ERR_BUSOFF);
static_assert(CanErrorClass::kRestarted == CAN_ERR_RESTARTED);
static_assert(CanErrorClass::kCtrlRxOverflow == CAN_ERR_CRTL_RX_OVERFLOW);
static_assert(CanErrorClass::kCtrlTxOverflow == CAN_ERR_CRTL_TX_OVERFLOW);
static_assert(CanErrorClass::kCtrlRxPassive == CAN_ERR_CRTL_RX_PASSIVE);
static_assert(CanErrorClass::kCtrlTxPassive == CAN_ERR_CRTL_TX_PASSIVE);
static_assert(CanErrorClass::kCtrlActive == 0x40, "CAN_ERR_CRTL_ACTIVE (Linux >= 4.19)");
static_assert(sizeof(can_frame) == CAN_MTU);

namespace {

constexpr int kMaxErrorFramesPerCall = 64;

std::int64_t clock_ns(clockid_t id) noexcept {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

bool is_full_errno(int e) noexcept { return e == EAGAIN || e == EWOULDBLOCK || e == ENOBUFS; }
bool is_gone_errno(int e) noexcept { return e == ENODEV || e == ENXIO; }

// ifindex of name, or -errno (ENODEV: no such interface). One ioctl.
int query_ifindex(int fd, const char* name) noexcept {
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, name, strnlen(name, IFNAMSIZ - 1));  // ifr zeroed: terminated
  if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) return -errno;
  return ifr.ifr_ifindex;
}

// 1 if administratively up, 0 if down, -errno. One ioctl.
int query_up(int fd, const char* name) noexcept {
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, name, strnlen(name, IFNAMSIZ - 1));  // ifr zeroed: terminated
  if (ioctl(fd, SIOCGIFFLAGS, &ifr) < 0) return -errno;
  return (ifr.ifr_flags & IFF_UP) != 0 ? 1 : 0;
}

int set_int_option(int fd, int level, int name, int value) noexcept {
  return setsockopt(fd, level, name, &value, sizeof value) < 0 ? -errno : 0;
}

}  // namespace

SocketCanBus::~SocketCanBus() { close(); }

void SocketCanBus::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ifindex_ = 0;
  down_ = false;
  gone_ = false;
}

int SocketCanBus::apply_filters(int fd) const noexcept {
  can_filter kf[CanFilterSet::kCapacity]{};
  std::size_t n = 0;
  if (filters_.empty()) {
    // Accept every data frame, standard and extended; RTR frames (unused by NMEA 2000,
    // and CanFrame cannot carry the flag) never pass.
    kf[0].can_id = 0;
    kf[0].can_mask = CAN_RTR_FLAG;
    n = 1;
  } else {
    for (const CanFilter& f : filters_) {
      // The kernel cuts a standard filter's mask to 11 bits (can_rcv_list_find(), "SFF
      // only" filters), so one that cares about an id bit above bit 10 would accept
      // frames CanFilterSet::matches() refuses. Such a filter matches no standard frame:
      // leave it out. With every filter left out the kernel gets none and passes nothing,
      // as the set says.
      if (!f.extended && (f.id & f.mask & ~CanFrame::kStdIdMask) != 0) continue;
      // EFF and RTR always in the mask: the extended flag must match, RTR never passes.
      // CanFilterSet keeps id and mask to 29 bits, so no flag bit comes from the caller.
      kf[n].can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0u);
      kf[n].can_mask = f.mask | CAN_EFF_FLAG | CAN_RTR_FLAG;
      ++n;
    }
  }
  const auto bytes = static_cast<socklen_t>(n * sizeof(can_filter));
  return setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, kf, bytes) < 0 ? -errno : 0;
}

int SocketCanBus::open_socket(int ifindex) noexcept {
  const int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) return -errno;
  int rc = 0;
  if (opts_.rcvbuf_bytes > 0) rc = set_int_option(fd, SOL_SOCKET, SO_RCVBUF, opts_.rcvbuf_bytes);
  if (rc == 0 && opts_.sndbuf_bytes > 0) {
    rc = set_int_option(fd, SOL_SOCKET, SO_SNDBUF, opts_.sndbuf_bytes);
  }
  if (rc == 0) rc = set_int_option(fd, SOL_SOCKET, SO_TIMESTAMPNS, 1);
  if (rc == 0) rc = set_int_option(fd, SOL_SOCKET, SO_RXQ_OVFL, 1);
  if (rc == 0) {
    const can_err_mask_t err_mask = CAN_ERR_MASK;
    if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0) {
      rc = -errno;
    }
  }
  // Filters before bind, so no unfiltered frame is ever queued.
  if (rc == 0) rc = apply_filters(fd);
  if (rc == 0) {
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifindex;
    if (bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) rc = -errno;
  }
  if (rc != 0) {
    ::close(fd);
    return rc;
  }
  return fd;
}

SocketCanOpenResult SocketCanBus::open(const char* ifname, const SocketCanOptions& opts) noexcept {
  close();
  SocketCanOpenResult r;
  if (ifname == nullptr || std::strlen(ifname) == 0 || std::strlen(ifname) >= sizeof ifname_) {
    std::snprintf(message_, sizeof message_, "SocketCAN: interface name must be 1..15 chars");
    r.status = CanStatus::kInvalidArgument;
    r.error_number = EINVAL;
    r.message = message_;
    return r;
  }
  std::memset(ifname_, 0, sizeof ifname_);
  std::memcpy(ifname_, ifname, std::strlen(ifname));
  opts_ = opts;
  counters_.last_errno = 0;

  // A throw-away socket only to resolve the name: the real one is bound to the index.
  const int probe = socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (probe < 0) {
    r.error_number = errno;
    if (r.error_number == EAFNOSUPPORT) {
      std::snprintf(message_, sizeof message_,
                    "SocketCAN %s: this kernel has no SocketCAN: use scripts/vcan-run", ifname_);
    } else {
      std::snprintf(message_, sizeof message_, "SocketCAN %s: socket(PF_CAN): %s", ifname_,
                    std::strerror(r.error_number));
    }
    r.status = CanStatus::kIoError;
    r.message = message_;
    counters_.last_errno = r.error_number;
    return r;
  }
  const int idx = query_ifindex(probe, ifname_);
  ::close(probe);
  if (idx < 0) {
    r.error_number = -idx;
    std::snprintf(message_, sizeof message_, "SocketCAN %s: no such interface (%s)", ifname_,
                  std::strerror(r.error_number));
    r.status = r.error_number == ENODEV ? CanStatus::kDown : CanStatus::kIoError;
    r.message = message_;
    counters_.last_errno = r.error_number;
    return r;
  }
  const int fd = open_socket(idx);
  if (fd < 0) {
    r.error_number = -fd;
    std::snprintf(message_, sizeof message_, "SocketCAN %s: socket setup: %s", ifname_,
                  std::strerror(r.error_number));
    r.status = CanStatus::kIoError;
    r.message = message_;
    counters_.last_errno = r.error_number;
    return r;
  }
  fd_ = fd;
  ifindex_ = idx;
  controller_ = CanBusState::kErrorActive;
  kernel_drops_seen_ = 0;
  offset_valid_ = false;
  const int up = query_up(fd_, ifname_);
  if (up == 0) enter_down(ENETDOWN, false);
  std::snprintf(message_, sizeof message_, "SocketCAN %s: open (ifindex %d%s)", ifname_, idx,
                up == 0 ? ", down" : "");
  r.status = CanStatus::kOk;
  r.message = message_;
  return r;
}

CanBusState SocketCanBus::state() const noexcept {
  return down_ ? CanBusState::kDown : controller_;
}

void SocketCanBus::enter_down(int err, bool gone) noexcept {
  counters_.last_errno = err;
  if (gone) gone_ = true;
  if (!down_) {
    down_ = true;
    ++counters_.down_events;
  }
  // First probe at the very next call: an error can be stale (sk_err left from a
  // down/up cycle we did not watch), and then service resumes without delay.
  next_probe_us_ = 0;
}

bool SocketCanBus::try_recover() noexcept {
  const std::uint64_t now = posix_monotonic_now_us();
  if (now < next_probe_us_) return false;
  next_probe_us_ = now + opts_.recovery_retry_interval_us;
  const int idx = query_ifindex(fd_, ifname_);
  if (idx < 0) return false;  // still gone
  if (query_up(fd_, ifname_) != 1) return false;
  if (opts_.expected_bitrate_bps != 0) {
    // Up again, possibly reconfigured while down: the start-up check no longer holds.
    const CanBitrateResult b = query_can_bitrate(ifname_);
    if (judge_can_bitrate(b, opts_.expected_bitrate_bps) == CanBitrateVerdict::kMismatch) {
      ++bitrate_refusals_;
      refused_bitrate_bps_ = b.bitrate_bps;
      return false;
    }
  }
  if (gone_ || idx != ifindex_) {
    // Re-created interface: the old socket is unbound, and its filters were dropped.
    const int fd = open_socket(idx);
    if (fd < 0) {
      counters_.last_errno = -fd;
      return false;
    }
    ::close(fd_);
    fd_ = fd;
    ifindex_ = idx;
    gone_ = false;
    kernel_drops_seen_ = 0;
  }
  // The interface is verified up: an error the kernel left pending on the socket
  // (ENETDOWN from the down, or from a bind while down) is stale; clear it so the first
  // call after recovery does not fail on it.
  int stale = 0;
  socklen_t len = sizeof stale;
  (void)getsockopt(fd_, SOL_SOCKET, SO_ERROR, &stale, &len);
  down_ = false;
  controller_ = CanBusState::kErrorActive;
  ++counters_.recoveries;
  return true;
}

CanStatus SocketCanBus::raw_send(std::uint32_t can_id, std::uint8_t len,
                                 const std::uint8_t* data) noexcept {
  can_frame cf{};
  cf.can_id = can_id;
  cf.len = len;
  std::memcpy(cf.data, data, len);
  for (int attempt = 0; attempt < 2; ++attempt) {
    const ssize_t n = ::send(fd_, &cf, sizeof cf, MSG_DONTWAIT);
    if (n == static_cast<ssize_t>(sizeof cf)) {
      ++counters_.tx_frames;
      return CanStatus::kOk;
    }
    const int e = n < 0 ? errno : EIO;
    if (e == EINTR) continue;
    counters_.last_errno = e;
    if (is_full_errno(e)) {
      ++counters_.tx_dropped_full;
      return CanStatus::kWouldBlock;
    }
    ++counters_.tx_errors;
    if (e == ENETDOWN || is_gone_errno(e)) {
      enter_down(e, is_gone_errno(e));
      return CanStatus::kDown;
    }
    return CanStatus::kIoError;
  }
  ++counters_.tx_errors;
  return CanStatus::kIoError;
}

CanStatus SocketCanBus::send(const CanFrame& frame) noexcept {
  if (fd_ < 0) {
    ++counters_.tx_errors;
    return CanStatus::kIoError;
  }
  if (!frame_is_valid(frame)) {
    ++counters_.tx_errors;
    return CanStatus::kInvalidArgument;
  }
  if (down_ && !try_recover()) {
    ++counters_.tx_errors;
    return CanStatus::kDown;
  }
  if (controller_ == CanBusState::kBusOff) {
    ++counters_.tx_errors;
    return CanStatus::kBusOff;
  }
  const std::uint32_t id = frame.extended ? (frame.id | CAN_EFF_FLAG) : frame.id;
  return raw_send(id, frame.len, frame.data.data());
}

CanStatus SocketCanBus::inject_error_frame(std::uint32_t error_class,
                                           const std::uint8_t (&data)[8]) noexcept {
  if (fd_ < 0) {
    ++counters_.tx_errors;
    return CanStatus::kIoError;
  }
  if (down_ && !try_recover()) {
    ++counters_.tx_errors;
    return CanStatus::kDown;
  }
  return raw_send(CAN_ERR_FLAG | (error_class & CAN_ERR_MASK), CAN_ERR_DLC, data);
}

void SocketCanBus::account_kernel_drops(std::uint32_t cumulative) noexcept {
  // sk_drops only grows; a frame queued before an SO_MEMINFO read carries an older
  // (smaller) value, which must not count twice.
  const std::uint32_t delta = cumulative - kernel_drops_seen_;
  if (delta != 0 && delta < 0x80000000u) {
    counters_.rx_dropped_overflow += delta;
    kernel_drops_seen_ = cumulative;
  }
}

void SocketCanBus::refresh_kernel_drops() noexcept {
  std::uint32_t mem[SK_MEMINFO_VARS] = {};
  socklen_t len = sizeof mem;
  if (getsockopt(fd_, SOL_SOCKET, SO_MEMINFO, mem, &len) == 0 &&
      len >= static_cast<socklen_t>((SK_MEMINFO_DROPS + 1) * sizeof(std::uint32_t))) {
    account_kernel_drops(mem[SK_MEMINFO_DROPS]);
  }
}

void SocketCanBus::refresh_clock_offset(std::uint64_t now_us) noexcept {
  // The narrowest bracket bounds the error of the offset by half its width. A bracket
  // is wide only when the thread was preempted between the reads; up to 8 tries, done
  // at the first one under 2 us.
  std::int64_t best_width = -1;
  for (int i = 0; i < 8 && (best_width < 0 || best_width > 2000); ++i) {
    const std::int64_t m1 = clock_ns(CLOCK_MONOTONIC);
    const std::int64_t rt = clock_ns(CLOCK_REALTIME);
    const std::int64_t m2 = clock_ns(CLOCK_MONOTONIC);
    const std::int64_t width = m2 - m1;
    if (best_width < 0 || width < best_width) {
      best_width = width;
      realtime_minus_mono_ns_ = rt - (m1 + width / 2);
    }
  }
  offset_measured_us_ = now_us;
  offset_valid_ = true;
}

std::uint64_t SocketCanBus::to_monotonic_us(std::int64_t realtime_ns) noexcept {
  const std::uint64_t now = posix_monotonic_now_us();
  if (!offset_valid_ || now - offset_measured_us_ >= opts_.clock_offset_refresh_us) {
    refresh_clock_offset(now);
  }
  std::uint64_t t = now;
  if (realtime_ns > 0) {
    const std::int64_t mono_ns = realtime_ns - realtime_minus_mono_ns_;
    t = mono_ns > 0 ? static_cast<std::uint64_t>(mono_ns) / 1000u : 0;
  }
  if (t > now) t = now;
  if (t < last_timestamp_us_) t = last_timestamp_us_;
  last_timestamp_us_ = t;
  return t;
}

void SocketCanBus::handle_error_frame(std::uint32_t err_class, const std::uint8_t* data) noexcept {
  ++counters_.rx_error_frames;
  if ((err_class & CAN_ERR_BUSOFF) != 0 && controller_ != CanBusState::kBusOff) {
    controller_ = CanBusState::kBusOff;
    ++counters_.bus_off_events;
  }
  if ((err_class & CAN_ERR_CRTL) != 0) {
    const std::uint8_t d1 = data[1];
    if ((d1 & CAN_ERR_CRTL_RX_OVERFLOW) != 0) ++counters_.rx_dropped_overflow;
    if ((d1 & CAN_ERR_CRTL_TX_OVERFLOW) != 0) ++counters_.tx_dropped_full;
    if ((d1 & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0 &&
        controller_ == CanBusState::kErrorActive) {
      controller_ = CanBusState::kErrorPassive;
    }
    if ((d1 & CanErrorClass::kCtrlActive) != 0 && controller_ != CanBusState::kErrorActive) {
      controller_ = CanBusState::kErrorActive;
      ++counters_.recoveries;
    }
  }
  if ((err_class & CAN_ERR_RESTARTED) != 0 && controller_ != CanBusState::kErrorActive) {
    controller_ = CanBusState::kErrorActive;
    ++counters_.recoveries;
  }
}

CanStatus SocketCanBus::receive(CanFrame& frame) noexcept {
  if (fd_ < 0) return CanStatus::kIoError;
  if (down_ && !try_recover()) return CanStatus::kDown;
  for (int i = 0; i < kMaxErrorFramesPerCall; ++i) {
    can_frame cf{};
    iovec iov{&cf, sizeof cf};
    alignas(cmsghdr) unsigned char
        ctrl[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t)) + 64];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = ctrl;
    msg.msg_controllen = sizeof ctrl;
    const ssize_t n = recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      const int e = errno;
      if (e == EINTR) continue;
      if (e == EAGAIN || e == EWOULDBLOCK) {
        refresh_kernel_drops();
        return CanStatus::kWouldBlock;
      }
      if (e == ENETDOWN || is_gone_errno(e)) {
        enter_down(e, is_gone_errno(e));
        return CanStatus::kDown;
      }
      counters_.last_errno = e;
      return CanStatus::kIoError;
    }
    std::int64_t stamp_ns = 0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level != SOL_SOCKET) continue;
      if (c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec ts{};
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        stamp_ns = static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
      } else if (c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t drops = 0;
        std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
        account_kernel_drops(drops);
      }
    }
    if (n != static_cast<ssize_t>(sizeof cf) || (msg.msg_flags & MSG_TRUNC) != 0) {
      // Not a classic frame (CAN FD is not enabled on this socket): nothing to deliver.
      counters_.last_errno = EMSGSIZE;
      continue;
    }
    if ((cf.can_id & CAN_ERR_FLAG) != 0) {
      handle_error_frame(cf.can_id & CAN_ERR_MASK, cf.data);
      continue;
    }
    if ((cf.can_id & CAN_RTR_FLAG) != 0) continue;  // excluded by every kernel filter
    frame.extended = (cf.can_id & CAN_EFF_FLAG) != 0;
    frame.id = cf.can_id & (frame.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    frame.len = cf.len > CAN_MAX_DLEN ? static_cast<std::uint8_t>(CAN_MAX_DLEN) : cf.len;
    frame.data = {};
    std::memcpy(frame.data.data(), cf.data, frame.len);
    frame.timestamp_us = to_monotonic_us(stamp_ns);
    ++counters_.rx_frames;
    if (controller_ == CanBusState::kBusOff) {
      controller_ = CanBusState::kErrorActive;  // a controller that receives is on the bus
      ++counters_.recoveries;
    }
    return CanStatus::kOk;
  }
  return CanStatus::kWouldBlock;  // only controller reports so far; call again
}

CanStatus SocketCanBus::wait_readable(std::uint32_t timeout_us) noexcept {
  if (fd_ < 0) return CanStatus::kIoError;
  const std::uint64_t deadline = posix_monotonic_now_us() + timeout_us;
  for (;;) {
    std::uint64_t now = posix_monotonic_now_us();
    if (down_ && !try_recover()) {
      // Wait for the link (not for frames) until the next probe or the deadline.
      if (now >= deadline) return CanStatus::kDown;
      const std::uint64_t until = next_probe_us_ < deadline ? next_probe_us_ : deadline;
      PosixMonotonicClock().sleep_until_us(until);
      if (posix_monotonic_now_us() >= deadline && !try_recover()) return CanStatus::kDown;
      continue;
    }
    now = posix_monotonic_now_us();
    const std::uint64_t left_us = deadline > now ? deadline - now : 0;
    const int ms = static_cast<int>((left_us + 999u) / 1000u);
    pollfd p{fd_, POLLIN, 0};
    const int r = poll(&p, 1, ms);
    if (r < 0) {
      if (errno == EINTR) continue;
      counters_.last_errno = errno;
      return CanStatus::kIoError;
    }
    if (r == 0) {
      if (posix_monotonic_now_us() < deadline) continue;  // poll rounds to whole ms
      return CanStatus::kTimeout;
    }
    if ((p.revents & POLLNVAL) != 0) return CanStatus::kIoError;
    if ((p.revents & POLLERR) != 0) {
      int err = 0;
      socklen_t len = sizeof err;
      if (getsockopt(fd_, SOL_SOCKET, SO_ERROR, &err, &len) == 0 && err != 0) {
        if (err == ENETDOWN || is_gone_errno(err)) {
          enter_down(err, is_gone_errno(err));
          return CanStatus::kDown;
        }
        counters_.last_errno = err;
        return CanStatus::kIoError;
      }
    }
    if ((p.revents & POLLIN) != 0) return CanStatus::kOk;
  }
}

CanStatus SocketCanBus::set_filters(const CanFilter* filters, std::size_t count) noexcept {
  const CanFilterSetStatus s = filters_.assign(filters, count);
  if (s != CanFilterSetStatus::kOk) return to_can_status(s);
  if (fd_ < 0) return CanStatus::kOk;  // applied at open
  const int rc = apply_filters(fd_);
  if (rc != 0) {
    counters_.last_errno = -rc;
    return CanStatus::kIoError;
  }
  return CanStatus::kOk;
}

}  // namespace usv::hal
