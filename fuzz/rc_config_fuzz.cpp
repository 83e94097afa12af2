// RC configuration text (keys and scenarios named relative to a scratch
// folder that holds `robot.key` and `scenario.yaml`): refused or loaded.
#include "fuzz_support.hpp"
#include "splitloop/deploy/deploy.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace splitloop;
  static const std::string path = fuzz::scratch() + "/rc.yaml";
  fuzz::refusals_only(
      [&] { (void)deploy::rc_config_from_text(fuzz::text(data, size), path, false); });
  return 0;
}
