#include "splitloop/study/sweep.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

#include "splitloop/core/error.hpp"
#include "splitloop/results/outputs.hpp"
#include "splitloop/scenario/scenario_yaml.hpp"
#include "splitloop/scenario/yaml_reader.hpp"

namespace splitloop::study {
namespace {

std::string number_text(double x) {
  std::ostringstream os;
  os.precision(12);
  os << x;
  return os.str();
}

}  // namespace

bool stable(const results::RunOutcome& r) {
  return r.error.empty() && r.metrics.finite && r.metrics.max_abs_deg.maxCoeff() < 5.0;
}

double mean_safe_periods(const SweepPoint& p) {
  double sum = 0;
  for (const auto& r : p.runs) sum += static_cast<double>(r.metrics.safety.safe_ticks);
  return p.runs.empty() ? 0.0 : sum / static_cast<double>(p.runs.size());
}
double oldest_command_ms(const SweepPoint& p) {
  double m = 0;
  for (const auto& r : p.runs)
    if (r.error.empty()) m = std::max(m, r.metrics.command_age_ms.max);
  return m;
}

nlohmann::json sweep_json(const SweepResult& s) {
  nlohmann::json j;
  j["axes"] = nlohmann::json::array();
  for (const auto& a : s.axes) j["axes"].push_back({{"key", a.key}, {"values", a.values}});
  j["points"] = nlohmann::json::array();
  for (const auto& p : s.points) {
    nlohmann::json pj = {
        {"values", p.values}, {"failed", p.failed}, {"tripped", p.tripped}, {"stable_seeds", 0}};
    // each joint's errors under its kind's key (deg, mm: results::put_per_kind)
    results::put_per_kind(pj, "rms_deg", "rms_mm", p.mean_rms_deg, s.types);
    results::put_per_kind(pj, "rms_settled_deg", "rms_settled_mm", p.mean_rms_settled_deg, s.types);
    results::put_per_kind(pj, "max_abs_deg", "max_abs_mm", p.mean_max_abs_deg, s.types);
    nlohmann::json per_seed = nlohmann::json::array(), per_seed_mm = nlohmann::json::array();
    int stable_seeds = 0;
    for (const auto& r : p.runs) {
      nlohmann::json seed;
      if (r.error.empty()) results::put_per_kind(seed, "deg", "mm", r.metrics.rms_deg, s.types);
      per_seed.push_back(r.error.empty() ? seed["deg"] : nlohmann::json(r.error));
      if (seed.contains("mm")) per_seed_mm.push_back(seed["mm"]);
      stable_seeds += stable(r);
    }
    pj["rms_deg_per_seed"] = per_seed;
    if (!per_seed_mm.empty()) pj["rms_mm_per_seed"] = per_seed_mm;
    pj["stable_seeds"] = stable_seeds;
    pj["safe_periods_mean"] = mean_safe_periods(p);
    pj["oldest_command_ms"] = oldest_command_ms(p);
    // the first seed's link and diagnosis, for the explanation
    if (!p.runs.empty() && p.runs.front().error.empty()) {
      const results::Metrics& m = p.runs.front().metrics;
      pj["command_age_ms"] = {{"mean", m.command_age_ms.mean},
                              {"p99", m.command_age_ms.p99},
                              {"max", m.command_age_ms.max}};
      if (m.model_term_error_rms_nm.size()) {
        pj["model_term_error_rms_nm"] = results::to_json(m.model_term_error_rms_nm);
        pj["model_term_error_p99_nm"] = results::to_json(m.model_term_error_p99_nm);
      }
      pj["downlink"] = {{"sent", m.downlink.sent},
                        {"delivered", m.downlink.delivered},
                        {"stale", m.downlink.stale},
                        {"lost", m.downlink.lost}};
    }
    j["points"].push_back(pj);
  }
  j["wall_s"] = s.wall_s;
  j["runs"] = s.runs;
  return j;
}

SweepAxis parse_axis(const std::string& text) {
  const scenario::Override kv = scenario::parse_override(text);
  SweepAxis axis{kv.first, {}};
  const std::string& v = kv.second;
  const auto colon = std::count(v.begin(), v.end(), ':');
  if (colon == 2) {
    double from, step, to;
    char c1, c2;
    std::istringstream is(v);
    if (!(is >> from >> c1 >> step >> c2 >> to) || !is.eof() || c1 != ':' || c2 != ':')
      throw Error(
          expected_found(cat("--set ", axis.key), "from:step:to with numbers", cat("'", v, "'")));
    if (!(step > 0) || to < from)
      throw Error(
          expected_found(cat("--set ", axis.key), "step > 0 and to >= from", cat("'", v, "'")));
    const auto count = static_cast<long>(std::floor((to - from) / step + 1e-9)) + 1;
    if (count > 10000)
      throw Error(expected_found(cat("--set ", axis.key), "at most 10000 values", cat(count)));
    for (long k = 0; k < count; ++k)
      axis.values.push_back(number_text(from + static_cast<double>(k) * step));
  } else if (colon == 0) {
    std::stringstream ss(v);
    for (std::string item; std::getline(ss, item, ',');) {
      if (item.empty())
        throw Error(
            expected_found(cat("--set ", axis.key), "comma-separated values", cat("'", v, "'")));
      axis.values.push_back(item);
    }
  } else {
    throw Error(expected_found(cat("--set ", axis.key),
                               "a value, a list a,b,c or a range from:step:to", cat("'", v, "'")));
  }
  if (axis.values.empty())
    throw Error(expected_found(cat("--set ", axis.key), "at least one value", "none"));
  return axis;
}

std::vector<scenario::Scenario> sweep_scenarios(const std::string& file,
                                                const std::vector<SweepAxis>& axes,
                                                const SweepOptions& options) {
  if (options.seeds < 1) throw Error(expected_found("--seeds", ">= 1", cat(options.seeds)));
  return sweep_scenarios(scenario::load_yaml(file), file, axes, options);
}

std::vector<scenario::Scenario> sweep_scenarios(const YAML::Node& base, const std::string& file,
                                                const std::vector<SweepAxis>& axes,
                                                const SweepOptions& options) {
  if (options.seeds < 1) throw Error(expected_found("--seeds", ">= 1", cat(options.seeds)));
  std::size_t points = 1;
  for (const auto& a : axes) points *= a.values.size();
  std::vector<scenario::Scenario> out;
  out.reserve(points * static_cast<std::size_t>(options.seeds));
  for (std::size_t p = 0; p < points; ++p) {
    std::vector<scenario::Override> sets = options.fixed;
    std::size_t rest = p;
    for (std::size_t a = axes.size(); a-- > 0;) {
      const auto& axis = axes[a];
      sets.emplace_back(axis.key, axis.values[rest % axis.values.size()]);
      rest /= axis.values.size();
    }
    sets.emplace_back("seed", "");
    for (int s = 0; s < options.seeds; ++s) {
      sets.back().second =
          number_text(static_cast<double>(options.first_seed + static_cast<std::uint64_t>(s)));
      out.push_back(scenario::parse_scenario(YAML::Clone(base), file, sets));
    }
  }
  return out;
}

Vec mean_of(const std::vector<results::RunOutcome>& runs, Vec results::Metrics::*field) {
  Vec sum;
  int count = 0;
  for (const results::RunOutcome& r : runs) {
    if (!r.error.empty() || !r.metrics.finite) continue;
    const Vec& v = r.metrics.*field;
    if (sum.size() == 0) sum = Vec::Zero(v.size());
    sum += v;
    ++count;
  }
  if (count == 0)
    return Vec::Constant(runs.empty() ? 0 : runs.front().scenario.reference.base.size(),
                         std::nan(""));
  return sum / count;
}

std::vector<SweepAxis> sweep_axes(const std::vector<std::string>& sets, SweepOptions& options) {
  if (sets.empty()) throw Error(expected_found("sweep", "at least one --set key=values", "none"));
  std::vector<SweepAxis> axes;
  for (const auto& s : sets) {
    SweepAxis axis = parse_axis(s);
    if (axis.values.size() == 1)
      options.fixed.push_back({axis.key, axis.values.front()});
    else
      axes.push_back(std::move(axis));
  }
  if (axes.empty())
    throw Error(expected_found("sweep",
                               "at least one --set with several values (a,b or from:step:to)",
                               "only single values"));
  return axes;
}

SweepResult run_sweep(const std::string& file, const std::vector<SweepAxis>& axes,
                      const SweepOptions& options) {
  if (options.seeds < 1) throw Error(expected_found("--seeds", ">= 1", cat(options.seeds)));
  return run_sweep(scenario::load_yaml(file), file, axes, options);
}

SweepResult run_sweep(const YAML::Node& base, const std::string& file,
                      const std::vector<SweepAxis>& axes, const SweepOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<scenario::Scenario> scenarios = sweep_scenarios(base, file, axes, options);
  std::vector<results::RunOutcome> outcomes = run_batch(scenarios, options.batch);
  SweepResult result;
  if (!scenarios.empty()) result.types = dynamics::joint_types(*scenarios.front().model);
  result.axes = axes;
  result.runs = outcomes.size();
  const auto seeds = static_cast<std::size_t>(options.seeds);
  for (std::size_t p = 0; p * seeds < outcomes.size(); ++p) {
    SweepPoint point;
    std::size_t rest = p;
    point.values.resize(axes.size());
    for (std::size_t a = axes.size(); a-- > 0;) {
      point.values[a] = axes[a].values[rest % axes[a].values.size()];
      rest /= axes[a].values.size();
    }
    for (std::size_t s = 0; s < seeds; ++s) {
      results::RunOutcome& r = outcomes[p * seeds + s];
      if (!r.error.empty() || !r.metrics.finite)
        ++point.failed;
      else if (r.metrics.safety.trips > 0)
        ++point.tripped;
      point.runs.push_back(std::move(r));
    }
    point.mean_rms_deg = mean_of(point.runs, &results::Metrics::rms_deg);
    point.mean_rms_settled_deg = mean_of(point.runs, &results::Metrics::rms_settled_deg);
    point.mean_max_abs_deg = mean_of(point.runs, &results::Metrics::max_abs_deg);
    result.points.push_back(std::move(point));
  }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace splitloop::study
