// The scenario's motion: `reference` (with a trajectory's waypoints), the
// `goals`' limits, and the check that the reference stays inside the URDF's
// limits (docs/scenarios.md).

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "sections.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/scenario/paths.hpp"
#include "splitloop/scenario/waypoints.hpp"

namespace splitloop::scenario::detail {

namespace {

/// reference.type: trajectory: the waypoints file and the limits
/// (control/trajectory.hpp).
void read_trajectory(YamlReader& r, const std::filesystem::path& dir, const dynamics::Model& m,
                     control::ReferenceSpec& ref) {
  const int n = m.nv();
  const std::string file = r.string("file", "");
  if (file.empty())
    throw Error(expected_found(r.where("file"),
                               "the path of a CSV of waypoints (t, q_1..q_n; docs/scenarios.md)",
                               "nothing"));
  ref.source = resolve_path(file, dir);
  std::vector<std::string> names;
  for (int i = 0; i < n; ++i) names.push_back(m.joint(i).name);
  const Waypoints w = read_waypoints(ref.source, names);
  // every waypoint inside its joint's limits, before any segment is judged:
  // a file in the wrong unit (mm, degrees) is that, not a segment too short
  for (std::size_t row = 0; row < w.rows(); ++row)
    for (int i = 0; i < n; ++i) {
      const double q = w.q[row * static_cast<std::size_t>(n) + static_cast<std::size_t>(i)];
      const dynamics::JointLimits& l = m.joint(i).limits;
      if (q < l.lower || q > l.upper)
        throw Error(expected_found(
            cat(ref.source, ":", w.lines[row], ": waypoint ", row + 1, ", joint ", i + 1, " ('",
                m.joint(i).name, "')"),
            cat(dynamics::format_value(l.lower, m.joint(i).type, Dim::kPosition), " to ",
                dynamics::format_value(l.upper, m.joint(i).type, Dim::kPosition),
                " (its URDF limits; the file's values are in rad or m)"),
            cat(q, " (", dynamics::format_value(q, m.joint(i).type, Dim::kPosition), ")")));
    }
  ref.waypoints = w.q;
  ref.waypoint_times = w.t;
  ref.base = Vec(n);
  for (int i = 0; i < n; ++i) ref.base[i] = w.q[static_cast<std::size_t>(i)];
  YamlReader lim = r.child("limits");
  lim.known({"velocity", "acceleration", "jerk"});
  // half the URDF's velocity, as goals: a motion at the limit itself trips
  // the guard at the first bit of tracking error
  Vec urdf_v(n);
  for (int i = 0; i < n; ++i) urdf_v[i] = 0.5 * m.joint(i).limits.velocity;
  if (!urdf_v.allFinite()) urdf_v.resize(0);  // a joint without one: the key is needed
  const auto required = [&](const char* key, const Vec& fallback, Dim dim, const char* unit) {
    const Vec v = lim.joint_values(key, m, dim, Plain::kSi, fallback, positive());
    if (v.size() == 0)
      throw Error(expected_found(lim.where(key),
                                 cat(n, " limits (one per joint, or one for all) [", unit, "]"),
                                 "nothing"));
    return v;
  };
  ref.limits.velocity =
      required("velocity", urdf_v, Dim::kVelocity, "rad/s or m/s; default: half the URDF's");
  // by default what the arm does with torque to spare, as goals: half its
  // effort over its inertia at the first waypoint, the velocity reached in
  // no less than 0.2 s, that acceleration in 50 ms
  Vec a(n);
  dynamics::Data data(m);
  Vec first(n);
  for (int i = 0; i < n; ++i) first[i] = w.q[static_cast<std::size_t>(i)];
  const Mat B = dynamics::crba(m, data, first);
  for (int i = 0; i < n; ++i) {
    const double effort = m.joint(i).limits.effort;
    const double v = ref.limits.velocity[i] / 0.2;
    a[i] = std::isfinite(effort) && B(i, i) > 0 ? std::min(0.5 * effort / B(i, i), v) : v;
  }
  ref.limits.acceleration = required("acceleration", a, Dim::kAcceleration, "rad/s^2 or m/s^2");
  ref.limits.jerk =
      required("jerk", Vec(ref.limits.acceleration / 0.05), Dim::kJerk, "rad/s^3 or m/s^3");
  lim.finish();
}

}  // namespace

void read_reference(YamlReader r, const std::filesystem::path& dir, Scenario& sc) {
  r.known({"type", "amplitude_deg", "amplitude_deg_per_s", "base_deg", "frequency_hz", "fourier_a",
           "fourier_b", "step_time_s", "period_s", "smooth_s", "file", "limits"});
  const int n = sc.model->nv();
  const control::ReferenceType type =
      r.option("type", control::ReferenceType::kSin, control::kReferenceTypeNames);
  control::ReferenceSpec& ref = sc.reference;
  ref = control::paper_reference(type, n);
  if (type == control::ReferenceType::kTrajectory) {
    read_trajectory(r, dir, *sc.model, ref);
    for (const std::string& key : r.take_unused_known())
      sc.warnings.push_back(cat(key, ": not used by a trajectory reference"));
    r.finish();
    (void)control::Reference(ref);  // validates: the spline within the limits
    return;
  }
  const bool spline = type == control::ReferenceType::kSpline;
  const bool fourier = type == control::ReferenceType::kFourier;
  if (!fourier) {
    // the paper's amplitudes fit the paper's arm only: any other must say its own
    const char* key = spline ? "amplitude_deg_per_s" : "amplitude_deg";
    if (!r.has(key) && !is_paper_arm(*sc.model))
      throw Error(expected_found(
          r.where(key), cat(n, " amplitudes for this arm (", spline ? "[deg/s]" : "[deg]", ")"),
          cat("nothing (the paper's defaults fit only its SMART3-S2, not '", sc.model->name(),
              "')")));
    ref.amplitude = r.joint_values(key, *sc.model, spline ? Dim::kVelocity : Dim::kPosition,
                                   Plain::kDegrees, ref.amplitude);
  }
  ref.base = r.joint_values("base_deg", *sc.model, Dim::kPosition, Plain::kDegrees, ref.base);
  if (type == control::ReferenceType::kSin || fourier)
    ref.frequency_hz = r.number("frequency_hz", ref.frequency_hz, positive());
  if (fourier) {
    const auto a = r.per_joint_lists("fourier_a", n, 50);
    const auto b = r.per_joint_lists("fourier_b", n, 50);
    if (a.empty() || b.empty())
      throw Error(expected_found(r.where(a.empty() ? "fourier_a" : "fourier_b"),
                                 "the Fourier coefficients [rad/s] of every joint (splitloop "
                                 "excite writes them)",
                                 "nothing"));
    if (a.front().size() != b.front().size())
      throw Error(expected_found(r.where("fourier_b"),
                                 cat(a.front().size(), " coefficients per joint, as fourier_a"),
                                 cat(b.front().size())));
    ref.harmonics = static_cast<int>(a.front().size());
    for (const auto& row : a) ref.fourier_a.insert(ref.fourier_a.end(), row.begin(), row.end());
    for (const auto& row : b) ref.fourier_b.insert(ref.fourier_b.end(), row.begin(), row.end());
  }
  if (type == control::ReferenceType::kStep)
    ref.step_time_s = r.number("step_time_s", ref.step_time_s, at_least(0));
  if (spline) ref.period_s = r.number("period_s", ref.period_s, positive());
  ref.smooth_s = r.number("smooth_s", 0.0, at_least(0));
  // a key of another reference type (left in the file when --set changed
  // the type): said, not refused
  for (const std::string& key : r.take_unused_known())
    sc.warnings.push_back(cat(key, ": not used by a ", control::to_string(type), " reference"));
  r.finish();
  (void)control::Reference(ref);  // validates
}

/// The reference (and an explicit start) inside the URDF's position and
/// velocity limits over the whole run, checked at 1 kHz before it starts:
/// a reference beyond them would only trip the guard at its first period.
void check_reference_limits(const Scenario& sc, const YamlReader& top) {
  const dynamics::Model& m = *sc.model;
  const int n = m.nv();
  using control::ReferenceType;
  const ReferenceType type = sc.reference.type;
  const std::string amplitude = type == ReferenceType::kFourier  ? "reference.fourier_a / fourier_b"
                                : type == ReferenceType::kSpline ? "reference.amplitude_deg_per_s"
                                                                 : "reference.amplitude_deg";
  const bool trajectory = type == ReferenceType::kTrajectory;
  const std::string position_keys =
      trajectory ? cat("the waypoints in reference.file (", sc.reference.source, ")")
      : type == ReferenceType::kSpline ? amplitude + ", reference.period_s or reference.base_deg"
                                       : amplitude + " or reference.base_deg";
  const std::string velocity_keys =
      trajectory ? "reference.limits.velocity (within the URDF's) or the waypoints' times"
      : type == ReferenceType::kSin || type == ReferenceType::kFourier
          ? amplitude + " or reference.frequency_hz"
          : amplitude;
  // in the joint's unit, to 4 significant digits (the limit is the URDF's, converted)
  const auto in_unit = [&](int i, double x, bool rate) {
    return dynamics::format_value(x, m.joint(i).type, rate ? Dim::kVelocity : Dim::kPosition);
  };
  const auto seconds = [](double t) {
    char text[32];
    std::snprintf(text, sizeof text, "%.4g", t);
    return std::string(text);
  };
  struct Worst {
    int joint = -1;
    double value = 0, beyond = 0;          // the value at the worst, and how far beyond the limit
    TimeNs t = -1, first = -1, last = -1;  // its time, and the span its joint is beyond
  };
  const auto refuse = [&](const Worst& w, const char* what, bool rate, const std::string& where,
                          const std::string& keys) {
    const int i = w.joint;
    const dynamics::JointLimits& l = m.joint(i).limits;
    const std::string range =
        rate ? cat("|", what, "| <= ", in_unit(i, l.velocity, true))
             : cat(in_unit(i, l.lower, false), " <= ", what, " <= ", in_unit(i, l.upper, false));
    const std::string when =
        w.t < 0
            ? ""
            : cat(" at t = ", seconds(to_seconds(w.t)), " s, the worst of the run (beyond from ",
                  seconds(to_seconds(w.first)), " to ", seconds(to_seconds(w.last)), " s)");
    throw Error(expected_found(where,
                               cat(range, " (joint '", m.joint(i).name, "': its URDF limit)"),
                               cat(in_unit(i, w.value, rate), when, ": change ", keys)));
  };
  if (sc.start == Start::kExplicit)
    for (int i = 0; i < n; ++i)
      if (sc.q0[i] < m.joint(i).limits.lower || sc.q0[i] > m.joint(i).limits.upper)
        refuse({i, sc.q0[i], 0, -1, -1, -1}, "q0", false, top.where("robot"), "robot.q0_deg");
  // the worst excursion beyond a limit over the whole run, not the first:
  // the first may be a rounding's 1e-11 where a spline overshoots by mm later
  const control::Reference ref(sc.reference);
  control::ReferenceSample s;
  const TimeNs end = from_seconds(sc.duration_s);
  std::vector<Worst> pos(static_cast<std::size_t>(n)), vel(static_cast<std::size_t>(n));
  const auto note = [](Worst& w, int i, double value, double beyond, TimeNs t) {
    if (beyond <= 0) return;
    if (w.first < 0) w.first = t;
    w.last = t;
    if (w.joint < 0 || beyond > w.beyond) {
      w.joint = i;
      w.value = value;
      w.beyond = beyond;
      w.t = t;
    }
  };
  for (TimeNs t = 0; t <= end; t += kNsPerMs) {
    ref.sample(t, s);
    for (int i = 0; i < n; ++i) {
      const dynamics::JointLimits& l = m.joint(i).limits;
      const auto k = static_cast<std::size_t>(i);
      note(pos[k], i, s.q[i], std::max(l.lower - s.q[i], s.q[i] - l.upper), t);
      note(vel[k], i, std::abs(s.v[i]), std::abs(s.v[i]) - l.velocity, t);
    }
  }
  // the joint that goes furthest beyond, in its own unit's terms: by the share of its range
  const auto worst_of = [&](const std::vector<Worst>& all, bool rate) {
    Worst w;
    double share = 0;
    for (int i = 0; i < n; ++i) {
      const Worst& x = all[static_cast<std::size_t>(i)];
      const dynamics::JointLimits& l = m.joint(i).limits;
      const double scale = rate ? l.velocity : std::max(l.upper - l.lower, 1e-9);
      if (x.joint >= 0 && x.beyond / scale > share) {
        share = x.beyond / scale;
        w = x;
      }
    }
    return w;
  };
  const Worst position = worst_of(pos, false), velocity = worst_of(vel, true);
  if (position.joint >= 0) refuse(position, "q_d", false, top.where("reference"), position_keys);
  if (velocity.joint >= 0) refuse(velocity, "q_d'", true, top.where("reference"), velocity_keys);
}

/// `goals`: the limits of the motions to goals sent at run time.
void read_goal_limits(YamlReader r, Scenario& sc) {
  r.known({"velocity", "acceleration", "jerk", "stream_timeout_ms"});
  const int n = sc.model->nv();
  const bool trajectory = sc.reference.type == control::ReferenceType::kTrajectory;
  sc.stream_timeout = from_seconds(r.number("stream_timeout_ms", 100.0, positive(10000.0)) * 1e-3);
  Vec v = trajectory ? sc.reference.limits.velocity : Vec(0.5 * sc.rejoin_limits.velocity);
  if (!trajectory)
    for (int i = 0; i < n && i < sc.safety.velocity_limit.size(); ++i)
      if (std::isfinite(sc.safety.velocity_limit[i]))
        v[i] = std::min(v[i], 0.5 * sc.safety.velocity_limit[i]);
  const Vec vel = r.joint_values("velocity", *sc.model, Dim::kVelocity, Plain::kSi, v, positive());
  // a goal is a motion someone asked for, not a recovery: at most the
  // rejoin's acceleration, and its velocity reached in no less than 0.2 s
  // (half the effort over a light wrist's inertia is thousands of rad/s^2)
  Vec a = trajectory ? sc.reference.limits.acceleration : sc.rejoin_limits.acceleration;
  if (!trajectory) a = a.cwiseMin(Vec(vel / 0.2));
  const Vec acc =
      r.joint_values("acceleration", *sc.model, Dim::kAcceleration, Plain::kSi, a, positive());
  const Vec jerk =
      r.joint_values("jerk", *sc.model, Dim::kJerk, Plain::kSi,
                     trajectory ? sc.reference.limits.jerk : Vec(acc / 0.05), positive());
  sc.goal_limits = {vel, acc, jerk};
  r.finish();
}

}  // namespace splitloop::scenario::detail
