// The identification module on its own: the zero-phase filter and the
// derivatives, the base parameters (Y pi = Y_b K pi on random arms), the
// estimate on an exact synthetic log (noise-free: the true base parameters to
// rounding; with noise: within the standard deviations it reports), the
// physical realisation (exact where possible, nearest physical point and a
// note where not), the excitation (feasible, at rest at its ends, better
// conditioned than where it started) and every bad input refused.

#include <Eigen/Eigenvalues>
#include <cmath>

#include "splitloop/control/reference.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/regressor.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/identification/base_parameters.hpp"
#include "splitloop/identification/excitation.hpp"
#include "splitloop/identification/filter.hpp"
#include "splitloop/identification/identify.hpp"
#include "splitloop/identification/realise.hpp"
#include "support/random_arm.hpp"
#include "support/test_support.hpp"

namespace splitloop::identification {
namespace {

using ::testing::HasSubstr;

// ---- filter ----

TEST(Butterworth, HalfPowerAtTheCutoffUnityAtDcAndFallingAbove) {
  for (int order : {2, 4, 6, 8}) {
    const Butterworth f(order, 10.0, 1000.0);
    EXPECT_NEAR(f.gain(0.0), 1.0, 1e-12) << order;
    EXPECT_NEAR(f.gain(10.0), 1.0 / std::sqrt(2.0), 1e-9) << order;
    // an analogue Butterworth falls as (fc/f)^order; the bilinear one faster
    EXPECT_LT(f.gain(40.0), std::pow(10.0 / 40.0, order)) << order;
    EXPECT_EQ(static_cast<int>(f.sections().size()), order / 2);
  }
}

TEST(Butterworth, FiltfiltHasZeroPhaseAndTheSquaredGain) {
  const double rate = 1000.0, fc = 10.0;
  const Butterworth f(4, fc, rate);
  for (double freq : {1.0, 5.0, 10.0, 15.0}) {
    std::vector<double> x(4000);
    for (std::size_t k = 0; k < x.size(); ++k) x[k] = std::sin(2 * M_PI * freq * k / rate);
    std::vector<double> y = x;
    f.filtfilt(y);
    const double g2 = f.gain(freq) * f.gain(freq);
    // away from the ends: y = g^2 x sample by sample (no phase shift)
    double worst = 0.0;
    for (std::size_t k = 1000; k < 3000; ++k) worst = std::max(worst, std::abs(y[k] - g2 * x[k]));
    EXPECT_LT(worst, 2e-3) << freq << " Hz";
  }
}

TEST(Butterworth, StartsSettledOnARampAndKeepsAConstant) {
  const Butterworth f(4, 10.0, 1000.0);
  std::vector<double> c(500, 3.25);
  f.filtfilt(c);
  for (double v : c) EXPECT_NEAR(v, 3.25, 1e-9);
  std::vector<double> ramp(3000);
  for (std::size_t k = 0; k < ramp.size(); ++k) ramp[k] = 0.001 * static_cast<double>(k) - 1.0;
  std::vector<double> y = ramp;
  f.filtfilt(y);
  // zero phase keeps a ramp (|H|^2 is flat at DC); odd reflection continues
  // it, so even at the ends only the start-up transient of a slope is left
  for (std::size_t k = 0; k < y.size(); ++k)
    EXPECT_NEAR(y[k], ramp[k], k > 1000 && k < 2000 ? 1e-8 : 1e-4) << k;
}

TEST(Butterworth, RefusesACutoffOutsideTheBandAndAnOddOrder) {
  EXPECT_THROW(Butterworth(4, 0.0, 1000.0), Error);
  EXPECT_THROW(Butterworth(4, 500.0, 1000.0), Error);
  EXPECT_THROW(Butterworth(4, -1.0, 1000.0), Error);
  EXPECT_THROW(Butterworth(3, 10.0, 1000.0), Error);
  EXPECT_THROW(Butterworth(4, std::nan(""), 1000.0), Error);
}

TEST(Differentiate, ExactOnAQuadraticInsideAndBoundedAtTheEnds) {
  const double h = 0.01;
  const int stride = 2;
  std::vector<double> table;
  for (int k = 0; k < 50; ++k) {
    const double t = k * h;
    table.push_back(1.0 + 2.0 * t - 3.0 * t * t);  // column 0
    table.push_back(0.0);
  }
  std::vector<double> d1, d2;
  differentiate(table, stride, 0, h, d1, d2);
  ASSERT_EQ(d1.size(), 50u);
  for (int k = 1; k < 49; ++k) {
    EXPECT_NEAR(d1[k], 2.0 - 6.0 * k * h, 1e-9) << k;
    EXPECT_NEAR(d2[k], -6.0, 1e-6) << k;
  }
  EXPECT_NEAR(d1[0], 2.0, 1e-9);  // a second-order one-sided difference
}

// ---- base parameters ----

TEST(BaseParameters, YPiEqualsTheBaseColumnsTimesKPiOnRandomArms) {
  Rng rng(test::test_seed());
  for (int trial = 0; trial < 6; ++trial) {
    const int n = 2 + trial % 5;
    const dynamics::Model model(test::random_arm(rng, n, trial % 2 == 0));
    const dynamics::ParameterLayout layout{n, trial % 3 == 0};
    const BaseParameters base = find_base_parameters(model, layout, 0, 1 + trial);
    ASSERT_GT(base.rank, 0);
    ASSERT_LT(base.rank, layout.size());  // some combination is never identifiable
    // any parameter vector, not only the model's: the identity is structural
    Eigen::VectorXd pi = Eigen::VectorXd::Random(layout.size());
    dynamics::Data data(model);
    Eigen::MatrixXd Y(n, layout.size());
    for (int s = 0; s < 30; ++s) {
      dynamics::regressor(model, data, layout, test::random_vec(rng, n, -2, 2),
                          test::random_vec(rng, n, -2, 2), test::random_vec(rng, n, -4, 4), Y);
      const Eigen::VectorXd full = Y * pi;
      const Eigen::VectorXd reduced = base.columns(Y) * base.of(pi);
      EXPECT_LT((full - reduced).norm(), 1e-8 * (1.0 + full.norm())) << "arm " << trial;
    }
  }
}

TEST(BaseParameters, TheSmart3s2PlanarArmHasFifteen) {
  const dynamics::Model model(dynamics::load_urdf(test::robot_path("smart3s2_planar.urdf")));
  const dynamics::ParameterLayout layout{3, false};
  const BaseParameters base = find_base_parameters(model, layout);
  // a planar 3R arm: 3 inertial combinations per link (ZZ-like, MX, MY) ...
  // here 3 joints x 3 = 9 inertial, plus viscous and Coulomb per joint
  EXPECT_EQ(base.rank, 15);
  int friction = 0;
  for (int k : base.independent) friction += k >= layout.viscous(0);
  EXPECT_EQ(friction, 6);
  // every description names a parameter of the arm
  for (int i = 0; i < base.rank; ++i) EXPECT_FALSE(base.describe(i).empty());
  EXPECT_EQ(parameter_name(layout, layout.coulomb(2)), "Fc3");
}

TEST(BaseParameters, ThePandaHasFortyThreeInertialOnesAndNoRoundingNoise) {
  // 43 inertial base parameters, as Gaz et al. (2019) found for the Panda,
  // plus viscous and Coulomb friction on each of its 7 joints. Columns that
  // vanish in exact arithmetic (MZ2: gravity cannot turn it about a
  // vertical joint 1) are rounding noise and must not count.
  const dynamics::Model model(dynamics::load_urdf(test::robot_path("panda.urdf")));
  const dynamics::ParameterLayout layout{7, false};
  for (std::uint64_t seed : {1, 2, 3}) {
    const BaseParameters base = find_base_parameters(model, layout, 0, seed);
    EXPECT_EQ(base.rank, 43 + 14) << seed;
    for (int i = 0; i < base.rank; ++i)
      EXPECT_LT(base.K.row(i).cwiseAbs().maxCoeff(), 1e3) << base.describe(i);
  }
}

TEST(BaseParameters, DeterministicForASeed) {
  Rng rng(5);
  const dynamics::Model model(test::random_arm(rng, 4));
  const dynamics::ParameterLayout layout{4, false};
  const BaseParameters a = find_base_parameters(model, layout, 0, 3);
  const BaseParameters b = find_base_parameters(model, layout, 0, 3);
  EXPECT_EQ(a.independent, b.independent);
  EXPECT_EQ((a.K - b.K).norm(), 0.0);
}

// ---- estimate on synthetic logs ----

/// A log of `model` following a smooth Fourier trajectory exactly: q from the
/// reference, tau = rnea + the model's friction (exact sign) + noise.
MotionLog synthetic_log(const dynamics::Model& model, double seconds, double noise_nm,
                        std::uint64_t seed) {
  const int n = model.nv();
  Rng rng(seed);
  control::ReferenceSpec spec;
  spec.type = control::ReferenceType::kFourier;
  spec.base = Vec::Zero(n);
  spec.amplitude = Vec::Zero(n);
  spec.frequency_hz = 0.2;
  spec.harmonics = 3;
  for (int i = 0; i < n * 3; ++i) {
    spec.fourier_a.push_back(rng.uniform(-0.5, 0.5));
    spec.fourier_b.push_back(rng.uniform(-0.5, 0.5));
  }
  const control::Reference ref(spec);
  control::ReferenceSample r;
  dynamics::Data data(model);
  MotionLog log;
  log.n = n;
  for (int k = 0; k <= static_cast<int>(seconds * 1000); ++k) {
    ref.sample(k * 1'000'000LL, r);
    Vec tau = dynamics::rnea(model, data, r.q, r.v, r.a);
    log.t.push_back(k * 1e-3);
    for (int i = 0; i < n; ++i) {
      dynamics::JointFriction f = model.joint(i).friction;
      f.sign_smoothing = 0.0;
      f.stribeck_velocity = 0.0;
      log.q.push_back(r.q[i]);
      log.tau.push_back(tau[i] + dynamics::friction_torque(f, r.v[i]) + noise_nm * rng.normal());
    }
  }
  return log;
}

/// The worst |estimate - truth| / (1 + |truth|) over the base parameters
/// identified from an exact log of `truth`.
double worst_error(const dynamics::ModelSpec& truth_spec) {
  const dynamics::Model truth(truth_spec);
  const IdentifyOptions o;
  const Prepared data = prepare(synthetic_log(truth, 30.0, 0.0, 2), o);
  // the prior is the same arm with other masses: the estimate must not lean on it
  dynamics::ModelSpec other = truth_spec;
  for (auto& j : other.joints) j.inertial.mass *= 1.7;
  const Estimate e = estimate(dynamics::Model(other), data, o);
  const Eigen::VectorXd expected = e.base.of(dynamics::model_parameters(truth, e.base.layout));
  double worst = 0.0;
  for (int i = 0; i < e.base.rank; ++i)
    worst = std::max(worst, std::abs(e.value[i] - expected[i]) / (1.0 + std::abs(expected[i])));
  const Validation v = validate(truth, data);
  for (int i = 0; i < truth.nv(); ++i) EXPECT_LT(v.relative()[i], 1e-3);
  return worst;
}

TEST(Estimate, RecoversTheTrueBaseParametersFromAnExactLog) {
  Rng rng(test::test_seed());
  for (int trial = 0; trial < 3; ++trial) {
    dynamics::ModelSpec spec = test::random_arm(rng, 3 + trial);
    // without Coulomb friction every signal is smooth: filtering and
    // differentiating lose almost nothing (central differences: O(h^2))
    dynamics::ModelSpec smooth = spec;
    for (auto& j : smooth.joints) j.friction.coulomb = 0.0;
    EXPECT_LT(worst_error(smooth), 1e-4) << trial;
    // with it, the torque jumps at each reversal; what the filter smears
    // beyond the samples left out is of order 1e-3
    EXPECT_LT(worst_error(spec), 3e-3) << trial;
  }
}

// The standard deviations are the estimate's own claim of its error: over
// logs of independent noise the errors normalised by them have an RMS near
// 1 (too small a sigma gives more, one 100x too large 0.01), and nearly
// every estimate lies within 4 of them.
TEST(Estimate, ItsStandardDeviationsAreTheSizeOfItsErrorUnderNoise) {
  Rng rng(test::test_seed() + 1);
  const dynamics::Model truth(test::random_arm(rng, 3, false));
  const IdentifyOptions o;
  double sum_z2 = 0.0;
  int count = 0, within = 0;
  for (std::uint64_t seed = 9; seed < 15; ++seed) {
    const Estimate e = estimate(truth, prepare(synthetic_log(truth, 30.0, 0.5, seed), o), o);
    const Eigen::VectorXd expected = e.base.of(dynamics::model_parameters(truth, e.base.layout));
    for (int i = 0; i < e.base.rank; ++i) {
      ASSERT_GT(e.std_dev[i], 0.0) << e.base.describe(i);
      const double z = (e.value[i] - expected[i]) / e.std_dev[i];
      sum_z2 += z * z;
      within += std::abs(z) < 4.0;
      ++count;
    }
    for (int i = 0; i < 3; ++i) EXPECT_GT(e.sigma[i], 0.0);
  }
  const double rms_z = std::sqrt(sum_z2 / count);
  std::cout << "[ measured ] " << count << " estimates: RMS of (estimate - truth) / sigma " << rms_z
            << ", " << within << " within 4 sigma\n";
  EXPECT_GT(rms_z, 0.5);
  EXPECT_LT(rms_z, 2.0);
  EXPECT_GE(within, count - count / 50 - 1);
}

TEST(Prepare, RefusesLogsItCannotUse) {
  Rng rng(3);
  const dynamics::Model model(test::random_arm(rng, 2));
  const IdentifyOptions o;
  MotionLog good = synthetic_log(model, 5.0, 0.0, 1);
  auto expect_error = [&](MotionLog log, const char* what) {
    try {
      (void)prepare(log, o);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(what));
    }
  };
  MotionLog nan = good;
  nan.tau[77] = std::nan("");
  expect_error(nan, "finite");
  MotionLog jump = good;
  for (std::size_t k = 2000; k < jump.t.size(); ++k) jump.t[k] += 0.01;
  expect_error(jump, "uniform");
  const auto first = [&](std::size_t rows) {  // the log's first rows
    MotionLog log = good;
    log.t.resize(rows);
    log.q.resize(2 * rows);
    log.tau.resize(2 * rows);
    return log;
  };
  expect_error(first(50), "at least 100 rows");
  MotionLog rows = good;
  rows.tau.pop_back();
  expect_error(rows, "rows of 2");
  expect_error(first(300), "log duration");
  MotionLog backwards = good;
  std::reverse(backwards.t.begin(), backwards.t.end());
  expect_error(backwards, "increasing");
}

TEST(Estimate, NamesTheParametersALogDoesNotExcite) {
  Rng rng(4);
  const dynamics::Model model(test::random_arm(rng, 3, false));
  MotionLog still = synthetic_log(model, 10.0, 0.0, 1);
  // joint 2 never moves: its log is a constant
  for (std::size_t k = 0; k < still.t.size(); ++k) still.q[k * 3 + 1] = 0.3;
  const IdentifyOptions o;
  try {
    (void)estimate(model, prepare(still, o), o);
    ADD_FAILURE() << "a log without joint 2's motion was identified";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("excite"));
  }
}

