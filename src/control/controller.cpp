#include "splitloop/control/controller.hpp"

#include <algorithm>
#include <cmath>

#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/algorithms.hpp"

namespace splitloop::control {

// ---------------------------------------------------------------- ModelTerms

dynamics::ModelSpec compensated_model(dynamics::ModelSpec spec, const Vec& sign_smoothing,
                                      double coulomb_fraction) {
  const std::size_t n = spec.joints.size();
  if (sign_smoothing.size() != 0 && static_cast<std::size_t>(sign_smoothing.size()) != n)
    throw Error(expected_found("controller sign_smoothing", cat(n, " values (one per joint)"),
                               cat(sign_smoothing.size())));
  if (!(coulomb_fraction >= 0.0 && coulomb_fraction <= 1.0))
    throw Error(
        expected_found("controller coulomb_fraction", "between 0 and 1", cat(coulomb_fraction)));
  for (std::size_t i = 0; i < n; ++i) {
    dynamics::JointSpec& j = spec.joints[i];
    const double eps = sign_smoothing.size() ? sign_smoothing[static_cast<int>(i)] : 0.0;
    if (!(eps >= 0.0 && std::isfinite(eps)))
      throw Error(expected_found(cat("controller sign_smoothing of joint '", j.name, "'"),
                                 ">= 0 [rad/s or m/s]", cat(eps)));
    j.friction.sign_smoothing = eps;
    j.friction.coulomb *= coulomb_fraction;
    j.friction.stribeck_static *= coulomb_fraction;
  }
  return spec;
}

void ModelTerms::configure(const dynamics::Model& identified, const Vec& sign_smoothing,
                           double coulomb_fraction) {
  dynamics::ModelSpec spec = compensated_model(identified.spec(), sign_smoothing, coulomb_fraction);
  model_ = std::make_unique<dynamics::Model>(std::move(spec));
  data_ = std::make_unique<dynamics::Data>(*model_);
  n_ = Vec::Zero(model_->nv());
}

const Vec& ModelTerms::n_hat(const Vec& q, const Vec& v, bool with_friction) noexcept {
  n_ = dynamics::bias(*model_, *data_, q, v);
  if (with_friction) n_ += dynamics::friction_torque(*model_, *data_, v);
  return n_;
}

const Vec& ModelTerms::friction(const Vec& v) noexcept {
  return dynamics::friction_torque(*model_, *data_, v);
}

const Vec& ModelTerms::gravity(const Vec& q) noexcept {
  return dynamics::gravity(*model_, *data_, q);
}

const Vec& ModelTerms::inertia_times(const Vec& q, const Vec& y) noexcept {
  return dynamics::inertia_product(*model_, *data_, q, y);
}

// ---------------------------------------------------------------- Tracker

namespace {

/// Whether every joint of `t` stays inside [lower, upper] on its way.
bool stays_within(const motion::Trajectory& t, const Vec& lower, const Vec& upper) noexcept {
  for (int i = 0; i < t.size(); ++i) {
    double lo = 0.0, hi = 0.0;
    t.joint(i).position_range(lo, hi);
    if (lo < lower[i] || hi > upper[i]) return false;
  }
  return true;
}

}  // namespace

void Tracker::configure(const ReferenceSpec& ref, const LawSpec& law, int n, double dt,
                        const motion::Limits& rejoin, const motion::Limits& goals) {
  if (ref.base.size() != n)
    throw Error(expected_found("reference", cat(n, " joints (the model's)"), cat(ref.base.size())));
  reference_ = std::make_unique<Reference>(ref);
  law_ = make_law(law);
  law_->configure(n, dt);
  ref_sample_ = {Vec::Zero(n), Vec::Zero(n), Vec::Zero(n), Vec::Zero(n)};
  error_ = {Vec::Zero(n), Vec::Zero(n)};
  started_ = false;
  rejoin_limits_ = rejoin;
  if (rejoin.velocity.size() != 0) {
    for (const Vec* l : {&rejoin.velocity, &rejoin.acceleration, &rejoin.jerk})
      if (l->size() != n || !l->allFinite() || (l->array() <= 0).any())
        throw Error(
            expected_found("the rejoin limits", cat(n, " finite values > 0 each"), "others"));
  }
  goal_limits_ = goals.velocity.size() != 0 ? goals : rejoin;
  if (goals.velocity.size() != 0)
    for (const Vec* l : {&goals.velocity, &goals.acceleration, &goals.jerk})
      if (l->size() != n || !l->allFinite() || (l->array() <= 0).any())
        throw Error(expected_found("the goal limits", cat(n, " finite values > 0 each"), "others"));
  offset_from_ = {Vec::Zero(n), Vec::Zero(n), Vec::Zero(n)};
  offset_to_ = {Vec::Zero(n), Vec::Zero(n)};
  o_q_ = o_v_ = o_a_ = o_j_ = Vec::Zero(n);
  offset_t0_ = offset_until_ = 0;
  commanded_ = false;
  goal_from_ = {Vec::Zero(n), Vec::Zero(n), Vec::Zero(n)};
  goal_to_ = goal_next_ = {Vec::Zero(n), Vec::Zero(n)};
  goal_t0_ = 0;
  streaming_ = stream_seen_ = false;
  stream_arrived_ = stream_sent_ = 0;
  stream_q_ = Vec::Zero(n);
  stream_end_ = {Vec::Zero(n), Vec::Zero(n), Vec::Zero(n)};
  if (!path_) path_ = std::make_unique<motion::TimedPath>();
  path_->reset(n);
  on_path_ = false;
  path_next_ = 0;
  path_start_ = 0;
  now_ = ref_sample_;
}

void Tracker::rejoin(TimeNs t, const Vec& q, const Vec& v) noexcept {
  started_ = false;
  if (commanded_) {
    // the goal stays: the arm, held, goes there from where it is (a path's
    // schedule is lost: it rests at the point it was heading for)
    on_path_ = false;
    goal_from_.q = q;
    goal_from_.v = v;
    goal_from_.a.setZero();
    // (refused, the plan rests where the arm is: it holds there)
    if (v.size() == goal_to_.q.size()) {
      (void)motion::plan(goal_from_, goal_to_, goal_limits_, planned_);
      goal_ = planned_;
      goal_t0_ = t;
    }
    return;
  }
  reference_->sample(t, ref_sample_);
  offset_until_ = t;  // none, unless planned below
  if (rejoin_limits_.velocity.size() != q.size() || v.size() != q.size()) return;
  offset_from_.q = q - ref_sample_.q;
  offset_from_.v = v - ref_sample_.v;
  offset_from_.a = -ref_sample_.a;  // the arm, held, at rest in acceleration
  if (motion::plan(offset_from_, offset_to_, rejoin_limits_, offset_) != motion::Status::kOk)
    return;
  offset_t0_ = t;
  offset_until_ = t + from_seconds(offset_.duration());
}

void Tracker::reference_at(TimeNs t, ReferenceSample& out) noexcept {
  if (commanded_) {
    commanded_reference(t, out);
    return;
  }
  reference_->sample(t, out);
  if (t < offset_until_ && offset_.size() == out.q.size()) {
    offset_.sample(to_seconds(t - offset_t0_), o_q_, o_v_, o_a_, o_j_);
    out.q += o_q_;
    out.v += o_v_;
    out.a += o_a_;
    out.j += o_j_;
  }
}

motion::Status Tracker::plan_move(TimeNs t, const Vec& goal, double min_duration) noexcept {
  have_planned_ = false;
  if (goal.size() != goal_to_.q.size()) return motion::Status::kBadSize;
  reference_at(t, now_);
  goal_from_.q = now_.q;
  goal_from_.v = now_.v;
  goal_from_.a = now_.a;
  goal_next_.q = goal;
  goal_next_.v.setZero();
  const motion::Status s =
      motion::plan(goal_from_, goal_next_, goal_limits_, planned_, min_duration);
  have_planned_ = s == motion::Status::kOk;
  return s;
}

motion::Status Tracker::plan_stop(TimeNs t) noexcept {
  have_planned_ = false;
  reference_at(t, now_);
  goal_from_.q = now_.q;
  goal_from_.v = now_.v;
  goal_from_.a = now_.a;
  const motion::Status s = motion::plan_stop(goal_from_, goal_limits_, planned_);
  if (s != motion::Status::kOk) return s;
  planned_.sample(planned_.duration(), goal_next_.q, o_v_, o_a_, o_j_);  // where it comes to rest
  goal_next_.v.setZero();
  have_planned_ = true;
  return s;
}

void Tracker::take_planned(TimeNs t) noexcept {
  if (!have_planned_) return;
  streaming_ = false;  // a goal or a stop ends a stream (stream() sets it again)
  goal_ = planned_;
  goal_to_.q = goal_next_.q;
  goal_t0_ = t;
  commanded_ = true;
  offset_until_ = 0;
  have_planned_ = false;
  on_path_ = false;  // a goal, a stop or a stream ends a path (follow() sets it again)
}

motion::Status Tracker::move_to(TimeNs t, const Vec& goal, double min_duration) noexcept {
  const motion::Status s = plan_move(t, goal, min_duration);
  if (s == motion::Status::kOk) take_planned(t);
  return s;
}

motion::Status Tracker::stop(TimeNs t) noexcept {
  const motion::Status s = plan_stop(t);
  if (s == motion::Status::kOk) take_planned(t);
  return s;
}

Tracker::StreamResult Tracker::stream(TimeNs t, const Vec& q_sp, TimeNs sent, TimeNs age,
                                      const Vec& lower, const Vec& upper) noexcept {
  const int n = static_cast<int>(goal_to_.q.size());
  if (q_sp.size() != n || lower.size() != n || upper.size() != n || !q_sp.allFinite())
    return StreamResult::kRefused;
  // (also once the stream went quiet: a setpoint that comes later than that
  // is no newer for it)
  if (stream_seen_ && sent <= stream_sent_) return StreamResult::kOld;
  // the setpoint's velocity, from the last one's by the commander's clock
  goal_next_.q = q_sp;
  goal_next_.v.setZero();
  const double dt = to_seconds(sent - stream_sent_);
  if (streaming_ && dt > 0.0 && dt <= 0.1)
    for (int i = 0; i < n; ++i) {
      const double cap = 0.99 * goal_limits_.velocity[i];
      goal_next_.v[i] = std::clamp((q_sp[i] - stream_q_[i]) / dt, -cap, cap);
    }
  // kept only if, moving on at it for the timeout, the arm could still stop in range
  stream_end_.q = q_sp + goal_next_.v * to_seconds(stream_timeout_);
  stream_end_.v = goal_next_.v;
  stream_end_.a.setZero();
  const bool keep = motion::plan_stop(stream_end_, goal_limits_, planned_) == motion::Status::kOk &&
                    stays_within(planned_, lower, upper);
  if (!keep) goal_next_.v.setZero();
  // where the setpoint has moved on to by now (its age at its velocity,
  // within the range: never aimed beyond a limit)
  const double ahead = to_seconds(std::clamp<TimeNs>(age, 0, stream_timeout_));
  for (int i = 0; i < n; ++i)
    goal_next_.q[i] = std::clamp(q_sp[i] + goal_next_.v[i] * ahead, lower[i], upper[i]);
  reference_at(t, now_);
  goal_from_ = {now_.q, now_.v, now_.a};
  // at rest at the setpoint if moving on at its velocity would pass a limit on the way
  for (int attempt = 0; attempt < 2; ++attempt) {
    // each joint on its own (a stream's joints must not wait for the
    // slowest), meeting the setpoint as it moves on at its velocity
    if (motion::plan_intercept(goal_from_, goal_next_, goal_limits_, planned_) !=
        motion::Status::kOk)
      return StreamResult::kRefused;
    if (stays_within(planned_, lower, upper)) {
      have_planned_ = true;
      take_planned(t);
      streaming_ = stream_seen_ = true;
      stream_arrived_ = t;
      stream_sent_ = sent;
      stream_q_ = q_sp;
      return StreamResult::kFollowed;
    }
    if (goal_next_.v.isZero()) break;
    goal_next_.v.setZero();
  }
  return StreamResult::kPassesLimits;
}

Tracker::PathResult Tracker::follow(TimeNs t, const motion::TimedPath& path, TimeNs start,
                                    const Vec& lower, const Vec& upper) noexcept {
  const int n = static_cast<int>(goal_to_.q.size());
  if (path.joints() != n || path.size() == 0 || lower.size() != n || upper.size() != n)
    return PathResult::kRefused;
  const auto due = [&](int k) { return start + from_seconds(path.point(k).t); };
  int k = 0;
  while (k + 1 < path.size() && due(k) <= t) ++k;
  reference_at(t, now_);
  goal_from_ = {now_.q, now_.v, now_.a};
  path.target(k, goal_next_);
  if (k + 1 == path.size()) goal_next_.v.setZero();
  const double left = std::max(0.0, to_seconds(due(k) - t));
  if (motion::plan(goal_from_, goal_next_, goal_limits_, planned_, left) != motion::Status::kOk)
    return PathResult::kRefused;
  if (!stays_within(planned_, lower, upper)) return PathResult::kPassesLimits;
  have_planned_ = true;
  take_planned(t);
  path_->assign(path);
  path_start_ = start;
  path_next_ = k + 1;
  on_path_ = true;
  return PathResult::kFollowed;
}

void Tracker::advance_path(TimeNs t) noexcept {
  // (a stall may have passed several points: each is planned in turn, from
  // where the one before ends, so that the schedule stays the path's)
  while (on_path_) {
    const TimeNs end = goal_t0_ + from_seconds(goal_.duration());
    if (t < end) return;
    if (path_next_ >= path_->size()) {
      on_path_ = false;  // at rest at the last point
      return;
    }
    path_->target(path_next_ - 1, goal_next_);
    goal_from_.q = goal_next_.q;
    goal_from_.v = goal_next_.v;
    goal_from_.a.setZero();
    path_->target(path_next_, goal_next_);
    if (path_next_ + 1 == path_->size()) goal_next_.v.setZero();
    const double left =
        std::max(0.0, to_seconds(path_start_ + from_seconds(path_->point(path_next_).t) - end));
    if (motion::plan(goal_from_, goal_next_, goal_limits_, planned_, left) != motion::Status::kOk) {
      // (checked before it was taken: not expected) the reference comes to rest
      if (plan_stop(t) == motion::Status::kOk) take_planned(t);
      on_path_ = false;
      return;
    }
    goal_ = planned_;
    goal_to_.q = goal_next_.q;
    goal_t0_ = end;
    ++path_next_;
  }
}

double Tracker::goal_remaining(TimeNs t) const noexcept {
  if (!commanded_) return 0.0;
  double left = goal_.duration() - to_seconds(t - goal_t0_);
  if (on_path_)  // to the last point's time, at least
    left = std::max(left, to_seconds(path_start_ - t) + path_->point(path_->size() - 1).t);
  return std::max(0.0, left);
}

Status Tracker::update(TimeNs t, const Vec& q, const Vec& v, Vec& y) noexcept {
  // a stream that went quiet: its reference comes to rest, as fast as the limits allow
  if (streaming_ && t - stream_arrived_ > stream_timeout_) {
    if (plan_stop(t) == motion::Status::kOk) take_planned(t);
    streaming_ = false;
  }
  if (on_path_) advance_path(t);
  reference_at(t, ref_sample_);
  error_.x1 = ref_sample_.q - q;
  error_.x2 = ref_sample_.v - v;
  if (!started_) {
    law_->reset(error_, ref_sample_);
    started_ = true;
  }
  return law_->update(error_, ref_sample_, y);
}

namespace {

void check_common(const ControllerConfig& c) {
  if (c.identified == nullptr) throw Error("controller: no identified model given");
  if (!(c.dt > 0.0)) throw Error(expected_found("controller dt", "> 0 [s]", cat(c.dt)));
}

// friction_velocity: reference. The reference's velocity while it moves;
// where it rests (q_d' = 0 exactly: a goal reached, a step's hold) the
// velocity the law asks for, its sliding variable s = x2 + beta x1 = beta
// (q_d - q) - q' there: the compensation then pushes the joint toward the
// reference, never away, and fades as it arrives (the estimate's sign at
// rest is noise, and following it crept a SCARA 2 rad in 38 s; waiting for
// the law to wind up the breakaway torque instead overshot a light wrist
// past its velocity limit). A law without s (PD): the estimate.
Vec friction_velocity(const Vec& v_ref, const Vec& v, const Vec& s) noexcept {
  Vec out = v_ref;
  const bool has_s = s.size() == v.size() && s.cwiseAbs().maxCoeff() > 0.0;
  for (int i = 0; i < out.size(); ++i)
    if (v_ref[i] == 0.0) out[i] = has_s ? s[i] : v[i];
  return out;
}

bool inputs_ok(const ControllerInput& in, int n) noexcept {
  return in.q.size() == n && in.v.size() == n && all_finite(in.q) && all_finite(in.v);
}

}  // namespace

// ---------------------------------------------------------------- full controller

void InverseDynamicsController::configure(const ControllerConfig& config) {
  check_common(config);
  terms_.configure(*config.identified, config.sign_smoothing, config.coulomb_fraction);
  const int n = terms_.nv();
  tracker_.configure(config.reference, config.law, n, config.dt, config.rejoin, config.goals);
  tracker_.set_stream_timeout(config.stream_timeout);
  friction_on_reference_ = config.friction_velocity == FrictionVelocity::kReference;
  y_ = Vec::Zero(n);
  u_ = Vec::Zero(n);
}

Status InverseDynamicsController::update(const ControllerInput& in,
                                         ControllerOutput& out) noexcept {
  const int n = terms_.nv();
  if (!inputs_ok(in, n)) return Status::kInvalid;
  const Status s = tracker_.update(in.t, in.q, in.v, y_);
  if (s != Status::kOk) return s;
  u_ = terms_.inertia_times(in.q, y_);
  u_ += terms_.n_hat(in.q, in.v, !friction_on_reference_);
  if (friction_on_reference_)
    u_ +=
        terms_.friction(friction_velocity(tracker_.reference().v, in.v, tracker_.law().sliding()));
  if (!all_finite(u_)) return Status::kNotFinite;
  out.u = u_;
  out.y = y_;
  return Status::kOk;
}

// ---------------------------------------------------------------- H block

void HBlock::configure(const ControllerConfig& config) {
  check_common(config);
  terms_.configure(*config.identified, config.sign_smoothing, config.coulomb_fraction);
  friction_ = !config.friction_on_rc;
  if (friction_ && config.friction_velocity == FrictionVelocity::kReference)
    throw Error(
        "controller: friction on the reference velocity needs the friction computed on the RC "
        "in split (friction_on_rc): the MC's H block has no reference");
}

Status HBlock::update(const ControllerInput& in, ControllerOutput& out) noexcept {
  if (!inputs_ok(in, terms_.nv())) return Status::kInvalid;
  const Vec& n = terms_.n_hat(in.q, in.v, friction_);
  if (!all_finite(n)) return Status::kNotFinite;
  out.n_hat = n;
  return Status::kOk;
}

// ---------------------------------------------------------------- LW block

void LwBlock::configure(const ControllerConfig& config) {
  check_common(config);
  terms_.configure(*config.identified, config.sign_smoothing, config.coulomb_fraction);
  const int n = terms_.nv();
  tracker_.configure(config.reference, config.law, n, config.dt, config.rejoin, config.goals);
  tracker_.set_stream_timeout(config.stream_timeout);
  friction_on_rc_ = config.friction_on_rc;
  friction_on_reference_ = config.friction_velocity == FrictionVelocity::kReference;
  y_ = Vec::Zero(n);
  u_ = Vec::Zero(n);
}

Status LwBlock::update(const ControllerInput& in, ControllerOutput& out) noexcept {
  const int n = terms_.nv();
  if (!inputs_ok(in, n)) return Status::kInvalid;
  const Status s = tracker_.update(in.t, in.q, in.v, y_);
  if (s != Status::kOk) return s;
  u_ = terms_.inertia_times(in.q, y_);  // tau' = B^(q) y
  const bool have_remote = in.remote_n != nullptr && in.remote_n->size() == n;
  if (have_remote) {
    u_ += *in.remote_n;
    if (friction_on_rc_)
      u_ += terms_.friction(friction_on_reference_ ? friction_velocity(tracker_.reference().v, in.v,
                                                                       tracker_.law().sliding())
                                                   : in.v);
  } else {
    u_ += terms_.gravity(in.q);  // nothing from the MC yet: hold against gravity
  }
  if (!all_finite(u_)) return Status::kNotFinite;
  out.u = u_;
  out.y = y_;
  return have_remote ? Status::kOk : Status::kNoData;
}

}  // namespace splitloop::control
