#include "splitloop/identification/identify.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/regressor.hpp"
#include "splitloop/identification/filter.hpp"

namespace splitloop::identification {

Prepared prepare(const MotionLog& log, const IdentifyOptions& o) {
  const int n = log.n;
  const std::size_t rows = log.rows();
  if (n < 1 || n > kMaxJoints)
    throw Error(expected_found("log joints", cat("1 to ", kMaxJoints), cat(n)));
  if (log.q.size() != rows * static_cast<std::size_t>(n) ||
      log.tau.size() != rows * static_cast<std::size_t>(n))
    throw Error(expected_found("log", cat(rows, " rows of ", n, " positions and torques"),
                               cat(log.q.size(), " positions, ", log.tau.size(), " torques")));
  if (rows < 100) throw Error(expected_found("log", "at least 100 rows", cat(rows)));
  for (std::size_t k = 0; k < rows; ++k) {
    if (!std::isfinite(log.t[k]))
      throw Error(expected_found(cat("log row ", k + 1, " t"), "a finite time", cat(log.t[k])));
    for (int i = 0; i < n; ++i) {
      const std::size_t at = k * static_cast<std::size_t>(n) + static_cast<std::size_t>(i);
      if (!std::isfinite(log.q[at]) || !std::isfinite(log.tau[at]))
        throw Error(expected_found(cat("log row ", k + 1, " joint ", i + 1),
                                   "finite position and torque",
                                   cat(log.q[at], " rad, ", log.tau[at], " N m")));
    }
  }
  // uniform sampling: the filter and the differences assume it
  const double h = (log.t.back() - log.t.front()) / static_cast<double>(rows - 1);
  if (!(h > 0.0)) throw Error(expected_found("log time", "increasing", "not increasing"));
  for (std::size_t k = 1; k < rows; ++k) {
    const double dt = log.t[k] - log.t[k - 1];
    if (std::abs(dt - h) > 0.02 * h + 1e-9)
      throw Error(expected_found(cat("log row ", k + 1, " time"),
                                 cat("uniform sampling every ", h * 1e3, " ms"),
                                 cat("a step of ", dt * 1e3, " ms")));
  }
  const double rate = 1.0 / h;
  const Butterworth filter(o.filter_order, o.cutoff_hz, rate);

  std::vector<double> q = log.q, tau = log.tau;
  std::vector<std::vector<double>> v(static_cast<std::size_t>(n)), a(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    filter.filtfilt(q, n, i);
    filter.filtfilt(tau, n, i);
    differentiate(q, n, i, h, v[static_cast<std::size_t>(i)], a[static_cast<std::size_t>(i)]);
  }

  const double out_rate =
      o.rate_hz > 0.0 ? std::min(o.rate_hz, rate) : std::min(20.0 * o.cutoff_hz, rate);
  const auto step = static_cast<std::size_t>(std::max(1.0, std::round(rate / out_rate)));
  const double trim = o.trim_s >= 0.0 ? o.trim_s : 3.0 / o.cutoff_hz;
  const double window = o.reversal_window_s >= 0.0 ? o.reversal_window_s : 3.0 / o.cutoff_hz;
  const double t0 = log.t.front() + trim, t1 = log.t.back() - trim;
  if (!(t1 > t0))
    throw Error(expected_found(
        "log duration", cat("more than ", 2 * trim, " s (the filter's settling at both ends)"),
        cat(log.t.back() - log.t.front(), " s")));

  // per joint, the times its filtered velocity changes sign
  std::vector<std::vector<double>> reversals(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto& vi = v[static_cast<std::size_t>(i)];
    for (std::size_t k = 1; k < rows; ++k)
      if ((vi[k - 1] > 0.0) != (vi[k] > 0.0))
        reversals[static_cast<std::size_t>(i)].push_back(log.t[k]);
  }

  // per joint, the speed below which samples are left out
  std::vector<double> slow(static_cast<std::size_t>(n), 0.0);
  for (int i = 0; i < n; ++i) {
    const auto& vi = v[static_cast<std::size_t>(i)];
    double peak = 0.0;
    for (std::size_t k = 0; k < rows; ++k)
      if (log.t[k] >= t0 && log.t[k] <= t1) peak = std::max(peak, std::abs(vi[k]));
    slow[static_cast<std::size_t>(i)] = o.min_speed_fraction * peak;
  }

  Prepared p;
  p.n = n;
  p.rate_hz = rate / static_cast<double>(step);
  std::vector<std::size_t> next(static_cast<std::size_t>(n), 0);  // next reversal at or after t
  for (std::size_t k = 0; k < rows; k += step) {
    const double t = log.t[k];
    if (t < t0 || t > t1) continue;
    p.t.push_back(t);
    for (int i = 0; i < n; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      const std::size_t at = k * static_cast<std::size_t>(n) + ii;
      p.q.push_back(q[at]);
      p.v.push_back(v[ii][k]);
      p.a.push_back(a[ii][k]);
      p.tau.push_back(tau[at]);
      const auto& r = reversals[ii];
      std::size_t& j = next[ii];
      while (j < r.size() && r[j] < t - window) ++j;
      const bool near = j < r.size() && std::abs(r[j] - t) <= window;
      p.use.push_back(near || std::abs(v[ii][k]) < slow[ii] ? 0 : 1);
    }
  }
  return p;
}

double Estimate::relative_std_pct(int i) const {
  const double x = std::abs(value[i]);
  return x > 0.0 ? 100.0 * std_dev[i] / x : std::numeric_limits<double>::infinity();
}

JointUncertainty joint_uncertainty(const Estimate& e, int joints) {
  JointUncertainty u;
  u.relative_std_pct.assign(static_cast<std::size_t>(joints), 0.0);
  u.left_out.resize(static_cast<std::size_t>(joints));
  const dynamics::ParameterLayout& L = e.base.layout;
  for (int i = 0; i < e.base.rank; ++i) {
    const int k = e.base.independent[static_cast<std::size_t>(i)];
    const int joint = k < L.viscous(0)     ? k / dynamics::kInertialParams
                      : k < L.offset_of(0) ? (k - L.viscous(0)) / dynamics::kFrictionParams
                                           : k - L.offset_of(0);
    if (joint < 0 || joint >= joints) continue;
    const auto j = static_cast<std::size_t>(joint);
    const double pct = e.relative_std_pct(i);
    // its largest share of any joint's torque
    double share = 0.0;
    for (int t = 0; t < e.torque_rms.size(); ++t)
      if (e.torque_rms[t] > 0.0)
        share =
            std::max(share, 100.0 * std::abs(e.value[i]) * e.column_rms(t, i) / e.torque_rms[t]);
    char text[32];
    if (share < 0.1) {
      std::snprintf(text, sizeof text, "%.2g", share);
      u.left_out[j].push_back(cat(e.base.describe(i), " (", text, " % of the torque)"));
    } else if (pct > 100.0) {
      std::snprintf(text, sizeof text, "%.3g", pct);
      u.left_out[j].push_back(cat(e.base.describe(i), " (relative deviation ", text, " %)"));
    } else {
      u.relative_std_pct[j] = std::max(u.relative_std_pct[j], pct);
    }
  }
  return u;
}

namespace {

/// Sample k's state.
void state_at(const Prepared& d, std::size_t k, Vec& q, Vec& v, Vec& a) {
  const std::size_t o = k * static_cast<std::size_t>(d.n);
  for (int i = 0; i < d.n; ++i) {
    q[i] = d.q[o + static_cast<std::size_t>(i)];
    v[i] = d.v[o + static_cast<std::size_t>(i)];
    a[i] = d.a[o + static_cast<std::size_t>(i)];
  }
}

/// Stacked base regressor and torques of the samples in use.
void stack(const dynamics::Model& model, const Prepared& d, const BaseParameters& base,
           Eigen::MatrixXd& W, Eigen::VectorXd& y, std::vector<int>& joint_of_row) {
  const int n = d.n;
  std::size_t equations = 0;
  for (std::uint8_t u : d.use) equations += u;
  W.resize(static_cast<Eigen::Index>(equations), base.rank);
  y.resize(static_cast<Eigen::Index>(equations));
  joint_of_row.resize(equations);
  dynamics::Data data(model);
  Eigen::MatrixXd Y(n, base.layout.size());
  Vec q(n), v(n), a(n);
  Eigen::Index row = 0;
  for (std::size_t k = 0; k < d.rows(); ++k) {
    const std::size_t o = k * static_cast<std::size_t>(n);
    state_at(d, k, q, v, a);
    dynamics::regressor(model, data, base.layout, q, v, a, Y);
    for (int i = 0; i < n; ++i) {
      if (!d.use[o + static_cast<std::size_t>(i)]) continue;
      for (int c = 0; c < base.rank; ++c)
        W(row, c) = Y(i, base.independent[static_cast<std::size_t>(c)]);
      y[row] = d.tau[o + static_cast<std::size_t>(i)];
      joint_of_row[static_cast<std::size_t>(row)] = i;
      ++row;
    }
  }
}

}  // namespace

Estimate estimate(const dynamics::Model& prior, const Prepared& d, const IdentifyOptions& o) {
  if (d.n != prior.nv())
    throw Error(expected_found("log joints", cat(prior.nv(), " (the robot's)"), cat(d.n)));
  Estimate e;
  e.base = find_base_parameters(prior, {prior.nv(), o.offset}, 0, o.seed);
  Eigen::MatrixXd W;
  Eigen::VectorXd y;
  std::vector<int> joint;
  stack(prior, d, e.base, W, y, joint);
  const int r = e.base.rank;
  e.equations = static_cast<std::size_t>(W.rows());
  if (W.rows() < 2 * r)
    throw Error(
        expected_found("identification data",
                       cat("at least ", 2 * r, " torque equations for ", r, " base parameters"),
                       cat(W.rows(), " (a longer log, or a smaller reversal window)")));

  // Columns scaled to unit norm (units, not excitation, make them differ by
  // orders of magnitude); the rank is judged on the scaled columns, x = S z.
  Eigen::VectorXd S = W.colwise().norm();
  {  // each parameter's reach into each joint's torque (joint_uncertainty)
    const int joints = d.n;
    e.column_rms = Eigen::MatrixXd::Zero(joints, r);
    e.torque_rms = Eigen::VectorXd::Zero(joints);
    Eigen::VectorXd rows = Eigen::VectorXd::Zero(joints);
    for (Eigen::Index k = 0; k < W.rows(); ++k) {
      const int j = joint[static_cast<std::size_t>(k)];
      e.column_rms.row(j) += W.row(k).cwiseAbs2();
      e.torque_rms[j] += y[k] * y[k];
      rows[j] += 1.0;
    }
    for (int j = 0; j < joints; ++j)
      if (rows[j] > 0) {
        e.column_rms.row(j) = (e.column_rms.row(j) / rows[j]).cwiseSqrt();
        e.torque_rms[j] = std::sqrt(e.torque_rms[j] / rows[j]);
      }
  }
  for (int c = 0; c < r; ++c) S[c] = S[c] > 0.0 ? 1.0 / S[c] : 1.0;
  W = W * S.asDiagonal();

  // ordinary least squares: each joint's residual sigma
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> ols(W);
  ols.setThreshold(1e-8);
  if (ols.rank() < r) {
    std::string missing;
    const Eigen::VectorXi perm = ols.colsPermutation().indices();
    for (int k = ols.rank(); k < r; ++k)
      missing += cat(missing.empty() ? "" : ", ", e.base.describe(perm[k]));
    throw Error(expected_found("identification data",
                               cat("motion exciting all ", r, " base parameters"),
                               cat("rank ", ols.rank(), ": not excited: ", missing)));
  }
  const Eigen::VectorXd x0 = ols.solve(y);
  const Eigen::VectorXd res0 = y - W * x0;
  const int n = d.n;
  e.sigma = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd count = Eigen::VectorXd::Zero(n);
  for (Eigen::Index k = 0; k < res0.size(); ++k) {
    e.sigma[joint[static_cast<std::size_t>(k)]] += res0[k] * res0[k];
    count[joint[static_cast<std::size_t>(k)]] += 1.0;
  }
  const double dof_share = static_cast<double>(W.rows() - r) / static_cast<double>(W.rows());
  for (int i = 0; i < n; ++i) {
    e.sigma[i] = count[i] > 0 ? std::sqrt(e.sigma[i] / (count[i] * dof_share)) : 1.0;
    if (!(e.sigma[i] > 0.0)) e.sigma[i] = 1e-12;  // an exact fit: weights stay finite
  }

  // weighted least squares, weights 1 / sigma_joint
  for (Eigen::Index k = 0; k < W.rows(); ++k) {
    const double w = 1.0 / e.sigma[joint[static_cast<std::size_t>(k)]];
    W.row(k) *= w;
    y[k] *= w;
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> wls(W);
  const Eigen::VectorXd z = wls.solve(y);
  e.value = S.asDiagonal() * z;
  const double s2 = (y - W * z).squaredNorm() / static_cast<double>(W.rows() - r);
  // covariance s2 (W^T W)^-1 from R: W P = Q R, (W^T W)^-1 = P R^-1 R^-T P^T
  const Eigen::MatrixXd R = wls.matrixR().topLeftCorner(r, r).triangularView<Eigen::Upper>();
  const Eigen::MatrixXd Rinv =
      R.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(r, r));
  const Eigen::MatrixXd cov_perm = s2 * Rinv * Rinv.transpose();
  const Eigen::VectorXi perm = wls.colsPermutation().indices();
  e.std_dev.resize(r);
  // The residuals are low-passed at the cutoff, so neighbouring samples are
  // not independent: band-limited noise carries about 2 cutoff independent
  // samples per second, not rate_hz. Scale the deviations accordingly, or
  // they would claim a precision the data does not have.
  const double correlated = std::sqrt(std::max(1.0, d.rate_hz / (2.0 * o.cutoff_hz)));
  for (int k = 0; k < r; ++k)
    e.std_dev[perm[k]] = correlated * S[perm[k]] * std::sqrt(cov_perm(k, k));
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(W).singularValues();
  e.condition = sv[0] / sv[sv.size() - 1];
  return e;
}

Validation validate(const dynamics::Model& model, const Prepared& d, const Vec& offsets) {
  if (d.n != model.nv())
    throw Error(expected_found("log joints", cat(model.nv(), " (the model's)"), cat(d.n)));
  const int n = d.n;
  dynamics::Data data(model);
  Vec q(n), v(n), a(n);
  Validation out{Vec::Zero(n), Vec::Zero(n), {}};
  out.predicted.assign(d.tau.size(), std::numeric_limits<double>::quiet_NaN());
  Vec count = Vec::Zero(n);
  for (std::size_t k = 0; k < d.rows(); ++k) {
    const std::size_t o = k * static_cast<std::size_t>(n);
    state_at(d, k, q, v, a);
    const Vec& tau = dynamics::rnea(model, data, q, v, a);
    for (int i = 0; i < n; ++i) {
      if (!d.use[o + static_cast<std::size_t>(i)]) continue;
      const dynamics::JointFriction& f = model.joint(i).friction;
      const double predicted = tau[i] + f.viscous * v[i] + f.coulomb * ((v[i] > 0) - (v[i] < 0)) +
                               (offsets.size() == n ? offsets[i] : 0.0);
      const double logged = d.tau[o + static_cast<std::size_t>(i)];
      out.predicted[o + static_cast<std::size_t>(i)] = predicted;
      out.rms_error[i] += (predicted - logged) * (predicted - logged);
      out.rms_torque[i] += logged * logged;
      count[i] += 1.0;
    }
  }
  for (int i = 0; i < n; ++i) {
    out.rms_error[i] = std::sqrt(out.rms_error[i] / std::max(1.0, count[i]));
    out.rms_torque[i] = std::sqrt(out.rms_torque[i] / std::max(1.0, count[i]));
  }
  return out;
}

}  // namespace splitloop::identification
