// Legitimate reconnects while unauthenticated senders flood the MC's answer
// budget (net::SourceLimiter), beside the budget it replaced (4096 hashed
// buckets shared by colliding sources: support/hashed_limiter.hpp), on the
// same traffic, in virtual time.
//
// The flood: forged HELLOs for robot 1 (no key needed: each costs the budget
// of its (source, robot) a REJECT(6) or a COOKIE) from K sources: 120 source
// ports at 100/s each (the report's attack), 10^4 addresses at 20/s each, and
// 10^5 spoofed addresses at 2/s each (2 * 10^5 datagrams/s). Meanwhile 300
// legitimate RCs at other addresses, starting 3 ms apart, each send a valid
// HELLO and again every 100 ms until answered, at most 11 times (1 s). Printed:
// how many were answered, and the time to the first answer (median, p99, max).
// Then what one allow() costs, median / p99 / max over batches, both designs.
//
//   admission_bench [--quick]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "splitloop/net/admission.hpp"
#include "support/hashed_limiter.hpp"

namespace sl = splitloop;
using sl::TimeNs;

namespace {

sl::net::Endpoint v4(std::uint32_t address, std::uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(address);
  sl::net::Endpoint e;
  std::memcpy(&e.addr, &a, sizeof a);
  e.len = sizeof a;
  return e;
}

struct Outcome {
  int answered = 0, clients = 0;
  std::vector<double> ms_to_answer;
};

template <typename Limiter>
Outcome attack(int sources, double per_source_hz, bool ports_of_one_address) {
  Limiter l(20.0, 20.0);  // the MC's budget: 20 answers/s, bursts of 20
  std::vector<sl::net::Endpoint> flood;
  for (int k = 0; k < sources; ++k)
    flood.push_back(ports_of_one_address ? v4(0xc0a80001u, static_cast<std::uint16_t>(20000 + k))
                                         : v4(0x64000000u + static_cast<std::uint32_t>(k), 40000));
  constexpr int kClients = 300;
  struct Client {
    sl::net::Endpoint at;
    TimeNs start, next;
    int tries = 0;
    bool done = false;
  };
  std::vector<Client> clients;
  for (int c = 0; c < kClients; ++c) {
    const TimeNs start = sl::kNsPerS + c * 3 * sl::kNsPerMs;
    clients.push_back({v4(0x0a100000u + static_cast<std::uint32_t>(c), 47000), start, start});
  }
  Outcome out;
  out.clients = kClients;
  const double flood_per_ms = sources * per_source_hz / 1000.0;
  double owed = 0.0;
  std::size_t next_source = 0;
  const TimeNs end = sl::kNsPerS + (kClients * 3 + 1200) * sl::kNsPerMs;
  for (TimeNs now = 0; now < end; now += sl::kNsPerMs) {
    for (owed += flood_per_ms; owed >= 1.0; owed -= 1.0) {
      (void)l.allow(flood[next_source], 1, now);
      next_source = (next_source + 1) % flood.size();
    }
    for (Client& c : clients) {
      if (c.done || c.next > now || c.tries > 10) continue;
      ++c.tries;
      if (l.allow(c.at, 1, now)) {
        c.done = true;
        ++out.answered;
        out.ms_to_answer.push_back(sl::to_seconds(now - c.start) * 1e3);
      } else {
        c.next = now + 100 * sl::kNsPerMs;
      }
    }
  }
  return out;
}

std::string summary(std::vector<double> x) {
  if (x.empty()) return "-";
  std::sort(x.begin(), x.end());
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.0f / %.0f / %.0f ms", x[x.size() / 2],
                x[static_cast<std::size_t>(0.99 * static_cast<double>(x.size() - 1))], x.back());
  return buf;
}

template <typename Limiter>
std::vector<double> cost_ns(int batches) {
  Limiter l(20.0, 20.0);
  std::vector<sl::net::Endpoint> sources;
  for (int k = 0; k < 50000; ++k)
    sources.push_back(v4(0x0b000000u + static_cast<std::uint32_t>(k), 1));
  std::vector<double> per_call;
  TimeNs now = sl::kNsPerS;
  int sink = 0;
  for (int b = 0; b < batches; ++b) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < 1000; ++k)
      sink += l.allow(sources[static_cast<std::size_t>((b * 1000 + k) % 50000)], 1, now += 1000);
    per_call.push_back(
        std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() /
        1000);
  }
  asm volatile("" : : "r"(sink));
  std::sort(per_call.begin(), per_call.end());
  return per_call;
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::string(argv[1]) == "--quick";
  struct Attack {
    const char* name;
    int sources;
    double hz;
    bool ports;
  };
  const Attack attacks[] = {{"120 ports x 100/s", 120, 100.0, true},
                            {"10^4 addresses x 20/s", 10000, 20.0, false},
                            {"10^5 spoofed x 2/s", 100000, 2.0, false}};
  std::printf(
      "admission_bench: 300 legitimate RCs reconnecting (a HELLO every 100 ms, 1 s at most)\n");
  std::printf("  %-24s %-28s %-10s %-26s\n", "flood", "budget", "answered",
              "time to answer med/p99/max");
  int unanswered = 0;  // legitimate RCs the design in use left unanswered: a failure
  for (const Attack& a : attacks) {
    if (quick && a.sources > 10000) continue;
    const Outcome before = attack<sl::bench::HashedBucketLimiter>(a.sources, a.hz, a.ports);
    const Outcome after = attack<sl::net::SourceLimiter>(a.sources, a.hz, a.ports);
    std::printf("  %-24s %-28s %3d / %-4d %s\n", a.name, "before: 4096 hashed buckets",
                before.answered, before.clients, summary(before.ms_to_answer).c_str());
    std::printf("  %-24s %-28s %3d / %-4d %s\n", "", "now: exact keys, 8-way LRU", after.answered,
                after.clients, summary(after.ms_to_answer).c_str());
    unanswered += after.clients - after.answered;
  }
  const int batches = quick ? 200 : 5000;
  const auto b = cost_ns<sl::bench::HashedBucketLimiter>(batches),
             n = cost_ns<sl::net::SourceLimiter>(batches);
  auto at = [](const std::vector<double>& x, double q) {
    return x[static_cast<std::size_t>(q * static_cast<double>(x.size() - 1))];
  };
  std::printf("  allow() [ns per call, 50000 sources]  median      p99      max\n");
  std::printf("  %-36s %7.1f  %7.1f  %7.1f\n", "before: 4096 hashed buckets", at(b, 0.5),
              at(b, 0.99), b.back());
  std::printf("  %-36s %7.1f  %7.1f  %7.1f\n", "now: exact keys, 8-way LRU", at(n, 0.5),
              at(n, 0.99), n.back());
  std::printf("  ratio (before / now)                 %6.2fx  %6.2fx\n", at(b, 0.5) / at(n, 0.5),
              at(b, 0.99) / at(n, 0.99));
  if (unanswered > 0) std::printf("FAILED: %d legitimate RCs left unanswered\n", unanswered);
  return unanswered > 0 ? 1 : 0;
}
