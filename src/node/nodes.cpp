#include "splitloop/node/nodes.hpp"

#include <utility>

#include "splitloop/node/goals.hpp"

#include <algorithm>
#include <cmath>

#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/algorithms.hpp"

namespace splitloop::node {

std::string to_string(Placement p) { return std::string(name_of(kPlacementNames, p)); }

// the table's words are literals: their data() is a C string
const char* to_string(SafeReason r) noexcept { return name_of(kSafeReasonNames, r).data(); }

Placement parse_placement(const std::string& s) {
  if (const auto p = value_of(kPlacementNames, s)) return *p;
  throw Error(expected_found("placement", choices(kPlacementNames), cat("'", s, "'")));
}

// ---------------------------------------------------------------- RC

RcNode::RcNode(const RcNodeConfig& config)
    : config_(config),
      estimator_(config.estimator, config.control.identified ? config.control.identified->nv() : 0,
                 config.control.dt) {
  if (config_.control.identified == nullptr) throw Error("RC node: no identified model given");
  const int n = config_.control.identified->nv();
  switch (config_.placement) {
    case Placement::kLocal:
      full_.configure(config_.control);
      break;
    case Placement::kSplit:
      lw_.configure(config_.control);
      break;
    case Placement::kCentral:
      hold_.configure(*config_.control.identified, config_.control.sign_smoothing);
      break;
  }
  out_ = {Vec::Zero(n), Vec::Zero(n), Vec::Zero(n)};
  u_ = Vec::Zero(n);

  // The guard: its own copy of the model, gains and limits fixed here.
  const dynamics::Model& model = *config_.control.identified;
  const SafetyConfig& sc = config_.safety;
  guard_.configure(model, config_.control.sign_smoothing);
  dynamics::Data data(model);
  const Mat B = dynamics::crba(model, data, Vec::Zero(n));
  const auto per_joint = [&](const Vec& given, const char* name, auto fallback) {
    if (given.size() == 0) {
      Vec v(n);
      for (int i = 0; i < n; ++i) v[i] = fallback(i);
      return v;
    }
    if (given.size() != n)
      throw Error(expected_found(cat("safety ", name), cat(n, " values"), cat(given.size())));
    for (int i = 0; i < n; ++i)
      if (!(given[i] > 0.0))
        throw Error(expected_found(cat("safety ", name, "[", i, "]"), "> 0", cat(given[i])));
    return given;
  };
  const double w = 15.0;
  kp_ = per_joint(sc.hold_kp, "hold_kp", [&](int i) { return B(i, i) * w * w; });
  kd_ = per_joint(sc.hold_kd, "hold_kd", [&](int i) { return B(i, i) * 2.0 * 0.9 * w; });
  tau_limit_ = per_joint(sc.torque_limit, "torque_limit",
                         [&](int i) { return model.joint(i).limits.effort; });
  vel_limit_ = per_joint(sc.velocity_limit, "velocity_limit",
                         [&](int i) { return model.joint(i).limits.velocity; });
  Vec margin = sc.position_margin;
  if (margin.size() == 0) {
    margin = Vec(n);
    for (int i = 0; i < n; ++i)
      margin[i] = model.joint(i).type == dynamics::JointType::kPrismatic ? 0.005 : 0.05;
  }
  if (margin.size() != n || !(margin.minCoeff() >= 0.0))
    throw Error(expected_found("safety position_margin", cat(n, " values >= 0 [rad or m]"),
                               cat(margin.size(), " values, the least ", margin.minCoeff())));
  pos_lo_ = Vec(n);
  pos_hi_ = Vec(n);
  for (int i = 0; i < n; ++i) {
    pos_lo_[i] = model.joint(i).limits.lower - margin[i];
    pos_hi_[i] = model.joint(i).limits.upper + margin[i];
  }
  if (sc.stale_after <= 0)
    throw Error(expected_found("safety stale_after", "> 0 ms", cat(sc.stale_after)));
  if (sc.sensor_stale_after <= 0)
    throw Error(expected_found("safety sensor_stale_after", "> 0 ms", cat(sc.sensor_stale_after)));
  if (sc.resume_after < 1)
    throw Error(expected_found("safety resume_after", ">= 1", cat(sc.resume_after)));
  if (!(sc.torque_rate > 0.0))
    throw Error(expected_found("safety torque_rate", "> 0 [N m/s]", cat(sc.torque_rate)));
  if (config_.replicas < 1 || config_.replicas > kMaxReplicas ||
      (config_.replicas > 1 && config_.placement == Placement::kLocal))
    throw Error(expected_found(
        "replicas", cat("1 to ", kMaxReplicas, " (more than 1: networked)"),
        cat(config_.replicas, " in the ", to_string(config_.placement), " placement")));
  if (sc.max_error.size() != 0 && (sc.max_error.size() != n || !(sc.max_error.minCoeff() > 0.0)))
    throw Error(expected_found("safety max_error", cat(n, " values > 0 [rad or m]"),
                               cat(sc.max_error.size(), " values")));
  if (sc.enabled && sc.watchdog == Watchdog::kModel && config_.placement == Placement::kSplit) {
    if (!sc.held_term.valid())
      throw Error(expected_found("safety watchdog model", "the held term's bound (set_model_guard)",
                                 "none"));
    if (sc.stale_max <= 0)
      throw Error(expected_found("safety stale_max", "> 0 ms", cat(sc.stale_max)));
    model_guard_ = ModelGuard(sc.held_term, sc.stale_max, from_seconds(config_.control.dt));
  }
  hold_q_ = Vec::Zero(n);
  last_u_ = Vec::Zero(n);
  last_q_ = Vec::Zero(n);
  zero_v_ = Vec::Zero(n);
}

void RcNode::trip(SafeReason r, const Vec& q, int joint, double value) noexcept {
  if (safe_reason_ == SafeReason::kNone) {
    ++safety_counters_.trips;
    hold_q_ = q;
  }
  // a latched reason is never downgraded to a recoverable one; the reason
  // in force names its joint and value
  if (safe_reason_ == SafeReason::kNone || safe_reason_ == SafeReason::kStale ||
      safe_reason_ == SafeReason::kModel) {
    if (safe_reason_ != r) {
      trip_joint_ = joint;
      trip_value_ = value;
    }
    safe_reason_ = r;
  }
  fresh_in_row_ = 0;
}

void RcNode::safe_torque(const Vec& q, const Vec& v) noexcept {
  if (!have_position_) {  // never a good reading: no position to hold, nothing to compensate
    u_.setZero();
    return;
  }
  const Vec& g = guard_.gravity(q);
  const int n = q.size();
  if (config_.safety.mode == SafeMode::kHold) {
    for (int i = 0; i < n; ++i) u_[i] = g[i] + kp_[i] * (hold_q_[i] - q[i]) - kd_[i] * v[i];
  } else {
    const double step = config_.safety.torque_rate * config_.control.dt;
    for (int i = 0; i < n; ++i) {
      const double target = g[i] - kd_[i] * v[i];
      u_[i] = last_u_[i] + std::clamp(target - last_u_[i], -step, step);
    }
  }
  if (!all_finite(u_)) u_.setZero();  // the model itself failed: the least harmful torque
}

bool RcNode::reading_ok(TimeNs t, const robot::JointMeasurement& m, Status read) noexcept {
  if (first_tick_ < 0) first_tick_ = t;
  const SafetyConfig& sc = config_.safety;
  const bool good = ok(read) && m.q.size() == u_.size() && all_finite(m.q) &&
                    (last_t_ < 0 || m.t > last_t_) && t - m.t <= sc.sensor_stale_after;
  if (good) {
    last_good_ = t;
    return true;
  }
  ++counters_.sensor_faults;
  const TimeNs since = last_good_ >= 0 ? last_good_ : first_tick_;
  if (sc.enabled && t - since >= sc.sensor_stale_after) trip(SafeReason::kSensor, last_q_);
  return false;
}

void RcNode::wrote(Status s) noexcept {
  if (s == Status::kSaturated)
    ++counters_.writes_saturated;
  else if (!ok(s))
    ++counters_.writes_refused;
}

void RcNode::goal(TimeNs t, const net::Goal& g, net::GoalStatus& out) noexcept {
  apply_goal(own_tracker(), *config_.control.identified, safe(), t, g, out);
}

net::GoalVerdict RcNode::follow(TimeNs t, const motion::TimedPath& path, TimeNs start) noexcept {
  return apply_path(own_tracker(), *config_.control.identified, safe(), t, path, start);
}

control::Tracker* RcNode::own_tracker() noexcept {
  return const_cast<control::Tracker*>(std::as_const(*this).tracker());
}

const control::Tracker* RcNode::tracker() const noexcept {
  switch (config_.placement) {
    case Placement::kLocal:
      return &full_.tracker();
    case Placement::kSplit:
      return &lw_.tracker();
    case Placement::kCentral:
      return nullptr;
  }
  return nullptr;
}

bool RcNode::receive(const net::Command& c, int replica) noexcept {
  const auto expected = config_.placement == Placement::kCentral ? net::CommandKind::kTorque
                                                                 : net::CommandKind::kModelTerm;
  if (config_.placement == Placement::kLocal || c.kind != expected) return false;
  if (config_.replicas <= 1) return inbox_.offer(c);
  if (replica < 0 || replica >= config_.replicas) return false;
  ReplicaCounters& from = replica_[static_cast<std::size_t>(replica)];
  if (inbox_.has() && c.t_sample <= inbox_.get().t_sample) {
    ++from.late;
    return false;
  }
  if (inbox_.has() && held_from_ >= 0 && held_from_ != replica)
    ++replica_[static_cast<std::size_t>(held_from_)].superseded;
  inbox_.renumber();  // each MC numbers its own: the sample's time decides
  (void)inbox_.offer(c);
  held_from_ = replica;
  ++from.applied;
  return true;
}

bool RcNode::model_term_error(Vec& d) noexcept {
  if (config_.placement != Placement::kSplit || !inbox_.has() || last_q_.size() == 0) return false;
  const Vec& fresh =
      lw_.terms().n_hat(last_q_, estimator_.velocity(), !config_.control.friction_on_rc);
  d = inbox_.get().values - fresh;
  return true;
}

Status RcNode::tick(TimeNs t, const robot::JointMeasurement& m, Status read, RcTick& out) noexcept {
  ++counters_.ticks;
  const bool good = reading_ok(t, m, read);
  out.send = false;
  out.command_age = -1;
  // a refused reading: the previous torque is held
  const Status status = good ? compute(m, out) : Status::kInvalid;
  const Vec& v = good ? estimator_.velocity() : zero_v_;
  return finish_tick(guard(good, good ? m.t : t, m, v, status), out);
}

Status RcNode::compute(const robot::JointMeasurement& m, RcTick& out) noexcept {
  const bool networked = config_.placement != Placement::kLocal;
  const double dt = last_t_ >= 0 ? to_seconds(m.t - last_t_) : config_.control.dt;
  const Vec& v = estimator_.update(m.q, dt);
  last_q_ = m.q;
  last_t_ = m.t;
  have_position_ = true;
  out.send = networked;
  if (networked) {
    out.sample.seq = next_seq_++;
    out.sample.t_sample = m.t;
    out.sample.q = m.q;
    out.sample.v = v;
    model_guard_.record(m.t, m.q, v);
  }
  control::ControllerInput in{m.t, m.q, v, nullptr};
  Status status = Status::kOk;
  switch (config_.placement) {
    case Placement::kLocal:
      status = full_.update(in, out_);
      if (ok(status)) u_ = out_.u;
      out.command_age = 0;
      break;
    case Placement::kSplit:
      if (inbox_.has()) {
        in.remote_n = &inbox_.get().values;
        out.command_age = m.t - inbox_.get().t_sample;
      }
      status = lw_.update(in, out_);
      if (ok(status) || status == Status::kNoData) u_ = out_.u;
      break;
    case Placement::kCentral:
      if (inbox_.has()) {
        u_ = inbox_.get().values;
        out.command_age = m.t - inbox_.get().t_sample;
      } else {
        u_ = hold_.gravity(m.q);
        status = Status::kNoData;
      }
      break;
  }
  if (!ok(status) && status != Status::kNoData) ++counters_.law_faults;
  if (networked && !inbox_.has()) ++counters_.without_command;
  return status;
}

bool RcNode::command_fresh(TimeNs now, const net::Command& c, const robot::JointMeasurement& m,
                           const Vec& v, bool good) noexcept {
  const SafetyConfig& sc = config_.safety;
  const TimeNs age = now - c.t_sample;
  if (!model_guard_.active()) {  // the age watchdog
    if (age <= sc.stale_after) return true;
    trip(SafeReason::kStale, last_q_, -1, static_cast<double>(age) * 1e-6);
    return false;
  }
  if (age > sc.stale_max) {  // an MC that is gone is gone
    trip(SafeReason::kStale, last_q_, -1, static_cast<double>(age) * 1e-6);
    return false;
  }
  if (!good) return false;  // no reading to judge the arm by: the sensor watchdog's
  const ModelGuard::Verdict verdict = model_guard_.check(c.t_sample, m.q, v);
  if (verdict.within) return true;
  trip(SafeReason::kModel, last_q_, verdict.joint, verdict.joint >= 0 ? verdict.value : NAN);
  return false;
}

void RcNode::check_limits(const robot::JointMeasurement& m, const Vec& v) noexcept {
  const SafetyConfig& sc = config_.safety;
  int fast = -1, far = -1;
  for (int i = 0; i < m.q.size(); ++i) {
    if (fast < 0 && std::abs(v[i]) > vel_limit_[i]) fast = i;
    if (far < 0 && (m.q[i] < pos_lo_[i] || m.q[i] > pos_hi_[i])) far = i;
  }
  safety_counters_.velocity_violations += fast >= 0;
  safety_counters_.position_violations += far >= 0;
  if (sc.trip_on_limits && fast >= 0) trip(SafeReason::kVelocity, m.q, fast, v[fast]);
  if (sc.trip_on_limits && far >= 0) trip(SafeReason::kPosition, m.q, far, m.q[far]);
  if (!all_finite(u_)) {
    ++safety_counters_.nonfinite;
    trip(SafeReason::kNotFinite, m.q);
  }
  const control::Tracker* law = tracker();
  if (sc.max_error.size() == 0 || law == nullptr || safe()) return;
  const Vec& e = law->error().x1;
  for (int i = 0; i < e.size(); ++i)
    if (std::abs(e[i]) > sc.max_error[i]) {
      trip(SafeReason::kTracking, m.q, i, e[i]);
      return;
    }
}

Status RcNode::guard(bool good, TimeNs now, const robot::JointMeasurement& m, const Vec& v,
                     Status status) noexcept {
  const bool networked = config_.placement != Placement::kLocal;
  const SafetyConfig& sc = config_.safety;
  if (sc.enabled) {
    bool progressing = good && !networked;  // local: a good reading is a healthy period
    if (networked && inbox_.has()) {
      // the watchdog on the newest valid command; a fresh stream ends a stale trip
      const net::Command& c = inbox_.get();
      const bool fresh = command_fresh(now, c, m, v, good);
      // newer: another command than last period's (replicas number their
      // own, so there the sample's time tells)
      const bool newer =
          config_.replicas > 1 ? c.t_sample != last_command_t_ : c.seq != last_command_seq_;
      last_command_seq_ = c.seq;
      last_command_t_ = c.t_sample;
      progressing = good && fresh && newer;
    }
    if (networked && !inbox_.has()) {
      // nothing from the MC yet in this session: once the bound has passed,
      // as stale as a command that stopped coming
      if (no_command_since_ < 0) no_command_since_ = now;
      if (now - no_command_since_ > sc.stale_after)
        trip(SafeReason::kStale, last_q_, -1, static_cast<double>(now - no_command_since_) * 1e-6);
    }
    // a recoverable trip ends after resume_after healthy periods in a row
    if (safe_reason_ == SafeReason::kStale || safe_reason_ == SafeReason::kSensor ||
        safe_reason_ == SafeReason::kModel) {
      fresh_in_row_ = progressing ? fresh_in_row_ + 1 : fresh_in_row_;
      if (fresh_in_row_ >= sc.resume_after) {
        safe_reason_ = SafeReason::kNone;
        ++safety_counters_.resumes;
        // the law restarts from the arm, and rejoins the reference smoothly
        if (config_.placement == Placement::kSplit) lw_.rejoin(m.t, m.q, v);
        if (config_.placement == Placement::kLocal) full_.rejoin(m.t, m.q, v);
      }
    }
    if (good) check_limits(m, v);
    if (safe_reason_ != SafeReason::kNone) {
      safe_torque(last_q_, v);
      ++safety_counters_.safe_ticks;
      status = Status::kStale;
    }
    bool clamped = false;
    for (int i = 0; i < u_.size(); ++i) {
      const double c = std::clamp(u_[i], -tau_limit_[i], tau_limit_[i]);
      clamped |= c != u_[i];
      u_[i] = c;
    }
    safety_counters_.clamped_ticks += clamped;
  } else if (!all_finite(u_)) {
    ++safety_counters_.nonfinite;
    u_.setZero();
  }
  return status;
}

Status RcNode::finish_tick(Status status, RcTick& out) noexcept {
  last_u_ = u_;
  out.sample.safe = safe_reason_ != SafeReason::kNone;
  out.u = u_;
  out.y = out_.y;
  out.status = status;
  out.safe = safe_reason_ != SafeReason::kNone;
  out.reason = safe_reason_;
  out.trip_joint = trip_joint_;
  out.trip_value = trip_value_;
  return status;
}

// ---------------------------------------------------------------- MC

McNode::McNode(const McNodeConfig& config) : config_(config) {
  if (config_.control.identified == nullptr) throw Error("MC node: no identified model given");
  const int n = config_.control.identified->nv();
  switch (config_.placement) {
    case Placement::kCentral:
      full_.configure(config_.control);
      break;
    case Placement::kSplit:
      h_.configure(config_.control);
      break;
    case Placement::kLocal:
      throw Error(expected_found("MC node placement", "central or split", "local (no MC)"));
  }
  out_ = {Vec::Zero(n), Vec::Zero(n), Vec::Zero(n)};
}

void McNode::goal(const net::Goal& g, net::GoalStatus& out) noexcept {
  const net::Sample* newest = inbox_.has() ? &inbox_.get() : nullptr;
  if (config_.placement == Placement::kCentral && !newest) {
    out.verdict = net::GoalVerdict::kNotRunning;
    return;
  }
  apply_goal(config_.placement == Placement::kCentral ? &full_.tracker() : nullptr,
             *config_.control.identified, newest && newest->safe, newest ? newest->t_sample : 0, g,
             out);
}

net::GoalVerdict McNode::follow(const motion::TimedPath& path, TimeNs start_realtime,
                                TimeNs realtime_now) noexcept {
  const net::Sample* newest = inbox_.has() ? &inbox_.get() : nullptr;
  const bool central = config_.placement == Placement::kCentral;
  if (central && !newest) return net::GoalVerdict::kNotRunning;
  const TimeNs t = newest ? newest->t_sample : 0;
  const TimeNs start = start_realtime == 0 ? t : t + (start_realtime - realtime_now);
  return apply_path(central ? &full_.tracker() : nullptr, *config_.control.identified,
                    newest && newest->safe, t, path, start);
}

const control::Tracker* McNode::tracker() const noexcept {
  return config_.placement == Placement::kCentral ? &full_.tracker() : nullptr;
}

bool McNode::receive(const net::Sample& s) noexcept { return inbox_.offer(s); }

Status McNode::tick(TimeNs /*now*/, McTick& out) noexcept {
  out.send = false;
  ++counters_.ticks;
  if (!inbox_.has()) {
    out.status = Status::kNoData;
    return out.status;
  }
  const net::Sample& s = inbox_.get();
  // The error is evaluated at the sample's own time: q_d(t_sample) - q(t_sample).
  const control::ControllerInput in{s.t_sample, s.q, s.v, nullptr};
  Status status;
  if (config_.placement == Placement::kCentral) {
    // while the RC holds, the law restarts from where the arm is, so that the
    // first commands after it resumes rejoin the reference from there
    if (s.safe) full_.rejoin(s.t_sample, s.q, s.v);
    status = full_.update(in, out_);
    out.command.kind = net::CommandKind::kTorque;
    if (ok(status)) out.command.values = out_.u;
  } else {
    status = h_.update(in, out_);
    out.command.kind = net::CommandKind::kModelTerm;
    if (ok(status)) out.command.values = out_.n_hat;
  }
  if (!ok(status)) ++counters_.law_faults;
  if (ok(status)) {
    out.send = true;
    out.command.seq = next_seq_++;
    out.command.sample_seq = s.seq;
    out.command.t_sample = s.t_sample;
    out.y = out_.y;
  }
  out.status = status;
  return status;
}

}  // namespace splitloop::node
