// A standby MC: the RC names two MCs that both serve its robot; the primary
// dies (SIGKILL) or freezes (SIGSTOP, then SIGCONT) mid-run, and the RC opens
// a session with the standby before its watchdog trips. Measured: when it
// gave up on the primary, how long the hand-over took, and the tracking
// error around it beside the error before it (docs/safety.md, "A standby MC").

#include <algorithm>

#include "process/fault_support.hpp"
#include "splitloop/results/outputs.hpp"

namespace splitloop {
namespace {

const std::string kScenario = "split_sin_30ms.yaml";
// no injected delay: the hand-over is the only thing that ages the commands
const std::string kSet = "duration_s=6;settling_s=1;network.t_max_ms=0;safety.stale_ms=50";

struct HandoverRun {
  nlohmann::json rc, primary, standby;
  nlohmann::json standby_run;  // the standby's whole mc.json (its loop's stalls)
  node::RunLog log;
};

std::string replace_all(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = 0; (at = text.find(from, at)) != std::string::npos; at += to.size())
    text.replace(at, from.size(), to);
  return text;
}

/// Two MCs, one RC naming both; `fault` hits the primary 2.5 s into the run
/// (SIGKILL, or SIGSTOP and SIGCONT 1 s later).
HandoverRun run_with_fault(const test::Scratch& s, int fault, const std::string& set = kSet) {
  const int primary_port = test::free_port(), standby_port = test::free_port();
  const std::string scenario = test::scenario_file(kScenario);
  s.write("primary.yaml", test::mc_yaml(s, primary_port, scenario, set));
  s.write("standby.yaml", replace_all(replace_all(test::mc_yaml(s, standby_port, scenario, set),
                                                  "mc.address", "standby.address"),
                                      "out: mc", "out: standby"));
  s.write("rc.yaml", test::rc_yaml(s, primary_port, 0, scenario, set, 1,
                                   "standby: 127.0.0.1:" + std::to_string(standby_port) +
                                       "\nhandover_after_ms: 20\n"));
  auto primary = test::start_mc(s, "primary.yaml", "primary.log");
  auto standby = test::start_mc(s, "standby.yaml", "standby.log", "standby.address");
  auto rc = test::start_rc(s, "rc.log");
  // the RC's run starts at its WELCOME, a few ms after it starts
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  primary->signal(fault);
  if (fault == SIGSTOP) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));
    primary->signal(SIGCONT);
  }
  HandoverRun out;
  EXPECT_EQ(rc->wait(), 0) << test::read_text(s.path("rc.log"));
  std::cout << test::read_text(s.path("rc.log"));
  if (fault != SIGKILL) primary->signal(SIGTERM);
  primary->wait();
  standby->signal(SIGTERM);
  standby->wait();
  out.rc = test::read_json(s.path("rc/summary.json"));
  if (fault != SIGKILL) out.primary = test::read_json(s.path("mc/mc.json"))["robots"][0];
  out.standby_run = test::read_json(s.path("standby/mc.json"));
  out.standby = out.standby_run["robots"][0];
  out.log = results::read_csv(s.path("rc/log.csv"));
  return out;
}

/// The oldest command applied in [from, to] [ms].
double oldest_command_ms(const node::RunLog& log, double from, double to) {
  double oldest = 0;
  for (std::size_t k = 0; k < log.rows(); ++k)
    if (log.t[k] >= from && log.t[k] <= to) oldest = std::max(oldest, log.age_ms[k]);
  return oldest;
}

