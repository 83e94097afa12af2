// Scenario YAML text -> Scenario (its robot resolved from the source tree):
// refused with splitloop::Error, or loaded.
#include "fuzz_support.hpp"
#include "splitloop/scenario/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace splitloop;
  fuzz::refusals_only([&] {
    (void)scenario::scenario_from_text(fuzz::text(data, size),
                                       SPLITLOOP_SOURCE_DIR "/config/experiments/fuzz.yaml");
  });
  return 0;
}
