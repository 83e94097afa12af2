// The global operator new and delete of a test binary that counts
// allocations (alloc_counter.hpp): counted while an AllocCounter of the
// thread is alive. In a binary's sources once (tests/CMakeLists.txt).

#include <cstdlib>
#include <new>

#include "support/alloc_counter.hpp"

namespace {

void* counted_alloc(std::size_t size) {
  if (splitloop::test::g_counting) ++splitloop::test::g_allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}

}  // namespace

void* operator new(std::size_t size) { return counted_alloc(size); }
void* operator new[](std::size_t size) { return counted_alloc(size); }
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
