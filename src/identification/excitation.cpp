#include "splitloop/identification/excitation.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "splitloop/core/error.hpp"
#include "splitloop/core/random.hpp"
#include "splitloop/dynamics/algorithms.hpp"

namespace splitloop::identification {

double regressor_condition(const dynamics::Model& model, const BaseParameters& base,
                           const control::ReferenceSpec& reference, int samples) {
  const control::Reference ref(reference);
  const int n = model.nv();
  dynamics::Data data(model);
  Eigen::MatrixXd Y(n, base.layout.size());
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(base.rank, base.rank);
  Eigen::MatrixXd Yb(n, base.rank);
  control::ReferenceSample s;
  const double period = 1.0 / reference.frequency_hz;
  for (int k = 0; k < samples; ++k) {
    ref.sample(from_seconds(period * k / samples), s);
    dynamics::regressor(model, data, base.layout, s.q, s.v, s.a, Y);
    for (int c = 0; c < base.rank; ++c)
      Yb.col(c) = Y.col(base.independent[static_cast<std::size_t>(c)]);
    gram.noalias() += Yb.transpose() * Yb;
  }
  // columns scaled to unit norm: parameters in kg, kg m, kg m^2 and N m s
  // differ by orders of magnitude, which is units, not excitation
  const Eigen::VectorXd d = gram.diagonal();
  if (!(d.minCoeff() > 0.0)) return std::numeric_limits<double>::infinity();
  const Eigen::VectorXd is = d.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd scaled = is.asDiagonal() * gram * is.asDiagonal();
  const Eigen::VectorXd l =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(scaled, Eigen::EigenvaluesOnly).eigenvalues();
  if (!(l[0] > 0.0)) return std::numeric_limits<double>::infinity();
  return std::sqrt(l[l.size() - 1] / l[0]);
}

namespace {

/// The search: free coefficients in, a feasible reference and its cost out.
class Designer {
 public:
  Designer(const dynamics::Model& prior, const ExcitationOptions& o)
      : model_(prior),
        o_(o),
        n_(prior.nv()),
        L_(o.harmonics),
        data_(prior),
        base_(find_base_parameters(prior, {prior.nv(), o.offset}, 0, o.seed)) {
    if (L_ < 2 || L_ > 20) throw Error(expected_found("excitation harmonics", "2 to 20", cat(L_)));
    if (!(o.period_s > 0.0))
      throw Error(expected_found("excitation period", "> 0 [s]", cat(o.period_s)));
    if (!(o.position_margin >= 0.0 && o.position_margin < 0.5))
      throw Error(
          expected_found("excitation position margin", "in [0, 0.5)", cat(o.position_margin)));
    for (int i = 0; i < n_; ++i) {
      const dynamics::JointSpec& j = prior.joint(i);
      double lo = j.limits.lower, hi = j.limits.upper;
      if (!std::isfinite(lo) || !std::isfinite(hi)) {  // continuous: a turn either way at most
        lo = -M_PI;
        hi = M_PI;
      }
      const double m = o.position_margin * (hi - lo);
      lo_.push_back(lo + m);
      hi_.push_back(hi - m);
      if (!(hi_.back() > lo_.back()))
        throw Error(expected_found(cat("joint '", j.name, "' range"),
                                   "room to move within the margins", cat("[", lo, ", ", hi, "]")));
      vmax_.push_back(o.velocity_fraction *
                      (std::isfinite(j.limits.velocity) ? j.limits.velocity : 2.0));
      amax_.push_back(o.acceleration_limit);
      tmax_.push_back(o.torque_fraction * j.limits.effort);
    }
  }

  int dimension() const noexcept { return 2 * n_ * (L_ - 1); }
  const BaseParameters& base() const noexcept { return base_; }

