#include "splitloop/identification/realise.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/regressor.hpp"

namespace splitloop::identification {
namespace {

constexpr int kP = dynamics::kInertialParams;
constexpr double kMargin = 1e-6;  // eigenvalues of the dimensionless J kept above this

/// Each body's J made dimensionless: T J T with T = diag(1/L, 1/L, 1/L, 1) / sqrt(m).
struct BodyScale {
  double L = 1.0, m = 1.0;
};

/// J~ <-> x: J~'s upper triangle, off-diagonals times sqrt 2, so that |x| is
/// J~'s Frobenius norm and the projections below are Euclidean.
Eigen::Matrix4d unpack(const double* x) {
  Eigen::Matrix4d Jt;
  int k = 0;
  for (int r = 0; r < 4; ++r)
    for (int c = r; c < 4; ++c) {
      Jt(r, c) = Jt(c, r) = r == c ? x[k] : x[k] / std::sqrt(2.0);
      ++k;
    }
  return Jt;
}

void pack(const Eigen::Matrix4d& Jt, double* x) {
  int k = 0;
  for (int r = 0; r < 4; ++r)
    for (int c = r; c < 4; ++c) x[k++] = r == c ? Jt(r, c) : Jt(r, c) * std::sqrt(2.0);
}

/// x (10 numbers, see unpack) -> standard parameters.
dynamics::BodyParameters to_parameters(const double* x, const BodyScale& s) {
  const Eigen::Matrix4d Jt = unpack(x);
  const Eigen::Vector4d Tinv(s.L * std::sqrt(s.m), s.L * std::sqrt(s.m), s.L * std::sqrt(s.m),
                             std::sqrt(s.m));
  const Eigen::Matrix4d J = Tinv.asDiagonal() * Jt * Tinv.asDiagonal();
  const Mat3 Sigma = J.topLeftCorner<3, 3>();
  const Mat3 I = Sigma.trace() * Mat3::Identity() - Sigma;  // inertia about the origin
  return {I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2), J(0, 3), J(1, 3), J(2, 3), J(3, 3)};
}

void to_x(const dynamics::BodyParameters& p, const BodyScale& s, double* x) {
  const Eigen::Matrix4d J = dynamics::pseudo_inertia(p);
  const Eigen::Vector4d T(1.0 / (s.L * std::sqrt(s.m)), 1.0 / (s.L * std::sqrt(s.m)),
                          1.0 / (s.L * std::sqrt(s.m)), 1.0 / std::sqrt(s.m));
  pack(T.asDiagonal() * J * T.asDiagonal(), x);
}

/// Nearest point with J~ >= margin (eigenvalues clipped), in place.
void project_body(double* x) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(unpack(x));
  if (eig.eigenvalues()[0] >= kMargin) return;
  const Eigen::Vector4d l = eig.eigenvalues().cwiseMax(kMargin);
  pack(eig.eigenvectors() * l.asDiagonal() * eig.eigenvectors().transpose(), x);
}

double min_eigen(const double* x) {
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(unpack(x), Eigen::EigenvaluesOnly)
      .eigenvalues()[0];
}

/// The affine set {x : M x = pi_b} (the base parameters reproduced) and the
/// physical set (every body's pseudo-inertia positive definite, friction
/// >= 0), with their projections.
struct Sets {
  Sets(const Eigen::MatrixXd& m, const Eigen::VectorXd& pi_b, const dynamics::ParameterLayout& l)
      : M(m),
        G(m.transpose() *
          (m * m.transpose()).ldlt().solve(Eigen::MatrixXd::Identity(m.rows(), m.rows()))),
        target(pi_b),
        layout(l),
        n(l.joints) {}
  Eigen::VectorXd on_affine(const Eigen::VectorXd& x) const { return x - G * (M * x - target); }
  Eigen::VectorXd on_physical(Eigen::VectorXd x) const {
    for (int i = 0; i < n; ++i) project_body(x.data() + kP * i);
    for (int j = 0; j < n; ++j) {  // friction >= 0; offsets free
      x[layout.viscous(j)] = std::max(0.0, x[layout.viscous(j)]);
      x[layout.coulomb(j)] = std::max(0.0, x[layout.coulomb(j)]);
    }
    return x;
  }
  bool physical(const Eigen::VectorXd& x) const {
    for (int i = 0; i < n; ++i)
      if (!(min_eigen(x.data() + kP * i) > 0.5 * kMargin)) return false;
    for (int j = 0; j < n; ++j)
      if (x[layout.viscous(j)] < 0.0 || x[layout.coulomb(j)] < 0.0) return false;
    return true;
  }
  const Eigen::MatrixXd& M;
  const Eigen::MatrixXd G;
  const Eigen::VectorXd& target;
  const dynamics::ParameterLayout& layout;
  const int n;
};

