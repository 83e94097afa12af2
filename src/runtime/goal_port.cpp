#include "splitloop/runtime/goal_port.hpp"

#include "splitloop/core/error.hpp"

namespace splitloop::runtime {

namespace {

net::UdpSocket bind_port(const CommandPortConfig& c) {
  if (!c.key.present)
    throw Error(expected_found("the command port's key", "a commander key file", "none"));
  if (c.freshness <= 0)
    throw Error(expected_found("the command port's freshness", "> 0", cat(c.freshness, " ns")));
  return net::UdpSocket::bind(c.listen);
}

}  // namespace

GoalPort::GoalPort(const CommandPortConfig& config)
    : socket_(bind_port(config)), server_(config.key, config.freshness, rt::realtime_now()) {
  goal_.q = Vec::Zero(kMaxJoints);
  status_.q = status_.q_ref = Vec::Zero(kMaxJoints);
}

}  // namespace splitloop::runtime
