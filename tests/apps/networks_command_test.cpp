// `splitloop networks` as a user runs it, on one profile: every case of the
// grid run and reported, the bursts laid over the profile as designed, the
// model guard riding out what the age watchdog trips on, the figure made;
// bad flags refused by name.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/process.hpp"
#include "support/test_support.hpp"

namespace splitloop {
namespace {

using ::testing::HasSubstr;

const std::string kBin = SPLITLOOP_BIN;

std::string scratch() {
  const auto p = std::filesystem::temp_directory_path() /
                 ("splitloop_networks_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  return p.string();
}

TEST(NetworksCommand, RunsTheGridOnAProfileAndStatesTheClaims) {
  const std::string out = scratch();
  const auto r =
      test::run(kBin + " networks --profiles wifi_home --bursts 0,5,50 --seeds 1 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::ifstream f(out + "/results.json");
  const nlohmann::json j = nlohmann::json::parse(f);
  // 3 burst lengths x (split: 2 watchdogs x 2 replica counts; central: 2), 1 seed, and the
  // ideal reference
  ASSERT_EQ(j["points"].size(), 18u);
  EXPECT_EQ(j["runs"], 19);
  EXPECT_EQ(j["stale_ms"]["wifi_home"], 50.0);  // its round trip is well inside the paper's 50
  for (const auto& p : j["points"]) {
    SCOPED_TRACE(p.dump());
    EXPECT_EQ(p["failed"], 0);
    if (p["burst_ms"] == 5.0) {
      // 2 % of the time in a burst (some 40 in 10 s), the profile's own 0.2 % beside
      EXPECT_GT(p["uplink_lost_share"].get<double>(), 0.012);
      EXPECT_LT(p["uplink_lost_share"].get<double>(), 0.035);
    }
    if (p["burst_ms"] == 50.0 && p["watchdog"] == "model") {
      EXPECT_EQ(p["trips"], 0);
    }
  }
  std::ifstream report(out + "/report.md");
  const std::string md((std::istreambuf_iterator<char>(report)), std::istreambuf_iterator<char>());
  EXPECT_THAT(md, HasSubstr("## wifi_home"));
  EXPECT_THAT(md, HasSubstr("with the model guard: split within 1.5x of central"));
  EXPECT_TRUE(std::filesystem::exists(out + "/networks.png")) << md;
}

TEST(NetworksCommand, ATinyGridWritesEveryCaseAndTheClaims) {
  // one profile as shipped, 1 s runs: the study's path in every build (the
  // sanitizers' too; the grid above is the release build's)
  const std::string out = scratch();
  const auto r = test::run(kBin +
                           " networks --profiles 5g --bursts 0 --seeds 1 --set duration_s=1"
                           " --set settling_s=0.5 --no-plots --out " +
                           out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::ifstream f(out + "/results.json");
  const nlohmann::json j = nlohmann::json::parse(f);
  EXPECT_EQ(j["points"].size(), 6u);
  for (const auto& p : j["points"]) EXPECT_EQ(p["failed"], 0) << p.dump();
  EXPECT_THAT(r.out, HasSubstr("The paper's claims on 5g as shipped"));
  EXPECT_THAT(r.out, HasSubstr("with the model guard: split within 1.5x"));
}

TEST(NetworksCommand, RefusesBadFlagsByName) {
  const std::string out = scratch();
  for (const auto& [flags, expected] : std::vector<std::pair<std::string, std::string>>{
           {"--profiles nowhere", "lte"},  // the list of the known ones
           {"--burst-share 0.7", "--burst-share"},
           {"--bursts -5", "--bursts"}}) {
    const auto r = test::run(kBin + " networks " + flags + " --seeds 1 --no-plots --out " + out);
    EXPECT_EQ(r.exit_code, 2) << flags << "\n" << r.out;
    EXPECT_THAT(r.out, HasSubstr(expected)) << flags;
  }
}

}  // namespace
}  // namespace splitloop