  /// The scaled, centred reference for free coefficients x; false if no
  /// scale satisfies the torque bound.
  bool reference(const std::vector<double>& x, control::ReferenceSpec& out) {
    out = {};
    out.type = control::ReferenceType::kFourier;
    out.frequency_hz = 1.0 / o_.period_s;
    out.harmonics = L_;
    out.base = Vec::Zero(n_);
    out.fourier_a.assign(static_cast<std::size_t>(n_ * L_), 0.0);
    out.fourier_b.assign(static_cast<std::size_t>(n_ * L_), 0.0);
    for (int i = 0; i < n_; ++i) {
      double sa = 0.0, sb = 0.0;
      for (int l = 1; l < L_; ++l) {
        const double a = x[static_cast<std::size_t>(free_index(i, l, 0))];
        const double b = x[static_cast<std::size_t>(free_index(i, l, 1))];
        out.fourier_a[static_cast<std::size_t>(i * L_ + l - 1)] = a;
        out.fourier_b[static_cast<std::size_t>(i * L_ + l - 1)] = b;
        sa += a;
        sb += l * b;
      }
      out.fourier_a[static_cast<std::size_t>(i * L_ + L_ - 1)] = -sa;       // sum a = 0: at rest
      out.fourier_b[static_cast<std::size_t>(i * L_ + L_ - 1)] = -sb / L_;  // sum l b = 0
    }
    // per joint: the tightest of position, velocity and acceleration bounds
    extremes(out);
    Vec scale(n_);
    for (int i = 0; i < n_; ++i) {
      const double span = pmax_[i] - pmin_[i];
      double s = std::numeric_limits<double>::infinity();
      if (span > 0.0) s = std::min(s, (hi_[i] - lo_[i]) / span);
      if (vpeak_[i] > 0.0) s = std::min(s, vmax_[i] / vpeak_[i]);
      if (apeak_[i] > 0.0) s = std::min(s, amax_[i] / apeak_[i]);
      if (!std::isfinite(s)) s = 0.0;
      scale[i] = s;
    }
    const control::ReferenceSpec unit = out;
    for (int attempt = 0; attempt < 30; ++attempt) {
      out = scaled(unit, scale);
      const double over = torque_ratio(out);
      if (over <= 1.0) return true;
      scale *= std::max(0.5, 0.97 / std::sqrt(over));  // dynamic torques grow with the scale
    }
    return false;
  }

  double cost(const std::vector<double>& x, control::ReferenceSpec* keep = nullptr) {
    control::ReferenceSpec r;
    if (!reference(x, r)) return std::numeric_limits<double>::infinity();
    const double c = regressor_condition(model_, base_, r, o_.samples);
    if (keep) *keep = r;
    return std::isfinite(c) ? c : std::numeric_limits<double>::infinity();
  }

  /// Peaks of the final reference, for the report.
  void report(const control::ReferenceSpec& r, Excitation& e) {
    extremes(r);
    e.position_min = pmin_;
    e.position_max = pmax_;
    e.velocity_peak = vpeak_;
    e.acceleration_peak = apeak_;
    torque_ratio(r);
    e.torque_peak = tpeak_;
  }

 private:
  int free_index(int joint, int l, int ab) const { return (joint * (L_ - 1) + (l - 1)) * 2 + ab; }
  int grid() const { return 64 * L_; }

  void extremes(const control::ReferenceSpec& r) {
    const control::Reference ref(r);
    control::ReferenceSample s;
    pmin_ = Vec::Constant(n_, 1e300);
    pmax_ = Vec::Constant(n_, -1e300);
    vpeak_ = apeak_ = Vec::Zero(n_);
    for (int k = 0; k < grid(); ++k) {
      ref.sample(from_seconds(o_.period_s * k / grid()), s);
      for (int i = 0; i < n_; ++i) {
        pmin_[i] = std::min(pmin_[i], s.q[i]);
        pmax_[i] = std::max(pmax_[i], s.q[i]);
        vpeak_[i] = std::max(vpeak_[i], std::abs(s.v[i]));
        apeak_[i] = std::max(apeak_[i], std::abs(s.a[i]));
      }
    }
    // Between grid points a trigonometric polynomial of degree L exceeds its
    // largest sampled value by at most sec(pi L / N) (Ehlich & Zeller 1964):
    // bound the peaks, not just sample them, so the limits hold everywhere.
    const double sec = 1.0 / std::cos(M_PI * L_ / grid());
    for (int i = 0; i < n_; ++i) {
      const double mid = 0.5 * (pmin_[i] + pmax_[i]), half = 0.5 * (pmax_[i] - pmin_[i]) * sec;
      pmin_[i] = mid - half;
      pmax_[i] = mid + half;
      vpeak_[i] *= sec;
      apeak_[i] *= sec;
    }
  }

