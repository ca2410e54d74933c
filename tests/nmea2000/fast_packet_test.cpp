// Fast-packet TX split and RX reassembly: in order, out of order, missing frames,
// interleaved senders, more senders than slots, sequence rollover, timeouts; a partial
// or corrupted message is never delivered.
#include "usv/n2k/fast_packet.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace usv::n2k {
namespace {

std::vector<std::uint8_t> pattern(std::size_t n, std::uint8_t seed) {
  std::vector<std::uint8_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<std::uint8_t>(seed + 37 * i);
  return v;
}

std::vector<hal::CanFrame> split(const std::vector<std::uint8_t>& p, std::uint8_t source,
                                 std::uint8_t seq, Pgn pgn = pgn::kHeadingTrackControl) {
  std::vector<hal::CanFrame> frames(kFastPacketMaxFrames);
  std::size_t n = 0;
  EXPECT_EQ(split_fast_packet(pgn, 2, source, kGlobalAddress, seq, p.data(), p.size(),
                              frames.data(), frames.size(), n),
            EncodeStatus::kOk);
  frames.resize(n);
  return frames;
}

// Independent expectation of the wire format of frame i.
void check_frames(const std::vector<hal::CanFrame>& frames, const std::vector<std::uint8_t>& p,
                  std::uint8_t seq) {
  const std::size_t expected_frames = p.size() <= 6 ? 1 : 1 + (p.size() - 6 + 6) / 7;
  ASSERT_EQ(frames.size(), expected_frames);
  std::size_t pos = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto& f = frames[i];
    ASSERT_EQ(f.len, 8);
    ASSERT_EQ(f.data[0], static_cast<std::uint8_t>((seq & 7) * 32 + i));
    std::size_t b = 1;
    if (i == 0) {
      ASSERT_EQ(f.data[1], p.size());
      b = 2;
    }
    for (; b < 8; ++b) {
      if (pos < p.size()) {
        ASSERT_EQ(f.data[b], p[pos++]);
      } else {
        ASSERT_EQ(f.data[b], 0xFF) << "padding";
      }
    }
  }
  ASSERT_EQ(pos, p.size());
}

TEST(FastPacket, SplitEveryLengthAndReassembleInOrder) {
  FastPacketAssembler a;
  for (std::size_t len = 1; len <= kFastPacketMaxPayload; ++len) {
    const auto p = pattern(len, static_cast<std::uint8_t>(len));
    const auto seq = static_cast<std::uint8_t>(len % 8);
    const auto frames = split(p, 0x23, seq);
    check_frames(frames, p, seq);
    FastPacketMessage m;
    for (std::size_t i = 0; i + 1 < frames.size(); ++i) {
      ASSERT_EQ(a.accept(frames[i], m), FastPacketStatus::kInProgress);
    }
    ASSERT_EQ(a.accept(frames.back(), m), FastPacketStatus::kComplete) << len;
    ASSERT_EQ(m.len, len);
    ASSERT_TRUE(std::equal(p.begin(), p.end(), m.data.begin()));
    ASSERT_EQ(m.source, 0x23);
    ASSERT_EQ(m.pgn, pgn::kHeadingTrackControl);
    ASSERT_EQ(m.sequence, seq);
  }
  EXPECT_EQ(a.diagnostics().completed, kFastPacketMaxPayload);
  EXPECT_EQ(a.open_count(), 0u);
}

TEST(FastPacket, SplitRefusesBadInput) {
  std::vector<hal::CanFrame> frames(kFastPacketMaxFrames);
  std::size_t n = 99;
  const auto p = pattern(224, 1);
  EXPECT_EQ(split_fast_packet(pgn::kHeadingTrackControl, 2, 0x23, 255, 0, p.data(), 224,
                              frames.data(), frames.size(), n),
            EncodeStatus::kTooLong);
  EXPECT_EQ(split_fast_packet(pgn::kHeadingTrackControl, 2, 0x23, 255, 0, p.data(), 0,
                              frames.data(), frames.size(), n),
            EncodeStatus::kTooLong);
  EXPECT_EQ(split_fast_packet(pgn::kHeadingTrackControl, 2, 0x23, 255, 0, p.data(), 21,
                              frames.data(), 3, n),
            EncodeStatus::kTooLong);
  EXPECT_EQ(split_fast_packet(pgn::kHeadingTrackControl, 9, 0x23, 255, 0, p.data(), 21,
                              frames.data(), frames.size(), n),
            EncodeStatus::kInvalidAddress);
  EXPECT_EQ(n, 99u);
}

