#include "alloc_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<std::uint64_t> g_allocations{0};
}

namespace usv::test {
std::uint64_t allocation_count() noexcept { return g_allocations.load(std::memory_order_relaxed); }
#if defined(USV_ALLOC_HOOK_MALLOC)
bool malloc_is_hooked() noexcept { return true; }
#else
bool malloc_is_hooked() noexcept { return false; }
#endif
}  // namespace usv::test

#if defined(USV_ALLOC_HOOK_MALLOC)
// Interpose the C allocator. glibc exports __libc_malloc & co. for exactly this use.
extern "C" {
void* __libc_malloc(std::size_t);                 // NOLINT(bugprone-reserved-identifier)
void* __libc_calloc(std::size_t, std::size_t);    // NOLINT(bugprone-reserved-identifier)
void* __libc_realloc(void*, std::size_t);         // NOLINT(bugprone-reserved-identifier)
void* __libc_memalign(std::size_t, std::size_t);  // NOLINT(bugprone-reserved-identifier)
void __libc_free(void*);                          // NOLINT(bugprone-reserved-identifier)

// The parameters carry glibc's own (reserved) names: a definition whose names differ from
// <stdlib.h>'s declaration is what readability-inconsistent-declaration-parameter-name
// reports, and <stdlib.h> cannot be changed.
// NOLINTBEGIN(bugprone-reserved-identifier)
void* malloc(std::size_t __size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(__size);
}
void* calloc(std::size_t __nmemb, std::size_t __size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(__nmemb, __size);
}
void* realloc(void* __ptr, std::size_t __size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(__ptr, __size);
}
int posix_memalign(void** __memptr, std::size_t __alignment, std::size_t __size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  void* p = __libc_memalign(__alignment, __size);
  if (p == nullptr) return 12;  // ENOMEM
  *__memptr = p;
  return 0;
}
void* aligned_alloc(std::size_t __alignment, std::size_t __size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(__alignment, __size);
}
void* memalign(std::size_t align, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(align, n);
}
void free(void* __ptr) { __libc_free(__ptr); }
// NOLINTEND(bugprone-reserved-identifier)
}
#endif

namespace {
void* counted_new(std::size_t n) {
#if !defined(USV_ALLOC_HOOK_MALLOC)
  g_allocations.fetch_add(1, std::memory_order_relaxed);
#endif
  void* p = std::malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* counted_new_aligned(std::size_t n, std::align_val_t a) {
#if !defined(USV_ALLOC_HOOK_MALLOC)
  g_allocations.fetch_add(1, std::memory_order_relaxed);
#endif
  const auto align = static_cast<std::size_t>(a);
  void* p = std::aligned_alloc(align, ((n + align - 1) / align) * align);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t n) { return counted_new(n); }
void* operator new[](std::size_t n) { return counted_new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return counted_new(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return counted_new(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t n, std::align_val_t a) { return counted_new_aligned(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return counted_new_aligned(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
