// The rtnetlink bit-rate query (can_bitrate.hpp). No SocketCAN header: <linux/can.h>
// stays in socketcan_bus.cpp alone; <linux/can/netlink.h> only describes the link
// attributes of CAN devices.
#include "usv/hal/can_bitrate.hpp"

// <net/if.h> before the <linux/...> headers: then linux/if.h (pulled in by rtnetlink.h)
// leaves out its copies of struct ifreq and the IFF_* flags.
#include <linux/can/netlink.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>
#include <net/if.h>
#include <net/if_arp.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace usv::hal {

namespace {

// Reads a T from unaligned bytes (a reply buffer of a test need not be aligned).
template <typename T>
T load(const unsigned char* p) noexcept {
  T v{};
  std::memcpy(&v, p, sizeof v);
  return v;
}

// Walks the rtattrs in [p, p + len). f(type, payload, payload_len) returns false to stop.
// Returns false (and sets *why) on an attribute whose length is out of bounds; trailing
// bytes shorter than an rtattr header are padding and ignored (the kernel pads to 4).
template <typename F>
bool for_each_attr(const unsigned char* p, std::size_t len, const char** why, F&& f) noexcept {
  std::size_t off = 0;
  while (len - off >= sizeof(rtattr)) {
    const rtattr a = load<rtattr>(p + off);
    if (a.rta_len < sizeof(rtattr) || a.rta_len > len - off) {
      *why = "attribute length out of bounds";
      return false;
    }
    const std::size_t payload = a.rta_len - RTA_LENGTH(0);
    if (!f(static_cast<unsigned>(a.rta_type & NLA_TYPE_MASK), p + off + RTA_LENGTH(0), payload)) {
      return true;
    }
    const std::size_t step = RTA_ALIGN(a.rta_len);
    if (step >= len - off) break;
    off += step;
  }
  return true;
}

bool is_virtual_kind(const char* kind) noexcept {
  return std::strcmp(kind, "vcan") == 0 || std::strcmp(kind, "vxcan") == 0;
}

// One RTM_NEWLINK message body (after the nlmsghdr) into r.
void parse_link(const unsigned char* p, std::size_t len, CanBitrateResult& r) noexcept {
  if (len < sizeof(ifinfomsg)) {
    r.status = CanBitrateStatus::kMalformed;
    r.detail = "RTM_NEWLINK shorter than struct ifinfomsg";
    return;
  }
  const ifinfomsg ifi = load<ifinfomsg>(p);
  r.ifi_type = ifi.ifi_type;
  r.up = (ifi.ifi_flags & IFF_UP) != 0;
  const std::size_t attrs_off = NLMSG_ALIGN(sizeof(ifinfomsg));
  const unsigned char* info = nullptr;  // IFLA_LINKINFO payload
  std::size_t info_len = 0;
  const char* why = "";
  bool ok =
      attrs_off > len || for_each_attr(p + attrs_off, len - attrs_off, &why,
                                       [&](unsigned type, const unsigned char* v, std::size_t n) {
                                         if (type == IFLA_LINKINFO) {
                                           info = v;
                                           info_len = n;
                                         }
                                         return true;
                                       });
  const unsigned char* data = nullptr;  // IFLA_INFO_DATA payload
  std::size_t data_len = 0;
  if (ok && info != nullptr) {
    ok = for_each_attr(info, info_len, &why,
                       [&](unsigned type, const unsigned char* v, std::size_t n) {
                         if (type == IFLA_INFO_KIND) {
                           // A string attribute; the kernel terminates it, but do not rely on it.
                           const std::size_t k = strnlen(reinterpret_cast<const char*>(v), n);
                           const std::size_t c = k < sizeof r.kind - 1 ? k : sizeof r.kind - 1;
                           std::memcpy(r.kind, v, c);
                           r.kind[c] = '\0';
                         } else if (type == IFLA_INFO_DATA) {
                           data = v;
                           data_len = n;
                         }
                         return true;
                       });
  }
  if (!ok) {
    r.status = CanBitrateStatus::kMalformed;
    r.detail = why;
    return;
  }
  if (ifi.ifi_type != ARPHRD_CAN) {
    r.status = CanBitrateStatus::kNotCan;
    return;
  }
  if (is_virtual_kind(r.kind)) {
    r.status = CanBitrateStatus::kVirtual;
    return;
  }
  r.status = CanBitrateStatus::kNotSet;
  // IFLA_INFO_DATA is per kind: only "can" (drivers/net/can/dev/netlink.c) carries
  // IFLA_CAN_* attributes. The kernel omits IFLA_CAN_BITTIMING while no bit rate is set.
  if (data == nullptr || std::strcmp(r.kind, "can") != 0) return;
  ok = for_each_attr(data, data_len, &why,
                     [&](unsigned type, const unsigned char* v, std::size_t n) {
                       if (type != IFLA_CAN_BITTIMING) return true;
                       if (n < sizeof(can_bittiming)) {
                         why = "IFLA_CAN_BITTIMING shorter than struct can_bittiming";
                         r.status = CanBitrateStatus::kMalformed;
                         return false;
                       }
                       const can_bittiming bt = load<can_bittiming>(v);
                       if (bt.bitrate != 0) {
                         r.status = CanBitrateStatus::kOk;
                         r.bitrate_bps = bt.bitrate;
                       }
                       return false;
                     });
  if (!ok || r.status == CanBitrateStatus::kMalformed) {
    r.status = CanBitrateStatus::kMalformed;
    r.bitrate_bps = 0;
    r.detail = why;
  }
}

}  // namespace

