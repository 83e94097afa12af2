// `splitloop plan`: the motion generator (splitloop::motion, docs/motion.md)
// for people and for checks: one case from the command line, printed and
// written as a profile CSV and PNG; or a file of cases, one row each, with
// the duration, the status and the solver's compute time per case.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>

#include "commands.hpp"
#include "progress.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/motion/cases.hpp"
#include "splitloop/results/plots.hpp"
#include "splitloop/scenario/paths.hpp"

namespace splitloop::app {
namespace {

/// One value per joint, or one value for every joint (limits only).
Vec joint_values(const std::vector<double>& values, int n, const char* flag, bool broadcast,
                 bool required) {
  if (values.empty()) {
    if (required)
      throw Error(expected_found(flag, cat(n ? cat(n) : std::string("one"), " value(s) per joint"),
                                 "none"));
    return Vec::Zero(n);
  }
  if (broadcast && values.size() == 1) return Vec::Constant(n, values[0]);
  if (static_cast<int>(values.size()) != n)
    throw Error(expected_found(flag,
                               cat(n, " values (one per joint, as --from-q has)",
                                   broadcast ? " or one for every joint" : ""),
                               cat(values.size())));
  Vec out(n);
  for (int i = 0; i < n; ++i) out[i] = values[static_cast<std::size_t>(i)];
  return out;
}

void write_profile(const motion::Trajectory& t, double dt, const std::string& path) {
  scenario::prepare_output_file(path);
  std::ofstream out(path);
  if (!out) throw Error(cat("cannot write the profile '", path, "'"));
  motion::write_profile_csv(t, dt, out);
  if (!out.flush()) throw Error(cat("cannot write the profile '", path, "' (disk full?)"));
}

std::string status_word(motion::Status s) { return std::string(name_of(motion::kStatusNames, s)); }

int plan_one(const PlanArgs& a) {
  if (a.from_q.empty())
    throw Error(
        expected_found("--from-q", "one start position per joint (or --cases FILE)", "none"));
  const int n = static_cast<int>(a.from_q.size());
  if (n > kMaxJoints)
    throw Error(expected_found("--from-q", cat("at most ", kMaxJoints, " joints"), cat(n)));
  if (!a.profiles.empty())
    throw Error("--profiles DIR goes with --cases FILE; one case writes --out FILE.csv");
  motion::Case c;
  c.from.q = joint_values(a.from_q, n, "--from-q", false, true);
  c.from.v = joint_values(a.from_v, n, "--from-v", false, false);
  c.from.a = joint_values(a.from_a, n, "--from-a", false, false);
  c.to.q = joint_values(a.to_q, n, "--to-q", false, true);
  c.to.v = joint_values(a.to_v, n, "--to-v", false, false);
  c.limits.velocity = joint_values(a.vmax, n, "--vmax", true, true);
  c.limits.acceleration = joint_values(a.amax, n, "--amax", true, true);
  c.limits.jerk = joint_values(a.jmax, n, "--jmax", true, true);
  motion::Trajectory t;
  const motion::Status s = motion::plan(c.from, c.to, c.limits, t);
  if (s != motion::Status::kOk) {
    std::string why;
    switch (s) {
      case motion::Status::kNotFinite:
        why = "a value is not a finite number";
        break;
      case motion::Status::kBadLimits:
        why = "every --vmax, --amax and --jmax must be > 0";
        break;
      case motion::Status::kTargetTooFast:
        why = "|--to-v| must be within --vmax";
        break;
      default:
        why = "the solver found no duration (a defect: please report the case)";
    }
    throw Error(cat("no motion (", status_word(s), "): ", why));
  }
  const std::string out = a.out.empty() ? "plan.csv" : a.out;
  write_profile(t, a.dt, out);
  std::printf("duration: %.9g s (%d joint%s)\n", t.duration(), n, n == 1 ? "" : "s");
  std::printf("  joint  alone [s]\n");
  for (int i = 0; i < n; ++i)
    std::printf(
        "  %5d  %.9g\n", i + 1,
        motion::joint_duration(c.from.q[i], c.from.v[i], c.from.a[i], c.to.q[i], c.to.v[i],
                               c.limits.velocity[i], c.limits.acceleration[i], c.limits.jerk[i]));
  std::printf("profile: %s\n", out.c_str());
  if (!a.no_plot) {
    std::string png = out;
    if (png.size() > 4 && png.compare(png.size() - 4, 4, ".csv") == 0) png.resize(png.size() - 4);
    png += ".png";
    if (results::run_plot("plot_profile.py", {out, png}).ok)
      std::printf("plot: %s\n", png.c_str());
    else
      std::fprintf(stderr,
                   "splitloop plan: warning: no plot (needs /usr/bin/python3 with matplotlib)\n");
  }
  return 0;
}

int plan_cases(const PlanArgs& a) {
  if (!a.from_q.empty() || !a.to_q.empty() || !a.vmax.empty())
    throw Error(
        "--cases FILE takes every case from the file: leave out --from-*, --to-* and the limits");
  // the results go to --out, or into the profiles' folder (results.csv) when only it is given
  const std::string results = !a.out.empty()        ? a.out
                              : !a.profiles.empty() ? a.profiles + "/results.csv"
                                                    : std::string();
  if (results.empty())
    throw Error(expected_found("--out", "the results file (OUT.csv) for --cases, or --profiles DIR",
                               "neither"));
  const std::vector<motion::Case> cases = motion::read_cases(a.cases);
  if (!a.profiles.empty()) scenario::prepare_output_folder(a.profiles);
  scenario::prepare_output_file(results);
  std::ofstream out(results);
  if (!out) throw Error(cat("cannot write '", results, "'"));
  out << "duration_s,status,compute_us\n";
  motion::Trajectory t;
  int ok = 0;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const motion::Case& c = cases[k];
    const auto t0 = std::chrono::steady_clock::now();
    const motion::Status s = motion::plan(c.from, c.to, c.limits, t);
    const double us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    if (s == motion::Status::kOk) {
      ++ok;
      out << shortest(t.duration()) << ",ok," << shortest(us) << '\n';
      if (!a.profiles.empty()) write_profile(t, a.dt, cat(a.profiles, "/case_", k + 1, ".csv"));
    } else {
      out << "nan," << status_word(s) << ',' << shortest(us) << '\n';
    }
  }
  if (!out.flush()) throw Error(cat("cannot write '", results, "' (disk full?)"));
  std::printf("%zu cases: %d solved, %zu refused (status in %s)\n", cases.size(), ok,
              cases.size() - static_cast<std::size_t>(ok), results.c_str());
  return 0;
}

}  // namespace

int run_plan(const PlanArgs& args) {
  return args.cases.empty() ? plan_one(args) : plan_cases(args);
}

}  // namespace splitloop::app
