#include "splitloop/identification/base_parameters.hpp"

#include <Eigen/QR>
#include <cmath>
#include <sstream>

#include "splitloop/core/error.hpp"
#include "splitloop/core/random.hpp"

namespace splitloop::identification {

std::string parameter_name(const dynamics::ParameterLayout& layout, int k) {
  static const char* const kInertial[] = {"XX", "XY", "XZ", "YY", "YZ",
                                          "ZZ", "MX", "MY", "MZ", "M"};
  const int inertial = dynamics::kInertialParams * layout.joints;
  if (k < inertial)
    return cat(kInertial[k % dynamics::kInertialParams], k / dynamics::kInertialParams + 1);
  k -= inertial;
  const int friction = dynamics::kFrictionParams * layout.joints;
  if (k < friction) return cat(k % 2 == 0 ? "Fv" : "Fc", k / 2 + 1);
  return cat("off", k - friction + 1);
}

Eigen::MatrixXd BaseParameters::columns(const Eigen::MatrixXd& Y) const {
  Eigen::MatrixXd out(Y.rows(), rank);
  for (int i = 0; i < rank; ++i) out.col(i) = Y.col(independent[static_cast<std::size_t>(i)]);
  return out;
}

std::string BaseParameters::describe(int i) const {
  std::ostringstream os;
  const int own = independent[static_cast<std::size_t>(i)];
  os << parameter_name(layout, own);
  for (int k = 0; k < K.cols(); ++k) {
    const double c = K(i, k);
    if (k == own || std::abs(c) < 1e-10) continue;
    os << (c < 0 ? " - " : " + ");
    if (std::abs(std::abs(c) - 1.0) > 1e-10) os << std::abs(c) << " ";
    os << parameter_name(layout, k);
  }
  return os.str();
}

BaseParameters find_base_parameters(const dynamics::Model& model,
                                    const dynamics::ParameterLayout& layout, int samples,
                                    std::uint64_t seed) {
  const int n = model.nv(), p = layout.size();
  if (layout.joints != n)
    throw Error(expected_found("parameter layout", cat(n, " joints"), cat(layout.joints)));
  if (samples <= 0) samples = std::max(50, 4 * p);
  Rng rng(seed);
  dynamics::Data data(model);
  Eigen::MatrixXd W(static_cast<Eigen::Index>(samples) * n, p);
  Vec q(n), v(n), a(n);
  for (int s = 0; s < samples; ++s) {
    for (int i = 0; i < n; ++i) {
      const dynamics::JointLimits& l = model.joint(i).limits;
      const double lo = std::isfinite(l.lower) ? l.lower : -M_PI;
      const double hi = std::isfinite(l.upper) ? l.upper : M_PI;
      q[i] = rng.uniform(lo, hi);
      v[i] = rng.uniform(-1.0, 1.0);
      a[i] = rng.uniform(-1.0, 1.0);
    }
    dynamics::regressor(model, data, layout, q, v, a, W, static_cast<Eigen::Index>(s) * n);
  }
  // columns of very different sizes (kg, kg m, kg m^2, N m s): scale them
  // to unit norm before deciding rank, so that a small column is not taken
  // for zero; but a column that is zero in exact arithmetic comes out as
  // rounding noise (e.g. a first moment along a joint axis that gravity
  // cannot turn), which scaling would blow up to a unit column: below 1e-10
  // of the largest column, a column is zero
  Eigen::VectorXd norms = W.colwise().norm();
  const double largest = norms.maxCoeff();
  Eigen::VectorXd scale(p);
  for (int k = 0; k < p; ++k) scale[k] = norms[k] > 1e-10 * largest ? 1.0 / norms[k] : 0.0;
  const Eigen::MatrixXd Ws = W * scale.asDiagonal();
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Ws);
  const Eigen::MatrixXd R = qr.matrixR().topRows(p).triangularView<Eigen::Upper>();
  const double r0 = std::abs(R(0, 0));
  int rank = 0;
  while (rank < p && std::abs(R(rank, rank)) > 1e-9 * r0) ++rank;
  const Eigen::VectorXi perm = qr.colsPermutation().indices();

  BaseParameters b;
  b.layout = layout;
  b.rank = rank;
  for (int i = 0; i < rank; ++i) b.independent.push_back(perm[i]);
  // Ws P = Q [R11 R12]: the dependent scaled columns are Ws1 R11^-1 R12;
  // unscaled, W_2 = W_1 beta with beta = S1 R11^-1 R12 S2^-1.
  const Eigen::MatrixXd R11 = R.topLeftCorner(rank, rank);
  const Eigen::MatrixXd R12 = R.topRightCorner(rank, p - rank);
  const Eigen::MatrixXd beta_s = R11.triangularView<Eigen::Upper>().solve(R12);
  b.K = Eigen::MatrixXd::Zero(rank, p);
  for (int i = 0; i < rank; ++i) {
    const int ci = perm[i];
    b.K(i, ci) = 1.0;
    for (int j = 0; j < p - rank; ++j) {
      const int cj = perm[rank + j];
      // a column the motion never excites (norm 0) contributes nothing
      if (scale[cj] == 0.0) continue;
      b.K(i, cj) = scale[ci] * beta_s(i, j) / scale[cj];
    }
  }
  // clean rounding: combinations are exact simple numbers in theory
  for (Eigen::Index k = 0; k < b.K.size(); ++k)
    if (std::abs(b.K.data()[k]) < 1e-11) b.K.data()[k] = 0.0;
  return b;
}

}  // namespace splitloop::identification