const char* to_string(CanBitrateStatus s) noexcept {
  switch (s) {
    case CanBitrateStatus::kOk:
      return "ok";
    case CanBitrateStatus::kVirtual:
      return "virtual / no bittiming";
    case CanBitrateStatus::kNotSet:
      return "no bit timing reported";
    case CanBitrateStatus::kNotCan:
      return "not a CAN interface";
    case CanBitrateStatus::kNoSuchInterface:
      return "no such interface";
    case CanBitrateStatus::kMalformed:
      return "malformed netlink reply";
    case CanBitrateStatus::kIoError:
      return "netlink error";
  }
  return "?";
}

CanBitrateResult parse_can_link_reply(const void* data, std::size_t len,
                                      std::uint32_t seq) noexcept {
  CanBitrateResult r;
  r.status = CanBitrateStatus::kMalformed;
  r.detail = "no RTM_NEWLINK answer in the reply";
  const auto* p = static_cast<const unsigned char*>(data);
  if (p == nullptr) len = 0;
  std::size_t off = 0;
  while (len - off >= sizeof(nlmsghdr)) {
    const nlmsghdr h = load<nlmsghdr>(p + off);
    if (h.nlmsg_len < sizeof(nlmsghdr) || h.nlmsg_len > len - off) {
      r = CanBitrateResult{};
      r.status = CanBitrateStatus::kMalformed;
      r.detail = "nlmsg_len out of bounds";
      return r;
    }
    const unsigned char* body = p + off + NLMSG_HDRLEN;
    const std::size_t body_len = h.nlmsg_len - NLMSG_HDRLEN;
    if (h.nlmsg_seq == seq) {
      if (h.nlmsg_type == NLMSG_ERROR) {
        if (body_len < sizeof(int)) {
          r.detail = "NLMSG_ERROR shorter than its error code";
          return r;
        }
        const int err = load<int>(body);
        if (err != 0) {  // 0 is an acknowledgement, not an answer
          r = CanBitrateResult{};
          r.error_number = -err;
          r.status =
              -err == ENODEV ? CanBitrateStatus::kNoSuchInterface : CanBitrateStatus::kIoError;
          r.detail = "RTM_GETLINK";
          return r;
        }
      } else if (h.nlmsg_type == RTM_NEWLINK) {
        r = CanBitrateResult{};
        parse_link(body, body_len, r);
        return r;
      } else if (h.nlmsg_type == NLMSG_DONE) {
        return r;
      }
    }
    const std::size_t step = NLMSG_ALIGN(h.nlmsg_len);
    if (step >= len - off) break;
    off += step;
  }
  return r;
}

