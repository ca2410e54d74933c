#pragma once
// Heap-allocation counter for tests. Linking usv_test_alloc_counter replaces the global
// operator new/delete (all forms) and, outside sanitizer builds, malloc/calloc/realloc
// (forwarding to glibc's __libc_* entry points), so any allocation in the code under test
// is counted, whether it comes from C++ or from C (Eigen's aligned_malloc, libstdc++).
//
// Usage:
//   usv::test::AllocScope scope;      // starts counting
//   ... code under test ...
//   EXPECT_EQ(scope.allocations(), 0u);
#include <cstdint>

namespace usv::test {

// Total allocations made by this process since start (all threads).
std::uint64_t allocation_count() noexcept;
// True when malloc itself is hooked (false in ASan builds, where only operator new is).
bool malloc_is_hooked() noexcept;

class AllocScope {
 public:
  AllocScope() noexcept : start_(allocation_count()) {}
  [[nodiscard]] std::uint64_t allocations() const noexcept { return allocation_count() - start_; }

 private:
  std::uint64_t start_;
};

}  // namespace usv::test
