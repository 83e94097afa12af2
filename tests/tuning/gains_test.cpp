// tune() against bounds worked out by hand: a one-joint prismatic arm (its
// inertia is its mass, gravity acts across the axis, so B and n are known in
// closed form) on a sinusoid, with one error at a time.

#include "splitloop/tuning/gains.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "splitloop/core/error.hpp"

namespace splitloop::tuning {
namespace {

constexpr double kMass = 2.0;     // [kg]
constexpr double kA = 0.1;        // reference amplitude [m]
constexpr double kF = 0.5;        // [Hz]
const double kW = 2 * M_PI * kF;  // [rad/s]
constexpr double kBeta = 10.0;

dynamics::ModelSpec slider(double viscous = 0.0, double coulomb = 0.0) {
  dynamics::ModelSpec s;
  s.name = "slider";
  s.base_link = "base";
  dynamics::JointSpec j;
  j.name = "x";
  j.link = "carriage";
  j.type = dynamics::JointType::kPrismatic;
  j.axis = Vec3::UnitX();
  j.inertial.mass = kMass;
  j.inertial.inertia = Mat3::Identity() * 0.01;
  j.friction.viscous = viscous;
  j.friction.coulomb = coulomb;
  s.joints.push_back(j);
  return s;
}

TuningProblem problem(const dynamics::ModelSpec& model) {
  TuningProblem p;
  p.model = p.plant = model;
  p.reference.type = control::ReferenceType::kSin;
  p.reference.base = Vec::Zero(1);
  p.reference.amplitude = Vec::Constant(1, kA);
  p.reference.frequency_hz = kF;
  p.duration_s = 4.0;
  p.beta = kBeta;
  p.alpha_star = 0.9;
  return p;
}

TEST(SufficientWmax, IsBartoliniFerrarraUsaisCondition) {
  // G1 = G2 = 1, alpha* = 0.9: max(F / 0.9, 4 F / 2.1) = 4 F / 2.1
  EXPECT_NEAR(sufficient_w_max(2.1, 1.0, 1.0, 0.9), 4.0, 1e-12);
  // alpha* small: the first term rules
  EXPECT_NEAR(sufficient_w_max(1.0, 1.0, 1.0, 0.2), 5.0, 1e-12);
  // alpha* >= 3 G1 / G2: no W_max works
  EXPECT_TRUE(std::isinf(sufficient_w_max(1.0, 0.5, 2.0, 0.9)));
}

TEST(Tune, AnExactModelNeedsNothing) {
  const TuningResult r = tune(problem(slider(3.0, 1.0)), {.samples = 4});
  EXPECT_LT(r.f[0], 1e-6);
  EXPECT_LT(r.w_max[0], 1e-5);
  EXPECT_NEAR(r.g_min[0], 1.0, 1e-12);
  EXPECT_NEAR(r.g_max[0], 1.0, 1e-12);
}

TEST(Tune, MassErrorGivesTheClosedFormBound) {
  // B = (1 + p) m: y* = (1 + p) a, eta = p a, w_eq = p (a' + beta a),
  // G = 1 / (1 + p); the worst corner of +-p is -p:
  // F = p / (1 - p) A w^2 sqrt(w^2 + beta^2).
  const double p = 0.2;
  TuningProblem pr = problem(slider());
  pr.uncertainty.mass_pct = {100 * p};
  const TuningResult r = tune(pr, {.samples = 32});
  const double f = p / (1 - p) * kA * kW * kW * std::sqrt(kW * kW + kBeta * kBeta);
  EXPECT_NEAR(r.f[0], f, 1e-4 * f);
  EXPECT_NEAR(r.g_min[0], 1 / (1 + p), 1e-9);
  EXPECT_NEAR(r.g_max[0], 1 / (1 - p), 1e-9);
  EXPECT_NEAR(r.w_required[0], sufficient_w_max(r.f[0], r.g_min[0], r.g_max[0], 0.9), 1e-9);
  EXPECT_NEAR(r.w_max[0], 2.0 * r.w_required[0], 1e-9);  // one joint: no coupling
  EXPECT_NEAR(r.margin_of(r.w_max)[0], 2.0, 1e-9);
}

TEST(Tune, TheModelTermsAgeEntersSplitsBound) {
  // Exact model, viscous friction Fv, n^ used `age` late: eta = -Fv (v(t - age) - v(t)) / m,
  // a sinusoid of amplitude 2 A w sin(w age / 2) Fv / m, times sqrt(w^2 + beta^2).
  const double fv = 4.0, age = 0.05;
  TuningProblem pr = problem(slider(fv));
  pr.model_term_age_s = age;
  const TuningResult r = tune(pr, {.samples = 2});
  const double f =
      fv / kMass * 2 * kA * kW * std::sin(kW * age / 2) * std::sqrt(kW * kW + kBeta * kBeta);
  EXPECT_NEAR(r.f[0], f, 2e-3 * f);
  EXPECT_LT(r.f_model[0], 1e-6);  // fresh, the model is exact
  EXPECT_NEAR(r.age_jump[0], fv / kMass * 2 * kA * kW * std::sin(kW * age / 2), 1e-3);
  // with the friction on the RC (fresh), the MC's n^ holds nothing that moves
  pr.friction_on_rc = true;
  EXPECT_LT(tune(pr, {.samples = 2}).f[0], 1e-6);
}

TEST(Tune, ACoulombReversalIsAJumpNotPartOfF) {
  // Coulomb off by p: eta = p Fc sgn(v) / m, constant between reversals:
  // F = beta p Fc / m, and each reversal is a jump of 2 p Fc / m.
  const double fc = 3.0, p = 0.2;
  TuningProblem pr = problem(slider(0.0, fc));
  pr.uncertainty.coulomb_pct = {100 * p};
  const TuningResult r = tune(pr, {.samples = 16});
  EXPECT_NEAR(r.f[0], kBeta * p * fc / kMass, 1e-9);
  EXPECT_NEAR(r.eta_jump[0], 2 * p * fc / kMass, 1e-9);
  EXPECT_GT(r.excluded_points, 0);
  // the Stribeck peak is smooth: it is in F, and F grows with it
  pr.uncertainty.stribeck_ratio = 1.5;
  pr.uncertainty.stribeck_velocity = {0.05};
  EXPECT_GT(tune(pr, {.samples = 16}).f[0], r.f[0] * 1.5);
}

TEST(Tune, TheSamplesCoverTheBoxCorners) {
  // a mass error of +p only in the profile: sample 0 alone sees G < 1; the
  // corners also see -p
  TuningProblem pr = problem(slider());
  pr.uncertainty.mass_pct = {10};
  EXPECT_NEAR(tune(pr, {.samples = 1}).g_max[0], 1 / 1.1, 1e-9);
  EXPECT_NEAR(tune(pr, {.samples = 16}).g_max[0], 1 / 0.9, 1e-9);
}

TEST(Tune, RefusesWhatItCannotBound) {
  TuningProblem pr = problem(slider());
  const auto refused = [&](const TuningProblem& p, const TuningOptions& o, const char* what) {
    try {
      tune(p, o);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr(what));
      EXPECT_THAT(e.what(), ::testing::HasSubstr("expected"));
    }
  };
  TuningProblem bad = pr;
  bad.alpha_star = 0.0;
  refused(bad, {}, "alpha_star");
  bad = pr;
  bad.duration_s = -1;
  refused(bad, {}, "duration");
  bad = pr;
  bad.plant.joints.push_back(bad.plant.joints[0]);
  refused(bad, {}, "true robot");
  refused(pr, {.samples = 0}, "samples");
  refused(pr, {.margin = 0.5}, "margin");
  refused(pr, {.step_s = 0.0}, "step");
  // a model so far off that G2 > 3 G1 / alpha*: no W_max
  bad = pr;
  bad.uncertainty.mass_pct = {80};
  refused(bad, {.samples = 8}, "G_ii");
}

}  // namespace
}  // namespace splitloop::tuning