/// The scales from the prior: its masses and radii of gyration about each joint origin.
std::vector<BodyScale> body_scales(const dynamics::Model& prior) {
  std::vector<BodyScale> scale(static_cast<std::size_t>(prior.nv()));
  for (int i = 0; i < prior.nv(); ++i) {
    const dynamics::Inertial& in = prior.joint(i).inertial;
    const dynamics::BodyParameters b = dynamics::body_parameters(in);
    const double m = std::max(in.mass, 1e-3);
    const double trace = b[0] + b[3] + b[5];
    scale[static_cast<std::size_t>(i)] = {
        std::max(0.05, std::sqrt(std::max(trace, 0.0) / (2.0 * m))), m};
  }
  return scale;
}

/// x -> pi is linear: its matrix, column by column.
Eigen::MatrixXd scaled_to_parameters(const std::vector<BodyScale>& scale, int n, int p) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(p, p);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < kP; ++k) {
      double e[kP] = {};
      e[k] = 1.0;
      const dynamics::BodyParameters col = to_parameters(e, scale[static_cast<std::size_t>(i)]);
      for (int r = 0; r < kP; ++r) A(kP * i + r, kP * i + k) = col[static_cast<std::size_t>(r)];
    }
  for (int k = kP * n; k < p; ++k) A(k, k) = 1.0;  // friction [N m s, N m], offsets [N m]
  return A;
}

/// The point of both sets nearest x0 (Dykstra), where it exists; else the
/// physical point nearest the affine set. `iterations`: Dykstra's (0: the
/// affine projection of x0 was physical already).
Eigen::VectorXd nearest_physical(const Sets& sets, const Eigen::VectorXd& x0, int& iterations) {
  iterations = 0;
  Eigen::VectorXd x = sets.on_affine(x0);
  if (sets.physical(x)) return x;
  const auto p = x0.size();
  Eigen::VectorXd b = x0, pa = Eigen::VectorXd::Zero(p), pc = Eigen::VectorXd::Zero(p), a;
  double gap = 0.0, previous_gap = 1e300;
  int it = 0;
  for (; it < 200000; ++it) {
    a = sets.on_affine(b + pa);
    pa = b + pa - a;
    const Eigen::VectorXd next = sets.on_physical(a + pc);
    pc = a + pc - next;
    b = next;
    gap = (a - b).norm();
    if (gap < 1e-10) break;
    if (it % 1000 == 999) {  // stalled at a positive distance: no physical point is exact
      if (gap > 0.999 * previous_gap && gap > 1e-7) break;
      previous_gap = gap;
    }
  }
  iterations = it + 1;
  if (gap < 1e-10 && sets.physical(a)) return a;
  // the estimate has no physical realisation: the physical point nearest
  // the affine set (plain alternating projections from where Dykstra stood)
  Eigen::VectorXd y = b;
  for (int k = 0; k < 20000; ++k) y = sets.on_physical(sets.on_affine(y));
  return y;
}

