// The sub-optimal SOSM law: Figure 4's extremum detection (including its
// one-sample delay), the alpha rule, the signs of w and the integration of y,
// and finite-time convergence of s and s' on a double integrator with a
// bounded disturbance that satisfies eq. 11.

#include <cmath>

#include "splitloop/control/laws.hpp"
#include "splitloop/core/error.hpp"
#include "support/test_support.hpp"

namespace splitloop::control {
namespace {

constexpr double kDt = 1e-3;

SosmSpec make_spec(double hysteresis = 0.0, SosmForm form = SosmForm::kPaper) {
  SosmSpec s;
  s.beta = 10.0;
  s.alpha_star = 0.9;
  s.w_max = Vec::Constant(1, 100.0);
  s.form = form;
  s.hysteresis = hysteresis;
  return s;
}

/// A one-joint law driven directly by a sequence of s (x1 = 0, x2 = s).
struct OneJoint {
  SosmLaw law;
  ReferenceSample r{Vec::Zero(1), Vec::Zero(1), Vec::Zero(1), Vec::Zero(1)};
  TrackingError e{Vec::Zero(1), Vec::Zero(1)};
  Vec y = Vec::Zero(1);

  explicit OneJoint(SosmSpec spec = make_spec()) : law(std::move(spec)) { law.configure(1, kDt); }
  void start(double s) {
    e.x2[0] = s;
    law.reset(e, r);
  }
  void step(double s) {
    e.x2[0] = s;
    ASSERT_EQ(law.update(e, r, y), Status::kOk);
  }
};

TEST(SosmExtremum, StartsAtXi0AndDetectsOneSampleLate) {
  OneJoint j;
  j.start(1.0);
  EXPECT_DOUBLE_EQ(j.law.xi_max()[0], 1.0);  // xi1_max = xi1(0)
  j.step(2.0);
  j.step(3.0);
  EXPECT_DOUBLE_EQ(j.law.xi_max()[0], 1.0);  // still rising: no extremum yet
  j.step(2.5);                               // the peak was the previous sample, seen only now
  EXPECT_DOUBLE_EQ(j.law.xi_max()[0], 3.0);
  j.step(1.0);
  j.step(-0.5);
  EXPECT_DOUBLE_EQ(j.law.xi_max()[0], 3.0);
  j.step(0.2);  // the trough (-0.5) is found one sample late
  EXPECT_DOUBLE_EQ(j.law.xi_max()[0], -0.5);
}

TEST(SosmExtremum, PaperRuleFiresOnNoiseHysteresisDoesNot) {
  OneJoint paper;
  OneJoint banded(make_spec(0.1));
  paper.start(1.0);
  banded.start(1.0);
  for (double s : {1.0, 1.001, 0.999, 1.002, 0.998}) {  // noise around 1
    paper.step(s);
    banded.step(s);
  }
  EXPECT_NE(paper.law.xi_max()[0], 1.0);  // the published rule took a wiggle as an extremum
  EXPECT_DOUBLE_EQ(banded.law.xi_max()[0], 1.0);
  banded.step(0.85);  // a real reversal, more than the band below the peak
  EXPECT_NEAR(banded.law.xi_max()[0], 1.002, 1e-12);
}

TEST(SosmSwitching, SignsAndAlpha) {
  OneJoint j;
  j.start(1.0);
  // xi_max = 1: at s = 1, (s - 1/2)(1 - s) = 0 -> alpha = 1, w = +W
  j.step(1.0);
  EXPECT_DOUBLE_EQ(j.law.alpha()[0], 1.0);
  EXPECT_DOUBLE_EQ(j.law.w()[0], 100.0);
  // falling towards zero: the peak (1.0) is the extremum; s = 0.7 is between
  // xi_max/2 and xi_max -> alpha*, and w still pushes s down (s'' = F - w)
  j.step(0.7);
  EXPECT_DOUBLE_EQ(j.law.xi_max()[0], 1.0);
  EXPECT_DOUBLE_EQ(j.law.alpha()[0], 0.9);
  EXPECT_DOUBLE_EQ(j.law.w()[0], 90.0);
  // below xi_max / 2: w reverses at full amplitude
  j.step(0.3);
  EXPECT_DOUBLE_EQ(j.law.alpha()[0], 1.0);
  EXPECT_DOUBLE_EQ(j.law.w()[0], -100.0);
}

TEST(SosmIntegration, DifferenceFormOfTheFeedForward) {
  SosmSpec spec = make_spec();
  SosmLaw law(spec);
  law.configure(1, kDt);
  ReferenceSample r{Vec::Zero(1), Vec::Constant(1, 0.0), Vec::Constant(1, 2.0), Vec::Zero(1)};
  TrackingError e{Vec::Zero(1), Vec::Zero(1)};
  law.reset(e, r);
  EXPECT_DOUBLE_EQ(law.y()[0], 2.0);  // y starts at q_d''(0)
  Vec y(1);
  // q_d' jumps by 0.5 and q_d'' by 1: y takes both (beta * dq_d' + dq_d'') plus dt w
  r.v[0] = 0.5;
  r.a[0] = 3.0;
  ASSERT_EQ(law.update(e, r, y), Status::kOk);
  EXPECT_NEAR(y[0], 2.0 + 1.0 + 10.0 * 0.5 + kDt * law.w()[0], 1e-12);
}

TEST(SosmIntegration, CompensatedFormSubtractsBetaY) {
  SosmLaw paper(make_spec(0.0, SosmForm::kPaper));
  SosmLaw comp(make_spec(0.0, SosmForm::kCompensated));
  paper.configure(1, kDt);
  comp.configure(1, kDt);
  ReferenceSample r{Vec::Zero(1), Vec::Zero(1), Vec::Constant(1, 4.0), Vec::Zero(1)};
  TrackingError e{Vec::Zero(1), Vec::Constant(1, 0.3)};
  paper.reset(e, r);
  comp.reset(e, r);
  Vec yp(1), yc(1);
  ASSERT_EQ(paper.update(e, r, yp), Status::kOk);
  ASSERT_EQ(comp.update(e, r, yc), Status::kOk);
  EXPECT_NEAR(yp[0] - yc[0], kDt * 10.0 * 4.0, 1e-12);  // dt beta y_(k-1)
}

/// s'' = F(t) - w on a double integrator (the auxiliary system eq. 7 with
/// y's dynamics folded in), integrated at 0.01 ms with the law at 1 kHz.
struct DoubleIntegrator {
  double s, ds;
};

// Sampled at dt, a second-order sliding mode holds |s| ~ W dt^2 and |s'| ~
// W dt instead of 0: with W = 100 and dt = 1 ms, 1e-4 and 0.1 (measured
// 4.7e-4 and 0.27 under the disturbance below). The band asserted is 10x
// and 4x those scales.
constexpr double kBandS = 1e-3, kBandDs = 0.4;

TEST(SosmConvergence, FiniteTimeOnADoubleIntegratorWithBoundedDisturbance) {
  const double W = 100.0, alpha = 0.9;
  const double Fbar = 20.0;  // eq. 11: W > max(F/alpha*, 4F/(3 - alpha*)) = max(22.2, 38.1)
  ASSERT_GT(W, std::max(Fbar / alpha, 4 * Fbar / (3 - alpha)));
  SosmSpec spec = make_spec();
  spec.w_max = Vec::Constant(1, W);
  SosmLaw law(spec);
  law.configure(1, kDt);
  ReferenceSample r{Vec::Zero(1), Vec::Zero(1), Vec::Zero(1), Vec::Zero(1)};
  TrackingError e{Vec::Zero(1), Vec::Zero(1)};
  DoubleIntegrator x{1.0, 0.0};
  e.x2[0] = x.s;
  law.reset(e, r);
  Vec y(1);
  double w = 0.0, t = 0.0;
  double last_big = 0.0;  // last time |s| or |s'| was outside the final band
  double late_s = 0.0, late_ds = 0.0;
  for (int k = 0; k < 6000; ++k) {  // 6 s
    e.x2[0] = x.s;
    ASSERT_EQ(law.update(e, r, y), Status::kOk);
    w = law.w()[0];
    for (int sub = 0; sub < 100; ++sub) {
      const double F = Fbar * std::sin(3.0 * t) * std::cos(0.7 * t);  // |F| <= Fbar
      const double h = kDt / 100;
      x.ds += h * (F - w);
      x.s += h * x.ds;
      t += h;
    }
    if (std::abs(x.s) > kBandS || std::abs(x.ds) > kBandDs) last_big = t;
    if (t > 3.0) {
      late_s = std::max(late_s, std::abs(x.s));
      late_ds = std::max(late_ds, std::abs(x.ds));
    }
  }
  std::cout << "[ measured ] after 3 s: max |s| " << late_s << ", max |s'| " << late_ds << "\n";
  // converged in finite time (from s = 1) into the band that sampling at
  // 1 kHz allows, and stayed there
  EXPECT_LT(last_big, 3.0) << "s = " << x.s << ", s' = " << x.ds;
  EXPECT_LT(late_s, kBandS);
}

TEST(SosmConvergence, FailsWhenWIsBelowTheBound) {
  // the same with W below F/alpha*: s is not held (the test above can fail)
  SosmSpec spec = make_spec();
  spec.w_max = Vec::Constant(1, 5.0);
  SosmLaw law(spec);
  law.configure(1, kDt);
  ReferenceSample r{Vec::Zero(1), Vec::Zero(1), Vec::Zero(1), Vec::Zero(1)};
  TrackingError e{Vec::Zero(1), Vec::Zero(1)};
  DoubleIntegrator x{1.0, 0.0};
  e.x2[0] = x.s;
  law.reset(e, r);
  Vec y(1);
  double t = 0.0, worst_late = 0.0;
  for (int k = 0; k < 6000; ++k) {
    e.x2[0] = x.s;
    ASSERT_EQ(law.update(e, r, y), Status::kOk);
    for (int sub = 0; sub < 100; ++sub) {
      const double h = kDt / 100;
      x.ds += h * (20.0 * std::sin(3.0 * t) - law.w()[0]);
      x.s += h * x.ds;
      t += h;
    }
    if (t > 3.0) worst_late = std::max(worst_late, std::abs(x.s));
  }
  EXPECT_GT(worst_late, kBandS);
}

TEST(SosmConfigure, RefusesBadGains) {
  SosmSpec s = make_spec();
  s.alpha_star = 1.5;
  EXPECT_THROW(SosmLaw(s).configure(1, kDt), Error);
  s = make_spec();
  s.w_max = Vec::Constant(2, 1.0);
  EXPECT_THROW(SosmLaw(s).configure(1, kDt), Error);
  s = make_spec();
  s.beta = -1;
  EXPECT_THROW(SosmLaw(s).configure(1, kDt), Error);
}

}  // namespace
}  // namespace splitloop::control
