// usv-autopilot --scan: the claims collected (one entry per NAME, newest address, a
// cannot-claim shown without address, other frames ignored, a malformed claim counted);
// over a loopback bus with simulated devices that answer (or do not): the request for the
// claims from the null address, the scan's own claim of a free address with the 250 ms
// hold-off and a move when a lower NAME contests it, the requests for 126996 / 126998 to
// each device, their fast-packet answers assembled, a NACK and a silent device shown as
// such, not waited on for ever; and the report (every device with its NAME and fields,
// the roles that trust it and how, its product line, the trusted sources nobody answered
// for). The real recordings' 126996 / 126998 against canboat: bus_scan_real_test.cpp.
#include "usv/fw/bus_scan.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "ais_frames.hpp"
#include "capture_logger.hpp"
#include "harness.hpp"
#include "scan_devices.hpp"
#include "usv/hal/loopback_bus.hpp"
#include "usv/hal/manual_clock.hpp"
#include "usv/n2k/can_id.hpp"
#include "usv/n2k/fast_packet.hpp"
#include "usv/n2k/messages.hpp"

namespace usv::fw::test {
namespace {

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

// --- simulated devices on the far side of a loopback bus ------------------------------

enum class Behaviour : std::uint8_t {
  kAnswers,          // claim on request, 126996 and 126998 on request
  kNoConfig,         // as kAnswers, but 126998 refused with a NACK
  kSilent,           // claims on request, answers nothing else (a dead or busy device)
  kLateContender,    // answers no request for claims; claims its address (a lower NAME)
                     // when it sees another NAME claim it, then answers like kAnswers
  kAsksUsForProduct  // as kAnswers, and asks the scan for its 126996 when asked for its own
};

struct SimDevice {
  n2k::AddressClaim claim;
  std::uint8_t address;
  Behaviour behaviour;
  const char* model;
  const char* software;
  bool contested = false;
  bool asked_us = false;
};

n2k::ProductInformation product_of(const SimDevice& d) {
  n2k::ProductInformation p;
  p.nmea2000_version = 2.1;
  p.product_code = static_cast<std::uint16_t>(1000 + d.address);
  n2k::set_product_string(p.model_id, d.model);
  n2k::set_product_string(p.software_version, d.software);
  n2k::set_product_string(p.model_version, "rev B");
  char serial[16];
  std::snprintf(serial, sizeof serial, "SN%05u", d.address);
  n2k::set_product_string(p.serial_code, serial);
  p.certification_level = 1;
  p.load_equivalency = 2;
  return p;
}

// Every frame the devices received, with the network's time.
struct Heard {
  hal::CanFrame f;
  n2k::CanId id;
};

// The devices: each call of pump() reads what reached their node and answers at once.
class Devices {
 public:
  Devices(hal::LoopbackBus& bus, std::vector<SimDevice> devs) : bus_(bus), devs_(std::move(devs)) {}

  void pump() {
    hal::CanFrame f;
    while (bus_.receive(f) == hal::CanStatus::kOk) {
      heard.push_back({f, n2k::parse_id(f.id)});
      handle(f);
    }
  }
  std::vector<Heard> heard;
  std::vector<SimDevice>& devices() { return devs_; }

