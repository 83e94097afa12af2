// A run's log.csv (what `splitloop identify` and `loopback` read back):
// refused with splitloop::Error, or read with consistent columns.
#include <cstdlib>
#include <fstream>

#include "fuzz_support.hpp"
#include "splitloop/experiment/outputs.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace splitloop;
  static const std::string path = fuzz::scratch() + "/log.csv";
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  fuzz::refusals_only([&] {
    const node::RunLog log = experiment::read_csv(path);
    const auto cells = log.rows() * static_cast<std::size_t>(log.n);
    if (log.q.size() != cells || log.qd.size() != cells || log.u.size() != cells ||
        log.s.size() != cells || log.y.size() != cells || log.age_ms.size() != log.rows())
      std::abort();
    for (const auto* optional : {&log.qm, &log.tau})
      if (!optional->empty() && optional->size() != cells) std::abort();
  });
  return 0;
}