// ---- realisation ----

bool physical(const dynamics::ModelSpec& spec) {
  for (const auto& j : spec.joints) {
    const Eigen::Matrix4d J = dynamics::pseudo_inertia(dynamics::body_parameters(j.inertial));
    if (Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(J).eigenvalues()[0] <= 0.0) return false;
    if (j.friction.viscous < 0.0 || j.friction.coulomb < 0.0) return false;
  }
  return true;
}

TEST(Realise, ReproducesPhysicalBaseParametersExactlyAndKeepsThePriorsFreedom) {
  Rng rng(test::test_seed());
  for (int trial = 0; trial < 4; ++trial) {
    const dynamics::ModelSpec truth_spec = test::random_arm(rng, 3 + trial % 2);
    const dynamics::Model truth(truth_spec);
    // the prior: masses and friction off by tens of percent
    dynamics::ModelSpec prior_spec = truth_spec;
    for (auto& j : prior_spec.joints) {
      j.inertial.mass *= rng.uniform(0.7, 1.3);
      j.friction.viscous *= rng.uniform(0.5, 1.5);
    }
    const dynamics::Model prior(prior_spec);
    const dynamics::ParameterLayout layout{truth.nv(), false};
    const BaseParameters base = find_base_parameters(prior, layout);
    const Eigen::VectorXd pi_b = base.of(dynamics::model_parameters(truth, layout));
    const Realisation r = realise(prior, base, pi_b);
    EXPECT_TRUE(r.exact) << trial;
    EXPECT_LT(r.base_residual, 1e-8) << trial;
    EXPECT_TRUE(physical(r.spec)) << trial;
    const Eigen::VectorXd again =
        base.of(dynamics::model_parameters(dynamics::Model(r.spec), layout));
    EXPECT_LT((again - pi_b).cwiseAbs().maxCoeff(), 1e-8 * (1.0 + pi_b.cwiseAbs().maxCoeff()));
  }
}

