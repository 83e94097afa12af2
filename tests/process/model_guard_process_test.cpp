// The model guard for real (docs/safety.md, "The model guard"): MC and RC
// as processes over loopback UDP with the impairment injected by our own
// code. Bursts of loss the age watchdog trips on are ridden out, tracking as
// the same run does on a calm network at the same time; an MC gone silent
// for 2 s puts the RC in its safe state within the hard age limit, and it
// resumes once the MC speaks again.

#include "process/fault_support.hpp"
#include "splitloop/results/outputs.hpp"

namespace splitloop {
namespace {

using test::kBin;

const std::vector<std::string> kGuardReasons = {"stale-commands", "model-term"};

struct Real {
  nlohmann::json summary, mc;
  node::RunLog log;
  /// The trips from index `first` on, each a stall's (test::stall_trips).
  std::vector<test::Trip> stalls(std::size_t first = 0) const {
    return test::stall_trips(test::trips(summary), first, log, mc.is_null() ? nullptr : &mc,
                             test::kWideStaleMs, kGuardReasons);
  }
};

Real loopback(const test::Scratch& s, const std::string& out, const std::string& sets) {
  const test::ProcessResult r =
      test::run(kBin + " loopback " + test::scenario_file("split_sin_30ms.yaml") + sets +
                test::rt_flag() + " --out " + s.path(out));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return {test::read_json(s.path(out + "/summary.json")),
          test::read_json(s.path(out + "/mc/mc.json")),
          results::read_csv(s.path(out + "/log.csv"))};
}

TEST(ModelGuardForReal, RidesOutBurstsAsACalmNetworkTracks) {
  test::Scratch s("guard_bursts");
  const std::string common = " --set duration_s=6 --set settling_s=1";
  // 20 ms bursts of loss, 4 % of the time, each way
  const std::string bursts =
      " --set network.gilbert_elliott.p_good_to_bad=0.002"
      " --set network.gilbert_elliott.p_bad_to_good=0.05"
      " --set network.gilbert_elliott.loss_good=0 --set network.gilbert_elliott.loss_bad=1";
  const Real calm = loopback(s, "calm", common + " --set " + test::kWideWatchdog);
  const Real bursty = loopback(s, "bursty", common + bursts + " --set safety.watchdog=model");
  // the bursts were injected for real
  EXPECT_GT(bursty.summary["metrics"]["uplink"]["lost"].get<int>(), 0);
  EXPECT_GT(bursty.summary["metrics"]["command_age_ms"]["max"].get<double>(), 60.0);
  if (test::kSanitized) return;  // tracking beside a calm run is the release build's property
  // 2 x 30 ms of jitter + 10 ms: a command older held up by the machine
  const std::vector<double> base = test::rms_deg_outside(calm.log, 0.0, calm.stalls(), 70.0);
  // the bursts' own ages are the network's: only the RC's log gaps and the
  // trips are the machine's here
  const std::vector<double> rms = test::rms_deg_outside(bursty.log, 0.0, bursty.stalls());
  for (std::size_t j = 0; j < 3; ++j) {
    std::cout << "[ measured ] joint " << j + 1 << ": bursts with the model guard " << rms[j]
              << " deg, calm " << base[j] << " deg, ratio " << rms[j] / base[j] << "\n";
    EXPECT_LE(rms[j], 1.5 * base[j]) << "joint " << j + 1;
  }
}

TEST(ModelGuardForReal, AnMcSilentForTwoSecondsIsMetWithinTheHardLimit) {
  test::Scratch s("guard_outage");
  const Real r = loopback(s, "lb",
                          " --set duration_s=7 --set settling_s=1 --set safety.watchdog=model"
                          " --set network.outage_start_ms=3000 --set network.outage_end_ms=5000");
  // the outage counts from the processes' start: in the RC's experiment
  // time it began at the last command's sample, give or take the jitter
  const std::vector<test::Trip> all = test::trips(r.summary);
  ASSERT_FALSE(all.empty()) << r.summary["safety_events"].dump();
  std::size_t k = 0;  // the outage's trip: the first that did not resume within 0.5 s
  while (k < all.size() && all[k].resumed >= 0 && all[k].resumed - all[k].safe < 0.5) ++k;
  ASSERT_LT(k, all.size()) << r.summary["safety_events"].dump();
  const test::Trip& t = all[k];
  double last_sample = -1;  // the sample of the last command applied before the trip
  for (std::size_t row = 0; row < r.log.rows() && r.log.t[row] < t.safe; ++row)
    if (r.log.age_ms[row] >= 0)
      last_sample = std::max(last_sample, r.log.t[row] - r.log.age_ms[row] * 1e-3);
  const test::Gap gap = test::longest_gap(r.log, last_sample, t.safe);
  std::cout << "[ measured ] the last command's sample at " << last_sample << " s, safe at "
            << t.safe << " s (" << t.reason << "), resumed at " << t.resumed << " s\n";
  // within the hard limit (1 s) of that sample, plus a period, plus any
  // period the RC's loop did not run in between
  EXPECT_LE(t.safe - last_sample, 1.0 + 0.001 + gap.ms * 1e-3 + 1e-6);
  EXPECT_TRUE(t.reason == "model-term" || t.reason == "stale-commands") << t.reason;
  EXPECT_GT(t.resumed - last_sample, 1.9);  // only once the MC spoke again
  // the trips before and after it: each a stall's
  for (std::size_t e = 0; e < all.size(); ++e) {
    if (e == k) continue;
    const std::vector<test::Trip> one = {all[e]};
    (void)test::stall_trips(one, 0, r.log, r.mc.is_null() ? nullptr : &r.mc, test::kWideStaleMs,
                            kGuardReasons);
  }
}

}  // namespace
}  // namespace splitloop
