// The codec runs in the firmware tick: no heap in any encoder, decoder or the assembler.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "usv/n2k/fast_packet.hpp"
#include "usv/n2k/messages.hpp"
#include "usv/n2k/proprietary.hpp"

namespace usv::n2k {
namespace {

TEST(NoAlloc, EncodeDecodeAndReassemble) {
  const ProprietaryConfig cfg{1851};
  FastPacketAssembler assembler;
  DecodeDiagnostics diag;
  FastPacketSequence seq;
  usv::test::AllocScope scope;
  for (int i = 0; i < 1000; ++i) {
    hal::CanFrame f;
    VesselHeading h{1, 0.5, std::nullopt, 0.01, DirectionReference::kTrue};
    ASSERT_EQ(encode(h, 0x23, f), EncodeStatus::kOk);
    ASSERT_EQ(decode(f, h, diag), DecodeStatus::kOk);
    Rudder r{0, RudderDirectionOrder::kNoOrder, 0.1, std::nullopt};
    ASSERT_EQ(encode(r, 0x23, f), EncodeStatus::kOk);
    ASSERT_EQ(decode(f, r, diag), DecodeStatus::kOk);
    CrossTrackError x{1, XteMode::kAutonomous, false, -1.0};
    ASSERT_EQ(encode(x, 0x23, f), EncodeStatus::kOk);
    ASSERT_EQ(decode(f, x, diag), DecodeStatus::kOk);
    AutopilotStatus s;
    ASSERT_EQ(encode(s, cfg, 0x23, f), EncodeStatus::kOk);
    ASSERT_EQ(decode(f, cfg, s, diag), DecodeStatus::kOk);
    ObstacleDetection o{1, 10.0, 1.0, 1.0};
    ASSERT_EQ(encode(o, cfg, 0x30, f), EncodeStatus::kOk);
    ASSERT_EQ(decode(f, cfg, o, diag), DecodeStatus::kOk);
    HeadingTrackControl htc;
    htc.commanded_rudder_angle_rad = 0.1;
    std::array<hal::CanFrame, 4> frames;
    std::size_t n = 0;
    ASSERT_EQ(encode(htc, 0x23, seq.take(), frames, n), EncodeStatus::kOk);
    FastPacketMessage m;
    FastPacketStatus st = FastPacketStatus::kDropped;
    for (std::size_t k = 0; k < n; ++k) st = assembler.accept(frames[k], m);
    ASSERT_EQ(st, FastPacketStatus::kComplete);
    ASSERT_EQ(decode(m, htc, diag), DecodeStatus::kOk);
  }
  EXPECT_EQ(scope.allocations(), 0u);
  if (!usv::test::malloc_is_hooked()) {
    GTEST_LOG_(INFO) << "malloc not hooked in this build (sanitizers): operator new only";
  }
}

}  // namespace
}  // namespace usv::n2k
