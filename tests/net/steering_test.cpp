// One port shared by several sockets (SO_REUSEPORT), each datagram steered
// by the kernel to socket (robot id % shards) by the program
// UdpSocket::steer_by_robot_id attaches: real sockets, every robot id from
// the wire's header offset, and what goes to socket 0 when a datagram is too
// short to name a robot.

#include <array>

#include "splitloop/core/error.hpp"
#include "splitloop/net/udp.hpp"
#include "splitloop/net/wire.hpp"
#include "support/test_support.hpp"

namespace splitloop::net {
namespace {

TEST(Steering, EachRobotIdToItsShardShortDatagramsToTheFirst) {
  constexpr std::uint32_t kShards = 3;
  std::vector<UdpSocket> shards;
  shards.push_back(UdpSocket::bind("127.0.0.1:0", true));
  const std::string at = shards[0].local().text();
  for (std::uint32_t k = 1; k < kShards; ++k) shards.push_back(UdpSocket::bind(at, true));
  shards[0].steer_by_robot_id(kShards);
  UdpSocket sender = UdpSocket::bind("127.0.0.1:0");
  const Endpoint to = shards[0].local();
  // robot ids whose bytes all matter: little-endian u32 at offset 8
  const std::vector<std::uint32_t> ids = {
      0, 1, 2, 3, 4, 5, 255, 256, 257, 65536, 65537, 16777216, 16777217, 0xFFFFFFFFu, 0x01020304u};
  for (std::uint32_t id : ids) {
    Header h;
    h.robot_id = id;
    h.joints = 3;
    h.session = 1;
    h.seq = 1;
    std::array<std::uint8_t, kMaxDatagram> buf{};
    const std::size_t n = encode_sample(h, Sample{1, 1, Vec3(0, 0, 0), Vec3(0, 0, 0)}, {}, buf);
    ASSERT_GT(n, 12u);
    ASSERT_TRUE(sender.send_to({buf.data(), n}, to));
  }
  const std::array<std::uint8_t, 5> runt{1, 2, 3, 4, 5};
  ASSERT_TRUE(sender.send_to(runt, to));

  std::vector<std::vector<std::uint32_t>> got(kShards);
  int runts_at_0 = 0;
  std::array<std::uint8_t, kMaxDatagram + 1> in{};
  Endpoint from;
  for (int spin = 0; spin < 1000; ++spin)
    for (std::uint32_t k = 0; k < kShards; ++k)
      for (long n; (n = shards[k].receive(in, from)) > 0;) {
        if (n < 12) {
          runts_at_0 += k == 0;
          continue;
        }
        Header h;
        ASSERT_EQ(decode_header({in.data(), static_cast<std::size_t>(n)}, h), WireError::kNone);
        got[k].push_back(h.robot_id);
      }
  std::size_t total = 0;
  for (std::uint32_t k = 0; k < kShards; ++k) {
    total += got[k].size();
    for (std::uint32_t id : got[k]) EXPECT_EQ(id % kShards, k) << "robot " << id;
  }
  EXPECT_EQ(total, ids.size());
  EXPECT_EQ(runts_at_0, 1);
}

TEST(Steering, AShardCountOfZeroIsRefused) {
  UdpSocket s = UdpSocket::bind("127.0.0.1:0", true);
  EXPECT_THAT(test::error_of([&] { s.steer_by_robot_id(0); }),
              ::testing::HasSubstr("at least 1 shard"));
}

}  // namespace
}  // namespace splitloop::net
