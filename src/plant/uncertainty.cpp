#include "splitloop/plant/uncertainty.hpp"

#include <Eigen/Eigenvalues>

#include "splitloop/core/error.hpp"
#include "splitloop/core/random.hpp"
#include "splitloop/dynamics/regressor.hpp"

namespace splitloop::plant {
namespace {

/// Joint i's value from a per-joint list (empty: 0, one value, or n).
double pct(const std::vector<double>& list, std::size_t i, std::size_t n, const char* name) {
  if (list.empty()) return 0.0;
  if (list.size() == 1) return list[0];
  if (list.size() != n)
    throw Error(
        expected_found(cat("uncertainty ", name), cat("1 or ", n, " values"), cat(list.size())));
  return list[i];
}

double scaled(double value, double percent, const std::string& what) {
  const double out = value * (1.0 + percent / 100.0);
  if (!(out >= 0.0))
    throw Error(expected_found(what, "a non-negative value after the error",
                               cat(out, " (", percent, "% of ", value, ")")));
  return out;
}

bool physical(const dynamics::BodyParameters& b) {
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(dynamics::pseudo_inertia(b))
             .eigenvalues()[0] > 0.0;
}

/// A draw inside the box that is physical: the draw itself, or else the
/// point of the segment from the model's body (physical) toward it where
/// physicality ends, pulled 1 % back inside. A slender body's ten parameters
/// drawn independently are almost never physical (its pseudo-inertia is
/// nearly singular), so rejection would never end; this keeps every draw
/// inside the box, on the physical bodies nearest to it.
dynamics::BodyParameters physical_toward(const dynamics::BodyParameters& model,
                                         const dynamics::BodyParameters& drawn,
                                         const std::string& joint) {
  if (physical(drawn)) return drawn;
  if (!physical(model))
    throw Error(expected_found(cat("joint '", joint, "' of the model"),
                               "a physical body to draw the true one around", "none"));
  const auto at = [&](double t) {
    dynamics::BodyParameters p = model;
    for (std::size_t k = 0; k < p.size(); ++k) p[k] = model[k] + t * (drawn[k] - model[k]);
    return p;
  };
  double lo = 0.0, hi = 1.0;  // physical at lo, not at hi
  for (int i = 0; i < 40; ++i) (physical(at(0.5 * (lo + hi))) ? lo : hi) = 0.5 * (lo + hi);
  return at(0.99 * lo);
}

void perturb_parameters(dynamics::ModelSpec& spec, const std::vector<double>& per_joint,
                        std::uint64_t seed) {
  for (double pct : per_joint)
    if (!(pct >= 0.0 && pct < 100.0))
      throw Error(expected_found("uncertainty random_parameter_pct", "in [0, 100)", cat(pct)));
  Rng rng(Rng::derive(seed, 1));  // its own stream: random_pct's draws stay as they were
  double pct = 0.0;
  const auto factor = [&] { return 1.0 + rng.uniform(-pct, pct) / 100.0; };
  for (std::size_t joint = 0; joint < spec.joints.size(); ++joint) {
    dynamics::JointSpec& j = spec.joints[joint];
    pct = per_joint[joint];
    const dynamics::BodyParameters b = dynamics::body_parameters(j.inertial);
    dynamics::BodyParameters drawn = b;
    for (std::size_t k = 0; k < b.size(); ++k) drawn[k] = b[k] * factor();
    j.inertial = dynamics::inertial_of(physical_toward(b, drawn, j.name));
    j.friction.viscous *= factor();
    const double coulomb = factor();  // the breakaway torque keeps its ratio to it
    j.friction.coulomb *= coulomb;
    j.friction.stribeck_static *= coulomb;
  }
}

}  // namespace

dynamics::ModelSpec perturb(const dynamics::ModelSpec& identified, const UncertaintyProfile& p) {
  if (!(p.random_pct >= 0.0))
    throw Error(expected_found("uncertainty random_pct", ">= 0", cat(p.random_pct)));
  if (!(p.stribeck_ratio >= 1.0))
    throw Error(expected_found("uncertainty stribeck_ratio", ">= 1", cat(p.stribeck_ratio)));
  for (const auto* list : {&p.stribeck_velocity, &p.sign_smoothing})
    for (double x : *list)
      if (!(x >= 0.0))
        throw Error(expected_found(list == &p.sign_smoothing ? "uncertainty sign_smoothing"
                                                             : "uncertainty stribeck_velocity",
                                   ">= 0 [rad/s or m/s]", cat(x)));

  dynamics::ModelSpec spec = identified;
  const std::size_t n = spec.joints.size();
  Rng rng(p.seed);
  const auto draw = [&] {
    return p.random_pct > 0.0 ? rng.uniform(-p.random_pct, p.random_pct) : 0.0;
  };
  for (std::size_t i = 0; i < n; ++i) {
    dynamics::JointSpec& j = spec.joints[i];
    const std::string where = cat("true plant joint '", j.name, "' ");
    dynamics::Inertial& in = j.inertial;
    in.mass = scaled(in.mass, pct(p.mass_pct, i, n, "mass_pct") + draw(), where + "mass");
    const double com_scale = 1.0 + (pct(p.com_pct, i, n, "com_pct") + draw()) / 100.0;
    in.com *= com_scale;
    const double inertia_pct = pct(p.inertia_pct, i, n, "inertia_pct") + draw();
    if (!(1.0 + inertia_pct / 100.0 >= 0.0))
      throw Error(expected_found(where + "inertia", "an error above -100%", cat(inertia_pct)));
    in.inertia *= 1.0 + inertia_pct / 100.0;
    dynamics::JointFriction& f = j.friction;
    f.viscous = scaled(f.viscous, pct(p.viscous_pct, i, n, "viscous_pct") + draw(),
                       where + "viscous friction");
    f.coulomb = scaled(f.coulomb, pct(p.coulomb_pct, i, n, "coulomb_pct") + draw(),
                       where + "Coulomb friction");
    f.viscous += pct(p.viscous_add, i, n, "viscous_add");
    f.coulomb += pct(p.coulomb_add, i, n, "coulomb_add");
    if (!(f.viscous >= 0.0) || !(f.coulomb >= 0.0))
      throw Error(expected_found(where + "friction added", "values >= 0",
                                 cat("viscous ", f.viscous, ", Coulomb ", f.coulomb)));
    f.stribeck_velocity = pct(p.stribeck_velocity, i, n, "stribeck_velocity");
    f.stribeck_static = p.stribeck_ratio * f.coulomb;
    f.sign_smoothing = p.sign_smoothing.empty()
                           ? (j.type == dynamics::JointType::kPrismatic ? 0.001 : 0.01)
                           : pct(p.sign_smoothing, i, n, "sign_smoothing");
  }
  if (!p.random_parameter_pct_per_joint.empty()) {
    if (p.random_parameter_pct_per_joint.size() != n)
      throw Error(expected_found("uncertainty random_parameter_pct per joint", cat(n, " values"),
                                 cat(p.random_parameter_pct_per_joint.size())));
    perturb_parameters(spec, p.random_parameter_pct_per_joint, p.seed);
  } else if (p.random_parameter_pct > 0.0) {
    perturb_parameters(spec, std::vector<double>(n, p.random_parameter_pct), p.seed);
  }
  return spec;
}

}  // namespace splitloop::plant