/// What the realisation did, and each base parameter it misses.
void add_notes(Realisation& out, const BaseParameters& base, const Eigen::VectorXd& pi_b,
               const Eigen::VectorXd& std_dev, const Eigen::VectorXd& miss) {
  if (out.iterations == 0)
    out.notes.push_back("the prior's nearest point reproducing the base parameters is physical");
  else if (out.exact)
    out.notes.push_back(
        cat("the prior's nearest point reproducing the base parameters was not "
            "physical; the nearest physical one that does was found in ",
            out.iterations, " projections"));
  else
    out.notes.push_back(
        "the estimate has no physically consistent realisation: the written "
        "model is the physical one nearest to it, and misses these base "
        "parameters:");
  if (out.exact) return;
  for (int i = 0; i < base.rank; ++i) {
    const double sigmas =
        std_dev.size() == base.rank && std_dev[i] > 0 ? std::abs(miss[i]) / std_dev[i] : 0.0;
    if (std::abs(miss[i]) > 1e-9 * std::max(std::abs(pi_b[i]), 1.0))
      out.notes.push_back(cat("  ", base.describe(i), ": estimated ", pi_b[i], ", written ",
                              pi_b[i] + miss[i], sigmas > 0 ? cat(" (", sigmas, " sigma)") : ""));
  }
}

/// The prior's spec with the realised inertials, friction and offsets.
void write_spec(const dynamics::Model& prior, const dynamics::ParameterLayout& layout,
                Realisation& out) {
  const int n = prior.nv();
  out.spec = prior.spec();
  for (int i = 0; i < n; ++i) {
    dynamics::BodyParameters b{};
    for (int k = 0; k < kP; ++k) b[static_cast<std::size_t>(k)] = out.pi[kP * i + k];
    dynamics::JointSpec& j = out.spec.joints[static_cast<std::size_t>(i)];
    j.inertial = dynamics::inertial_of(b);
    j.inertial.inertia = 0.5 * (j.inertial.inertia + j.inertial.inertia.transpose());
    j.friction = {};
    j.friction.viscous = out.pi[layout.viscous(i)];
    j.friction.coulomb = out.pi[layout.coulomb(i)];
  }
  if (layout.offset) {
    out.offsets.setZero(n);
    for (int i = 0; i < n; ++i) out.offsets[i] = out.pi[layout.offset_of(i)];
  }
}

}  // namespace

Realisation realise(const dynamics::Model& prior, const BaseParameters& base,
                    const Eigen::VectorXd& pi_b, const Eigen::VectorXd& std_dev) {
  const dynamics::ParameterLayout& layout = base.layout;
  const int n = prior.nv(), p = layout.size(), inertial = kP * n;
  if (layout.joints != n || pi_b.size() != base.rank)
    throw Error(expected_found("base parameters", cat(base.rank, " for ", n, " joints"),
                               cat(pi_b.size(), " for ", layout.joints)));
  const std::vector<BodyScale> scale = body_scales(prior);
  const Eigen::MatrixXd A = scaled_to_parameters(scale, n, p);
  Eigen::VectorXd x0(p);
  const Eigen::VectorXd pi0 = dynamics::model_parameters(prior, layout);
  for (int i = 0; i < n; ++i)
    to_x(dynamics::body_parameters(prior.joint(i).inertial), scale[static_cast<std::size_t>(i)],
         x0.data() + kP * i);
  for (int k = inertial; k < p; ++k) x0[k] = pi0[k];

  const Eigen::MatrixXd M = base.K * A;
  const Sets sets(M, pi_b, layout);
  Realisation out;
  out.pi = A * nearest_physical(sets, x0, out.iterations);
  const Eigen::VectorXd miss = base.K * out.pi - pi_b;
  out.base_residual = 0.0;
  for (int i = 0; i < base.rank; ++i)
    out.base_residual =
        std::max(out.base_residual, std::abs(miss[i]) / std::max(std::abs(pi_b[i]), 1.0));
  out.exact = out.base_residual < 1e-9;
  add_notes(out, base, pi_b, std_dev, miss);
  write_spec(prior, layout, out);
  return out;
}

}  // namespace splitloop::identification
