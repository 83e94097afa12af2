// The generic codec: any message as one value (net::Payload, a variant),
// one type's codec of wire.cpp behind each case. tests/net/
// message_types_test.cpp drives every row of kMessageTypes through it.

#include <optional>
#include <variant>

#include "splitloop/net/wire.hpp"

namespace splitloop::net {

std::optional<Payload> blank_payload(MsgType type, int n) {
  const Vec zero = Vec::Zero(n);
  switch (type) {
    case MsgType::kHello: {
      Hello hello;  // a placement the decoder takes (0 is no placement)
      hello.placement = static_cast<std::uint8_t>(Placement8::kSplit);
      return hello;
    }
    case MsgType::kWelcome:
      return Welcome{};
    case MsgType::kReject:
      return Reject{};
    case MsgType::kSample: {
      Sample s;
      s.q = s.v = zero;
      return s;
    }
    case MsgType::kModelTerm:
    case MsgType::kTorque: {
      Command c;
      c.kind = type == MsgType::kTorque ? CommandKind::kTorque : CommandKind::kModelTerm;
      c.values = zero;
      return c;
    }
    case MsgType::kCookie:
      return Cookie{};
    case MsgType::kGoal: {
      Goal g;
      g.q = zero;
      return g;
    }
    case MsgType::kGoalStatus: {
      GoalStatus g;
      g.q = g.q_ref = zero;
      return g;
    }
  }
  return std::nullopt;
}

std::size_t encode_payload(const Header& h, const Payload& p, const MacKey& key,
                           std::span<std::uint8_t> out) noexcept {
  switch (h.type) {
    case MsgType::kHello:
      return std::holds_alternative<Hello>(p) ? encode_hello(h, std::get<Hello>(p), key, out) : 0;
    case MsgType::kWelcome:
      return std::holds_alternative<Welcome>(p) ? encode_welcome(h, std::get<Welcome>(p), key, out)
                                                : 0;
    case MsgType::kReject:
      return std::holds_alternative<Reject>(p) ? encode_reject(h, std::get<Reject>(p), key, out)
                                               : 0;
    case MsgType::kSample:
      return std::holds_alternative<Sample>(p) ? encode_sample(h, std::get<Sample>(p), key, out)
                                               : 0;
    case MsgType::kModelTerm:
    case MsgType::kTorque:
      return std::holds_alternative<Command>(p) ? encode_command(h, std::get<Command>(p), key, out)
                                                : 0;
    case MsgType::kCookie:
      return std::holds_alternative<Cookie>(p) ? encode_cookie(h, std::get<Cookie>(p), key, out)
                                               : 0;
    case MsgType::kGoal:
      return std::holds_alternative<Goal>(p) ? encode_goal(h, std::get<Goal>(p), key, out) : 0;
    case MsgType::kGoalStatus:
      return std::holds_alternative<GoalStatus>(p)
                 ? encode_goal_status(h, std::get<GoalStatus>(p), key, out)
                 : 0;
  }
  return 0;
}

WireError decode_payload(std::span<const std::uint8_t> in, const Header& h, Payload& p) noexcept {
  switch (h.type) {
    case MsgType::kHello:
      return decode_hello(in, p.emplace<Hello>());
    case MsgType::kWelcome:
      return decode_welcome(in, p.emplace<Welcome>());
    case MsgType::kReject:
      return decode_reject(in, p.emplace<Reject>());
    case MsgType::kSample:
      return decode_sample(in, h, p.emplace<Sample>());
    case MsgType::kModelTerm:
    case MsgType::kTorque:
      return decode_command(in, h, p.emplace<Command>());
    case MsgType::kCookie:
      return decode_cookie(in, p.emplace<Cookie>());
    case MsgType::kGoal:
      return decode_goal(in, h, p.emplace<Goal>());
    case MsgType::kGoalStatus:
      return decode_goal_status(in, h, p.emplace<GoalStatus>());
  }
  return WireError::kBadType;
}

}  // namespace splitloop::net
