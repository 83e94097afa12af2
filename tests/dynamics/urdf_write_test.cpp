// Writing URDF: a spec written by to_urdf loads back as the same spec (any
// arm: arbitrary origins and axes, prismatic joints, poses at gimbal lock);
// update_urdf writes new mass properties and friction into a user's URDF,
// keeps everything else, and gives the same dynamics as the spec.

#include <fstream>
#include <sstream>

#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "support/random_arm.hpp"
#include "support/test_support.hpp"

namespace splitloop::dynamics {
namespace {

using ::testing::HasSubstr;

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

double max_abs(const Mat3& m) { return m.cwiseAbs().maxCoeff(); }

void expect_same_spec(const ModelSpec& a, const ModelSpec& b, double tol) {
  ASSERT_EQ(a.joints.size(), b.joints.size());
  for (std::size_t i = 0; i < a.joints.size(); ++i) {
    const JointSpec &x = a.joints[i], &y = b.joints[i];
    SCOPED_TRACE(x.name);
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.link, y.link);
    EXPECT_EQ(x.type, y.type);
    EXPECT_LE(max_abs(x.origin_rotation - y.origin_rotation), tol);
    EXPECT_LE((x.origin_translation - y.origin_translation).cwiseAbs().maxCoeff(), tol);
    EXPECT_LE((x.axis - y.axis).cwiseAbs().maxCoeff(), tol);
    EXPECT_NEAR(x.inertial.mass, y.inertial.mass, tol);
    EXPECT_LE((x.inertial.com - y.inertial.com).cwiseAbs().maxCoeff(), tol);
    EXPECT_LE(max_abs(x.inertial.inertia - y.inertial.inertia), tol);
    EXPECT_EQ(x.limits.lower, y.limits.lower);
    EXPECT_EQ(x.limits.upper, y.limits.upper);
    EXPECT_EQ(x.limits.velocity, y.limits.velocity);
    EXPECT_EQ(x.limits.effort, y.limits.effort);
    EXPECT_EQ(x.friction.viscous, y.friction.viscous);
    EXPECT_EQ(x.friction.coulomb, y.friction.coulomb);
  }
}

TEST(UrdfWrite, ShippedRobotsRoundTrip) {
  for (const char* robot : {"smart3s2_planar.urdf", "panda.urdf"}) {
    SCOPED_TRACE(robot);
    const ModelSpec spec = load_urdf_spec(test::robot_path(robot));
    expect_same_spec(parse_urdf_spec(to_urdf(spec), "written"), spec, 1e-15);
  }
}

TEST(UrdfWrite, RandomArmsRoundTrip) {
  Rng rng(test::test_seed());
  for (int k = 0; k < 20; ++k) {
    ModelSpec spec = test::random_arm(rng, 1 + k % kMaxJoints);
    // origins at gimbal lock (pitch +-90 deg), where roll and yaw are one angle
    spec.joints[0].origin_rotation = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()).toRotationMatrix() *
                                     Eigen::AngleAxisd(0.3, Vec3::UnitX()).toRotationMatrix();
    if (spec.joints.size() > 1)
      spec.joints[1].origin_rotation =
          Eigen::AngleAxisd(0.7, Vec3::UnitZ()).toRotationMatrix() *
          Eigen::AngleAxisd(-M_PI / 2, Vec3::UnitY()).toRotationMatrix();
    expect_same_spec(parse_urdf_spec(to_urdf(spec), "written"), spec, 1e-14);
  }
}

TEST(UrdfWrite, ContinuousJointStaysContinuous) {
  Rng rng(test::test_seed());
  ModelSpec spec = test::random_arm(rng, 2, false);
  spec.joints[1].limits.lower = -JointLimits::kInf;
  spec.joints[1].limits.upper = JointLimits::kInf;
  const std::string xml = to_urdf(spec);
  EXPECT_THAT(xml, HasSubstr("type=\"continuous\""));
  expect_same_spec(parse_urdf_spec(xml, "written"), spec, 1e-14);
}