 private:
  void send(const hal::CanFrame& f) { ASSERT_EQ(bus_.send(f), hal::CanStatus::kOk); }
  void send_claim(const SimDevice& d) {
    hal::CanFrame f;
    ASSERT_EQ(n2k::encode(d.claim, d.address, n2k::kGlobalAddress, f), n2k::EncodeStatus::kOk);
    send(f);
  }
  void send_fast(n2k::Pgn pgn, std::uint8_t source, const std::uint8_t* payload, std::size_t len) {
    std::array<hal::CanFrame, n2k::kFastPacketMaxFrames> frames{};
    std::size_t n = 0;
    ASSERT_EQ(n2k::split_fast_packet(pgn, 6, source, n2k::kGlobalAddress, seq_++, payload, len,
                                     frames.data(), frames.size(), n),
              n2k::EncodeStatus::kOk);
    for (std::size_t i = 0; i < n; ++i) send(frames[i]);
  }
  void answer(SimDevice& d, n2k::Pgn pgn, std::uint8_t requester) {
    if (d.behaviour == Behaviour::kSilent) return;
    if (d.behaviour == Behaviour::kAsksUsForProduct && !d.asked_us) {
      d.asked_us = true;  // asked by the scan: asks it back, as a chartplotter would
      n2k::IsoRequest r;
      r.requested_pgn = n2k::pgn::kProductInformation;
      hal::CanFrame q;
      ASSERT_EQ(n2k::encode(r, d.address, requester, q), n2k::EncodeStatus::kOk);
      send(q);
    }
    if (pgn == n2k::pgn::kProductInformation) {
      std::array<std::uint8_t, n2k::kProductInformationLen> p{};
      ASSERT_EQ(n2k::encode_payload(product_of(d), p), n2k::EncodeStatus::kOk);
      send_fast(pgn, d.address, p.data(), p.size());
    } else if (pgn == n2k::pgn::kConfigurationInformation) {
      if (d.behaviour == Behaviour::kNoConfig) {
        n2k::IsoAcknowledgement a;
        a.control = n2k::IsoControl::kNack;
        a.pgn = pgn;
        hal::CanFrame f;
        ASSERT_EQ(n2k::encode(a, d.address, requester, f), n2k::EncodeStatus::kOk);
        send(f);
        return;
      }
      n2k::ConfigurationInformation c;
      c.installation_description_1 = "mast foot";
      c.installation_description_2 = "";
      c.manufacturer_information = d.model;
      std::array<std::uint8_t, 223> buf{};
      std::size_t len = 0;
      ASSERT_EQ(n2k::encode_payload(c, buf.data(), buf.size(), len), n2k::EncodeStatus::kOk);
      send_fast(pgn, d.address, buf.data(), len);
    }
  }
  void handle(const hal::CanFrame& f) {
    const n2k::CanId id = n2k::parse_id(f.id);
    n2k::DecodeDiagnostics diag;
    if (id.pgn == n2k::pgn::kIsoRequest) {
      n2k::IsoRequest r;
      ASSERT_EQ(n2k::decode(f, r, diag), n2k::DecodeStatus::kOk);
      for (SimDevice& d : devs_) {
        if (id.destination != n2k::kGlobalAddress && id.destination != d.address) continue;
        if (r.requested_pgn == n2k::pgn::kIsoAddressClaim) {
          if (d.behaviour != Behaviour::kLateContender || d.contested) send_claim(d);
        } else if (id.destination == d.address) {
          answer(d, r.requested_pgn, id.source);
        }
      }
    } else if (id.pgn == n2k::pgn::kIsoAddressClaim) {
      n2k::AddressClaim c;
      ASSERT_EQ(n2k::decode(f, c, diag), n2k::DecodeStatus::kOk);
      for (SimDevice& d : devs_) {
        if (d.behaviour == Behaviour::kLateContender && !d.contested && id.source == d.address) {
          d.contested = true;  // ours by a lower NAME: claim it (the other has to move)
          send_claim(d);
        }
      }
    }
  }

  hal::LoopbackBus& bus_;
  std::vector<SimDevice> devs_;
  std::uint8_t seq_ = 0;
};

// The scan's bus: the scanner's node, with the devices answering whenever the scan looks.
class PumpedBus final : public hal::CanBus {
 public:
  PumpedBus(hal::LoopbackBus& inner, Devices& devices) : inner_(inner), devices_(devices) {}
  hal::CanStatus send(const hal::CanFrame& f) noexcept override { return inner_.send(f); }
  hal::CanStatus receive(hal::CanFrame& f) noexcept override {
    devices_.pump();
    return inner_.receive(f);
  }
  hal::CanStatus wait_readable(std::uint32_t timeout_us) noexcept override {
    devices_.pump();
    return inner_.wait_readable(timeout_us);
  }
  hal::CanStatus set_filters(const hal::CanFilter* filters, std::size_t n) noexcept override {
    return inner_.set_filters(filters, n);
  }
  [[nodiscard]] hal::CanBusState state() const noexcept override { return inner_.state(); }
  [[nodiscard]] const hal::CanCounters& counters() const noexcept override {
    return inner_.counters();
  }

