// The answer budget per (source, robot) of the MC's admission
// (net::SourceLimiter): every source its own budget under its exact key,
// whatever others send, from however many addresses; bounded memory; a
// source pushed out comes back with a full budget; no allocation.

#include <gtest/gtest.h>

#include <random>

#include "splitloop/core/error.hpp"
#include "splitloop/net/admission.hpp"
#include "support/alloc_counter.hpp"

namespace splitloop::net {
namespace {

Endpoint v4(std::uint32_t address, std::uint16_t port) {
  return resolve(std::to_string(address >> 24) + "." + std::to_string((address >> 16) & 255) + "." +
                 std::to_string((address >> 8) & 255) + "." + std::to_string(address & 255) + ":" +
                 std::to_string(port));
}

TEST(SourceLimiter, ABurstThenTheRatePerSourceAndRobot) {
  SourceLimiter l(20.0, 20.0);
  const Endpoint a = v4(0x0a000001, 4000);
  TimeNs now = kNsPerS;
  int allowed = 0;
  for (int k = 0; k < 100; ++k) allowed += l.allow(a, 7, now);
  EXPECT_EQ(allowed, 20);                              // the burst
  EXPECT_TRUE(l.allow(a, 8, now));                     // another robot: its own budget
  EXPECT_TRUE(l.allow(v4(0x0a000001, 4001), 7, now));  // another port: another source
  now += kNsPerS / 2;                                  // half a second: 10 more
  allowed = 0;
  for (int k = 0; k < 100; ++k) allowed += l.allow(a, 7, now);
  EXPECT_EQ(allowed, 10);
}

TEST(SourceLimiter, AFloodFromTenThousandSourcesLeavesEveryOtherSourceItsBudget) {
  // the attack of the report: forged HELLOs for robot 1 from many source ports
  // and addresses at 100/s each, while 300 other addresses ask once each
  SourceLimiter l(20.0, 20.0);
  std::mt19937 rng(1);
  const int attackers = 10000;
  TimeNs now = kNsPerS;
  int answered = 0;
  for (int round = 0; round < 20; ++round) {  // 0.2 s of flood, 2 * 10^5 datagrams
    for (int a = 0; a < attackers; ++a)
      (void)l.allow(v4(0xc0a80000u + static_cast<std::uint32_t>(a / 60),
                       static_cast<std::uint16_t>(1024 + a % 60)),
                    1, now + a * 1000);
    now += 10 * kNsPerMs;
    for (int k = 0; k < 15; ++k) {  // 300 legitimate addresses over the flood
      const Endpoint legit = v4(0x0a100000u + static_cast<std::uint32_t>(round * 15 + k), 47000);
      answered += l.allow(legit, 1, now);
    }
  }
  EXPECT_EQ(answered, 300);  // every one: nothing the flood did is theirs
}

TEST(SourceLimiter, MoreSourcesThanItRemembersStillNeverStarveOne) {
  // 10^5 spoofed sources cycle through a table of 16384: legitimate ones get
  // pushed out, and come back with a full budget
  SourceLimiter l(20.0, 20.0);
  TimeNs now = kNsPerS;
  const Endpoint legit = v4(0x0a200001, 47000);
  int answered = 0;
  for (int k = 0; k < 300000; ++k) {
    (void)l.allow(v4(0x64000000u + static_cast<std::uint32_t>(k), 9), 1, now);
    if (k % 10000 == 0) answered += l.allow(legit, 1, now);  // 10/s, within its rate
    now += 10000;                                            // the flood: 10^5/s
  }
  EXPECT_EQ(answered, 30);
  EXPECT_GT(l.evictions(), 0u);
  // a source that asks too often is refused in between, pushed out or not
  int refused = 0;
  for (int k = 0; k < 50; ++k) refused += !l.allow(legit, 1, now);
  EXPECT_GE(refused, 50 - 20);
}

TEST(SourceLimiter, IPv6SourcesAreTheirOwnToo) {
  SourceLimiter l(1.0, 1.0);
  const Endpoint a = resolve("[2001:db8::1]:5000"), b = resolve("[2001:db8::2]:5000");
  EXPECT_TRUE(l.allow(a, 1, kNsPerS));
  EXPECT_FALSE(l.allow(a, 1, kNsPerS));
  EXPECT_TRUE(l.allow(b, 1, kNsPerS));
  EXPECT_TRUE(l.allow(v4(0x7f000001, 5000), 1, kNsPerS));
}

TEST(SourceLimiter, AllowAllocatesNothing) {
  SourceLimiter l(20.0, 20.0);
  std::vector<Endpoint> sources;
  for (int k = 0; k < 20000; ++k)
    sources.push_back(v4(0x0b000000u + static_cast<std::uint32_t>(k), 1));
  test::AllocCounter counter;
  TimeNs now = kNsPerS;
  for (const Endpoint& e : sources) (void)l.allow(e, 1, now += 1000);
  EXPECT_EQ(counter.count(), 0u);
}

}  // namespace
// Addresses in configuration files: digits and dots are an IPv4 address or
// an error (never a name to look up, which can wait on a name server for
// seconds); numeric-only mode refuses every name; both say what they expected.
TEST(Resolve, DottedNumbersAreAnAddressOrAnErrorAndNumericModeLooksNothingUp) {
  EXPECT_NO_THROW((void)resolve("127.0.0.1:47000"));
  EXPECT_NO_THROW((void)resolve("[::1]:47000", false));
  EXPECT_NO_THROW((void)resolve("10.1.2.3:0", false));
  for (const char* bad : {"2.2.070.1:47000", "1.2.3:5", "256.1.1.1:1", "1..2.3:4", "1.2.3.4.5:6"}) {
    try {
      (void)resolve(bad);
      ADD_FAILURE() << bad << " accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("an IPv4 address (four numbers 0..255"),
                std::string::npos)
          << e.what();
    }
  }
  try {
    (void)resolve("localhost:1", false);
    ADD_FAILURE() << "a name taken in numeric mode";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("host names are not looked up here"), std::string::npos)
        << e.what();
  }
}

}  // namespace splitloop::net
