// URDF text -> model: every input is refused with splitloop::Error or loads
// a model whose dynamics are finite at rest.
#include <cstdlib>

#include "fuzz_support.hpp"
#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/urdf.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace splitloop;
  fuzz::refusals_only([&] {
    const dynamics::Model m(dynamics::parse_urdf_spec(fuzz::text(data, size), "fuzz.urdf"));
    dynamics::Data d(m);
    const Vec z = Vec::Zero(m.nv());
    const Mat& B = dynamics::crba(m, d, z);
    if (!B.allFinite()) std::abort();  // a model that loaded must be usable
    if (dynamics::forward_dynamics(m, d, z, z, z) == Status::kOk && !all_finite(d.qdd))
      std::abort();
  });
  return 0;
}