 private:
  hal::LoopbackBus& inner_;
  Devices& devices_;
};

n2k::AddressClaim named(std::uint32_t unique, std::uint8_t function, std::uint8_t cls,
                        std::uint16_t mfr = 1857) {
  n2k::AddressClaim c = device(unique, function, cls);
  c.manufacturer_code = mfr;
  return c;
}

struct ScanRig {
  hal::ManualClock clock{1000000};
  hal::LoopbackNetwork net{clock};
  hal::LoopbackBus scanner{net, 256}, others{net, 256};
  BoardConfig board;
  MissionConfig mission;
  std::unique_ptr<Devices> devices;
  std::unique_ptr<PumpedBus> bus;
  std::unique_ptr<BusScan> scan = std::make_unique<BusScan>();
  std::unique_ptr<ScanSession> session;

  explicit ScanRig(std::vector<SimDevice> devs) {
    load_configs(board, mission);  // host-sim: heading/rate 10, position/cog 20, rudder 30 ...
    devices = std::make_unique<Devices>(others, std::move(devs));
    bus = std::make_unique<PumpedBus>(scanner, *devices);
    session = std::make_unique<ScanSession>(*scan, ScanSession::scan_name(board.iso_name),
                                            board.preferred_address);
  }
  // The frames the scan sent, in order: all the devices' node heard (a node does not
  // hear its own frames).
  const std::vector<Heard>& from_scan() const { return devices->heard; }
};

std::string hex_name(const n2k::AddressClaim& c) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(n2k::name_of(c)));
  return b;
}

