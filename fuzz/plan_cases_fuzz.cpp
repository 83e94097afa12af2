// A cases file of `splitloop plan --cases`: refused with splitloop::Error, or
// read with every vector the header's size; and every case read either
// planned (a finite duration, the end state the target) or refused by status.
#include <cmath>
#include <cstdlib>
#include <string_view>

#include "fuzz_support.hpp"
#include "splitloop/motion/cases.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace splitloop;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  fuzz::refusals_only([&] {
    const auto cases = motion::parse_cases(text, "fuzz.csv");
    motion::Trajectory t;
    for (const motion::Case& c : cases) {
      const auto n = c.from.q.size();
      for (const Vec* v : {&c.from.v, &c.from.a, &c.to.q, &c.to.v, &c.limits.velocity,
                           &c.limits.acceleration, &c.limits.jerk})
        if (v->size() != n) std::abort();
      if (motion::plan(c.from, c.to, c.limits, t) != motion::Status::kOk) continue;
      if (!std::isfinite(t.duration()) || t.duration() < 0) std::abort();
      Vec q, v, a, j;
      t.sample(t.duration(), q, v, a, j);
      if (q != c.to.q || v != c.to.v) std::abort();
    }
  });
  return 0;
}
