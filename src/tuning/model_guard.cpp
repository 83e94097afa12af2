#include "splitloop/tuning/model_guard.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <vector>

#include "splitloop/control/reference.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/data.hpp"

namespace splitloop::tuning {
namespace {

/// n^ as the MC sends it, without the Coulomb sign (a jump, not a slope):
/// the bias and the viscous friction.
Vec smooth_term(const dynamics::Model& model, dynamics::Data& data, const Vec& q, const Vec& v) {
  Vec n = dynamics::bias(model, data, q, v);
  for (int i = 0; i < model.nv(); ++i) n[i] += model.joint(i).friction.viscous * v[i];
  return n;
}

/// Elementwise maxima along the reference: |B^-1|, |dn^/dq|, |dn^/dq'|, and
/// |B^-1 dn^/dt| per joint.
struct Slopes {
  Mat b_inv, d_q, d_v;
  Vec rate;
};

Slopes slopes_along(const TuningProblem& p, const dynamics::Model& model, double step_s) {
  const int n = model.nv();
  const control::Reference reference(p.reference);
  dynamics::Data data(model);
  Slopes s{Mat::Zero(n, n), Mat::Zero(n, n), Mat::Zero(n, n), Vec::Zero(n)};
  const int points = std::max(2, static_cast<int>(std::floor(p.duration_s / step_s)) + 1);
  control::ReferenceSample r, next;
  for (int k = 0; k + 1 < points; ++k) {
    reference.sample(from_seconds(k * step_s), r);
    reference.sample(from_seconds((k + 1) * step_s), next);
    const Mat b_inv = Eigen::LLT<Mat>(dynamics::crba(model, data, r.q)).solve(Mat::Identity(n, n));
    s.b_inv = s.b_inv.cwiseMax(b_inv.cwiseAbs());
    const Vec base = smooth_term(model, data, r.q, r.v);
    for (int j = 0; j < n; ++j) {
      // central differences, a step well inside any joint's motion
      const double h = 1e-6 * std::max(1.0, std::abs(r.q[j]));
      Vec qp = r.q, qm = r.q, vp = r.v, vm = r.v;
      qp[j] += h;
      qm[j] -= h;
      vp[j] += h;
      vm[j] -= h;
      const Vec dq =
          (smooth_term(model, data, qp, r.v) - smooth_term(model, data, qm, r.v)) / (2 * h);
      const Vec dv =
          (smooth_term(model, data, r.q, vp) - smooth_term(model, data, r.q, vm)) / (2 * h);
      s.d_q.col(j) = s.d_q.col(j).cwiseMax(dq.cwiseAbs());
      s.d_v.col(j) = s.d_v.col(j).cwiseMax(dv.cwiseAbs());
    }
    const Vec rate = b_inv * (smooth_term(model, data, next.q, next.v) - base) / step_s;
    s.rate = s.rate.cwiseMax(rate.cwiseAbs());
  }
  return s;
}

}  // namespace

control::HeldTermBound model_guard_bound(TuningProblem problem, const Vec& w, double margin,
                                         const TuningOptions& options) {
  const int n = static_cast<int>(w.size());
  if (!(margin >= 1.0) || !std::isfinite(margin))
    throw Error(expected_found("safety.model_margin", ">= 1", cat(margin)));
  if (n == 0 || !(w.array() > 0.0).all() || !all_finite(w))
    throw Error(expected_found("the model guard's gains W_max", "positive values, one per joint",
                               cat(n, " values")));
  problem.model_term_age_s = 0.0;  // the fresh F: the held term is what the guard bounds
  const TuningResult fresh = tune(problem, options);
  if (fresh.f.size() != n)
    throw Error(
        expected_found("the model guard's gains W_max", cat(fresh.f.size(), " values"), cat(n)));
  const dynamics::Model model(problem.model);
  const Slopes s = slopes_along(problem, model, std::max(options.step_s, 2e-3));
  control::HeldTermBound b;
  b.k_q = s.b_inv * s.d_q;
  b.k_v = s.b_inv * s.d_v;
  b.rate = s.rate;
  b.load = fresh.coupling;
  b.load.diagonal() = fresh.g_max;
  b.beta = problem.beta;
  b.budget = Vec(n);
  for (int i = 0; i < n; ++i) {
    double others = 0.0;
    for (int j = 0; j < n; ++j)
      if (j != i) others += fresh.coupling(i, j) * w[j];
    const double per_unit_f =
        sufficient_w_max(1.0, fresh.g_min[i], fresh.g_max[i], problem.alpha_star);
    b.budget[i] = w[i] / (margin * per_unit_f) - others - fresh.f[i];
    // the term's own rate is felt even at no distance from its sample
    const double at_rest = (b.load * b.rate)[i];
    if (!(b.budget[i] > at_rest))
      throw Error(expected_found(
          cat("safety.watchdog model: joint ", i + 1, "'s W_max = ", w[i], " rad/s^3"),
          cat("room for a held model term at margin ", margin,
              " (what W_max covers, less the fresh model's error F = ", fresh.f[i],
              ", the coupling ", others, " and the held term's own rate ", at_rest, ")"),
          cat(b.budget[i] + fresh.f[i] + others,
              " rad/s^3 covered in all: raise W_max (splitloop "
              "tune), lower safety.model_margin, or use safety.watchdog: age")));
  }
  return b;
}

double shortest_hold_s(const TuningProblem& p, const control::HeldTermBound& b, double cap_s,
                       double step_s) {
  const control::Reference reference(p.reference);
  const int n = static_cast<int>(b.budget.size());
  const double march = 1e-3;
  const int starts = std::max(1, static_cast<int>(std::floor(p.duration_s / step_s)));
  std::vector<control::ReferenceSample> along(
      static_cast<std::size_t>(std::ceil((p.duration_s + cap_s) / march)) + 1);
  for (std::size_t k = 0; k < along.size(); ++k)
    reference.sample(from_seconds(static_cast<double>(k) * march), along[k]);
  Vec scratch(n), load(n);
  double shortest = cap_s;
  for (int s = 0; s < starts; ++s) {
    const auto from = static_cast<std::size_t>(std::llround(s * step_s / march));
    const control::ReferenceSample& x = along[from];
    for (std::size_t k = from + 1; k < along.size() && (k - from) * march < shortest; ++k) {
      b.load_of((along[k].q - x.q).cwiseAbs(), (along[k].v - x.v).cwiseAbs(), scratch, load);
      if (!(load.array() <= b.budget.array()).all()) {
        shortest = static_cast<double>(k - from - 1) * march;
        break;
      }
    }
  }
  return shortest;
}

}  // namespace splitloop::tuning