// The whole scan over a loopback bus with six devices: the board's preferred address is
// taken (the scan claims the next), a lower NAME that did not answer the request contests
// that one (the scan moves once more, and is silent 250 ms after each claim), one device
// never answers and one refuses 126998. Every answering device's 126996 is in the report,
// the silent one is "no answer" after two requests, and the scan ends when all are settled.
TEST(BusScan, ClaimsAnAddressAndAsksEveryDeviceForItsProduct) {
  BoardConfig probe;
  MissionConfig unused;
  load_configs(probe, unused);
  const std::uint8_t p = probe.preferred_address;  // 35 in host-sim
  ScanRig r({
      {named(1, 140, 60), 10, Behaviour::kAnswers, "Precision-9 Compass", "2.0.4-3"},
      {named(2, 145, 60), 20, Behaviour::kNoConfig, "ZG100 Antenna", "1.1"},
      {named(3, 130, 25), p, Behaviour::kAsksUsForProduct, "Zeus3 9 MFD", "22.2.66"},
      // Class 0, function 0: lower than any NAME the scan can have.
      {named(4, 0, 0, 1), static_cast<std::uint8_t>(p + 1), Behaviour::kLateContender, "Late Box",
       "0.9"},
      {named(5, 155, 40), 33, Behaviour::kSilent, "Rudder", "-"},
      {named(6, 150, 40), 16, Behaviour::kAnswers, "H5000 Sail Pilot", "1100 120508"},
  });
  const std::uint64_t t0 = r.clock.now_us();
  const std::uint64_t listen_us = 3000000;
  ASSERT_EQ(run_scan(*r.bus, r.clock, listen_us, *r.session), hal::CanStatus::kOk);
  const std::uint64_t took = r.clock.now_us() - t0;
  EXPECT_GE(took, listen_us);
  // The silent device: two requests of 1.25 s after the claims' delay and the hold-off.
  EXPECT_LT(took, listen_us + 2 * kQueryTimeoutUs + 1000000u) << took;
  EXPECT_TRUE(r.session->queries_done());

  const std::vector<Heard>& sent = r.from_scan();
  ASSERT_GE(sent.size(), 4u);
  // First the request for the claims, from the null address, global.
  EXPECT_EQ(sent[0].id.pgn, n2k::pgn::kIsoRequest);
  EXPECT_EQ(sent[0].id.source, n2k::kNullAddress);
  EXPECT_EQ(sent[0].id.destination, n2k::kGlobalAddress);
  const std::uint64_t scan_name = ScanSession::scan_name(r.board.iso_name);
  // Then our claims: p + 1 (p is taken), contested by the lower NAME there, then p + 2.
  std::vector<const Heard*> claims;
  for (const Heard& h : sent) {
    if (h.id.pgn == n2k::pgn::kIsoAddressClaim) claims.push_back(&h);
  }
  ASSERT_EQ(claims.size(), 2u);
  EXPECT_EQ(claims[0]->id.source, p + 1);
  EXPECT_EQ(claims[1]->id.source, p + 2);
  n2k::AddressClaim ours;
  n2k::DecodeDiagnostics diag;
  ASSERT_EQ(n2k::decode(claims[1]->f, ours, diag), n2k::DecodeStatus::kOk);
  EXPECT_EQ(n2k::name_of(ours), scan_name);
  EXPECT_EQ(ours.device_class, 10);      // System tools
  EXPECT_EQ(ours.device_function, 130);  // Diagnostic
  EXPECT_TRUE(ours.arbitrary_address_capable);
  EXPECT_EQ(ours.unique_number, r.board.iso_name.unique_number);
  EXPECT_GE(claims[0]->f.timestamp_us - t0, kScanClaimDelayUs);
  // Nothing but claims from the address we lost, and nothing else within 250 ms of the
  // claim that holds.
  int product_requests = 0, config_requests = 0, nacks = 0;
  std::vector<int> asked(256, 0);
  for (const Heard& h : sent) {
    if (h.id.pgn == n2k::pgn::kIsoAddressClaim) continue;
    if (&h == &sent[0]) continue;
    EXPECT_EQ(h.id.source, p + 2) << h.id.pgn;
    EXPECT_GE(h.f.timestamp_us, claims[1]->f.timestamp_us + kClaimHoldOffUs) << h.id.pgn;
    if (h.id.pgn == n2k::pgn::kIsoRequest) {
      n2k::IsoRequest q;
      ASSERT_EQ(n2k::decode(h.f, q, diag), n2k::DecodeStatus::kOk);
      if (q.requested_pgn == n2k::pgn::kProductInformation) {
        ++product_requests;
        ++asked[h.id.destination];
      }
      if (q.requested_pgn == n2k::pgn::kConfigurationInformation) ++config_requests;
    }
    if (h.id.pgn == n2k::pgn::kIsoAcknowledgement) {
      ++nacks;
      EXPECT_EQ(h.id.destination, p);  // the display that asked us
    }
  }
  EXPECT_EQ(nacks, 1);
  // One request each for the five that answer, two for the silent one; 126998 to the
  // five that answered 126996 (the one that refuses it included), never to the silent one.
  EXPECT_EQ(product_requests, 5 + 2);
  EXPECT_EQ(asked[33], 2);
  EXPECT_EQ(asked[10], 1);
  EXPECT_EQ(config_requests, 5);
  EXPECT_EQ(r.session->requests_sent(), 12u);
  EXPECT_EQ(r.session->queue_overflows(), 0u);

  // What the scan learnt.
  const BusScan& s = *r.scan;
  EXPECT_EQ(s.info(10).product_state, QueryState::kAnswered);
  EXPECT_STREQ(s.info(10).product.model_id.data(), "Precision-9 Compass");
  EXPECT_STREQ(s.info(10).product.software_version.data(), "2.0.4-3");
  EXPECT_EQ(s.info(10).config_state, QueryState::kAnswered);
  EXPECT_STREQ(s.info(10).config.installation_1.data(), "mast foot");
  EXPECT_STREQ(s.info(10).config.manufacturer.data(), "Precision-9 Compass");
  EXPECT_EQ(s.info(20).config_state, QueryState::kNotProvided);
  EXPECT_EQ(s.info(33).product_state, QueryState::kNoAnswer);
  EXPECT_EQ(s.info(33).config_state, QueryState::kSkipped);
  EXPECT_EQ(s.info(p + 1).product_state, QueryState::kAnswered);  // the contender
  EXPECT_STREQ(s.info(p + 1).product.model_id.data(), "Late Box");

  r.scan->sort();
  Lines out;
  const std::size_t missing = report_scan(*r.scan, r.board, out, r.session.get());
  for (const auto& l : out.lines) std::printf("  | %s\n", l.c_str());  // what a user sees
  // Each device line is followed by its product line, with the values it sent.
  for (const SimDevice& d : r.devices->devices()) {
    std::size_t at = out.lines.size();
    for (std::size_t i = 0; i < out.lines.size(); ++i) {
      if (out.lines[i].find(hex_name(d.claim)) != std::string::npos) at = i;
    }
    ASSERT_LT(at + 1, out.lines.size()) << d.model;
    const std::string& product = out.lines[at + 1];
    if (d.behaviour == Behaviour::kSilent) {
      EXPECT_NE(product.find("product: no answer (2 request(s)"), std::string::npos) << product;
      continue;
    }
    const n2k::ProductInformation pi = product_of(d);
    EXPECT_NE(
        product.find(std::string("product: model \"") + d.model + "\" software \"" + d.software +
                     "\" model-version \"rev B\" serial \"" + pi.serial_code.data() +
                     "\" level B load 2 (100 mA) nmea2000 2.100 code " +
                     std::to_string(1000 + d.address)),
        std::string::npos)
        << product;
    if (d.behaviour == Behaviour::kNoConfig) {
      EXPECT_NE(product.find("; configuration: not provided (NACK)"), std::string::npos) << product;
    } else {
      ASSERT_LT(at + 2, out.lines.size());
      EXPECT_NE(out.lines[at + 2].find(std::string("configuration: installation \"mast foot\" \"\" "
                                                   "manufacturer \"") +
                                       d.model + "\""),
                std::string::npos)
          << out.lines[at + 2];
    }
  }
  EXPECT_EQ(out.count("product information: 5 of 6 device(s) answered, 1 no answer, 0 not "
                      "provided; asked from address " +
                      std::to_string(p + 2)),
            1);
  EXPECT_EQ(out.count("6 device(s) answered;"), 1);
  // Trusted by the host-sim board and absent here: 30 (rudder), 40, 50, 60.
  EXPECT_EQ(missing, 4u);
  EXPECT_EQ(out.count("not seen: sources.rudder address 30"), 1);
}

