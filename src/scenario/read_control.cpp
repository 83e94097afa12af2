// The scenario's controller: `controller` (the law and its gains block),
// `estimator` and `timing` (docs/scenarios.md).

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "sections.hpp"
#include "splitloop/core/error.hpp"

namespace splitloop::scenario::detail {

namespace {

/// controller.sign_smoothing: auto: 1 % of each joint's velocity limit, or
/// where the URDF gives none 0.01 rad/s (0.001 m/s).
Vec auto_sign_smoothing(const dynamics::Model& m) {
  Vec v(m.nv());
  for (int i = 0; i < m.nv(); ++i) {
    const double limit = m.joint(i).limits.velocity;
    v[i] = std::isfinite(limit) && limit > 0
               ? 0.01 * limit
               : (m.joint(i).type == dynamics::JointType::kPrismatic ? 0.001 : 0.01);
  }
  return v;
}

// Each law's own block under `controller` (its name in control::kLaws):
// its reader. A new law: its row there and its reader here.
using LawBlockReader = void (*)(YamlReader& block, int n, double beta, const Vec& w_max,
                                control::LawSpec& law);

void read_pd_block(YamlReader& b, int n, double, const Vec&, control::LawSpec& law) {
  b.known({"kp", "kd"});
  law.pd.kp = b.per_joint("kp", n, constant(n, 900.0), at_least(0));
  law.pd.kd = b.per_joint("kd", n, constant(n, 60.0), at_least(0));
}

void read_smc_block(YamlReader& b, int n, double beta, const Vec&, control::LawSpec& law) {
  b.known({"k", "boundary_layer"});
  law.smc.beta = beta;
  law.smc.k = b.per_joint("k", n, constant(n, 20.0), positive());
  law.smc.boundary_layer = b.number("boundary_layer", 0.0, at_least(0));
}

void read_super_twisting_block(YamlReader& b, int n, double beta, const Vec& w_max,
                               control::LawSpec& law) {
  b.known({"k1", "k2"});
  const control::SuperTwistingSpec gains = control::SuperTwistingSpec::from_w_max(beta, w_max);
  law.super_twisting.beta = beta;
  law.super_twisting.k1 = b.per_joint("k1", n, gains.k1, positive());
  law.super_twisting.k2 = b.per_joint("k2", n, gains.k2, positive());
}

constexpr std::pair<control::LawSpec::Type, LawBlockReader> kLawBlocks[] = {
    {control::LawSpec::Type::kPd, &read_pd_block},
    {control::LawSpec::Type::kSmc, &read_smc_block},
    {control::LawSpec::Type::kSuperTwisting, &read_super_twisting_block},
};

void read_rate(YamlReader& r, cosim::Timing& t, const char* rate_key, double default_hz,
               const char* exec_key, double default_exec_ms) {
  const double hz = r.number(rate_key, default_hz, positive());
  t.rc_period = t.mc_period = from_seconds(1.0 / hz);
  t.rc_exec = ms(r.number(exec_key, default_exec_ms, between(0, kMaxMs)));
}

}  // namespace

void read_controller(YamlReader r, Scenario& sc) {
  std::vector<std::string> blocks;
  for (const control::LawInfo& l : control::kLaws)
    if (!l.block.empty()) blocks.emplace_back(l.block);
  r.known({"law", "beta", "alpha_star", "w_max", "form", "hysteresis", "sign_smoothing",
           "friction_on_rc", "coulomb_fraction", "friction_velocity", "tuned_for"},
          blocks);
  sc.tuned_for = r.string("tuned_for", "");
  const int n = sc.model->nv();
  sc.law.type = r.option("law", control::LawSpec::Type::kSosm, control::kLawNames);
  const double beta = r.number("beta", 10.0, positive());
  // Table 1's W_max fits the paper's arm only: any other must say its own
  const Vec w_default = is_paper_arm(*sc.model) ? Vec(Vec3(230.0, 1330.0, 10220.0)) : Vec();
  const Vec w_max =
      r.joint_values("w_max", *sc.model, Dim::kJerk, Plain::kSi, w_default, positive());
  if (w_max.size() == 0 && control::law_info(sc.law.type).needs_w_max)
    throw Error(expected_found(
        r.where("w_max"), cat(n, " values of W_max [rad/s^3] (splitloop tune computes them)"),
        cat("nothing (Table 1's values fit only the paper's SMART3-S2, not '", sc.model->name(),
            "')")));
  sc.law.sosm.beta = beta;
  sc.law.sosm.alpha_star = r.number("alpha_star", 0.9, positive(1));
  sc.law.sosm.w_max = w_max;
  sc.law.sosm.form = r.option("form", control::SosmForm::kCompensated, control::kSosmFormNames);
  sc.law.sosm.hysteresis = r.number("hysteresis", 0.0, at_least(0));
  // the compensated Coulomb sign: `auto` (the default) fades the
  // compensation out below 1 % of each joint's velocity limit (industrial
  // drives' friction feed-forward does this), so that at rest, where the
  // estimate's sign is noise, it cannot push the arm; 0: the exact sign
  if (r.holds("sign_smoothing", "auto") || !r.has("sign_smoothing")) {
    r.string("sign_smoothing", "auto");
    sc.sign_smoothing = auto_sign_smoothing(*sc.model);
  } else {
    sc.sign_smoothing =
        r.joint_values("sign_smoothing", *sc.model, Dim::kVelocity, Plain::kSi, Vec(), at_least(0));
  }
  sc.friction_on_rc = r.boolean("friction_on_rc", false);
  sc.coulomb_fraction = r.number("coulomb_fraction", 1.0, between(0.0, 1.0));
  sc.friction_velocity = r.option("friction_velocity", control::FrictionVelocity::kEstimated,
                                  control::kFrictionVelocityNames);
  if (sc.placement == node::Placement::kSplit && !sc.friction_on_rc &&
      sc.friction_velocity == control::FrictionVelocity::kReference)
    throw Error(expected_found(r.where("friction_velocity"),
                               "`estimated` in split unless controller.friction_on_rc is true "
                               "(the MC's H block has no reference)",
                               "`reference`"));
  // every law's block is read (and checked), whichever law runs
  for (const auto& [type, read] : kLawBlocks) {
    YamlReader block = r.child(std::string(control::law_info(type).block));
    read(block, n, beta, w_max, sc.law);
    block.finish();
  }
  r.finish();
}

void read_estimator(YamlReader r, Scenario& sc) {
  r.known({"type", "cutoff_hz", "lipschitz", "substeps"});
  const int n = sc.model->nv();
  sc.estimator.type =
      r.option("type", control::EstimatorType::kFilteredDifference, control::kEstimatorNames);
  sc.estimator.cutoff_hz = r.number("cutoff_hz", 200.0, at_least(0));
  sc.estimator.lipschitz = r.joint_values("lipschitz", *sc.model, Dim::kAcceleration, Plain::kSi,
                                          constant(n, 50.0), positive());
  sc.estimator.substeps = static_cast<int>(r.integer("substeps", 10, between(1, 1000)));
  r.finish();
}

void read_timing(YamlReader r, Scenario& sc) {
  r.known({"control_hz", "rc_exec_ms", "rc_send_ms", "mc_phase_ms", "mc_exec_ms", "local_hz",
           "local_exec_ms"});
  read_rate(r, sc.timing, "control_hz", 1000.0, "rc_exec_ms", 0.1);
  sc.timing.rc_send = ms(r.number("rc_send_ms", 0.02, between(0, kMaxMs)));
  sc.timing.mc_phase = ms(r.number("mc_phase_ms", 0.5, between(0, kMaxMs)));
  sc.timing.mc_exec = ms(r.number("mc_exec_ms", 0.2, between(0, kMaxMs)));
  read_rate(r, sc.local_timing, "local_hz", 500.0, "local_exec_ms", 1.0);
  r.finish();
}

}  // namespace splitloop::scenario::detail
