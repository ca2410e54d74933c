// The codecs' bit-field reader and writer (hal/nmea2000/src/fields.hpp, a byte at a time)
// against the bit-at-a-time definition, written again here: every offset 0..71 and length
// 1..64 over random buffers, and that a write leaves every other bit of the buffer alone.
#include "fields.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <random>

namespace {
using usv::n2k::detail::get_bits;
using usv::n2k::detail::put_bits;

std::uint64_t bit_at_a_time(const std::uint8_t* d, unsigned off, unsigned len) {
  std::uint64_t v = 0;
  for (unsigned i = 0; i < len; ++i) {
    const unsigned b = off + i;
    if ((d[b >> 3] >> (b & 7u)) & 1u) v |= std::uint64_t{1} << i;
  }
  return v;
}

TEST(N2kFields, GetBitsIsTheBitAtATimeReadAtEveryOffsetAndLength) {
  std::mt19937_64 rng(20261221);
  int checked = 0;
  for (int rep = 0; rep < 20; ++rep) {
    std::array<std::uint8_t, 18> buf{};
    for (auto& b : buf) b = static_cast<std::uint8_t>(rng());
    for (unsigned off = 0; off < 72; ++off) {
      for (unsigned len = 1; len <= 64; ++len) {
        ASSERT_EQ(get_bits(buf.data(), off, len), bit_at_a_time(buf.data(), off, len))
            << "off " << off << " len " << len;
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 20 * 72 * 64);
}

TEST(N2kFields, PutBitsWritesTheFieldAndKeepsEveryOtherBit) {
  std::mt19937_64 rng(7);
  for (int rep = 0; rep < 10; ++rep) {
    for (unsigned off = 0; off < 72; ++off) {
      for (unsigned len = 1; len <= 64; ++len) {
        std::array<std::uint8_t, 18> buf{};
        for (auto& b : buf) b = static_cast<std::uint8_t>(rng());
        const std::array<std::uint8_t, 18> before = buf;
        const std::uint64_t v = rng();
        put_bits(buf.data(), off, len, v);
        const std::uint64_t want = len == 64 ? v : v & ((std::uint64_t{1} << len) - 1u);
        ASSERT_EQ(bit_at_a_time(buf.data(), off, len), want) << "off " << off << " len " << len;
        for (unsigned b = 0; b < 8 * buf.size(); ++b) {
          if (b >= off && b < off + len) continue;
          ASSERT_EQ((unsigned{buf[b >> 3]} >> (b & 7u)) & 1u,
                    (unsigned{before[b >> 3]} >> (b & 7u)) & 1u)
              << "bit " << b << " off " << off << " len " << len;
        }
      }
    }
  }
}

}  // namespace