/// A URDF with fixed links inside bodies, visuals and an extension element.
const char* kPrior = R"(<?xml version="1.0"?>
<!-- the user's own comment -->
<robot name="two">
  <link name="base"><visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="50" velocity="2"/></joint>
  <link name="a"><inertial><mass value="2"/><origin xyz="0.1 0 0"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
    <visual><geometry><cylinder radius="0.05" length="0.3"/></geometry></visual></link>
  <joint name="weld" type="fixed"><parent link="a"/><child link="a_cover"/>
    <origin xyz="0.2 0 0" rpy="0 0.5 0"/></joint>
  <link name="a_cover"><inertial><mass value="0.3"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="j2" type="revolute"><parent link="a_cover"/><child link="b"/>
    <origin xyz="0.1 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="20" velocity="3"/>
    <dynamics damping="0.1"/></joint>
  <link name="b"><inertial><mass value="1"/><origin xyz="0.05 0 0"/>
    <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.003"/></inertial></link>
  <gazebo reference="b"><material>Gazebo/Grey</material></gazebo>
</robot>
)";

TEST(UrdfUpdate, WritesTheSpecAndKeepsTheRest) {
  ModelSpec spec = parse_urdf_spec(kPrior, "prior");
  spec.joints[0].inertial.mass *= 1.3;
  spec.joints[0].inertial.com = Vec3(0.12, 0.01, -0.02);
  spec.joints[0].inertial.inertia(0, 1) = spec.joints[0].inertial.inertia(1, 0) = 0.001;
  spec.joints[1].inertial.mass = 0.8;
  spec.joints[0].friction = {1.5, 2.5};
  spec.joints[1].friction = {0.25, 0.75};
  const std::string xml = update_urdf(kPrior, spec, "prior");
  expect_same_spec(parse_urdf_spec(xml, "updated"), spec, 1e-15);
  EXPECT_THAT(xml, HasSubstr("the user's own comment"));
  EXPECT_THAT(xml, HasSubstr("<gazebo reference=\"b\">"));
  EXPECT_THAT(xml, HasSubstr("<cylinder radius=\"0.05\" length=\"0.3\""));
  // the cover's mass now lives in link a's inertial, not twice
  std::size_t inertials = 0;
  for (auto at = xml.find("<inertial>"); at != std::string::npos;
       at = xml.find("<inertial>", at + 1))
    ++inertials;
  EXPECT_EQ(inertials, 2u);
  const Model m(parse_urdf_spec(xml, "updated")), ref(spec);
  EXPECT_NEAR(m.total_mass(), ref.total_mass(), 1e-15);
}

TEST(UrdfUpdate, RefusesASpecOfAnotherRobot) {
  const ModelSpec other = load_urdf_spec(test::robot_path("smart3s2_planar.urdf"));
  EXPECT_THAT(test::error_of([&] { (void)update_urdf(kPrior, other, "prior"); }),
              HasSubstr("prior: moving joints: expected 3, found 2"));
  ModelSpec renamed = parse_urdf_spec(kPrior, "prior");
  renamed.joints[1].name = "elbow";
  EXPECT_THAT(test::error_of([&] { (void)update_urdf(kPrior, renamed, "prior"); }),
              HasSubstr("joint 'elbow' moving link 'b'"));
}

TEST(UrdfUpdate, ShippedRobotsUpdateToTheirOwnDynamics) {
  for (const char* robot : {"smart3s2_planar.urdf", "panda.urdf"}) {
    SCOPED_TRACE(robot);
    const std::string text = read(test::robot_path(robot));
    const ModelSpec spec = parse_urdf_spec(text, robot);
    expect_same_spec(parse_urdf_spec(update_urdf(text, spec, robot), "updated"), spec, 1e-14);
  }
}

}  // namespace
}  // namespace splitloop::dynamics
