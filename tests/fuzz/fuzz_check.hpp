#pragma once
// Shared by the fuzz targets: the check that turns a broken promise into a crash the
// fuzzer records (with the promise named on stderr), and a byte reader over the input.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

namespace usv::fuzz {

// A broken promise is a finding like a crash: print what was promised, then abort so
// libFuzzer (or the corpus replay test) keeps the input.
[[noreturn]] inline void fail(const char* what, const char* file, int line) noexcept {
  std::fprintf(stderr, "fuzz check failed: %s (%s:%d)\n", what, file, line);
  std::abort();
}

#define USV_FUZZ_REQUIRE(cond)                                 \
  do {                                                         \
    if (!(cond)) ::usv::fuzz::fail(#cond, __FILE__, __LINE__); \
  } while (false)

// Reads the input front to back; past the end every read gives 0, so a target never
// has to check the length before each field.
class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) noexcept : data_(data), size_(size) {}
  [[nodiscard]] std::uint8_t u8() noexcept { return at_ < size_ ? data_[at_++] : 0; }
  [[nodiscard]] std::uint32_t u32() noexcept {
    std::uint32_t v = 0;
    for (unsigned i = 0; i < 4; ++i) v |= std::uint32_t{u8()} << (8 * i);
    return v;
  }
  [[nodiscard]] std::size_t left() const noexcept { return size_ - at_; }
  [[nodiscard]] const std::uint8_t* here() const noexcept { return data_ + at_; }
  void skip(std::size_t n) noexcept { at_ = n < left() ? at_ + n : size_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t at_ = 0;
};

}  // namespace usv::fuzz