TEST(FastPacket, OutOfOrderDropsTheMessage) {
  FastPacketAssembler a;
  const auto p = pattern(21, 3);
  auto frames = split(p, 0x23, 1);
  std::swap(frames[1], frames[2]);
  FastPacketMessage m;
  m.len = 12345;
  EXPECT_EQ(a.accept(frames[0], m), FastPacketStatus::kInProgress);
  EXPECT_EQ(a.accept(frames[1], m), FastPacketStatus::kDropped);  // index 2 where 1 expected
  EXPECT_EQ(a.accept(frames[2], m), FastPacketStatus::kDropped);  // orphan now
  EXPECT_EQ(a.accept(frames[3], m), FastPacketStatus::kDropped);
  EXPECT_EQ(m.len, 12345u) << "nothing delivered";
  EXPECT_EQ(a.diagnostics().out_of_order, 1u);
  EXPECT_EQ(a.diagnostics().orphan, 2u);
  EXPECT_EQ(a.diagnostics().completed, 0u);
  // The next message of the same sender is received normally.
  const auto next = split(p, 0x23, 2);
  for (std::size_t i = 0; i + 1 < next.size(); ++i) (void)a.accept(next[i], m);
  EXPECT_EQ(a.accept(next.back(), m), FastPacketStatus::kComplete);
}

TEST(FastPacket, MissingFramesNeverDeliverCorruptMessages) {
  const auto p = pattern(21, 9);
  const auto frames = split(p, 0x23, 4);
  for (std::size_t missing = 0; missing < frames.size(); ++missing) {
    FastPacketAssembler a;
    FastPacketMessage m;
    std::size_t completes = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      if (i == missing) continue;
      completes += a.accept(frames[i], m) == FastPacketStatus::kComplete ? 1u : 0u;
    }
    EXPECT_EQ(completes, 0u) << "missing " << missing;
    // A later complete message from the same sender still gets through, and a lost
    // tail is counted when the next frame 0 restarts the slot.
    const auto next = split(p, 0x23, 5);
    for (const auto& f : next) {
      if (a.accept(f, m) == FastPacketStatus::kComplete) ++completes;
    }
    EXPECT_EQ(completes, 1u);
    const auto& d = a.diagnostics();
    // Lost frame 0: three orphans. Lost frame 1: gap at frame 2, frame 3 orphan. Lost
    // frame 2: gap at frame 3. Lost last frame: noticed when the next frame 0 restarts.
    const std::uint32_t expected_events[] = {3, 2, 1, 1};
    EXPECT_EQ(d.out_of_order + d.orphan + d.restarted, expected_events[missing]) << missing;
    EXPECT_EQ(d.restarted, missing == 3 ? 1u : 0u);
  }
}

TEST(FastPacket, TwoInterleavedSenders) {
  FastPacketAssembler a(2);
  const auto p1 = pattern(40, 1);
  const auto p2 = pattern(21, 2);
  const auto f1 = split(p1, 0x10, 3);
  const auto f2 = split(p2, 0x11, 3);  // same sequence number, other sender
  std::size_t i1 = 0, i2 = 0;
  std::vector<FastPacketMessage> done;
  FastPacketMessage m;
  while (i1 < f1.size() || i2 < f2.size()) {
    if (i1 < f1.size() && a.accept(f1[i1++], m) == FastPacketStatus::kComplete) done.push_back(m);
    if (i2 < f2.size() && a.accept(f2[i2++], m) == FastPacketStatus::kComplete) done.push_back(m);
  }
  ASSERT_EQ(done.size(), 2u);
  const auto& a2 = done[0].source == 0x11 ? done[0] : done[1];
  const auto& a1 = done[0].source == 0x10 ? done[0] : done[1];
  EXPECT_TRUE(std::equal(p1.begin(), p1.end(), a1.data.begin()));
  EXPECT_EQ(a1.len, 40u);
  EXPECT_TRUE(std::equal(p2.begin(), p2.end(), a2.data.begin()));
  EXPECT_EQ(a2.len, 21u);
}

TEST(FastPacket, SenderBeyondSlotLimitIsDroppedAndCounted) {
  FastPacketAssembler a(2);
  const auto p = pattern(21, 5);
  const auto f1 = split(p, 0x10, 0);
  const auto f2 = split(p, 0x11, 0);
  const auto f3 = split(p, 0x12, 0);
  FastPacketMessage m;
  EXPECT_EQ(a.accept(f1[0], m), FastPacketStatus::kInProgress);
  EXPECT_EQ(a.accept(f2[0], m), FastPacketStatus::kInProgress);
  EXPECT_EQ(a.accept(f3[0], m), FastPacketStatus::kDropped);
  EXPECT_EQ(a.diagnostics().no_free_slot, 1u);
  for (std::size_t i = 1; i < f3.size(); ++i)
    EXPECT_EQ(a.accept(f3[i], m), FastPacketStatus::kDropped);
  EXPECT_EQ(a.diagnostics().orphan, f3.size() - 1);
  // The two admitted senders finish normally.
  int completes = 0;
  for (std::size_t i = 1; i < f1.size(); ++i) {
    completes += a.accept(f1[i], m) == FastPacketStatus::kComplete;
    completes += a.accept(f2[i], m) == FastPacketStatus::kComplete;
  }
  EXPECT_EQ(completes, 2);
  // Now a slot is free for the third sender.
  for (const auto& f : f3) completes += a.accept(f, m) == FastPacketStatus::kComplete;
  EXPECT_EQ(completes, 3);
}