  /// The unit shape (whose extremes were measured last) with joint i's
  /// coefficients times scale[i], centred in its range.
  control::ReferenceSpec scaled(const control::ReferenceSpec& unit, const Vec& scale) const {
    control::ReferenceSpec r = unit;
    for (int i = 0; i < n_; ++i) {
      for (int l = 0; l < L_; ++l) {
        r.fourier_a[static_cast<std::size_t>(i * L_ + l)] *= scale[i];
        r.fourier_b[static_cast<std::size_t>(i * L_ + l)] *= scale[i];
      }
      r.base[i] = 0.5 * (lo_[i] + hi_[i]) - scale[i] * 0.5 * (pmin_[i] + pmax_[i]);
    }
    return r;
  }

  /// max over joints and a period of |tau_prior| / bound.
  double torque_ratio(const control::ReferenceSpec& r) {
    const control::Reference ref(r);
    control::ReferenceSample s;
    tpeak_ = Vec::Zero(n_);
    for (int k = 0; k < grid(); ++k) {
      ref.sample(from_seconds(o_.period_s * k / grid()), s);
      const Vec& tau = dynamics::rnea(model_, data_, s.q, s.v, s.a);
      for (int i = 0; i < n_; ++i) {
        const double t = tau[i] + dynamics::friction_torque(model_.joint(i).friction, s.v[i]);
        tpeak_[i] = std::max(tpeak_[i], std::abs(t));
      }
    }
    double worst = 0.0;
    for (int i = 0; i < n_; ++i)
      if (std::isfinite(tmax_[i])) worst = std::max(worst, tpeak_[i] / tmax_[i]);
    return worst;
  }

  const dynamics::Model& model_;
  ExcitationOptions o_;
  int n_, L_;
  dynamics::Data data_;
  BaseParameters base_;
  std::vector<double> lo_, hi_, vmax_, amax_, tmax_;
  Vec pmin_, pmax_, vpeak_, apeak_, tpeak_;
};

}  // namespace

Excitation design_excitation(const dynamics::Model& prior, const ExcitationOptions& o) {
  Designer d(prior, o);
  Rng rng(o.seed);
  const int dim = d.dimension();
  std::vector<double> best(static_cast<std::size_t>(dim)), x(best.size());
  double best_cost = std::numeric_limits<double>::infinity();
  int evaluations = 0;
  for (int s = 0; s < std::max(1, o.random_starts); ++s) {
    for (double& v : x) v = rng.normal();
    const double c = d.cost(x);
    ++evaluations;
    if (c < best_cost) {
      best_cost = c;
      best = x;
    }
  }
  if (!std::isfinite(best_cost))
    throw Error(expected_found(cat("an excitation of '", prior.name(), "'"),
                               "a trajectory within the torque bound",
                               "none: the prior's gravity torque alone exceeds it (raise the "
                               "torque fraction or check the effort limits)"));
  Excitation e;
  e.start_condition = best_cost;
  // (1+1)-ES; coefficients are shapes (each joint is rescaled), so steps are relative
  double sigma = 0.3;
  while (evaluations < o.evaluations) {
    for (std::size_t k = 0; k < x.size(); ++k) x[k] = best[k] + sigma * rng.normal();
    const double c = d.cost(x);
    ++evaluations;
    if (c < best_cost) {
      best_cost = c;
      best = x;
      sigma *= 1.5;
    } else {
      sigma *= std::pow(1.5, -0.25);  // one success in five keeps sigma
    }
    sigma = std::clamp(sigma, 1e-3, 1.0);
  }
  (void)d.cost(best, &e.reference);
  e.condition = best_cost;
  e.evaluations = evaluations;
  d.report(e.reference, e);
  return e;
}

}  // namespace splitloop::identification
