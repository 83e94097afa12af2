// URDF loading: the shipped robots load with the expected structure, fixed
// joints merge into their moving body, and every kind of bad file is refused
// with one clear message naming the file, the element and what was expected.

#include "splitloop/dynamics/urdf.hpp"

#include <filesystem>
#include <fstream>

#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/algorithms.hpp"
#include "support/test_support.hpp"

namespace splitloop::dynamics {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::string bad(const std::string& name) { return test::source_path("tests/data/urdf/" + name); }

/// The message load_urdf throws, or "" if it did not throw.
std::string load_error(const std::string& path) {
  return test::error_of([&] { (void)load_urdf(path); });
}

TEST(UrdfLoad, Smart3s2Structure) {
  const Model m = load_urdf(test::robot_path("smart3s2_planar.urdf"));
  EXPECT_EQ(m.name(), "smart3s2_planar");
  EXPECT_EQ(m.spec().base_link, "base_link");
  ASSERT_EQ(m.nv(), 3);
  EXPECT_EQ(m.joint(0).name, "joint1");
  EXPECT_EQ(m.joint(2).link, "link3");
  EXPECT_NEAR(m.total_mass(), 55.0, 1e-12);
  EXPECT_EQ(m.joint_index("joint2"), 1);
  EXPECT_EQ(m.joint_index("nope"), -1);
}

TEST(UrdfLoad, PandaStructure) {
  const Model m = load_urdf(test::robot_path("panda.urdf"));
  ASSERT_EQ(m.nv(), 7);
  EXPECT_EQ(m.joint(6).name, "panda_joint7");
  EXPECT_DOUBLE_EQ(m.joint(3).limits.upper, -0.0698);
  EXPECT_DOUBLE_EQ(m.joint(4).limits.effort, 12.0);
}

TEST(UrdfLoad, FixedJointsMergeIntoTheMovingBody) {
  const Model m = load_urdf(bad("fixed_merge_split.urdf"));
  ASSERT_EQ(m.nv(), 2);
  const Inertial& body = m.joint(1).inertial;
  EXPECT_NEAR(body.mass, 1.0 + 0.5 + 0.2, 1e-12);
  // centre of mass of the three links, computed here from the file's numbers
  const Mat3 Rweld = Eigen::AngleAxisd(0.5, Vec3::UnitZ()).toRotationMatrix();
  const Mat3 Rsensor = Eigen::AngleAxisd(0.4, Vec3::UnitY()).toRotationMatrix();
  const Vec3 c_a(0, 0.1, 0.1);
  const Vec3 c_b = Vec3(0, 0, 0.3) + Rweld * Vec3(0.05, 0, 0.05);
  const Vec3 c_s = Vec3(0, -0.05, 0) + Rsensor * Vec3(0, 0, 0.02);
  const Vec3 com = (1.0 * c_a + 0.5 * c_b + 0.2 * c_s) / 1.7;
  EXPECT_LE((body.com - com).norm(), 1e-12);
}

TEST(UrdfLoad, ContinuousJointHasNoPositionLimits) {
  const std::string xml = R"(<robot name="wheel"><link name="b"/>
    <joint name="spin" type="continuous"><parent link="b"/><child link="w"/><axis xyz="0 0 1"/>
      <limit effort="5" velocity="10"/></joint>
    <link name="w"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  </robot>)";
  const Model m(parse_urdf_spec(xml, "inline"));
  EXPECT_TRUE(std::isinf(m.joint(0).limits.lower));
  EXPECT_DOUBLE_EQ(m.joint(0).limits.effort, 5.0);
}

TEST(UrdfLoad, PrismaticJoint) {
  const std::string xml = R"(<robot name="slider"><link name="b"/>
    <joint name="rail" type="prismatic"><parent link="b"/><child link="cart"/><axis xyz="1 0 0"/>
      <limit lower="-0.5" upper="0.5" effort="100" velocity="1"/></joint>
    <link name="cart"><inertial><mass value="3"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  </robot>)";
  const Model m(parse_urdf_spec(xml, "inline"));
  ASSERT_EQ(m.nv(), 1);
  Data d(m);
  EXPECT_NEAR(crba(m, d, Vec::Zero(1))(0, 0), 3.0, 1e-12);
  // a horizontal rail: no gravity load; pushing accelerates the cart as F/m
  EXPECT_NEAR(gravity(m, d, Vec::Zero(1))[0], 0.0, 1e-12);
  Vec u(1);
  u << 6.0;
  ASSERT_EQ(forward_dynamics(m, d, Vec::Zero(1), Vec::Zero(1), u), Status::kOk);
  EXPECT_NEAR(d.qdd[0], 2.0, 1e-12);
}