/// `law_restart_deg`: what the law's own restart may add (central: its
/// state lived on the primary; split: none, the law runs on the RC).
/// Returns the trips a stall of the machine made (none expected).
std::vector<test::Trip> expect_one_clean_handover(const HandoverRun& r, const char* fault,
                                                  double law_restart_deg = 0) {
  // one hand-over to the standby; a scheduling stall of the standby's loop beyond
  // handover_after may start another later, which its answer cancels: the
  // session never moves then (the property of docs/safety.md), so it is
  // accepted, cancelled, and said
  if (r.rc["handovers"].empty()) {
    ADD_FAILURE() << "no hand-over: " << r.rc.dump(2);
    return {};
  }
  for (std::size_t k = 1; k < r.rc["handovers"].size(); ++k) {
    const auto& later = r.rc["handovers"][k];
    std::cout << "[ measured ] a later hand-over (a stall): " << later.dump() << "\n";
    EXPECT_TRUE(later["cancelled"].get<bool>()) << later.dump();
    EXPECT_TRUE(later["session_ms"].is_null()) << later.dump();
  }
  const auto& h = r.rc["handovers"][0];
  EXPECT_EQ(h["to"], "standby");
  if (h["session_ms"].is_null() || h["first_command_ms"].is_null()) {
    ADD_FAILURE() << "the hand-over never completed: " << h.dump();
    return {};
  }
  const double t = h["t_s"], quiet = h["quiet_ms"];
  const double took = h["first_command_ms"];
  const double before = test::worst_error_deg(r.log, 1.5, t - quiet * 1e-3 - 0.01);
  const double during = test::worst_error_deg(r.log, t - quiet * 1e-3, t + 0.5);
  const double oldest = oldest_command_ms(r.log, t - 0.1, t + 0.1);
  std::cout << "[ measured ] primary " << fault << " mid-run: no command for " << quiet
            << " ms, standby's WELCOME after " << h["session_ms"].get<double>()
            << " ms, its first command after " << took << " ms; oldest command applied " << oldest
            << " ms; max |e| " << during << " deg within 0.5 s of the hand-over, " << before
            << " deg before; trips " << r.rc["metrics"]["safety"]["trips"] << "; RMS "
            << r.rc["metrics"]["rms_deg"].dump() << " deg\n";
  EXPECT_GE(quiet, 20.0);
  EXPECT_GT(r.standby["commands_sent"].get<double>(), 2000);  // ~3.5 s at 1 kHz
  if (test::kSanitized) {
    // 3-10x slower: a trip may come, but the standby brings the robot back
    for (const auto& e : r.rc["safety_events"]) EXPECT_EQ(e["reason"], "stale-commands");
    return {};
  }
  // inside the watchdog: no safe state but one a stall of the machine explains
  // (how fast the standby answered is a figure, printed above)
  const std::vector<test::Trip> stalls = test::machine_trips(r.rc, r.log, &r.standby_run, 50.0);
  test::expect_sessions(r.standby["sessions"], 1, stalls, "the standby");
  test::expect_sessions(r.rc["sessions"], 2, stalls, "the RC");
  // the split law's error through the hand-over: what an aging model term
  // costs, far from what the safe state's hold would (the sinusoid moves
  // degrees in 0.5 s)
  if (!test::in_trip(stalls, t, 0.5)) {
    EXPECT_LT(during, std::max(0.5, 5 * before) + law_restart_deg);
  }
  return stalls;
}

TEST(Standby, PrimaryKilledTheStandbyTakesOverInsideTheWatchdog) {
  test::Scratch s("standby_kill");
  const HandoverRun r = run_with_fault(s, SIGKILL);
  expect_one_clean_handover(r, "SIGKILL");
}

TEST(Standby, PrimaryFrozenThenThawedItsAnswersAreRefusedTheStandbyStays) {
  test::Scratch s("standby_stop");
  const HandoverRun r = run_with_fault(s, SIGSTOP);
  const std::vector<test::Trip> stalls = expect_one_clean_handover(r, "SIGSTOP");
  // thawed, the primary answers the samples queued in its socket, in a
  // session the RC has left: refused, counted, never applied
  std::cout << "[ measured ] thawed primary: " << r.primary["commands_sent"]
            << " commands sent in all; the RC refused " << r.rc["received"]["wrong_session"]
            << " as another session's\n";
  EXPECT_GT(r.rc["received"]["wrong_session"].get<double>(), 0);
  test::expect_sessions(r.primary["sessions"], 1, stalls, "the primary");
}

// Central: the law runs on the MC, so the standby's law starts afresh (its
// SOSM state was the primary's) and the held command is a whole torque, not
// a model term: a transient of about a degree, no trip.
TEST(Standby, CentralPrimaryKilledTheStandbysLawStartsAfresh) {
  test::Scratch s("standby_central");
  const HandoverRun r = run_with_fault(s, SIGKILL, kSet + ";placement=central");
  expect_one_clean_handover(r, "SIGKILL (central)", 2.5);
}

}  // namespace
}  // namespace splitloop
