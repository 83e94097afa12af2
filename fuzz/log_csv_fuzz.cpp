// A run's log.csv (what `splitloop identify` and `loopback` read back):
// refused with splitloop::Error, or read with consistent columns.
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "fuzz_support.hpp"
#include "splitloop/results/outputs.hpp"
#include "splitloop/study/identification_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace splitloop;
  static const std::string path = fuzz::scratch() + "/log.csv";
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  fuzz::refusals_only([&] {
    const node::RunLog log = results::read_csv(path);
    const auto cells = log.rows() * static_cast<std::size_t>(log.n);
    if (log.q.size() != cells || log.qd.size() != cells || log.u.size() != cells ||
        log.s.size() != cells || log.y.size() != cells || log.age_ms.size() != log.rows())
      std::abort();
    for (const auto* optional : {&log.qm, &log.tau})
      if (!optional->empty() && optional->size() != cells) std::abort();
  });
  // what `splitloop identify` makes of the same file: a motion log whose
  // sizes fit, and samples that are finite and uniformly spaced, or a refusal
  fuzz::refusals_only([&] {
    const identification::MotionLog m = study::read_motion_log(path, {});
    if (m.q.size() != m.rows() * static_cast<std::size_t>(m.n) || m.tau.size() != m.q.size())
      std::abort();
    const identification::Prepared p = identification::prepare(m, {});
    for (double x : p.v)
      if (!std::isfinite(x)) std::abort();
  });
  return 0;
}