struct BadCase {
  const char* file;
  std::vector<const char*> fragments;
};

// Readable test logs: gtest otherwise dumps the parameter's raw bytes.
void PrintTo(const BadCase& c, std::ostream* os) { *os << c.file; }

class BadUrdf : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadUrdf, GivesOneClearMessage) {
  const BadCase& c = GetParam();
  const std::string path = bad(c.file);
  const std::string msg = load_error(path);
  ASSERT_FALSE(msg.empty()) << c.file << " was accepted";
  EXPECT_THAT(msg, HasSubstr(path)) << "the message must name the file";
  for (const char* f : c.fragments) EXPECT_THAT(msg, HasSubstr(f));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadUrdf,
    ::testing::Values(
        BadCase{"does_not_exist.urdf", {"no such file"}}, BadCase{"empty.urdf", {"malformed XML"}},
        BadCase{"malformed.urdf", {"malformed XML", ":5:"}},
        BadCase{"not_a_robot.urdf", {"expected a <robot> root element", "found <sdf>"}},
        BadCase{"missing_inertial.urdf",
                {"<link name=\"link2\">", "expected an <inertial>", "joint 'j2'", "found none"}},
        BadCase{"floating_joint.urdf",
                {"<joint name=\"free\">", "expected revolute, continuous, prismatic or fixed",
                 "found 'floating'"}},
        BadCase{"planar_joint.urdf", {"<joint name=\"slider2d\">", "found 'planar'"}},
        BadCase{"unknown_joint_type.urdf",
                {":4: <joint name=\"ball\"> type", "planar, found 'spherical'"}},
        BadCase{"branching.urdf",
                {"<link name=\"torso\">", "expected a serial chain", "'left_shoulder'",
                 "'right_shoulder'"}},
        BadCase{"revolute_without_limit.urdf", {"not a valid URDF", "limit"}},
        BadCase{"bad_inertia.urdf", {"joint 'j1'", "triangle inequality"}},
        BadCase{"negative_mass.urdf", {"joint 'j1'", "mass", "found -2"}},
        BadCase{"zero_axis.urdf", {"<joint name=\"j1\"> <axis xyz>", "expected a non-zero vector"}},
        BadCase{"no_moving_joint.urdf", {"expected at least one moving joint"}},
        BadCase{"mimic_joint.urdf", {"<joint name=\"j2\">", "mimic"}},
        BadCase{"massless_tip.urdf", {"joint 'j1'", "mass or inertia"}}),
    [](const ::testing::TestParamInfo<BadCase>& param_info) {
      return test::FileStemName{}(
          ::testing::TestParamInfo<std::string>(param_info.param.file, param_info.index));
    });

TEST(BadUrdfCapacity, MoreJointsThanCapacity) {
  std::string xml = "<robot name=\"long\"><link name=\"l0\"/>";
  for (int i = 1; i <= kMaxJoints + 1; ++i) {
    xml += cat("<joint name=\"j", i, "\" type=\"revolute\"><parent link=\"l", i - 1,
               "\"/><child link=\"l", i,
               "\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" "
               "velocity=\"1\"/></joint>");
    xml += cat("<link name=\"l", i,
               "\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" "
               "iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>");
  }
  xml += "</robot>";
  const auto path = std::filesystem::temp_directory_path() / "splitloop_13_joints.urdf";
  std::ofstream(path) << xml;
  const std::string msg = load_error(path.string());
  EXPECT_THAT(msg, AllOf(HasSubstr(path.string()), HasSubstr("at most 12 moving joints"),
                         HasSubstr("'j13'")));
  std::filesystem::remove(path);
}

TEST(BadUrdfCapacity, DirectoryIsNotAFile) {
  EXPECT_THAT(load_error(test::source_path("config")), HasSubstr("not a regular file"));
}

}  // namespace
}  // namespace splitloop::dynamics