// A bus where nobody answers anything: the scan still claims, ends at its listening time
// (nobody to ask), and says so.
TEST(BusScan, EmptyBusEndsOnTime) {
  ScanRig r({});
  const std::uint64_t t0 = r.clock.now_us();
  ASSERT_EQ(run_scan(*r.bus, r.clock, 2000000, *r.session), hal::CanStatus::kOk);
  EXPECT_LT(r.clock.now_us() - t0, 2000000u + 20000u);
  EXPECT_EQ(r.session->claimer().state(), ClaimState::kClaimed);
  EXPECT_EQ(r.session->claimer().address(), r.board.preferred_address);
  Lines out;
  (void)report_scan(*r.scan, r.board, out, r.session.get());
  EXPECT_EQ(out.count("no device answered"), 1);
  EXPECT_EQ(out.count("product information: 0 of 0 device(s) answered"), 1);
}

// The bound: a scan whose queries have not settled by the end of its listening time goes
// on at most max_extra_us longer (here the silent device's first request is still open).
TEST(BusScan, NeverWaitsLongerThanItsBound) {
  ScanRig r({{named(5, 155, 40), 33, Behaviour::kSilent, "Rudder", "-"}});
  const std::uint64_t t0 = r.clock.now_us();
  ASSERT_EQ(run_scan(*r.bus, r.clock, 1000000, *r.session, 500000), hal::CanStatus::kOk);
  const std::uint64_t took = r.clock.now_us() - t0;
  EXPECT_GE(took, 1500000u);
  EXPECT_LT(took, 1500000u + 20000u);
  EXPECT_FALSE(r.session->queries_done());  // cut short: its requests not timed out
  Lines out;
  r.scan->sort();
  (void)report_scan(*r.scan, r.board, out, r.session.get());
  EXPECT_EQ(out.count("product: asked") + out.count("product: not asked (the scan ended first)"),
            1);
}

