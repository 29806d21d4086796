#pragma once
// Counts heap allocations, for tests that prove a hot path never allocates. Include it in exactly one
// translation unit of a test executable: it replaces, for that executable only,
//  * every global operator new / delete variant;
//  * the C allocator (malloc, calloc, realloc, aligned_alloc, posix_memalign, memalign), forwarded to
//    glibc's __libc_* entry points. This matters because Eigen's own scratch allocations
//    (internal::aligned_malloc, e.g. the GEMM packing blocks of a plain `C.noalias() = A * B`) call
//    std::malloc directly and would be invisible to an operator-new counter alone.
// Under AddressSanitizer the C allocator belongs to the sanitizer, so only operator new is counted there.
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__)
#define SS_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SS_COUNT_MALLOC 0
#endif
#endif
#ifndef SS_COUNT_MALLOC
#define SS_COUNT_MALLOC 1
#endif

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_new_count{0};
std::atomic<long> g_malloc_count{0};

inline void count_new() {
  if (g_counting.load(std::memory_order_relaxed)) g_new_count.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#if SS_COUNT_MALLOC
extern "C" {
void* __libc_malloc(size_t);
void __libc_free(void*);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);

static inline void count_malloc() {
  if (g_counting.load(std::memory_order_relaxed)) g_malloc_count.fetch_add(1, std::memory_order_relaxed);
}
void* malloc(size_t n) noexcept {
  count_malloc();
  return __libc_malloc(n);
}
void free(void* p) noexcept { __libc_free(p); }
void* calloc(size_t a, size_t b) noexcept {
  count_malloc();
  return __libc_calloc(a, b);
}
void* realloc(void* p, size_t n) noexcept {
  count_malloc();
  return __libc_realloc(p, n);
}
void* memalign(size_t al, size_t n) noexcept {
  count_malloc();
  return __libc_memalign(al, n);
}
void* aligned_alloc(size_t al, size_t n) noexcept {
  count_malloc();
  return __libc_memalign(al, n);
}
int posix_memalign(void** out, size_t al, size_t n) noexcept {
  count_malloc();
  void* p = __libc_memalign(al, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif

// ---- operator new / delete replacements ----
namespace {
void* counted_alloc(size_t n) {
  count_new();
  if (n == 0) n = 1;
  void* p = std::malloc(n);
  if (!p) throw std::bad_alloc();
  return p;
}
void* counted_alloc_aligned(size_t n, std::align_val_t al) {
  count_new();
  size_t a = static_cast<size_t>(al);
  if (a < sizeof(void*)) a = sizeof(void*);
  void* p = nullptr;
  if (posix_memalign(&p, a, n ? n : 1) != 0) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(size_t n) { return counted_alloc(n); }
void* operator new[](size_t n) { return counted_alloc(n); }
void* operator new(size_t n, const std::nothrow_t&) noexcept {
  try {
    return counted_alloc(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](size_t n, const std::nothrow_t&) noexcept {
  try {
    return counted_alloc(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(size_t n, std::align_val_t al) { return counted_alloc_aligned(n, al); }
void* operator new[](size_t n, std::align_val_t al) { return counted_alloc_aligned(n, al); }
void* operator new(size_t n, std::align_val_t al, const std::nothrow_t&) noexcept {
  try {
    return counted_alloc_aligned(n, al);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](size_t n, std::align_val_t al, const std::nothrow_t&) noexcept {
  try {
    return counted_alloc_aligned(n, al);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }

namespace ss::test {

struct AllocCounts {
  long news = 0, mallocs = 0;
  long total() const { return news + mallocs; }
};

// Runs f with counting on. f must not use gtest assertions (they allocate).
template <class F>
AllocCounts count_allocations(F&& f) {
  g_new_count = 0;
  g_malloc_count = 0;
  g_counting = true;
  f();
  g_counting = false;
  return {g_new_count.load(), g_malloc_count.load()};
}

}  // namespace ss::test
