#pragma once
// Counts heap allocations made by the current thread. Include in exactly one
// translation unit of a test binary: it replaces the global operator new.
//
//   AllocCounter c;       // starts counting
//   hot_path();
//   EXPECT_EQ(c.count(), 0u);

#include <cstddef>
#include <cstdlib>
#include <new>

namespace splitloop::test {

inline thread_local std::size_t g_allocations = 0;
inline thread_local bool g_counting = false;

class AllocCounter {
 public:
  AllocCounter() : start_(g_allocations) { g_counting = true; }
  ~AllocCounter() { g_counting = false; }
  std::size_t count() const { return g_allocations - start_; }

 private:
  std::size_t start_;
};

}  // namespace splitloop::test

inline void* splitloop_counted_alloc(std::size_t size) {
  if (splitloop::test::g_counting) ++splitloop::test::g_allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}

void* operator new(std::size_t size) { return splitloop_counted_alloc(size); }
void* operator new[](std::size_t size) { return splitloop_counted_alloc(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  if (splitloop::test::g_counting) ++splitloop::test::g_allocations;
  return std::malloc(size ? size : 1);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  if (splitloop::test::g_counting) ++splitloop::test::g_allocations;
  return std::malloc(size ? size : 1);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