TEST(Realise, ThePriorItselfComesBackUnchanged) {
  Rng rng(11);
  const dynamics::Model prior(test::random_arm(rng, 3));
  const dynamics::ParameterLayout layout{3, false};
  const BaseParameters base = find_base_parameters(prior, layout);
  const Eigen::VectorXd pi = dynamics::model_parameters(prior, layout);
  const Realisation r = realise(prior, base, base.of(pi));
  EXPECT_TRUE(r.exact);
  EXPECT_LT((r.pi - pi).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + pi.cwiseAbs().maxCoeff()));
}

TEST(Realise, AnUnphysicalEstimateGivesAPhysicalModelAndSaysWhatItMisses) {
  Rng rng(12);
  const dynamics::Model prior(test::random_arm(rng, 3));
  const dynamics::ParameterLayout layout{3, false};
  const BaseParameters base = find_base_parameters(prior, layout);
  Eigen::VectorXd pi_b = base.of(dynamics::model_parameters(prior, layout));
  // a negative Coulomb friction: no physical robot has it
  for (int i = 0; i < base.rank; ++i)
    if (base.independent[static_cast<std::size_t>(i)] == layout.coulomb(1)) pi_b[i] = -2.0;
  const Realisation r = realise(prior, base, pi_b);
  EXPECT_FALSE(r.exact);
  EXPECT_TRUE(physical(r.spec));
  EXPECT_GT(r.base_residual, 0.1);
  ASSERT_FALSE(r.notes.empty());
  std::string all;
  for (const auto& n : r.notes) all += n + "\n";
  EXPECT_THAT(all, HasSubstr("Fc2"));
}