TEST(FastPacket, SequenceRolloverAndForeignSequence) {
  FastPacketAssembler a;
  FastPacketSequence seq;
  const auto p = pattern(21, 7);
  FastPacketMessage m;
  std::vector<std::uint8_t> seen;
  for (int k = 0; k < 20; ++k) {
    const std::uint8_t s = seq.take();
    for (const auto& f : split(p, 0x23, s)) {
      if (a.accept(f, m) == FastPacketStatus::kComplete) seen.push_back(m.sequence);
    }
  }
  ASSERT_EQ(seen.size(), 20u);
  for (int k = 0; k < 20; ++k) EXPECT_EQ(seen[static_cast<std::size_t>(k)], k % 8);
  // Frame 0 of sequence 7 followed by frame 1 of sequence 0 (7 -> 0 wrap): not one message.
  const auto s7 = split(p, 0x23, 7);
  const auto s0 = split(p, 0x23, 0);
  EXPECT_EQ(a.accept(s7[0], m), FastPacketStatus::kInProgress);
  EXPECT_EQ(a.accept(s0[1], m), FastPacketStatus::kDropped);
  EXPECT_EQ(a.diagnostics().sequence_mismatch, 1u);
}

TEST(FastPacket, StaleMessageTimesOut) {
  FastPacketAssembler a(1);
  const auto p = pattern(21, 1);
  auto f1 = split(p, 0x10, 0);
  auto f2 = split(p, 0x11, 0);
  FastPacketMessage m;
  f1[0].timestamp_us = 1'000'000;
  EXPECT_EQ(a.accept(f1[0], m), FastPacketStatus::kInProgress);
  f2[0].timestamp_us = 1'500'000;  // within the timeout: slot still busy
  EXPECT_EQ(a.accept(f2[0], m), FastPacketStatus::kDropped);
  f2[0].timestamp_us = 1'000'000 + FastPacketAssembler::kTimeout_us + 1;
  EXPECT_EQ(a.accept(f2[0], m), FastPacketStatus::kInProgress);
  EXPECT_EQ(a.diagnostics().timed_out, 1u);
  int completes = 0;
  for (std::size_t i = 1; i < f2.size(); ++i) {
    f2[i].timestamp_us = f2[0].timestamp_us + i;
    completes += a.accept(f2[i], m) == FastPacketStatus::kComplete;
  }
  EXPECT_EQ(completes, 1);
  EXPECT_EQ(m.source, 0x11);
}

TEST(FastPacket, BadFramesAreCountedNotCrashing) {
  FastPacketAssembler a;
  FastPacketMessage m;
  hal::CanFrame f;
  f.id = 0x09F10523;
  f.len = 0;
  EXPECT_EQ(a.accept(f, m), FastPacketStatus::kDropped);
  f.len = 8;
  f.data = {0x00, 0x00, 1, 2, 3, 4, 5, 6};  // total length 0
  EXPECT_EQ(a.accept(f, m), FastPacketStatus::kDropped);
  f.data[1] = 224;  // > 223
  EXPECT_EQ(a.accept(f, m), FastPacketStatus::kDropped);
  f.extended = false;
  EXPECT_EQ(a.accept(f, m), FastPacketStatus::kDropped);
  EXPECT_EQ(a.diagnostics().bad_frame, 4u);
  // Random garbage: never a crash, every completed message has a sane length.
  std::mt19937_64 rng(11);
  for (int i = 0; i < 20000; ++i) {
    hal::CanFrame g;
    g.id = 0x09F10500u | static_cast<std::uint32_t>(rng() % 4);
    g.len = static_cast<std::uint8_t>(rng() % 10);
    for (auto& b : g.data) b = static_cast<std::uint8_t>(rng());
    g.data[0] = static_cast<std::uint8_t>(g.data[0] & 0xE3);  // small indices: more progress
    g.timestamp_us = static_cast<std::uint64_t>(i) * 1000u;
    if (a.accept(g, m) == FastPacketStatus::kComplete) {
      ASSERT_GE(m.len, 1u);
      ASSERT_LE(m.len, kFastPacketMaxPayload);
    }
  }
}

}  // namespace
}  // namespace usv::n2k
