#include <algorithm>
#include <string>

#include "splitloop/core/error.hpp"
#include "splitloop/scenario/system.hpp"
#include "splitloop/scenario/tuning_problem.hpp"
#include "splitloop/tuning/model_guard.hpp"

namespace splitloop::scenario {
namespace {

double channel_delay_ms(const net::ChannelSpec& c) { return net::worst_delay_ms(c); }

bool loses(const net::ChannelSpec& c) {
  return c.loss > 0 || c.burst.enabled || c.outage_start_ms >= 0 || (c.trace && c.trace->loss > 0);
}

/// The load-time bound: tune's 64 true robots on a 2 ms grid, not 1 ms: about
/// 0.2 s instead of 0.4, the budget within 0.1 % of tune's
/// (tests/cosim/model_guard_test.cpp).
tuning::TuningOptions model_guard_options() {
  tuning::TuningOptions o;
  o.samples = 64;
  o.step_s = 2e-3;
  return o;
}

}  // namespace

double model_term_age_bound_s(const Scenario& sc) {
  if (sc.placement != node::Placement::kSplit) return 0.0;
  const cosim::Timing& t = sc.timing;
  double ms = channel_delay_ms(sc.uplink) + channel_delay_ms(sc.downlink) +
              to_seconds(t.mc_period + t.mc_exec + t.rc_period) * 1e3;
  if ((loses(sc.uplink) || loses(sc.downlink)) && sc.safety.enabled &&
      sc.safety.watchdog == node::Watchdog::kAge)
    ms = std::max(ms, to_seconds(sc.safety.stale_after) * 1e3);
  return ms * 1e-3;
}

tuning::TuningProblem tuning_problem(const Scenario& sc,
                                     const std::vector<double>& model_error_pct_per_joint) {
  const bool stated = !model_error_pct_per_joint.empty();
  if (stated && static_cast<int>(model_error_pct_per_joint.size()) != sc.model->nv())
    throw Error(expected_found("tune: model error per joint", cat(sc.model->nv(), " values"),
                               cat(model_error_pct_per_joint.size())));
  tuning::TuningProblem p;
  p.model = sc.model->spec();
  p.plant = sc.plant_model->spec();
  p.uncertainty = sc.uncertainty;
  // sample 0: the run's plant
  p.uncertainty.seed = plant_parameter_seed(sc);
  if (stated) {
    p.plant = p.model;
    plant::UncertaintyProfile box;
    box.random_parameter_pct_per_joint = model_error_pct_per_joint;
    box.stribeck_ratio = sc.uncertainty.stribeck_ratio;
    box.stribeck_velocity = sc.uncertainty.stribeck_velocity;
    box.sign_smoothing = sc.uncertainty.sign_smoothing;
    box.seed = p.uncertainty.seed;
    p.uncertainty = box;
  }
  p.reference = sc.reference;
  p.duration_s = sc.duration_s;
  p.beta = sc.law.sosm.beta;
  p.alpha_star = sc.law.sosm.alpha_star;
  p.form = sc.law.sosm.form;
  p.model_term_age_s = model_term_age_bound_s(sc);
  p.friction_on_rc = sc.friction_on_rc;
  p.period_s = to_seconds(sc.active_timing().rc_period);
  // the model as the controller compensates with it: its Coulomb sign
  // smoothed as the controller's is, and the share of the Coulomb friction it
  // leaves, both uncertainty the gains must dominate (the plant keeps it all;
  // docs/controller.md)
  p.model = control::compensated_model(std::move(p.model), sc.sign_smoothing, sc.coulomb_fraction);
  return p;
}

void set_model_guard(Scenario& sc) {
  node::SafetyConfig& s = sc.safety;
  if (!s.enabled || s.watchdog != node::Watchdog::kModel || sc.placement != node::Placement::kSplit)
    return;
  if (sc.law.type != control::LawSpec::Type::kSosm)
    throw Error(expected_found(
        "safety.watchdog: model",
        "controller.law sosm (the sub-optimal SOSM: its W_max is what the guard's bound "
        "certifies)",
        cat("law ", control::law_info(sc.law.type).name,
            ", which has no such bound: use safety.watchdog: age")));
  try {
    s.held_term = tuning::model_guard_bound(tuning_problem(sc), sc.law.sosm.w_max, s.model_margin,
                                            model_guard_options());
  } catch (const Error& e) {
    throw Error(cat(sc.file.empty() ? std::string() : sc.file + ": ", e.what()));
  }
}

}  // namespace splitloop::scenario
