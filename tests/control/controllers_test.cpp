// Every law tracks the sinusoid on the nominal plant (true = identified, no
// sensor or network imperfection), through the real node and co-simulation
// code; the split blocks add up to the full controller when n^ is fresh.

#include "splitloop/control/controller.hpp"
#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/scenario/scenario.hpp"
#include "splitloop/study/runner.hpp"
#include "support/test_support.hpp"

namespace splitloop {
namespace {

scenario::Scenario nominal(const std::string& law, node::Placement p) {
  scenario::Scenario s =
      scenario::scenario_from_text("robot: {urdf: " + test::robot_path("smart3s2_planar.urdf") +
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

/// The paper's sinusoid and Table 1's gains on `model`.
control::ControllerConfig paper_sin(const dynamics::Model& model) {
  control::ControllerConfig cfg;
  cfg.identified = &model;
  cfg.reference = control::paper_reference(control::ReferenceType::kSin, 3);
  cfg.law.sosm.w_max = Vec3(230, 1330, 10220);
  return cfg;
}

/// Two full controllers, configured `a` and `b`, fed the same 50 random
/// states; `check(v, out_a, out_b, b's controller)` after each.
template <typename Check>
void side_by_side(const control::ControllerConfig& a, const control::ControllerConfig& b,
                  Check check) {
  control::InverseDynamicsController ca, cb;
  ca.configure(a);
  cb.configure(b);
  Rng rng(test::test_seed());
  control::ControllerOutput oa, ob;
  for (int k = 0; k < 50; ++k) {
    const Vec q = test::random_vec(rng, 3, -1, 1), v = test::random_vec(rng, 3, -1, 1);
    ASSERT_EQ(ca.update({k * kNsPerMs, q, v, nullptr}, oa), Status::kOk);
    ASSERT_EQ(cb.update({k * kNsPerMs, q, v, nullptr}, ob), Status::kOk);
    check(v, oa, ob, cb);
  }
}

class EveryLaw : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryLaw, TracksOnTheNominalPlant) {
  for (node::Placement p :
       {node::Placement::kLocal, node::Placement::kCentral, node::Placement::kSplit}) {
    const results::RunOutcome r = study::run_scenario(nominal(GetParam(), p), false);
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
  control::ControllerConfig cfg = paper_sin(model);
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
  control::ControllerConfig cfg = paper_sin(model);
  control::LwBlock lw;
  lw.configure(cfg);
  control::ControllerOutput out;
  const Vec q = Vec3(0.3, -0.2, 0.1), v = Vec::Zero(3);
  EXPECT_EQ(lw.update({0, q, v, nullptr}, out), Status::kNoData);
  // at rest its own model's gravity stands in for n^ (friction at v = 0 is
  // none), on top of B^ y: the value is known
  dynamics::Data d(model);
  const Vec g = dynamics::gravity(model, d, q);
  const Vec expected = dynamics::crba(model, d, q) * out.y + g;
  EXPECT_LE((out.u - expected).cwiseAbs().maxCoeff(), 1e-9 * g.cwiseAbs().maxCoeff())
      << "u " << out.u.transpose() << ", B^ y + g^ " << expected.transpose();
}

TEST(Blocks, RefuseNonFiniteInputsAndKeepTheirOutput) {
  const dynamics::Model model = dynamics::load_urdf(test::robot_path("smart3s2_planar.urdf"));
  control::ControllerConfig cfg = paper_sin(model);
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

// controller.friction_velocity: reference. While the reference moves, the
// friction term is the model's friction at the reference's velocity,
// whatever the estimate says; every other term is the same as with the estimate.
TEST(FrictionVelocity, ReferenceTakesTheFrictionAtTheReferencesVelocity) {
  const dynamics::Model model = dynamics::load_urdf(test::robot_path("smart3s2_planar.urdf"));
  control::ControllerConfig cfg = paper_sin(model);
  cfg.friction_on_rc = true;  // the LW block computes the friction (split)
  for (bool lw_block : {false, true}) {
    control::ControllerConfig ref_cfg = cfg;
    ref_cfg.friction_velocity = control::FrictionVelocity::kReference;
    control::InverseDynamicsController full_est, full_ref;
    control::LwBlock lw_est, lw_ref;
    control::HBlock h;
    full_est.configure(cfg);
    full_ref.configure(ref_cfg);
    lw_est.configure(cfg);
    lw_ref.configure(ref_cfg);
    h.configure(ref_cfg);  // friction on the RC: the H block leaves it out, allowed
    control::ModelTerms terms;
    terms.configure(model, Vec());
    Rng rng(test::test_seed());
    control::ControllerOutput oe, orf, oh;
    for (int k = 0; k < 50; ++k) {
      const Vec q = test::random_vec(rng, 3, -1, 1), v = test::random_vec(rng, 3, -1, 1);
      const TimeNs t = k * kNsPerMs;
      if (lw_block) {
        ASSERT_EQ(h.update({t, q, v, nullptr}, oh), Status::kOk);
        ASSERT_EQ(lw_est.update({t, q, v, &oh.n_hat}, oe), Status::kOk);
        ASSERT_EQ(lw_ref.update({t, q, v, &oh.n_hat}, orf), Status::kOk);
      } else {
        ASSERT_EQ(full_est.update({t, q, v, nullptr}, oe), Status::kOk);
        ASSERT_EQ(full_ref.update({t, q, v, nullptr}, orf), Status::kOk);
      }
      const Vec& v_ref =
          lw_block ? lw_ref.tracker().reference().v : full_ref.tracker().reference().v;
      ASSERT_GT((v_ref - v).norm(), 0.1);        // the two velocities differ: the test can fail
      const Vec at_ref = terms.friction(v_ref);  // a copy: friction() returns its workspace
      const Vec want = at_ref - terms.friction(v);
      const Vec got = orf.u - oe.u;
      EXPECT_LE((got - want).norm(), 1e-9 * (1 + want.norm())) << (lw_block ? "LW" : "full");
      EXPECT_EQ(orf.y, oe.y);  // the law is not touched
    }
  }
}

// Where the reference rests (q_d' = 0 exactly, a step's hold) the estimate
// decides which way the friction acts: the same torque as the paper's.
// Where the reference rests, the friction is compensated at the velocity the
// law asks for, its sliding variable s = beta (q_d - q) - q': toward the
// reference, never away (the estimate's sign at rest is noise).
TEST(FrictionVelocity, WhereTheReferenceRestsTheLawsSlidingVariableIsUsed) {
  const dynamics::Model model = dynamics::load_urdf(test::robot_path("smart3s2_planar.urdf"));
  control::ControllerConfig cfg = paper_sin(model);
  cfg.reference = control::paper_reference(control::ReferenceType::kStep, 3);
  cfg.sign_smoothing = Vec3(0.02, 0.02, 0.05);
  control::ControllerConfig ref_cfg = cfg;
  ref_cfg.friction_velocity = control::FrictionVelocity::kReference;
  control::ModelTerms terms;
  terms.configure(model, cfg.sign_smoothing, cfg.coulomb_fraction);
  side_by_side(cfg, ref_cfg, [&](const Vec& v, const auto& oe, const auto& orf, const auto& ref) {
    ASSERT_EQ(ref.tracker().reference().v, Vec::Zero(3));
    const Vec s = ref.tracker().law().sliding();
    const Vec at_v = terms.friction(v);
    const Vec at_s = terms.friction(s);
    EXPECT_LE(test::rel_error(Vec(orf.u - oe.u), Vec(at_s - at_v)), 1e-9);
    for (int i = 0; i < 3; ++i)  // its Coulomb part pushes the way s points
      EXPECT_GE((at_s[i] - model.joint(i).friction.viscous * s[i]) * s[i], 0.0);
  });
}

TEST(FrictionVelocity, SplitWithoutTheFrictionOnTheRcIsRefused) {
  const dynamics::Model model = dynamics::load_urdf(test::robot_path("smart3s2_planar.urdf"));
  control::ControllerConfig cfg = paper_sin(model);
  cfg.friction_velocity = control::FrictionVelocity::kReference;
  control::HBlock h;
  EXPECT_THROW(h.configure(cfg), Error);
  const std::string yaml = "robot: {urdf: " + test::robot_path("smart3s2_planar.urdf") +
                           "}\ncontroller: {friction_velocity: reference}\nplacement: ";
  try {
    (void)scenario::scenario_from_text(yaml + "split\n", "split");
    ADD_FAILURE() << "split with the friction on the MC's reference accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("friction_velocity"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("friction_on_rc"));
  }
  EXPECT_NO_THROW((void)scenario::scenario_from_text(yaml + "local\n", "local"));
  EXPECT_NO_THROW((void)scenario::scenario_from_text(
      "robot: {urdf: " + test::robot_path("smart3s2_planar.urdf") +
          "}\ncontroller: {friction_velocity: reference, friction_on_rc: true}\nplacement: split\n",
      "split_on_rc"));
}

// controller.coulomb_fraction: the controller compensates that share of the
// model's Coulomb friction, the rest of the model unchanged.
TEST(CoulombFraction, CompensatesThatShareOfTheModelsCoulombFriction) {
  const dynamics::Model model = dynamics::load_urdf(test::robot_path("smart3s2_planar.urdf"));
  control::ControllerConfig cfg = paper_sin(model);
  control::ControllerConfig part = cfg;
  part.coulomb_fraction = 0.6;
  side_by_side(cfg, part, [&](const Vec& v, const auto& of, const auto& op, const auto&) {
    for (int i = 0; i < 3; ++i) {
      const double fc = model.joint(i).friction.coulomb;
      ASSERT_GT(std::abs(v[i]), 0.0);
      EXPECT_NEAR(op.u[i] - of.u[i], -0.4 * fc * (v[i] > 0 ? 1 : -1), 1e-9 * (1 + fc))
          << "joint " << i + 1;
    }
  });
  control::InverseDynamicsController partial;
  for (double bad : {-0.1, 1.5, std::nan("")}) {
    part.coulomb_fraction = bad;
    EXPECT_THROW(partial.configure(part), Error) << bad;
  }
  try {
    (void)scenario::scenario_from_text("robot: {urdf: " + test::robot_path("smart3s2_planar.urdf") +
                                           "}\ncontroller: {coulomb_fraction: 1.5}\n",
                                       "fraction");
    ADD_FAILURE() << "coulomb_fraction 1.5 accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("coulomb_fraction"));
  }
}

// What it is for: the Coulomb term switches with the reference's velocity,
// which has no estimator lag, so it stops pushing the wrong way for a few
// milliseconds at every reversal. Table 2's sinusoid, central at 0 ms, seed 1:
// joint 3's error halves (docs/controller.md has the figures over 10 seeds).
TEST(FrictionVelocity, ReferenceCutsJoint3sErrorOnTable2sSinusoid) {
  const auto run = [](const std::string& mode) {
    scenario::Scenario s =
        scenario::load_scenario(test::source_path("config/experiments/table2.yaml"),
                                {{"placement", "central"},
                                 {"network.t_max_ms", "0"},
                                 {"controller.friction_velocity", mode},
                                 {"controller.sign_smoothing", "0.01"}});
    return study::run_scenario(s, false).metrics.rms_deg;
  };
  const Vec est = run("estimated"), ref = run("reference");
  std::cout << "[ measured ] joint RMS [deg], friction on the estimate " << est.transpose()
            << ", on the reference " << ref.transpose() << "\n";
  EXPECT_LT(ref[2], 0.7 * est[2]);
  for (int j = 0; j < 2; ++j) EXPECT_LT(ref[j], 1.1 * est[j]) << "joint " << j + 1;
}

// The law registry (control::kLaws): every law type has its row, the row
// makes that law, names match the name table, and every law loads from a
// scenario by its name (its block read by the scenario's reader).
TEST(LawRegistry, EveryLawHasItsRowAndLoadsByName) {
  ASSERT_EQ(control::kLaws.size(), control::kLawNames.size());
  for (std::size_t i = 0; i < control::kLaws.size(); ++i) {
    const control::LawInfo& row = control::kLaws[i];
    EXPECT_EQ(&control::law_info(row.type), &row);
    control::LawSpec spec;
    spec.type = row.type;
    spec.sosm.w_max = Vec3(230, 1330, 10220);
    spec.super_twisting = control::SuperTwistingSpec::from_w_max(10, spec.sosm.w_max);
    spec.pd.kp = spec.pd.kd = spec.smc.k = Vec3(1, 1, 1);
    EXPECT_EQ(control::make_law(spec)->name(), row.name);
    EXPECT_EQ(name_of(control::kLawNames, row.type), row.name);
    const scenario::Scenario sc =
        scenario::load_scenario(test::source_path("config/experiments/table2.yaml"),
                                {{"controller.law", std::string(row.name)}});
    EXPECT_EQ(sc.law.type, row.type) << row.name;
  }
}

}  // namespace
}  // namespace splitloop
