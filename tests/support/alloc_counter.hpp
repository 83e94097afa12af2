#pragma once
// Counts heap allocations made by the current thread. A test binary that
// counts lists support/alloc_hook.cpp among its sources (it replaces the
// global operator new, once per binary); any of its files may include this.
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
