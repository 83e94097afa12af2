// The scenario's guard: `safety` and its rejoin limits (docs/safety.md).

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "sections.hpp"
#include "splitloop/core/error.hpp"

namespace splitloop::scenario::detail {

namespace {

/// The limits of the offset back onto the reference after a resume: a
/// trajectory's own limits; otherwise the URDF's velocity, half the URDF's
/// effort over the joint's inertia B_ii at the reference's start (what the
/// arm can do with torque to spare), and that acceleration reached in 50 ms.
/// Where the URDF gives no effort limit: the full velocity in a quarter of
/// safety.rejoin_s.
void read_rejoin_limits(YamlReader r, Scenario& sc) {
  r.known({"velocity", "acceleration", "jerk"});
  const int n = sc.model->nv();
  const bool trajectory = sc.reference.type == control::ReferenceType::kTrajectory;
  Vec v = trajectory ? sc.reference.limits.velocity : Vec(n);
  if (!trajectory)
    for (int i = 0; i < n; ++i) v[i] = sc.model->joint(i).limits.velocity;
  if (!v.allFinite()) v.resize(0);  // a joint without a URDF velocity limit: the key is needed
  v = r.joint_values("velocity", *sc.model, Dim::kVelocity, Plain::kSi, v, positive());
  if (v.size() == 0)
    throw Error(expected_found(r.where("velocity"),
                               cat(n,
                                   " velocity limits [rad/s or m/s] (the URDF gives none for "
                                   "every joint)"),
                               "nothing"));
  Vec a_default = trajectory ? sc.reference.limits.acceleration : Vec(n);
  if (!trajectory) {
    dynamics::Data data(*sc.model);
    const Mat B = dynamics::crba(*sc.model, data, sc.reference.base);
    for (int i = 0; i < n; ++i) {
      const double effort = sc.model->joint(i).limits.effort;
      a_default[i] = std::isfinite(effort) && B(i, i) > 0 ? 0.5 * effort / B(i, i)
                                                          : 4.0 * v[i] / sc.safety.rejoin_s;
    }
  }
  const Vec a = r.joint_values("acceleration", *sc.model, Dim::kAcceleration, Plain::kSi, a_default,
                               positive());
  const Vec j = r.joint_values("jerk", *sc.model, Dim::kJerk, Plain::kSi,
                               trajectory ? sc.reference.limits.jerk : Vec(a / 0.05), positive());
  sc.rejoin_limits = {v, a, j};
  r.finish();
}

}  // namespace

void read_safety(YamlReader r, Scenario& sc) {
  r.known({"enabled", "watchdog", "stale_ms", "stale_ms_max", "model_margin", "max_error",
           "sensor_stale_ms", "mode", "hold_kp", "hold_kd", "torque_rate", "torque_limit",
           "velocity_limit", "position_margin", "position_margin_rad", "trip_on_limits",
           "resume_after", "rejoin_s", "rejoin_limits"});
  const int n = sc.model->nv();
  node::SafetyConfig& s = sc.safety;
  s.enabled = r.boolean("enabled", true);
  s.watchdog = r.option("watchdog", node::Watchdog::kAge, node::kWatchdogNames);
  s.stale_after = ms(r.number("stale_ms", 50.0, positive(kMaxMs)));
  // the model guard's hard age limit and margin (scenario::set_model_guard)
  s.stale_max = ms(r.number("stale_ms_max", 1000.0, positive(kMaxMs)));
  s.model_margin = r.number("model_margin", 1.0, at_least(1.0));
  s.max_error =
      r.joint_values("max_error", *sc.model, Dim::kPosition, Plain::kSi, Vec(), positive());
  s.sensor_stale_after = ms(r.number("sensor_stale_ms", 10.0, positive(kMaxMs)));
  s.mode = r.option("mode", node::SafeMode::kHold, node::kSafeModeNames);
  s.hold_kp = r.per_joint("hold_kp", n, Vec(), positive());
  s.hold_kd = r.per_joint("hold_kd", n, Vec(), positive());
  s.torque_rate = r.number("torque_rate", 2000.0, positive());
  s.torque_limit =
      r.joint_values("torque_limit", *sc.model, Dim::kEffort, Plain::kSi, Vec(), positive());
  s.velocity_limit =
      r.joint_values("velocity_limit", *sc.model, Dim::kVelocity, Plain::kSi, Vec(), positive());
  // beyond a limit by this much trips: 0.05 rad (2.9 deg) or 5 mm by default
  s.position_margin = r.joint_values(
      r.has("position_margin_rad") ? "position_margin_rad" : "position_margin", *sc.model,
      Dim::kPosition, Plain::kSi, by_kind(*sc.model, 0.05, 0.005), at_least(0));
  if (r.has("position_margin_rad") && r.has("position_margin"))
    throw Error(expected_found(r.where("position_margin_rad"),
                               "one of safety.position_margin and its old name "
                               "position_margin_rad",
                               "both"));
  s.trip_on_limits = r.boolean("trip_on_limits", true);
  s.resume_after = static_cast<int>(r.integer("resume_after", 10, between(1, 100000)));
  s.rejoin_s = r.number("rejoin_s", 1.0, positive());
  read_rejoin_limits(r.child("rejoin_limits"), sc);
  r.finish();
}

}  // namespace splitloop::scenario::detail
