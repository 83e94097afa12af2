#include "splitloop/tuning/gains.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "splitloop/core/error.hpp"
#include "splitloop/core/random.hpp"
#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/data.hpp"

namespace splitloop::tuning {
namespace {

double sgn(double x) { return (x > 0.0) - (x < 0.0); }

/// One corner of the uncertainty box: every percent error +-|p| at random
/// per joint (F is close to linear in the errors, so its largest values lie
/// at corners); the random parts drawn from the sample's own seed.
plant::UncertaintyProfile corner(const plant::UncertaintyProfile& p, int n, Rng& rng,
                                 std::uint64_t seed) {
  plant::UncertaintyProfile out = p;
  const auto flip = [&](const std::vector<double>& list, std::vector<double>& to) {
    if (list.empty()) return;
    if (list.size() != 1 && list.size() != static_cast<std::size_t>(n))
      return;  // perturb() names the wrong size
    to.assign(static_cast<std::size_t>(n), 0.0);
    for (int i = 0; i < n; ++i) {
      const double bound = std::abs(list.size() == 1 ? list[0] : list[static_cast<std::size_t>(i)]);
      to[static_cast<std::size_t>(i)] = rng.bernoulli(0.5) ? bound : -bound;
    }
  };
  flip(p.mass_pct, out.mass_pct);
  flip(p.com_pct, out.com_pct);
  flip(p.inertia_pct, out.inertia_pct);
  flip(p.viscous_pct, out.viscous_pct);
  flip(p.coulomb_pct, out.coulomb_pct);
  out.seed = seed;
  return out;
}

/// The controller's side along the reference, the same for every true robot.
struct ModelTrack {
  std::vector<control::ReferenceSample> ref;
  std::vector<Mat> b_hat, b_hat_inv;
  std::vector<Vec> smooth_hat;   // n^ + Fv^ q_d' (fresh)
  std::vector<Vec> coulomb_hat;  // Coulomb magnitude of f^ (fresh)
  std::vector<Vec> sign;         // sgn(q_d')
  // the model term at its largest age
  std::vector<Vec> smooth_age;   // (n^ + Fv^ q')(t - age) - (n^ + Fv^ q_d')(t) (friction part
                                 // only when the MC computes it)
  std::vector<Vec> coulomb_age;  // Coulomb magnitude at t - age (MC friction only)
  std::vector<Vec> sign_age;     // sgn(q_d'(t - age))
  std::vector<bool> corner;      // the interval (k, k+1) holds a jump of the reference
  std::vector<double> width;     // per joint: the compensated Coulomb sign's width [rad/s or m/s]
};

/// Whether x moved from x0 to x1 over one step h by more than its
/// derivatives d0, d1 allow: a jump (the step's level, a spline's corner).
bool jumps(const Vec& x0, const Vec& x1, const Vec& d0, const Vec& d1, double h) {
  for (int i = 0; i < x0.size(); ++i) {
    const double slope = std::max(std::abs(d0[i]), std::abs(d1[i]));
    if (std::abs(x1[i] - x0[i]) > 2.0 * h * slope + 1e-9) return true;
  }
  return false;
}

ModelTrack track_model(const TuningProblem& p, const dynamics::Model& model, int points, double h) {
  const int n = model.nv();
  const control::Reference reference(p.reference);
  dynamics::Data data(model);
  ModelTrack m;
  m.ref.resize(static_cast<std::size_t>(points));
  for (auto* list :
       {&m.smooth_hat, &m.coulomb_hat, &m.sign, &m.smooth_age, &m.coulomb_age, &m.sign_age})
    list->resize(static_cast<std::size_t>(points));
  m.b_hat.resize(static_cast<std::size_t>(points));
  m.b_hat_inv.resize(static_cast<std::size_t>(points));
  m.corner.assign(static_cast<std::size_t>(points), false);
  for (int i = 0; i < n; ++i) m.width.push_back(model.joint(i).friction.sign_smoothing);
  const double age = p.model_term_age_s;
  std::vector<control::ReferenceSample> olds(static_cast<std::size_t>(points));
  for (int k = 0; k < points; ++k) {
    const auto K = static_cast<std::size_t>(k);
    const double t = k * h;
    reference.sample(from_seconds(t), m.ref[K]);
    const auto& r = m.ref[K];
    m.b_hat[K] = dynamics::crba(model, data, r.q);
    m.b_hat_inv[K] = Eigen::LLT<Mat>(m.b_hat[K]).solve(Mat::Identity(n, n));
    const Vec& nb = dynamics::bias(model, data, r.q, r.v);
    Vec smooth = nb, coul(n), sign(n);
    for (int i = 0; i < n; ++i) {
      const auto& f = model.joint(i).friction;
      smooth[i] += f.viscous * r.v[i];
      coul[i] = dynamics::coulomb_magnitude(f, r.v[i]);
      sign[i] = sgn(r.v[i]);
    }
    m.smooth_hat[K] = smooth;
    m.coulomb_hat[K] = coul;
    m.sign[K] = sign;

    // The MC's n^ from a sample `age` old (the reference before t = 0 is
    // its value at 0: the arm waited there).
    reference.sample(from_seconds(std::max(0.0, t - age)), olds[K]);
    const auto& o = olds[K];
    Vec smooth_old = dynamics::bias(model, data, o.q, o.v);
    Vec coul_old = Vec::Zero(n), sign_old = Vec::Zero(n);
    for (int i = 0; i < n; ++i) {
      const auto& f = model.joint(i).friction;
      if (p.friction_on_rc) {
        smooth_old[i] += f.viscous * r.v[i];  // the RC's own, fresh
      } else {
        smooth_old[i] += f.viscous * o.v[i];
        coul_old[i] = dynamics::coulomb_magnitude(f, o.v[i]);
        sign_old[i] = sgn(o.v[i]);
      }
    }
    m.smooth_age[K] = smooth_old - smooth;
    m.coulomb_age[K] = coul_old;
    m.sign_age[K] = sign_old;
    if (k > 0) {
      const auto& a = m.ref[K - 1];
      const auto& oa = olds[K - 1];
      m.corner[K - 1] =
          jumps(a.q, r.q, a.v, r.v, h) || jumps(a.v, r.v, a.a, r.a, h) ||
          (age > 0 && (jumps(oa.q, o.q, oa.v, o.v, h) || jumps(oa.v, o.v, oa.a, o.a, h)));
    }
  }
  return m;
}

/// One true robot along the reference.
struct TrueTrack {
  std::vector<Vec> r;  // B q_d'' + n + Fv q_d' - (n^ + Fv^ q_d')  (true: this sample's robot)
  std::vector<Vec> d;  // Coulomb magnitude, true - model
  std::vector<Mat> g;  // G = B^-1 B^
};

/// eta at grid point `at` with the Coulomb signs held at those of point
/// `held` (so that a reversal inside the stencil is not differentiated),
/// with a fresh model term or an aged one.
/// n^(t - age) - n^(t) at grid point `at`, Coulomb signs held at `held`'s.
Vec aged_minus_fresh(const ModelTrack& m, std::size_t at, std::size_t held, bool friction_on_rc) {
  Vec d = m.smooth_age[at];
  if (!friction_on_rc)
    d += m.sign_age[held].cwiseProduct(m.coulomb_age[at]) -
         m.sign[held].cwiseProduct(m.coulomb_hat[at]);
  return d;
}

Vec eta(const ModelTrack& m, const TrueTrack& tt, std::size_t at, std::size_t held, bool aged,
        bool friction_on_rc) {
  Vec rhs = tt.r[at] + m.sign[held].cwiseProduct(tt.d[at]);
  if (aged) rhs -= aged_minus_fresh(m, at, held, friction_on_rc);
  return m.b_hat_inv[at] * rhs - m.ref[at].a;  // eta = y* - q_d''
}

void check_problem(const TuningProblem& p, const TuningOptions& o) {
  const auto n = p.model.joints.size();
  if (p.plant.joints.size() != n)
    throw Error(expected_found("tune: the true robot", cat(n, " joints, as the model"),
                               cat(p.plant.joints.size())));
  if (!(p.duration_s > 0.0) || !std::isfinite(p.duration_s))
    throw Error(expected_found("tune: duration", "> 0 [s]", cat(p.duration_s)));
  if (!(p.beta > 0.0) || !std::isfinite(p.beta))
    throw Error(expected_found("tune: beta", "> 0 [1/s]", cat(p.beta)));
  if (!(p.alpha_star > 0.0 && p.alpha_star <= 1.0))
    throw Error(expected_found("tune: alpha_star", "a value in (0, 1]", cat(p.alpha_star)));
  if (!(p.model_term_age_s >= 0.0) || !std::isfinite(p.model_term_age_s))
    throw Error(expected_found("tune: model term age", ">= 0 [s]", cat(p.model_term_age_s)));
  if (o.samples < 1 || o.samples > 100000)
    throw Error(expected_found("tune: samples", "1 to 100000", cat(o.samples)));
  if (!(o.step_s > 0.0) || !(o.step_s <= p.duration_s / 4))
    throw Error(
        expected_found("tune: step", cat("in (0, ", p.duration_s / 4, "] [s]"), cat(o.step_s)));
  if (!(o.margin >= 1.0) || !std::isfinite(o.margin))
    throw Error(expected_found("tune: margin", ">= 1", cat(o.margin)));
}

/// k_i of W_i > k_i F_i: Bartolini-Ferrara-Usai's condition, per unit of F.
double gain_per_unit_f(double g_min, double g_max, double alpha_star) {
  if (!(g_min > 0.0) || !(3.0 * g_min > alpha_star * g_max))
    return std::numeric_limits<double>::infinity();
  return std::max(1.0 / (alpha_star * g_min), 4.0 / (3.0 * g_min - alpha_star * g_max));
}

}  // namespace

double sufficient_w_max(double f, double g_min, double g_max, double alpha_star) {
  return f * gain_per_unit_f(g_min, g_max, alpha_star);
}

Vec TuningResult::margin_of(const Vec& w) const {
  const int n = static_cast<int>(f.size());
  Vec out(n);
  for (int i = 0; i < n; ++i) {
    double load = f[i];
    for (int j = 0; j < n; ++j)
      if (j != i) load += coupling(i, j) * w[j];
    const bool hold = w_hold.size() && held.size() && held[static_cast<std::size_t>(i)];
    const double need =
        std::max(sufficient_w_max(load, g_min[i], g_max[i], alpha_star), hold ? w_hold[i] : 0.0);
    out[i] = need > 0.0 ? w[i] / need : std::numeric_limits<double>::infinity();
  }
  return out;
}

namespace {

/// One true robot along the reference: its G = B^-1 B^, the model's
/// residual r and Coulomb difference d into `tt`; G's range and coupling,
/// F (fresh and aged) and the jumps of eta into `res`. `first`: the
/// profile itself, which counts the points left out of F.
void add_true_robot(const TuningProblem& p, const ModelTrack& m, const dynamics::Model& truth,
                    int points, double h, bool first, TrueTrack& tt, TuningResult& res,
                    int& excluded) {
  const int n = truth.nv();
  const bool aged = p.model_term_age_s > 0.0;
  dynamics::Data data(truth);
  for (int k = 0; k < points; ++k) {
    const auto K = static_cast<std::size_t>(k);
    const auto& r = m.ref[K];
    const Mat& B = dynamics::crba(truth, data, r.q);
    Eigen::LLT<Mat> llt(B);
    if (llt.info() != Eigen::Success)
      throw Error(expected_found("tune: the true robot's inertia matrix", "positive definite",
                                 cat("not, at t = ", k * h, " s of the reference")));
    tt.g[K] = llt.solve(m.b_hat[K]);
    Vec tau = B * r.a + dynamics::bias(truth, data, r.q, r.v);
    Vec d(n);
    for (int i = 0; i < n; ++i) {
      const auto& f = truth.joint(i).friction;
      tau[i] += f.viscous * r.v[i];
      d[i] = dynamics::coulomb_magnitude(f, r.v[i]) - m.coulomb_hat[K][i];
    }
    tt.r[K] = tau - m.smooth_hat[K];
    tt.d[K] = d;
    for (int i = 0; i < n; ++i) {
      res.g_min[i] = std::min(res.g_min[i], tt.g[K](i, i));
      res.g_max[i] = std::max(res.g_max[i], tt.g[K](i, i));
      for (int j = 0; j < n; ++j)
        if (j != i) res.coupling(i, j) = std::max(res.coupling(i, j), std::abs(tt.g[K](i, j)));
    }
  }
  // Rest: where a joint's reference rests or reverses (|q_d'| within the
  // compensation's width, where its Coulomb term fades out), the joint may
  // stick, its friction then anything up to its breakaway torque, and its
  // law must pull it free. While it sticks s stays near its extremum, so
  // alpha = alpha*, and the compensated form's y settles at most alpha*
  // W_max / beta beyond q_d'': W_max must reach beta a / alpha*, a = the
  // acceleration the breakaway torque is worth (B^-1)_ii (the paper's form
  // integrates y without bound: no such floor). A quill whose W_max fell
  // short stayed stuck millimetres from its goal. Each joint's own friction:
  // the others' reaches it as a passing disturbance through the coupling.
  if (p.form == control::SosmForm::kCompensated)
    for (int k = 0; k < points; ++k) {
      const auto K = static_cast<std::size_t>(k);
      const Mat b_inv = tt.g[K] * m.b_hat_inv[K];
      for (int j = 0; j < n; ++j) {
        // an exact sign does not fade: at rest it flips with the estimate's noise
        const double width = m.width[static_cast<std::size_t>(j)];
        if (!(width > 0.0) || std::abs(m.ref[K].v[j]) > width) continue;
        const auto& f = truth.joint(j).friction;
        const double breakaway =
            std::max(f.coulomb, f.stribeck_velocity > 0.0 ? f.stribeck_static : 0.0);
        const double a = std::abs(b_inv(j, j)) * (breakaway + m.coulomb_hat[K][j]);
        res.w_hold[j] = std::max(res.w_hold[j], p.beta * a / p.alpha_star);
      }
    }
  for (int k = 1; k + 1 < points; ++k) {
    const auto K = static_cast<std::size_t>(k);
    const bool reversal = m.sign[K - 1] != m.sign[K] || m.sign[K] != m.sign[K + 1] ||
                          m.sign_age[K - 1] != m.sign_age[K] || m.sign_age[K] != m.sign_age[K + 1];
    if (reversal || m.corner[K - 1] || m.corner[K]) {
      if (first) ++excluded;
      const Vec jump = eta(m, tt, K + 1, K + 1, false, p.friction_on_rc) -
                       eta(m, tt, K, K, false, p.friction_on_rc);
      res.eta_jump = res.eta_jump.cwiseMax(jump.cwiseAbs());
      continue;
    }
    for (bool with_age : {false, true}) {
      if (with_age && !aged) continue;
      const Vec e = eta(m, tt, K, K, with_age, p.friction_on_rc);
      const Vec de = (eta(m, tt, K + 1, K, with_age, p.friction_on_rc) -
                      eta(m, tt, K - 1, K, with_age, p.friction_on_rc)) /
                     (2.0 * h);
      Vec w_eq = de + p.beta * e;
      if (p.form == control::SosmForm::kPaper) w_eq -= p.beta * (e + m.ref[K].a);
      const Vec f = (tt.g[K] * w_eq).cwiseAbs();
      res.f = res.f.cwiseMax(f);
      if (!with_age) res.f_model = res.f_model.cwiseMax(f);
    }
  }
}

/// k_i, W per unit of F on joint i, from G_ii's range; an error naming the
/// joint whose range no W_max can dominate.
Vec gains_per_unit_f(const TuningProblem& p, const TuningResult& res) {
  const int n = static_cast<int>(res.f.size());
  Vec k(n);
  for (int i = 0; i < n; ++i) {
    k[i] = gain_per_unit_f(res.g_min[i], res.g_max[i], p.alpha_star);
    if (!std::isfinite(k[i]))
      throw GainRangeError(
          expected_found(cat("tune: joint ", i + 1, "'s range of G_ii = (B^-1 B^)_ii"),
                         cat("G1 > 0 and alpha* < 3 G1 / G2 (alpha* = ", p.alpha_star, ")"),
                         cat("G1 = ", res.g_min[i], ", G2 = ", res.g_max[i],
                             ": the stated error box is too large for joint ", i + 1,
                             "'s link (not necessarily the model: the box is what tune assumes); "
                             "the spread of G_ii grows with the box, and the condition needs "
                             "(G2 - G1) / (G2 + G1) < (3 - alpha*) / (3 + alpha*) = ",
                             (3 - p.alpha_star) / (3 + p.alpha_star), ", here ",
                             (res.g_max[i] - res.g_min[i]) / (res.g_max[i] + res.g_min[i]))),
          i);
  }
  return k;
}

/// W = factor k (F + C W), solved; CouplingError when the coupling C is too
/// strong for any W to dominate with that factor.
Vec solve_w_max(const TuningResult& res, const Vec& k, double factor) {
  const int n = static_cast<int>(k.size());

  const Mat mkc = (factor * k).asDiagonal() * res.coupling;
  const double radius = mkc.eigenvalues().cwiseAbs().maxCoeff();
  if (!(radius < 1.0)) {
    int worst_i = 0, worst_j = 1 % n;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (i != j && mkc(i, j) > mkc(worst_i, worst_j)) {
          worst_i = i;
          worst_j = j;
        }
    throw CouplingError(
        expected_found("tune: the coupling between joints, max |G_ij| W_max,j",
                       cat("weak enough that some W_max dominates it with margin ", factor,
                           " (spectral radius of margin k C < 1)"),
                       cat("radius ", radius, " (most: joint ", worst_i + 1, " by joint ",
                           worst_j + 1, ", |G| up to ", res.coupling(worst_i, worst_j),
                           "): the uncertainty box is too large for this arm")),
        radius, worst_i, worst_j, res.coupling(worst_i, worst_j));
  }
  return Vec((Mat::Identity(n, n) - mkc).partialPivLu().solve(Vec(factor * k.cwiseProduct(res.f))));
}

/// The coupled solution w raised to each joint's hold floor (factor x
/// w_hold) where it falls short, and the others raised with it by the
/// coupling (W = max(factor w_hold, factor k (F + C W)), iterated: it
/// converges, the coupling's radius being below 1).
Vec with_hold(const TuningResult& res, const Vec& k, double factor, Vec w) {
  Vec floor = factor * res.w_hold;
  for (int i = 0; i < floor.size(); ++i)
    if (!res.held[static_cast<std::size_t>(i)]) floor[i] = 0.0;
  for (int it = 0; it < 200; ++it) {
    const Vec next = floor.cwiseMax(factor * k.cwiseProduct(res.f + res.coupling * w));
    if ((next - w).cwiseAbs().maxCoeff() <= 1e-9 * std::max(1.0, next.cwiseAbs().maxCoeff())) break;
    w = next;
  }
  return w;
}

}  // namespace

TuningResult tune(const TuningProblem& p, const TuningOptions& o) {
  check_problem(p, o);
  const dynamics::Model model(p.model);
  const int n = model.nv();
  if (p.reference.base.size() != n)
    throw Error(expected_found("tune: reference", cat(n, " joints, as the model"),
                               cat(p.reference.base.size())));
  const int points = static_cast<int>(std::floor(p.duration_s / o.step_s)) + 1;
  const double h = o.step_s;
  const ModelTrack m = track_model(p, model, points, h);
  const bool aged = p.model_term_age_s > 0.0;

  TuningResult res;
  res.alpha_star = p.alpha_star;
  res.samples = o.samples;
  res.grid_points = points;
  res.f = res.f_model = res.w_hold = res.eta_jump = res.age_jump = Vec::Zero(n);
  res.g_min = Vec::Constant(n, std::numeric_limits<double>::infinity());
  res.g_max = Vec::Constant(n, -std::numeric_limits<double>::infinity());
  res.coupling = Mat::Zero(n, n);

  // jumps of the model term's age do not depend on the true robot
  for (int k = 0; k < points && aged; ++k) {
    const auto K = static_cast<std::size_t>(k);
    const Vec jump = m.b_hat_inv[K] * aged_minus_fresh(m, K, K, p.friction_on_rc);
    res.age_jump = res.age_jump.cwiseMax(jump.cwiseAbs());
  }

  Rng rng(o.seed);
  TrueTrack tt;
  tt.r.resize(static_cast<std::size_t>(points));
  tt.d.resize(static_cast<std::size_t>(points));
  tt.g.resize(static_cast<std::size_t>(points));
  int excluded = 0;
  for (int s = 0; s < o.samples; ++s) {
    const plant::UncertaintyProfile prof =
        s == 0 ? p.uncertainty : corner(p.uncertainty, n, rng, Rng::derive(o.seed, 1000 + s));
    add_true_robot(p, m, dynamics::Model(plant::perturb(p.plant, prof)), points, h, s == 0, tt, res,
                   excluded);
  }
  res.excluded_points = excluded;
  if (!all_finite(res.f) || !all_finite(res.coupling))
    throw Error(expected_found("tune: the bound F along the reference", "finite values",
                               "a non-finite one (a singular model along the reference?)"));

  // W_i = margin k_i (F_i + sum_j C_ij W_j): every joint's margin over its
  // sufficient bound, with the others at their chosen W_max, is `margin`.
  // a joint is held by the floor where its limit cycle at that gain stays
  // inside a rest's tolerance (0.1 deg; 1 mm)
  for (int i = 0; i < n; ++i) {
    const bool prismatic = model.joint(i).type == dynamics::JointType::kPrismatic;
    const double tolerance = prismatic ? 1e-3 : 0.1 * M_PI / 180.0;
    res.held.push_back(2.0 * o.margin * res.w_hold[i] * p.period_s * p.period_s / p.beta <=
                       tolerance);
  }
  const Vec k = gains_per_unit_f(p, res);
  res.w_required = with_hold(res, k, 1.0, solve_w_max(res, k, 1.0));
  res.w_max = with_hold(res, k, o.margin, solve_w_max(res, k, o.margin));
  return res;
}

}  // namespace splitloop::tuning
