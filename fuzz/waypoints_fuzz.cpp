// A waypoints file of `reference.type: trajectory`: refused with
// splitloop::Error, or read with one value per joint per row; and what is
// read either refused by the spline / the motion generator or sampled finite.
#include <cmath>
#include <cstdlib>
#include <string_view>

#include "fuzz_support.hpp"
#include "splitloop/control/reference.hpp"
#include "splitloop/scenario/waypoints.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace splitloop;
  static const std::vector<std::string> joints = {"shoulder", "elbow", "wrist"};
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  fuzz::refusals_only([&] {
    const scenario::Waypoints w = scenario::parse_waypoints(text, "fuzz.csv", joints);
    if (w.q.size() != w.rows() * 3 || (!w.t.empty() && w.t.size() != w.rows())) std::abort();
    if (w.rows() > 200) return;  // the builders' cost, not their correctness
    const control::WaypointLimits lim{Vec::Constant(3, 1e3), Vec::Constant(3, 1e5),
                                      Vec::Constant(3, 1e7)};
    const control::JerkTable t = w.t.empty() ? control::JerkTable::rest_to_rest(w.q, 3, lim, "f")
                                             : control::JerkTable::spline(w.q, w.t, 3, lim, "f");
    control::ReferenceSample s;
    for (int k = 0; k <= 16; ++k) {
      t.sample(t.start() + (t.end() - t.start()) * k / 16.0, s);
      if (!s.q.allFinite() || !s.v.allFinite() || !s.a.allFinite() || !s.j.allFinite())
        std::abort();
    }
  });
  return 0;
}
