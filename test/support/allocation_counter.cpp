#include "allocation_counter.hpp"

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

#include "support/skip.hpp"

// clang links its TSan runtime statically, with its own operator new/delete: two
// definitions of each would not link. There the allocation tests skip (the release
// and ASan builds run them); gcc's TSan runtime is a shared library, so it counts.
#if defined(__clang__) && defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define QUADTRACK_RUNTIME_OWNS_NEW 1
#endif
#endif

#ifdef QUADTRACK_RUNTIME_OWNS_NEW
namespace {
[[noreturn]] void no_counter() {
  quadtrack::test::skip_test("clang's TSan runtime replaces operator new: nothing to count with");
}
}  // namespace
long quadtrack::test::allocation_count() { no_counter(); }
long quadtrack::test::thread_allocation_count() { no_counter(); }
#else
namespace {
std::atomic<long> g_allocations{0};
thread_local long t_allocations = 0;  // constant-initialised: safe inside operator new
constexpr std::size_t kDefaultAlign = alignof(std::max_align_t);

void* counted_alloc(std::size_t size, std::size_t align) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  ++t_allocations;
  if (size == 0) size = 1;
  if (align <= kDefaultAlign) return std::malloc(size);
  return std::aligned_alloc(align, (size + align - 1) / align * align);
}
void* counted_alloc_or_throw(std::size_t size, std::size_t align) {
  if (void* p = counted_alloc(size, align)) return p;
  throw std::bad_alloc();
}
}  // namespace

long quadtrack::test::allocation_count() { return g_allocations.load(); }
long quadtrack::test::thread_allocation_count() { return t_allocations; }

void* operator new(std::size_t n) { return counted_alloc_or_throw(n, kDefaultAlign); }
void* operator new[](std::size_t n) { return counted_alloc_or_throw(n, kDefaultAlign); }
void* operator new(std::size_t n, std::align_val_t a) {
  return counted_alloc_or_throw(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return counted_alloc_or_throw(n, static_cast<std::size_t>(a));
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  return counted_alloc(n, kDefaultAlign);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return counted_alloc(n, kDefaultAlign);
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_alloc(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_alloc(n, static_cast<std::size_t>(a));
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
#endif  // QUADTRACK_RUNTIME_OWNS_NEW