// ---- excitation ----

TEST(Excitation, FeasibleAtRestAtItsEndsAndBetterThanItsStart) {
  const dynamics::Model prior(dynamics::load_urdf(test::robot_path("smart3s2_planar.urdf")));
  ExcitationOptions o;
  o.evaluations = 400;
  const Excitation x = design_excitation(prior, o);
  EXPECT_LE(x.condition, x.start_condition);
  EXPECT_GT(x.condition, 1.0);
  const control::Reference ref(x.reference);
  control::ReferenceSample r;
  for (double t : {0.0, o.period_s, 2 * o.period_s}) {
    ref.sample(static_cast<TimeNs>(t * 1e9), r);
    EXPECT_LT(r.v.cwiseAbs().maxCoeff(), 1e-9) << t;
    EXPECT_LT(r.a.cwiseAbs().maxCoeff(), 1e-9) << t;
  }
  dynamics::Data data(prior);
  for (int k = 0; k <= 2000; ++k) {
    ref.sample(static_cast<TimeNs>(k * o.period_s / 2000 * 1e9), r);
    for (int i = 0; i < prior.nv(); ++i) {
      const auto& lim = prior.joint(i).limits;
      const double margin = o.position_margin * (lim.upper - lim.lower);
      EXPECT_GE(r.q[i], lim.lower + margin - 1e-9);
      EXPECT_LE(r.q[i], lim.upper - margin + 1e-9);
      EXPECT_LE(std::abs(r.v[i]), o.velocity_fraction * lim.velocity + 1e-9);
      EXPECT_LE(std::abs(r.a[i]), o.acceleration_limit + 1e-9);
    }
  }
  EXPECT_NEAR(
      regressor_condition(prior, find_base_parameters(prior, {3, false}), x.reference, o.samples),
      x.condition, 1e-6 * x.condition);
}

TEST(Excitation, DeterministicForASeedAndDifferentForAnother) {
  const dynamics::Model prior(dynamics::load_urdf(test::robot_path("smart3s2_planar.urdf")));
  ExcitationOptions o;
  o.evaluations = 100;
  const Excitation a = design_excitation(prior, o), b = design_excitation(prior, o);
  EXPECT_EQ(a.reference.fourier_a, b.reference.fourier_a);
  o.seed = 2;
  EXPECT_NE(design_excitation(prior, o).reference.fourier_a, a.reference.fourier_a);
}

TEST(Excitation, RefusesAJointWithNoRoom) {
  const dynamics::Model prior(dynamics::load_urdf(test::robot_path("smart3s2_planar.urdf")));
  ExcitationOptions o;
  o.position_margin = 0.5;  // both ends' margins cover the whole range
  EXPECT_THROW((void)design_excitation(prior, o), Error);
}

}  // namespace
}  // namespace splitloop::identification
