// The wire protocol's rules on the RC's side (docs/wire-protocol.md): a real
// `splitloop rc` against an MC written by hand from the codec alone (HandMc):
// a placement's wrong message type refused and counted, only a REJECT of its
// own HELLO about itself believed, both sides of a real refusal named, and an
// RC with another key told why it cannot connect.

#include "process/peer.hpp"
#include "process/real_mc.hpp"
#include "process/realtime_support.hpp"
#include "splitloop/link/rc_link.hpp"

namespace splitloop {
namespace {

using test::kBin;
using test::RealMc;
using ::testing::HasSubstr;

class RcProtocol : public ::testing::Test {
 protected:
  void SetUp() override { net::crypto_init(); }
};

/// A fake MC for a real `splitloop rc`: answers its handshake by hand.
struct HandMc {
  test::Peer peer;
  net::MacKey psk;
  net::Nonce rc_nonce{}, mc_nonce{};
  std::uint64_t session = 0x1234;
  net::MacKey session_key;
  std::uint64_t seq = 0;
  net::Endpoint rc;

  /// Waits for the RC's HELLO; returns it.
  std::optional<test::Datagram> hello(int ms = 3000) {
    auto d = peer.receive(net::MsgType::kHello, ms);
    if (d) {
      net::Hello h;
      net::decode_hello(d->span(), h);
      rc_nonce = h.nonce;
      rc = d->from;
      peer.to = d->from;
    }
    return d;
  }
  void cookie(const test::Datagram& hello) {
    std::array<std::uint8_t, net::kMaxDatagram> b{};
    net::CookieBytes cookie{};
    cookie[0] = 42;
    peer.send({b.data(),
               net::encode_cookie(test::header(net::MsgType::kCookie, 3, 1, 0, hello.header.seq),
                                  {rc_nonce, cookie}, net::hello_key(psk, 1), b)});
  }
  void welcome(const test::Datagram& hello) {
    std::array<std::uint8_t, net::kMaxDatagram> b{};
    net::random_bytes(mc_nonce);
    session_key = net::session_key(psk, 1, rc_nonce, mc_nonce, session);
    peer.send({b.data(), net::encode_welcome(
                             test::header(net::MsgType::kWelcome, 3, 1, session, hello.header.seq),
                             {rc_nonce, mc_nonce}, session_key, b)});
  }
  bool handshake() {
    const auto h1 = hello();
    if (!h1) return false;
    cookie(*h1);
    const auto h2 = hello();
    if (!h2) return false;
    welcome(*h2);
    return true;
  }
  void command(net::MsgType type, const net::Command& c) {
    std::array<std::uint8_t, net::kMaxDatagram> b{};
    net::Command cc = c;
    cc.kind =
        type == net::MsgType::kTorque ? net::CommandKind::kTorque : net::CommandKind::kModelTerm;
    peer.send({b.data(),
               net::encode_command(test::header(type, 3, 1, session, ++seq), cc, session_key, b)});
  }
  std::vector<std::uint8_t> reject(net::RejectReason why, std::uint32_t expected,
                                   std::uint32_t found, const net::Nonce& nonce) {
    std::array<std::uint8_t, net::kMaxDatagram> b{};
    const std::size_t n =
        net::encode_reject(test::header(net::MsgType::kReject, 3, 1, 0, 1),
                           {why, expected, found, nonce}, net::hello_key(psk, 1), b);
    return test::bytes_of({b.data(), n});
  }
};

/// `splitloop rc` for robot 1 of the split sinusoid against `port`.
std::unique_ptr<test::Child> real_rc(test::Scratch& s, int port, const std::string& set) {
  s.write("rc.yaml", test::rc_yaml(s, port, 0, test::scenario_file("split_sin_30ms.yaml"), set));
  return std::make_unique<test::Child>(
      std::vector<std::string>{kBin, "rc", "--config", s.path("rc.yaml")}, s.path("rc.log"));
}

// The defect: a split RC applied a TORQUE (central's message) as its command.
TEST_F(RcProtocol, ARcRefusesTheOtherPlacementsCommand) {
  test::Scratch s("proto_type");
  HandMc mc;
  mc.psk = net::load_key_file(s.key());
  const std::string port = mc.peer.sock.local().text();
  auto rc = real_rc(s, std::stoi(port.substr(port.rfind(':') + 1)),
                    "duration_s=1;settling_s=0.5;network.t_max_ms=0");
  ASSERT_TRUE(mc.handshake());
  int torques = 0, terms = 0;
  while (auto d = mc.peer.receive(net::MsgType::kSample, 1500)) {
    net::Sample smp;
    net::decode_sample(d->span(), d->header, smp);
    net::Command c{net::CommandKind::kModelTerm, 0, smp.seq, smp.t_sample, Vec3(1e4, 1e4, 1e4)};
    if (smp.seq % 2) {
      mc.command(net::MsgType::kTorque, c);  // 10 kN m: applied, it would throw the arm
      ++torques;
    } else {
      c.values = Vec3::Zero();
      mc.command(net::MsgType::kModelTerm, c);
      ++terms;
    }
  }
  rc->wait();
  const auto j = test::read_json(s.path("rc/summary.json"));
  ASSERT_TRUE(j.contains("received")) << test::read_text(s.path("rc.log"));
  // (the last one or two may arrive after the run ended: "late")
  const int late = j["received"]["late"];
  EXPECT_GT(torques, 300);
  EXPECT_GE(j["received"]["wrong_type"].get<int>(), torques - late);
  EXPECT_GE(j["received"]["accepted"].get<int>(), terms - late);
  EXPECT_LE(j["received"]["accepted"].get<int>(), terms);
  // 10 kN m added to any period would have hit the torque clamp
  EXPECT_EQ(j["metrics"]["safety"]["clamped_ticks"], 0);
}

// The defect: any REJECT ever sent for a robot stopped every later RC, and
// the RC did not check that what it was told was about itself.
TEST_F(RcProtocol, ARcBelievesOnlyARejectOfItsOwnHelloAboutItself) {
  test::Scratch s("proto_reject");
  HandMc mc;
  mc.psk = net::load_key_file(s.key());
  const std::string port = mc.peer.sock.local().text();
  auto rc = real_rc(s, std::stoi(port.substr(port.rfind(':') + 1)), "duration_s=1;settling_s=0.5");
  const auto h = mc.hello();
  ASSERT_TRUE(h);
  net::Nonce old{};
  old[0] = 1;  // a REJECT captured from another HELLO
  mc.peer.send(mc.reject(net::RejectReason::kPlacement, 1, 2, old));
  // one for this HELLO, but naming a placement this RC does not have (it is split: 2)
  mc.peer.send(mc.reject(net::RejectReason::kPlacement, 2, 1, mc.rc_nonce));
  // unauthenticated claims are reported, never obeyed
  std::array<std::uint8_t, net::kMaxDatagram> b{};
  mc.peer.send({b.data(), net::encode_reject(
                              test::header(net::MsgType::kReject, 3, 1, 0, 1),
                              {net::RejectReason::kUnauthenticated, 1, 1, mc.rc_nonce}, {}, b)});
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_TRUE(mc.handshake()) << "the RC stopped on a REJECT it should not have believed";
  EXPECT_EQ(rc->wait(), 0);  // nobody answers its samples: it goes safe, but it runs
  const auto j = test::read_json(s.path("rc/summary.json"));
  ASSERT_TRUE(j.contains("received")) << test::read_text(s.path("rc.log"));
  EXPECT_FALSE(j.contains("failure") &&
               std::string(j["failure"]).find("refused") != std::string::npos)
      << j["failure"];
  EXPECT_EQ(j["received"]["wrong_session"], 2);
  EXPECT_EQ(j["received"]["refused"]["unauthenticated"], 1);
  EXPECT_EQ(j["sessions"], 1);
}

TEST_F(RcProtocol, ARcNamesBothSidesOfARealRefusal) {
  test::Scratch s("proto_refusal");
  RealMc mc(s, "placement=central");
  auto rc = real_rc(s, mc.port, "duration_s=1;settling_s=0.5");
  EXPECT_EQ(rc->wait(), 1);
  EXPECT_THAT(test::read_text(s.path("rc.log")),
              HasSubstr("the MC refused robot 1: its placement is central (1), this RC's is "
                        "split (2)"));
  mc.stop();
}

TEST_F(RcProtocol, ARcWithAnotherKeyIsToldWhyItCannotConnect) {
  test::Scratch s("proto_key");
  RealMc mc(s, "");
  const std::string other = s.path("other.key");
  net::write_key_file(other);
  s.write("rc.yaml", test::rc_yaml(s, mc.port, 0, test::scenario_file("split_sin_30ms.yaml"),
                                   "duration_s=1;settling_s=0.5", 1, "handshake_timeout_s: 0.5\n"));
  std::string yaml = test::read_text(s.path("rc.yaml"));
  yaml.replace(yaml.find(s.key()), s.key().size(), other);
  s.write("rc.yaml", yaml);
  const auto r = test::run(kBin + " rc --config " + s.path("rc.yaml"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.out, HasSubstr("no WELCOME from the MC"));
  EXPECT_THAT(r.out, HasSubstr("its key for this robot is not this RC's key"));
  mc.stop();
}

}  // namespace
}  // namespace splitloop
