#include "splitloop/node/nodes.hpp"

#include "splitloop/core/error.hpp"

namespace splitloop::node {

std::string to_string(Placement p) {
  switch (p) {
    case Placement::kLocal: return "local";
    case Placement::kCentral: return "central";
    case Placement::kSplit: return "split";
  }
  return "?";
}

Placement parse_placement(const std::string& s) {
  if (s == "local") return Placement::kLocal;
  if (s == "central") return Placement::kCentral;
  if (s == "split") return Placement::kSplit;
  throw Error(expected_found("placement", "local, central or split", cat("'", s, "'")));
}

// ---------------------------------------------------------------- RC

RcNode::RcNode(const RcNodeConfig& config)
    : config_(config),
      estimator_(config.estimator, config.control.identified ? config.control.identified->nv() : 0,
                 config.control.dt) {
  if (config_.control.identified == nullptr) throw Error("RC node: no identified model given");
  const int n = config_.control.identified->nv();
  switch (config_.placement) {
    case Placement::kLocal: full_.configure(config_.control); break;
    case Placement::kSplit: lw_.configure(config_.control); break;
    case Placement::kCentral:
      hold_.configure(*config_.control.identified, config_.control.sign_smoothing);
      break;
  }
  out_ = {Vec::Zero(n), Vec::Zero(n), Vec::Zero(n)};
  u_ = Vec::Zero(n);
}

const control::Tracker* RcNode::tracker() const noexcept {
  switch (config_.placement) {
    case Placement::kLocal: return &full_.tracker();
    case Placement::kSplit: return &lw_.tracker();
    case Placement::kCentral: return nullptr;
  }
  return nullptr;
}

void RcNode::receive(const net::Command& c) noexcept {
  const auto expected = config_.placement == Placement::kCentral ? net::CommandKind::kTorque
                                                                 : net::CommandKind::kModelTerm;
  if (config_.placement == Placement::kLocal || c.kind != expected) return;
  inbox_.offer(c);
}

bool RcNode::model_term_error(Vec& d) noexcept {
  if (config_.placement != Placement::kSplit || !inbox_.has() || last_q_.size() == 0) return false;
  const Vec& fresh = lw_.terms().n_hat(last_q_, estimator_.velocity(), !config_.control.friction_on_rc);
  d = inbox_.get().values - fresh;
  return true;
}

Status RcNode::tick(const plant::JointMeasurement& m, RcTick& out) noexcept {
  const Vec& v = estimator_.update(m.q);
  last_q_ = m.q;
  const bool networked = config_.placement != Placement::kLocal;
  out.send = networked;
  if (networked) {
    out.sample.seq = next_seq_++;
    out.sample.t_sample = m.t;
    out.sample.q = m.q;
    out.sample.v = v;
  }
  control::ControllerInput in{m.t, &m.q, &v, nullptr};
  Status status = Status::kOk;
  out.command_age = -1;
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
  out.u = u_;
  out.y = out_.y;
  out.status = status;
  return status;
}

// ---------------------------------------------------------------- MC

McNode::McNode(const McNodeConfig& config) : config_(config) {
  if (config_.control.identified == nullptr) throw Error("MC node: no identified model given");
  const int n = config_.control.identified->nv();
  switch (config_.placement) {
    case Placement::kCentral: full_.configure(config_.control); break;
    case Placement::kSplit: h_.configure(config_.control); break;
    case Placement::kLocal:
      throw Error(expected_found("MC node placement", "central or split", "local (no MC)"));
  }
  out_ = {Vec::Zero(n), Vec::Zero(n), Vec::Zero(n)};
}

const control::Tracker* McNode::tracker() const noexcept {
  return config_.placement == Placement::kCentral ? &full_.tracker() : nullptr;
}

void McNode::receive(const net::Sample& s) noexcept { inbox_.offer(s); }

Status McNode::tick(TimeNs /*now*/, McTick& out) noexcept {
  out.send = false;
  if (!inbox_.has()) {
    out.status = Status::kNoData;
    return out.status;
  }
  const net::Sample& s = inbox_.get();
  // The error is evaluated at the sample's own time: q_d(t_sample) - q(t_sample).
  const control::ControllerInput in{s.t_sample, &s.q, &s.v, nullptr};
  Status status;
  if (config_.placement == Placement::kCentral) {
    status = full_.update(in, out_);
    out.command.kind = net::CommandKind::kTorque;
    if (ok(status)) out.command.values = out_.u;
  } else {
    status = h_.update(in, out_);
    out.command.kind = net::CommandKind::kModelTerm;
    if (ok(status)) out.command.values = out_.n_hat;
  }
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