// The scan's session, frame by frame: before its claim it sends only the request from
// 254 and answers no request; it claims an address nobody was seen at, answers a global
// request for claims from there, and asks a device only once the hold-off is over.
TEST(BusScan, SessionAnswersRequestsForItsClaimOnlyOnceItClaimed) {
  auto scan = std::make_unique<BusScan>();
  BoardConfig b;
  ScanSession s(*scan, ScanSession::scan_name(b.iso_name), 40);
  std::array<hal::CanFrame, 8> out{};
  s.start(0);
  ASSERT_EQ(s.take(out.data(), out.size()), 1u);
  n2k::IsoRequest q;
  q.requested_pgn = n2k::pgn::kIsoAddressClaim;
  hal::CanFrame req;
  ASSERT_EQ(n2k::encode(q, 10, n2k::kGlobalAddress, req), n2k::EncodeStatus::kOk);
  s.on_frame(req, 1000);
  s.poll(1000);
  EXPECT_EQ(s.take(out.data(), out.size()), 0u);          // no address yet: nothing to answer with
  s.on_frame(claim_frame(device(9, 140, 60), 40), 2000);  // 40 taken meanwhile
  s.poll(kScanClaimDelayUs);
  ASSERT_EQ(s.take(out.data(), out.size()), 1u);
  EXPECT_EQ(n2k::parse_id(out[0].id).pgn, n2k::pgn::kIsoAddressClaim);
  EXPECT_EQ(n2k::parse_id(out[0].id).source, 41);
  s.on_frame(req, kScanClaimDelayUs + 1000);
  ASSERT_EQ(s.take(out.data(), out.size()), 1u);
  EXPECT_EQ(n2k::parse_id(out[0].id).source, 41);
  // The compass at 40 is asked only after the hold-off.
  s.poll(kScanClaimDelayUs + kClaimHoldOffUs - 1);
  EXPECT_EQ(s.take(out.data(), out.size()), 0u);
  s.poll(kScanClaimDelayUs + kClaimHoldOffUs);
  ASSERT_EQ(s.take(out.data(), out.size()), 1u);
  const n2k::CanId id = n2k::parse_id(out[0].id);
  EXPECT_EQ(id.pgn, n2k::pgn::kIsoRequest);
  EXPECT_EQ(id.source, 41);
  EXPECT_EQ(id.destination, 40);
  n2k::DecodeDiagnostics d;
  ASSERT_EQ(n2k::decode(out[0], q, d), n2k::DecodeStatus::kOk);
  EXPECT_EQ(q.requested_pgn, n2k::pgn::kProductInformation);
}

