#include "splitloop/dynamics/model.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <set>

#include "spatial.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/data.hpp"

namespace splitloop::dynamics {
namespace {

bool finite(double x) { return std::isfinite(x); }
bool finite(const Vec3& x) { return x.allFinite(); }
bool finite(const Mat3& x) { return x.allFinite(); }

void check_inertial(const JointSpec& j) {
  const std::string where = cat("joint '", j.name, "' (link '", j.link, "') inertial");
  const Inertial& in = j.inertial;
  if (!finite(in.mass) || in.mass < 0.0)
    throw Error(expected_found(where + " mass", "a finite value >= 0 [kg]", cat(in.mass)));
  if (!finite(in.com)) throw Error(expected_found(where + " origin", "finite values", "NaN/Inf"));
  if (!finite(in.inertia))
    throw Error(expected_found(where + " inertia", "finite values", "NaN/Inf"));
  const Mat3& I = in.inertia;
  const double scale = std::max(1e-12, I.cwiseAbs().maxCoeff());
  if ((I - I.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale)
    throw Error(expected_found(where + " inertia", "a symmetric matrix", "an asymmetric one"));
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(I, Eigen::EigenvaluesOnly);
  const Vec3 p = eig.eigenvalues();  // ascending
  const double tol = 1e-9 * scale;
  if (p(0) < -tol)
    throw Error(expected_found(where + " inertia", "principal moments >= 0",
                               cat("smallest principal moment ", p(0))));
  if (p(0) + p(1) < p(2) - tol)
    throw Error(expected_found(where + " inertia",
                               "principal moments satisfying the triangle inequality",
                               cat("moments ", p(0), ", ", p(1), ", ", p(2))));
}

void check_joint(const JointSpec& j) {
  const std::string where = cat("joint '", j.name, "'");
  if (!finite(j.origin_translation) || !finite(j.origin_rotation))
    throw Error(expected_found(where + " origin", "finite values", "NaN/Inf"));
  const Mat3& R = j.origin_rotation;
  if ((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-9 || R.determinant() < 0.0)
    throw Error(expected_found(where + " origin rotation", "a proper rotation matrix",
                               "a matrix that is not orthonormal"));
  if (!finite(j.axis) || j.axis.norm() < 1e-12)
    throw Error(expected_found(where + " axis", "a non-zero finite vector", "zero or NaN"));
  if (std::abs(j.axis.norm() - 1.0) > 1e-9)
    throw Error(expected_found(where + " axis", "a unit vector", cat("norm ", j.axis.norm())));
  check_inertial(j);
  const JointLimits& l = j.limits;
  if (std::isnan(l.lower) || std::isnan(l.upper) || l.lower > l.upper)
    throw Error(expected_found(where + " limits", "lower <= upper",
                               cat("lower ", l.lower, ", upper ", l.upper)));
  if (!(l.velocity > 0.0))
    throw Error(expected_found(where + " velocity limit", "> 0", cat(l.velocity)));
  if (!(l.effort > 0.0)) throw Error(expected_found(where + " effort limit", "> 0", cat(l.effort)));
  const JointFriction& f = j.friction;
  for (auto [name, value] : {std::pair{"viscous", f.viscous}, std::pair{"coulomb", f.coulomb},
                             std::pair{"stribeck_static", f.stribeck_static},
                             std::pair{"stribeck_velocity", f.stribeck_velocity},
                             std::pair{"sign_smoothing", f.sign_smoothing}}) {
    if (!finite(value) || value < 0.0)
      throw Error(
          expected_found(cat(where, " friction ", name), "a finite value >= 0", cat(value)));
  }
}

}  // namespace

FixedRotation FixedRotation::of(const Mat3& m) {
  FixedRotation r;
  r.matrix = m;
  r.is_permutation = true;
  for (int row = 0; row < 3; ++row) {
    int hits = 0;
    for (int col = 0; col < 3; ++col) {
      const double x = m(row, col);
      if (std::abs(std::abs(x) - 1.0) < 1e-12) {
        r.index[static_cast<std::size_t>(row)] = static_cast<std::uint8_t>(col);
        r.sign[static_cast<std::size_t>(row)] = x > 0 ? 1.0 : -1.0;
        ++hits;
      } else if (std::abs(x) > 1e-12) {
        hits = 2;  // not a permutation row
      }
    }
    if (hits != 1) r.is_permutation = false;
  }
  r.is_identity = false;
  if (r.is_permutation) {
    r.is_identity = r.index[0] == 0 && r.index[1] == 1 && r.index[2] == 2 && r.sign[0] > 0 &&
                    r.sign[1] > 0 && r.sign[2] > 0;
    r.matrix.setZero();
    for (int row = 0; row < 3; ++row)
      r.matrix(row, r.index[static_cast<std::size_t>(row)]) = r.sign[static_cast<std::size_t>(row)];
  }
  return r;
}

Model::Model(ModelSpec spec, ModelOptions options) : spec_(std::move(spec)) {
  const std::string where = cat("model '", spec_.name, "'");
  const auto n = spec_.joints.size();
  if (n == 0) throw Error(expected_found(where, "at least one moving joint", "none"));
  if (n > static_cast<std::size_t>(kMaxJoints))
    throw Error(expected_found(where, cat("at most ", kMaxJoints, " moving joints"),
                               cat(n, " moving joints")));
  if (!spec_.gravity.allFinite())
    throw Error(expected_found(where + " gravity", "finite values", "NaN/Inf"));
  std::set<std::string> names;
  for (const JointSpec& j : spec_.joints) {
    check_joint(j);
    if (!names.insert(j.name).second)
      throw Error(expected_found(where, "unique joint names", cat("'", j.name, "' twice")));
  }

  // Canonical form: joint frame i' = frame i turned by Q_i (Q_i e_z = axis_i),
  // so R0'_i = Q_{i-1}^T R0_i Q_i, t0'_i = Q_{i-1}^T t0_i, inertias Q_i^T (.) Q_i.
  canonical_.reserve(n);
  Mat3 parent_q = Mat3::Identity();
  for (const JointSpec& j : spec_.joints) {
    Mat3 q = spatial::frame_with_z_along(j.axis);
    Mat3 r0 = parent_q.transpose() * j.origin_rotation * q;
    // Spin Q about its z so that R0 becomes a signed permutation, when R0's
    // z column (this axis seen from the parent's canonical frame) is a
    // coordinate axis: then turn R0's x column onto a coordinate axis too.
    int k = 0;
    const bool z_on_axis = std::abs(r0.col(2).cwiseAbs().maxCoeff(&k) - 1.0) < 1e-12;
    if (z_on_axis && !FixedRotation::of(r0).is_permutation) {
      const int a = (k + 1) % 3;                          // a coordinate axis orthogonal to e_k
      const double phi = std::atan2(r0(a, 1), r0(a, 0));  // Rz(phi) e_x lands on e_a
      const Mat3 spin = Eigen::AngleAxisd(phi, Vec3::UnitZ()).toRotationMatrix();
      q = q * spin;
      r0 = r0 * spin;
    }
    CanonicalJoint c;
    c.rotation = FixedRotation::of(r0);
    c.translation = parent_q.transpose() * j.origin_translation;
    c.prismatic = j.type == JointType::kPrismatic;
    c.body = spatial::body_inertia(j.inertial.mass, q.transpose() * j.inertial.com,
                                   q.transpose() * j.inertial.inertia * q);
    c.axis_frame = q;
    canonical_.push_back(c);
    parent_q = q;
  }

  planar_ = options.planar_kernels;
  for (std::size_t i = 0; i < canonical_.size(); ++i)
    planar_ = planar_ && !canonical_[i].prismatic && (i == 0 || canonical_[i].rotation.is_identity);
  base_acc_canonical_ = canonical_.front().rotation.matrix.transpose() * (-spec_.gravity);

  // Every joint must move some mass or inertia, or B(q) is singular. Check at
  // q = 0 (a joint that moves nothing there moves nothing anywhere).
  Data data(*this);
  const Mat& B = crba(*this, data, Vec::Zero(nv()));
  for (int i = 0; i < nv(); ++i) {
    if (!(B(i, i) > 1e-12))
      throw Error(expected_found(cat("joint '", joint(i).name, "'"),
                                 "to move a body with mass or inertia about its axis",
                                 cat("B(q=0)(", i, ",", i, ") = ", B(i, i))));
  }
}

double Model::total_mass() const noexcept {
  double m = 0.0;
  for (const JointSpec& j : spec_.joints) m += j.inertial.mass;
  return m;
}

int Model::joint_index(const std::string& name) const noexcept {
  for (int i = 0; i < nv(); ++i)
    if (joint(i).name == name) return i;
  return -1;
}

Data::Data(const Model& model)
    : nv(model.nv()),
      tau(Vec::Zero(nv)),
      By(Vec::Zero(nv)),
      g(Vec::Zero(nv)),
      n(Vec::Zero(nv)),
      friction(Vec::Zero(nv)),
      qdd(Vec::Zero(nv)),
      B(Mat::Zero(nv, nv)),
      L(Mat::Zero(nv, nv)) {
  for (int i = 0; i < kMaxJoints; ++i) {
    cos_q[i] = 1.0;
    sin_q[i] = 0.0;
    trans[i].setZero();
    w[i].setZero();
    v[i].setZero();
    dw[i].setZero();
    dv[i].setZero();
    fn[i].setZero();
    ff[i].setZero();
    world_rot[i].setIdentity();
    world_pos[i].setZero();
  }
}

}  // namespace splitloop::dynamics