int request_link_reply(const char* ifname, void* buf, std::size_t cap, std::size_t* len,
                       std::uint32_t* seq, const char** call) noexcept {
  const char* unused = "";
  if (call == nullptr) call = &unused;
  if (ifname == nullptr || std::strlen(ifname) == 0 || std::strlen(ifname) >= IFNAMSIZ ||
      buf == nullptr || len == nullptr || seq == nullptr) {
    *call = "interface name must be 1..15 characters";
    return EINVAL;
  }
  *len = 0;
  const int fd = socket(AF_NETLINK, SOCK_RAW | SOCK_CLOEXEC, NETLINK_ROUTE);
  if (fd < 0) {
    *call = "socket(AF_NETLINK)";
    return errno;
  }
  timeval tv{};
  tv.tv_sec = 1;
  (void)setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);

  struct Request {
    nlmsghdr h;
    ifinfomsg ifi;
    unsigned char attrs[RTA_SPACE(IFNAMSIZ)];
  } req{};
  const std::size_t name_len = std::strlen(ifname) + 1;
  *seq = 0x55534231u;  // any value: the reply echoes it
  req.h.nlmsg_len =
      static_cast<std::uint32_t>(NLMSG_LENGTH(sizeof(ifinfomsg)) + RTA_SPACE(name_len));
  req.h.nlmsg_type = RTM_GETLINK;
  req.h.nlmsg_flags = NLM_F_REQUEST;
  req.h.nlmsg_seq = *seq;
  req.ifi.ifi_family = AF_UNSPEC;
  rtattr name{};
  name.rta_len = static_cast<unsigned short>(RTA_LENGTH(name_len));
  name.rta_type = IFLA_IFNAME;
  std::memcpy(req.attrs, &name, sizeof name);
  std::memcpy(req.attrs + RTA_LENGTH(0), ifname, name_len);

  sockaddr_nl kernel{};
  kernel.nl_family = AF_NETLINK;
  int rc = 0;
  if (sendto(fd, &req, req.h.nlmsg_len, 0, reinterpret_cast<const sockaddr*>(&kernel),
             sizeof kernel) < 0) {
    rc = errno;
    *call = "sendto(RTM_GETLINK)";
  }
  while (rc == 0) {
    const ssize_t n = recv(fd, buf, cap, MSG_TRUNC);  // MSG_TRUNC: the real length
    if (n < 0) {
      if (errno == EINTR) continue;
      rc = errno;
      *call = rc == EAGAIN || rc == EWOULDBLOCK ? "recv: no answer from the kernel within 1 s"
                                                : "recv(RTM_NEWLINK)";
    } else if (static_cast<std::size_t>(n) > cap) {
      rc = EMSGSIZE;
      *call = "recv: reply larger than the buffer";
    } else {
      *len = static_cast<std::size_t>(n);
    }
    break;
  }
  ::close(fd);
  return rc;
}

CanBitrateResult query_can_bitrate(const char* ifname) noexcept {
  // Enough for any link message (a CAN link's reply is about 1.5 KiB with its stats).
  alignas(nlmsghdr) unsigned char buf[16384];
  std::size_t len = 0;
  std::uint32_t seq = 0;
  const char* call = "";
  const int rc = request_link_reply(ifname, buf, sizeof buf, &len, &seq, &call);
  if (rc != 0) {
    CanBitrateResult r;
    r.status = rc == EMSGSIZE ? CanBitrateStatus::kMalformed : CanBitrateStatus::kIoError;
    r.error_number = rc;
    r.detail = call;
    return r;
  }
  return parse_can_link_reply(buf, len, seq);
}

CanBitrateVerdict judge_can_bitrate(const CanBitrateResult& r,
                                    std::uint32_t expected_bps) noexcept {
  switch (r.status) {
    case CanBitrateStatus::kOk:
      return r.bitrate_bps == expected_bps ? CanBitrateVerdict::kMatch
                                           : CanBitrateVerdict::kMismatch;
    case CanBitrateStatus::kNotCan:
      return CanBitrateVerdict::kNotCan;
    case CanBitrateStatus::kNoSuchInterface:
      return CanBitrateVerdict::kNoDevice;
    case CanBitrateStatus::kVirtual:
    case CanBitrateStatus::kNotSet:
    case CanBitrateStatus::kMalformed:
    case CanBitrateStatus::kIoError:
      return CanBitrateVerdict::kUnchecked;
  }
  return CanBitrateVerdict::kUnchecked;
}

}  // namespace usv::hal
