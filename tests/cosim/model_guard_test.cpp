// The model guard in virtual time, from scenarios (docs/safety.md, "The
// model guard"): its bound is a bound (the held term's error along the
// reference never passes what K says of the distance); bursts the age
// watchdog trips on are ridden out with the tracking of a calm network; an
// MC gone silent puts the arm in its safe state within the bound and before
// the hard age limit, its tracking unspoiled until then; what has no bound
// is refused by name.

#include <Eigen/Cholesky>

#include "splitloop/control/reference.hpp"
#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/data.hpp"
#include "splitloop/results/outputs.hpp"
#include "splitloop/scenario/tuning_problem.hpp"
#include "splitloop/study/runner.hpp"
#include "splitloop/tuning/model_guard.hpp"
#include "support/test_support.hpp"

namespace splitloop {
namespace {

using Overrides = std::vector<scenario::Override>;

scenario::Scenario split_sin(const Overrides& extra) {
  return scenario::load_scenario(test::source_path("config/experiments/split_sin_30ms.yaml"),
                                 extra);
}

/// Gilbert-Elliott bursts: every datagram of a burst lost, none between,
/// mean burst 1 / p_bad_to_good periods.
Overrides bursts(double p_good_to_bad, double p_bad_to_good) {
  return {{"network.gilbert_elliott.p_good_to_bad", cat(p_good_to_bad)},
          {"network.gilbert_elliott.p_bad_to_good", cat(p_bad_to_good)},
          {"network.gilbert_elliott.loss_good", "0"},
          {"network.gilbert_elliott.loss_bad", "1"}};
}

Overrides with(Overrides a, const Overrides& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

TEST(ModelGuardBound, BoundsTheHeldTermsErrorAlongTheReference) {
  const scenario::Scenario sc = split_sin({{"safety.watchdog", "model"}});
  ASSERT_TRUE(sc.safety.held_term.valid());
  const control::HeldTermBound& b = sc.safety.held_term;
  const tuning::TuningProblem p = scenario::tuning_problem(sc);
  const dynamics::Model model(p.model);
  dynamics::Data data(model);
  const control::Reference reference(p.reference);
  const int n = model.nv();
  const auto smooth = [&](const control::ReferenceSample& r) {
    Vec x = dynamics::bias(model, data, r.q, r.v);
    for (int i = 0; i < n; ++i) x[i] += model.joint(i).friction.viscous * r.v[i];
    return x;
  };
  // a term held from t - age against the arm at t, for ages up to 300 ms:
  // |B^-1 (n^(t - age) - n^(t))|_i <= (Kq |dq| + Kv |dv|)_i, and by how much
  double closest = 0;  // the largest share of the bound the true error reached
  control::ReferenceSample now, then;
  for (double t = 0.3; t < p.duration_s; t += 0.013) {
    reference.sample(from_seconds(t), now);
    const Mat b_inv =
        Eigen::LLT<Mat>(dynamics::crba(model, data, now.q)).solve(Mat::Identity(n, n));
    for (double age : {0.005, 0.03, 0.1, 0.3}) {
      reference.sample(from_seconds(t - age), then);
      const Vec error = (b_inv * (smooth(then) - smooth(now))).cwiseAbs();
      const Vec bound = b.k_q * (then.q - now.q).cwiseAbs() + b.k_v * (then.v - now.v).cwiseAbs();
      for (int i = 0; i < n; ++i) {
        EXPECT_LE(error[i], bound[i] + 1e-9) << "t " << t << " s, age " << age << " s, joint " << i;
        if (bound[i] > 0) closest = std::max(closest, error[i] / bound[i]);
      }
    }
  }
  std::cout << "[ measured ] the held term's error reached at most " << closest
            << " of the bound along the reference\n";
  EXPECT_GT(closest, 0.05);  // a bound, not an arbitrarily loose one
}

TEST(ModelGuardBound, TheLoadTimeBoundIsTunes) {
  const scenario::Scenario sc = split_sin({{"safety.watchdog", "model"}});
  const control::HeldTermBound full =
      tuning::model_guard_bound(scenario::tuning_problem(sc), sc.law.sosm.w_max, 1.0);
  for (int i = 0; i < full.budget.size(); ++i) {
    std::cout << "[ measured ] joint " << i + 1 << ": budget at load "
              << sc.safety.held_term.budget[i] << ", with tune's 64 robots and 1 ms grid "
              << full.budget[i] << " rad/s^3\n";
    EXPECT_NEAR(sc.safety.held_term.budget[i], full.budget[i], 0.01 * full.budget[i]);
  }
}

TEST(ModelGuard, RidesOutBurstsTheAgeWatchdogTripsOn) {
  for (const auto& [name, net] : {std::pair{"20 ms bursts", bursts(0.002, 0.05)},
                                  std::pair{"50 ms bursts", bursts(0.005, 0.02)}}) {
    SCOPED_TRACE(name);
    Vec calm = Vec::Zero(3), model = Vec::Zero(3);
    std::uint64_t age_trips = 0;
    for (int seed = 1; seed <= 3; ++seed) {
      const Overrides s = {{"seed", cat(seed)}};
      const auto calm_run = study::run_scenario(split_sin(s), false);
      const auto age_run = study::run_scenario(split_sin(with(s, net)), false);
      const auto model_run =
          study::run_scenario(split_sin(with(with(s, net), {{"safety.watchdog", "model"}})), false);
      EXPECT_EQ(model_run.result.safety.trips, 0u) << "seed " << seed;
      age_trips += age_run.result.safety.trips;
      calm += calm_run.metrics.rms_deg / 3;
      model += model_run.metrics.rms_deg / 3;
    }
    EXPECT_GT(age_trips, 0u);  // the network is one the age watchdog cannot ride out
    for (int i = 0; i < 3; ++i) {
      std::cout << "[ measured ] " << name << ", joint " << i + 1 << ": RMS " << model[i]
                << " deg with the model guard, calm " << calm[i] << " deg (mean of 3 seeds)\n";
      EXPECT_LE(model[i], 1.5 * calm[i]) << "joint " << i + 1;
    }
  }
}

TEST(ModelGuard, AnMcSilentForTwoSecondsIsSafeWithinTheHardLimit) {
  const double start = 3.0;
  const auto run = study::run_scenario(split_sin({{"safety.watchdog", "model"},
                                                  {"network.outage_start_ms", "3000"},
                                                  {"network.outage_end_ms", "5000"}}));
  const auto calm = study::run_scenario(split_sin({}));
  const std::vector<node::SafetyEvent>& ev = run.result.events;
  ASSERT_GE(ev.size(), 2u);
  ASSERT_TRUE(ev[0].entered);
  const double safe_at = to_seconds(ev[0].t);
  EXPECT_TRUE(ev[0].reason == node::SafeReason::kModel || ev[0].reason == node::SafeReason::kStale)
      << node::to_string(ev[0].reason);
  // the last command answers a sample of the outage's first 60 ms at most
  // (both ways' 30 ms); past the hard limit of 1 s from there it is stale
  EXPECT_GT(safe_at, start);
  EXPECT_LE(safe_at, start + 1.0 + 0.001 + 1e-9);
  std::cout << "[ measured ] safe " << (safe_at - start) * 1e3 << " ms after the outage began ("
            << node::to_string(ev[0].reason) << ")\n";
  // until then the arm tracked as it does on a calm network, within 10x its worst
  const node::RunLog& log = run.result.log;
  double worst = 0, calm_worst = calm.metrics.max_abs_deg.maxCoeff();
  for (std::size_t k = 0; k < log.rows() && log.t[k] < safe_at; ++k)
    for (int i = 0; i < log.n; ++i)
      worst = std::max(worst, std::abs(log.qd[k * 3 + i] - log.q[k * 3 + i]) * 180 / M_PI);
  EXPECT_LE(worst, 10 * calm_worst);
  EXPECT_FALSE(ev[1].entered);  // and it resumed once the MC spoke again
  EXPECT_GT(to_seconds(ev[1].t), 5.0);
  // the trip names its joint and value in summary.json's events
  const nlohmann::json events = results::safety_events_json(run.result);
  ASSERT_TRUE(events[0].contains("value")) << events.dump();
  if (ev[0].reason == node::SafeReason::kModel) {
    EXPECT_EQ(events[0]["joint"], ev[0].joint + 1);
    EXPECT_GT(events[0]["value"].get<double>(), 1.0);
    EXPECT_EQ(events[0]["unit"], "of the budget");
  } else {
    EXPECT_EQ(events[0]["unit"], "ms");
  }
}

TEST(ModelGuard, WhatHasNoBoundIsRefusedByName) {
  EXPECT_THAT(test::error_of([] {
                split_sin({{"safety.watchdog", "model"}, {"controller.law", "pd"}});
              }),
              ::testing::HasSubstr("safety.watchdog: model"));
  EXPECT_THAT(test::error_of([] {
                split_sin({{"safety.watchdog", "model"}, {"controller.w_max", "[230, 1330, 50]"}});
              }),
              ::testing::HasSubstr("joint 3's W_max = 50"));
  EXPECT_THAT(test::error_of([] {
                split_sin({{"safety.watchdog", "model"}, {"safety.model_margin", "0.5"}});
              }),
              ::testing::HasSubstr("model_margin"));
  EXPECT_THAT(test::error_of([] {
                split_sin({{"safety.watchdog", "clock"}});
              }),
              ::testing::HasSubstr("age"));
}

}  // namespace
}  // namespace splitloop
