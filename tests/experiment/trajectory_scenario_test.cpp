// reference.type: trajectory from a user's point of view: the waypoints file
// (parsed column by column, refused line by line), its path relative to the
// scenario wherever the user runs from, the limits keys, and the run tracking it.

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "splitloop/core/error.hpp"
#include "splitloop/scenario/scenario.hpp"
#include "splitloop/scenario/waypoints.hpp"
#include "splitloop/study/runner.hpp"
#include "support/test_support.hpp"

namespace splitloop::scenario {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const std::vector<std::string> kJoints = {"joint1", "joint2", "joint3"};

std::string parse_error(const std::string& text) {
  try {
    parse_waypoints(text, "wp.csv", kJoints);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Waypoints, ColumnsByIndexOrJointNameInAnyOrderWithOrWithoutTime) {
  const Waypoints a = parse_waypoints("# comment\nt, q_2, q_1, q_3\n0, 1, 2, 3\n\n0.5, 4, 5, 6\r\n", "wp", kJoints);
  ASSERT_EQ(a.rows(), 2u);
  EXPECT_EQ(a.t, (std::vector<double>{0.0, 0.5}));
  EXPECT_EQ(a.q, (std::vector<double>{2, 1, 3, 5, 4, 6}));
  const Waypoints b = parse_waypoints("joint3,joint1,joint2\n3,1,2\n", "wp", kJoints);
  EXPECT_TRUE(b.t.empty());
  EXPECT_EQ(b.q, (std::vector<double>{1, 2, 3}));
}

TEST(Waypoints, EveryMalformedFileIsRefusedNamingLineAndColumn) {
  EXPECT_THAT(parse_error(""), HasSubstr("wp.csv: expected a header row"));
  EXPECT_THAT(parse_error("t,q_1,q_2\n0,0,0\n"), HasSubstr("none for q_3 ('joint3')"));
  EXPECT_THAT(parse_error("t,q_1,q_2,q_3,q_4\n"), HasSubstr("wp.csv:1: column 'q_4': expected t or a joint"));
  EXPECT_THAT(parse_error("t,q_1,joint1,q_2,q_3\n"), HasSubstr("joint 1 ('joint1') has two columns"));
  EXPECT_THAT(parse_error("t,t,q_1,q_2,q_3\n"), HasSubstr("column 't' appears twice"));
  EXPECT_THAT(parse_error("t,q_1,q_2,q_3\n"), HasSubstr("at least one waypoint"));
  EXPECT_THAT(parse_error("t,q_1,q_2,q_3\n0,0,0\n"), HasSubstr("wp.csv:2: expected 4 values"));
  EXPECT_THAT(parse_error("t,q_1,q_2,q_3\n0,0,0,0\n1,0,x,0\n"),
              HasSubstr("wp.csv:3: column q_2: expected a finite number, found 'x'"));
  EXPECT_THAT(parse_error("t,q_1,q_2,q_3\n0,0,nan,0\n"), HasSubstr("found 'nan'"));
  EXPECT_THAT(parse_error("t,q_1,q_2,q_3\n0,,0,0\n"), HasSubstr("found nothing"));
}

struct Cell {
  fs::path dir = fs::temp_directory_path() / ("splitloop_traj_" + std::to_string(::getpid()));
  Cell() {
    fs::create_directories(dir / "cell" / "paths");
    std::ofstream(dir / "cell" / "paths" / "wp.csv")
        << "t,q_1,q_2,q_3\n0,0,0,0\n1.5,0.6,-0.4,0.5\n3,0,0,0\n";
  }
  std::string scenario(const std::string& reference_extra,
                       const std::string& file = "paths/wp.csv") const {
    const fs::path p = dir / "cell" / "cell.yaml";
    std::ofstream(p) << "robot:\n  urdf: " << test::robot_path("smart3s2_planar.urdf")
                     << "\nplacement: local\nduration_s: 4\nsettling_s: 0.5\n"
                     << "reference:\n  type: trajectory\n  file: " << file << "\n" << reference_extra;
    return p.string();
  }
};

TEST(TrajectoryScenario, TheFileIsFoundBesideTheScenarioFromAnyFolder) {
  const Cell cell;
  const std::string path = cell.scenario("  limits:\n    acceleration: 5\n    jerk: 50\n");
  const fs::path before = fs::current_path();
  fs::current_path("/");
  const Scenario sc = load_scenario(path, {});
  fs::current_path(before);
  EXPECT_EQ(sc.reference.type, control::ReferenceType::kTrajectory);
  EXPECT_EQ(sc.reference.source, (cell.dir / "cell" / "paths" / "wp.csv").string());
  EXPECT_EQ(sc.reference.waypoint_times.size(), 3u);
  EXPECT_EQ(sc.reference.limits.velocity[0], 2.5);  // the URDF's
  EXPECT_EQ(sc.reference.limits.acceleration[2], 5.0);
}

TEST(TrajectoryScenario, TheLimitsKeysAreRequiredAndChecked) {
  const Cell cell;
  EXPECT_THAT(test::error_of([&] { load_scenario(cell.scenario(""), {}); }),
              HasSubstr("reference.limits.acceleration: expected 3 limits"));
  EXPECT_THAT(test::error_of([&] { load_scenario(cell.scenario("  limits:\n    acceleration: 5\n"), {}); }),
              HasSubstr("reference.limits.jerk"));
  EXPECT_THAT(test::error_of([&] {
                load_scenario(cell.scenario("  limits:\n    acceleration: 5\n    jerk: 0.5\n"), {});
              }),
              HasSubstr("segment 1 (waypoints 1 to 2, t = 0 to 1.5 s), joint 1: expected |q_d'''| <= 0.5"));
  EXPECT_THAT(test::error_of([&] {
                load_scenario(cell.scenario("  limits:\n    acceleration: 5\n    jerk: 50\n    snap: 1\n"), {});
              }),
              HasSubstr("snap"));
  EXPECT_THAT(test::error_of([&] {
                load_scenario(cell.scenario("  amplitude_deg: 3\n  limits:\n    acceleration: 5\n    jerk: 50\n"), {});
              }),
              HasSubstr("amplitude_deg"));
  EXPECT_THAT(test::error_of([&] {
                load_scenario(cell.scenario("  limits:\n    acceleration: 5\n    jerk: 50\n", "nowhere.csv"), {});
              }),
              HasSubstr("cannot read the waypoints file '" + (cell.dir / "cell" / "nowhere.csv").string()));
}

TEST(TrajectoryScenario, TheControllerTracksItWithItsJerkFeedForward) {
  const Cell cell;
  const Scenario sc = load_scenario(cell.scenario("  limits:\n    acceleration: 5\n    jerk: 50\n"),
                                    {{"placement", "split"}, {"network.t_max_ms", "30"}});
  const auto run = study::run_scenario(sc, false);
  ASSERT_TRUE(run.metrics.finite);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(run.metrics.rms_deg[i], 0.05) << "joint " << i + 1;
    EXPECT_LT(run.metrics.max_abs_deg[i], 0.5) << "joint " << i + 1;
  }
}

}  // namespace
}  // namespace splitloop::scenario
