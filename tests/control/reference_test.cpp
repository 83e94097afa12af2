// References: the paper's shapes, derivatives consistent with the positions
// (central differences), smoothed variants continuous, spline periodic.

#include "splitloop/control/reference.hpp"

#include "splitloop/control/reference.hpp"
#include "splitloop/core/error.hpp"
#include "support/test_support.hpp"

namespace splitloop::control {
namespace {

constexpr double kDeg = M_PI / 180.0;

ReferenceSample at(const Reference& r, double t) {
  ReferenceSample s;
  r.sample(from_seconds(t), s);
  return s;
}

/// Checks v, a, j against central differences of q, v, a at t.
void expect_consistent(const Reference& r, double t, double tol) {
  const double h = 1e-5;
  const ReferenceSample m = at(r, t - h), c = at(r, t), p = at(r, t + h);
  for (int i = 0; i < r.size(); ++i) {
    EXPECT_NEAR((p.q[i] - m.q[i]) / (2 * h), c.v[i], tol) << "v, joint " << i << ", t = " << t;
    EXPECT_NEAR((p.v[i] - m.v[i]) / (2 * h), c.a[i], tol * 100)
        << "a, joint " << i << ", t = " << t;
    EXPECT_NEAR((p.a[i] - m.a[i]) / (2 * h), c.j[i], tol * 1e4)
        << "j, joint " << i << ", t = " << t;
  }
}

TEST(Reference, PaperStep) {
  const Reference r(control::paper_reference(ReferenceType::kStep, 3));
  EXPECT_DOUBLE_EQ(at(r, 0.49).q[0], 0.0);
  EXPECT_DOUBLE_EQ(at(r, 0.5).q[2], 2 * kDeg);
  EXPECT_DOUBLE_EQ(at(r, 3.0).v[1], 0.0);  // the jump's derivative is dropped
}

TEST(Reference, PaperSinusoidAndItsDerivatives) {
  const Reference r(control::paper_reference(ReferenceType::kSin, 3));
  EXPECT_NEAR(at(r, 1.0).q[2], 40 * kDeg, 1e-12);  // quarter period of 0.25 Hz
  EXPECT_NEAR(at(r, 0.0).v[0], 30 * kDeg * 2 * M_PI * 0.25, 1e-12);
  for (double t : {0.1, 0.7, 2.3, 3.9}) expect_consistent(r, t, 1e-6);
}

TEST(Reference, PaperSplineIsEquation19) {
  const Reference r(control::paper_reference(ReferenceType::kSpline, 3));
  EXPECT_NEAR(at(r, 0.0).q[0], -20 * kDeg, 1e-12);
  EXPECT_NEAR(at(r, 0.5).v[0], 70 * kDeg, 1e-12);
  EXPECT_NEAR(at(r, 2.0).v[1], 0.0, 1e-12);
  EXPECT_NEAR(at(r, 3.5).v[2], -60 * kDeg, 1e-12);
  EXPECT_NEAR(at(r, 5.0).v[2], 0.0, 1e-12);
  // +A for 1 s then -A for 1 s: back where it started after each period
  EXPECT_NEAR(at(r, 2.0).q[1], 40 * kDeg, 1e-12);
  EXPECT_NEAR(at(r, 6.0).q[0], -20 * kDeg, 1e-12);
  EXPECT_NEAR(at(r, 13.7).q[2], at(r, 1.7).q[2], 1e-12);
  EXPECT_EQ(at(r, 0.5).a[0], 0.0);  // the corners' impulses are dropped
}

TEST(Reference, SmoothedVariantsAreContinuousAndConsistent) {
  for (ReferenceType type : {ReferenceType::kStep, ReferenceType::kSin, ReferenceType::kSpline}) {
    ReferenceSpec spec = control::paper_reference(type, 3);
    spec.smooth_s = 0.2;
    const Reference r(spec);
    for (double t = 0.013; t < 7.0; t += 0.0517) expect_consistent(r, t, 1e-5);
  }
}

TEST(Reference, SmoothedSinusoidStartsAtRest) {
  ReferenceSpec spec = control::paper_reference(ReferenceType::kSin, 3);
  spec.smooth_s = 1.0;
  const Reference r(spec);
  const ReferenceSample s = at(r, 0.0);
  EXPECT_EQ(s.v.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(s.a.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_NEAR(at(r, 1.0).q[2], 40 * kDeg, 1e-12);  // faded in fully after smooth_s
}

TEST(Reference, SmoothedSplineKeepsItsPeriod) {
  ReferenceSpec spec = control::paper_reference(ReferenceType::kSpline, 3);
  spec.smooth_s = 0.3;
  const Reference r(spec);
  EXPECT_NEAR(at(r, 6.0).q[0], at(r, 0.0).q[0], 1e-12);
  EXPECT_NEAR(at(r, 0.5).v[0], 70 * kDeg, 1e-12);  // past the blend: the full velocity
}

TEST(Reference, Smoothstep) {
  EXPECT_DOUBLE_EQ(smoothstep(0.5).s, 0.5);
  EXPECT_DOUBLE_EQ(smoothstep(-1).s, 0.0);
  EXPECT_DOUBLE_EQ(smoothstep(2).s, 1.0);
  EXPECT_DOUBLE_EQ(smoothstep(1.0).d1, 0.0);
  EXPECT_NEAR(smoothstep_integral(1.0), 0.5, 1e-15);
  EXPECT_NEAR(smoothstep_integral(3.0), 2.5, 1e-15);
}

/// A 2-joint, 3-harmonic series at rest at t = 0: sum a = 0, sum l b = 0.
ReferenceSpec fourier() {
  ReferenceSpec s;
  s.type = ReferenceType::kFourier;
  s.base = Vec::Zero(2);
  s.base << 0.2, -0.4;
  s.frequency_hz = 0.2;
  s.harmonics = 3;
  s.fourier_a = {0.3, -0.1, -0.2, 0.05, 0.15, -0.2};
  s.fourier_b = {0.2, 0.05, -0.1, -0.3, 0.3, -0.1};  // 0.2 + 0.1 - 0.3, -0.3 + 0.6 - 0.3
  return s;
}

TEST(Reference, FourierSeriesIsConsistentPeriodicAndAtRestAtItsEnds) {
  const Reference r(fourier());
  for (double t = 0.013; t < 11.0; t += 0.0517) expect_consistent(r, t, 1e-6);
  for (double t : {0.0, 5.0, 10.0}) {  // the period is 5 s
    const ReferenceSample s = at(r, t);
    EXPECT_LE(s.v.cwiseAbs().maxCoeff(), 1e-15) << t;
    EXPECT_LE(s.a.cwiseAbs().maxCoeff(), 1e-14) << t;
    EXPECT_LE((s.q - at(r, 0.0).q).cwiseAbs().maxCoeff(), 1e-14) << t;
  }
  // q(0) = base - sum b / (w l)
  const double w = 2 * M_PI * 0.2;
  EXPECT_NEAR(at(r, 0.0).q[0], 0.2 - (0.2 / w + 0.05 / (2 * w) - 0.1 / (3 * w)), 1e-15);
}

TEST(Reference, BadFourierSpecsAreRefused) {
  ReferenceSpec s = fourier();
  s.fourier_b.pop_back();
  EXPECT_THAT(test::error_of([&] { Reference{s}; }),
              testing::HasSubstr("reference fourier_b: expected 2 x 3 coefficients, found 5"));
  s = fourier();
  s.harmonics = 0;
  EXPECT_THAT(test::error_of([&] { Reference{s}; }), testing::HasSubstr("harmonics"));
  s = fourier();
  s.fourier_a[2] = std::nan("");
  EXPECT_THAT(test::error_of([&] { Reference{s}; }), testing::HasSubstr("finite"));
  s = fourier();
  s.smooth_s = 1;
  EXPECT_THAT(test::error_of([&] { Reference{s}; }), testing::HasSubstr("smooth_s"));
}

TEST(Reference, BadSpecs) {
  ReferenceSpec s = control::paper_reference(ReferenceType::kSpline, 3);
  s.amplitude = Vec::Zero(2);
  EXPECT_THROW(Reference{s}, Error);
  s = control::paper_reference(ReferenceType::kSpline, 3);
  s.smooth_s = 2.0;  // blends would overlap
  EXPECT_THROW(Reference{s}, Error);
  s = control::paper_reference(ReferenceType::kSin, 3);
  s.frequency_hz = 0.0;
  EXPECT_THROW(Reference{s}, Error);
}

}  // namespace
}  // namespace splitloop::control