// 126998's strings as canboat reads STRING_LAU: ASCII and UTF-16, trailing padding
// dropped, an unset field (encoding 0xFF), and malformed lengths refused.
TEST(BusScan, ConfigurationStrings) {
  ConfigurationText c;
  const std::uint8_t ok[] = {6, 1, 'R', 'A', '7', '0',          // "RA70"
                             8, 0, 'M', 0,   'S', 0,   ' ', 0,  // UTF-16 "MS "
                             5, 1, 'V', '@', 0xFF};             // "V" then padding
  ASSERT_TRUE(decode_configuration(ok, sizeof ok, c));
  EXPECT_STREQ(c.installation_1.data(), "RA70");
  EXPECT_STREQ(c.installation_2.data(), "MS");
  EXPECT_STREQ(c.manufacturer.data(), "V");
  const std::uint8_t unset[] = {2, 0xFF, 2, 1, 4, 0xFF, 0xFF, 0xFF};
  ASSERT_TRUE(decode_configuration(unset, sizeof unset, c));
  EXPECT_STREQ(c.installation_1.data(), "");
  EXPECT_STREQ(c.manufacturer.data(), "");
  const std::uint8_t short_len[] = {1, 1, 2, 1, 2, 1};
  EXPECT_FALSE(decode_configuration(short_len, sizeof short_len, c));
  const std::uint8_t truncated[] = {6, 1, 'R', 'A'};
  EXPECT_FALSE(decode_configuration(truncated, sizeof truncated, c));  // no second field
  const std::uint8_t encoding[] = {4, 7, 'a', 'b', 2, 1, 2, 1};
  EXPECT_FALSE(decode_configuration(encoding, sizeof encoding, c));
}

// The AIS part: every vessel heard is listed (ranked or not), with its range and bearing
// from our first position, the age of its last report at the end of the scan; a vessel
// 0.01 deg of latitude north (1113 m) and one 0.01 deg of longitude east at 52 N (685 m).
TEST(BusScan, ListsEveryAisVesselHeard) {
  auto s = std::make_unique<BusScan>();
  n2k::PositionRapid own;
  own.latitude_deg = 52.0;
  own.longitude_deg = 5.0;
  hal::CanFrame fix;
  ASSERT_EQ(n2k::encode(own, 20, fix), n2k::EncodeStatus::kOk);
  (void)s->feed(fix, 1000000);
  AisReport north;
  north.mmsi = 244000001;
  north.lat_deg = 52.01;
  north.lon_deg = 5.0;
  north.sog_mps = 0;
  AisReport east = north;
  east.mmsi = 244000002;
  east.lat_deg = 52.0;
  east.lon_deg = 5.01;
  east.sog_mps = 2.0;
  east.cog_rad = 0.5 * control::kPi;
  for (const hal::CanFrame& f : class_a_frames(north, 60, 0)) (void)s->feed(f, 2000000);
  for (const hal::CanFrame& f : class_a_frames(east, 60, 1)) (void)s->feed(f, 5000000);
  s->finish(12000000);
  Lines out;
  BoardConfig board;
  (void)report_scan(*s, board, out);
  for (const auto& l : out.lines) std::printf("  | %s\n", l.c_str());
  EXPECT_EQ(out.count("ais vessel mmsi="), 2);
  const double r_east =
      0.01 * control::kPi / 180.0 * 6378137.0 * std::cos(52.0 * control::kPi / 180.0);
  int found = 0;
  for (const auto& l : out.lines) {
    if (l.rfind("ais vessel mmsi=244000002", 0) == 0) {
      ++found;
      // The local frame is not a sphere: within 0.5 % of the spherical estimate.
      const std::size_t at = l.find("range=");
      ASSERT_NE(at, std::string::npos);
      const double range = std::atof(l.c_str() + at + 6);
      EXPECT_NEAR(range, r_east, 0.005 * r_east) << l;
      EXPECT_NE(l.find("bearing=90deg sog=2.0m/s cog=90deg report 7 s old"), std::string::npos)
          << l;
    }
    if (l.rfind("ais vessel mmsi=244000001", 0) == 0) {
      ++found;
      EXPECT_NE(l.find("bearing=0deg"), std::string::npos) << l;
      EXPECT_NE(l.find("report 10 s old"), std::string::npos) << l;
    }
  }
  EXPECT_EQ(found, 2);
}

}  // namespace
}  // namespace usv::fw::test
