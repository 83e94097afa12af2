// Every law tracks the sinusoid on the nominal plant (true = identified, no
// sensor or network imperfection), through the real node and co-simulation
// code; the split blocks add up to the full controller when n^ is fresh.

#include "splitloop/control/controller.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/experiment/runner.hpp"
#include "support/test_support.hpp"

namespace splitloop {
namespace {

experiment::Scenario nominal(const std::string& law, node::Placement p) {
  experiment::Scenario s = experiment::scenario_from_text(
      "robot: {urdf: " + test::robot_path("smart3s2_planar.urdf") +
          "}\n"
          "plant: {quantisation_rad: 0}\n"
          "uncertainty: {sign_smoothing: 0.01}\n"
          "controller: {law: " +
          law +
          ", sign_smoothing: 0.01}  # the plant's own friction shape\n"
          "reference: {type: sin}\n"
          "duration_s: 4\nsettling_s: 1\nnetwork: {t_max_ms: 0}\n",
      "nominal");
  s.placement = p;
  return s;
}

class EveryLaw : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryLaw, TracksOnTheNominalPlant) {
  for (node::Placement p :
       {node::Placement::kLocal, node::Placement::kCentral, node::Placement::kSplit}) {
    const experiment::RunOutcome r = experiment::run_scenario(nominal(GetParam(), p), false);
    const double worst = r.metrics.rms_settled_deg.maxCoeff();
    std::cout << "[ measured ] " << GetParam() << " " << node::to_string(p) << " settled RMS [deg] "
              << r.metrics.rms_settled_deg.transpose() << "\n";
    // the sinusoid's amplitude is 30-40 deg: every law must be two orders better
    EXPECT_LT(worst, 0.3) << GetParam() << " in " << node::to_string(p);
    EXPECT_TRUE(r.metrics.finite);
    EXPECT_EQ(r.metrics.controller_faults, 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(Laws, EveryLaw, ::testing::Values("sosm", "pd", "smc", "super_twisting"));

TEST(Blocks, SplitEqualsFullWhenTheModelTermIsFresh) {
  const dynamics::Model model = dynamics::load_urdf(test::robot_path("smart3s2_planar.urdf"));
  control::ControllerConfig cfg;
  cfg.identified = &model;
  cfg.reference = experiment::paper_reference(control::ReferenceType::kSin, 3);
  cfg.law.sosm.w_max = Vec3(230, 1330, 10220);
  for (bool friction_on_rc : {false, true}) {
    cfg.friction_on_rc = friction_on_rc;
    control::InverseDynamicsController full;
    control::HBlock h;
    control::LwBlock lw;
    full.configure(cfg);
    h.configure(cfg);
    lw.configure(cfg);
    Rng rng(test::test_seed());
    control::ControllerOutput of, oh, ol;
    for (int k = 0; k < 50; ++k) {
      const Vec q = test::random_vec(rng, 3, -1, 1), v = test::random_vec(rng, 3, -1, 1);
      const TimeNs t = k * kNsPerMs;
      ASSERT_EQ(full.update({t, q, v, nullptr}, of), Status::kOk);
      ASSERT_EQ(h.update({t, q, v, nullptr}, oh), Status::kOk);
      ASSERT_EQ(lw.update({t, q, v, &oh.n_hat}, ol), Status::kOk);
      EXPECT_LE(test::rel_error(ol.u, of.u), 1e-12) << "friction_on_rc " << friction_on_rc;
    }
  }
}

TEST(Blocks, LwHoldsAgainstGravityBeforeTheFirstModelTerm) {
  const dynamics::Model model = dynamics::load_urdf(test::robot_path("smart3s2_planar.urdf"));
  control::ControllerConfig cfg;
  cfg.identified = &model;
  cfg.reference = experiment::paper_reference(control::ReferenceType::kSin, 3);
  cfg.law.sosm.w_max = Vec3(230, 1330, 10220);
  control::LwBlock lw;
  lw.configure(cfg);
  control::ControllerOutput out;
  const Vec q = Vec3(0.3, -0.2, 0.1), v = Vec::Zero(3);
  EXPECT_EQ(lw.update({0, q, v, nullptr}, out), Status::kNoData);
  EXPECT_TRUE(all_finite(out.u));
}

TEST(Blocks, RefuseNonFiniteInputsAndKeepTheirOutput) {
  const dynamics::Model model = dynamics::load_urdf(test::robot_path("smart3s2_planar.urdf"));
  control::ControllerConfig cfg;
  cfg.identified = &model;
  cfg.reference = experiment::paper_reference(control::ReferenceType::kSin, 3);
  cfg.law.sosm.w_max = Vec3(230, 1330, 10220);
  control::InverseDynamicsController full;
  full.configure(cfg);
  control::ControllerOutput out;
  const Vec q = Vec3(0.1, 0.2, 0.3), v = Vec::Zero(3);
  ASSERT_EQ(full.update({0, q, v, nullptr}, out), Status::kOk);
  const Vec before = out.u;
  Vec bad = q;
  bad[1] = std::nan("");
  EXPECT_EQ(full.update({kNsPerMs, bad, v, nullptr}, out), Status::kInvalid);
  EXPECT_EQ(out.u, before);
}

}  // namespace
}  // namespace splitloop
