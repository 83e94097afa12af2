#include "splitloop/study/tuning_io.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "splitloop/core/error.hpp"
#include "splitloop/scenario/paths.hpp"
#include "splitloop/scenario/scenario_yaml.hpp"
#include "splitloop/scenario/system.hpp"
#include "splitloop/scenario/yaml_reader.hpp"

namespace splitloop::study {
namespace {

YAML::Node with_overrides(const std::string& path,
                          const std::vector<scenario::Override>& overrides) {
  YAML::Node root = scenario::load_yaml(path);
  scenario::apply_overrides(root, overrides);
  return root;
}

bool has_w_max(const YAML::Node& root) {
  if (!root.IsMap()) return false;
  const YAML::Node c = root["controller"];
  return c && c.IsMap() && c["w_max"];
}

}  // namespace

TuningInput load_for_tuning(const std::string& path,
                            const std::vector<scenario::Override>& overrides) {
  const bool given = has_w_max(with_overrides(path, overrides));
  std::vector<scenario::Override> all = overrides;
  all.emplace_back("controller.law", "sosm");  // any law: tune designs the SOSM's gains
  TuningInput in;
  try {
    in.scenario = scenario::load_scenario(path, all);
    in.given_w_max = in.scenario.law.sosm.w_max;  // its own, or the default (Table 1's, 3 joints)
  } catch (const Error&) {
    if (given) throw;
    all.emplace_back("controller.w_max", "1");         // a placeholder: what tune computes
    in.scenario = scenario::load_scenario(path, all);  // throws any other error again
  }
  return in;
}

tuning::TuningProblem tuning_problem(const scenario::Scenario& sc, double model_error_pct) {
  if (!(model_error_pct >= 0.0 && model_error_pct < 100.0))
    throw Error(
        expected_found("tune: model error", "a percentage in [0, 100)", cat(model_error_pct)));
  return tuning_problem(
      sc, model_error_pct > 0.0
              ? std::vector<double>(static_cast<std::size_t>(sc.model->nv()), model_error_pct)
              : std::vector<double>());
}

std::vector<double> model_error_from_identification(const std::string& file, int joints,
                                                    double sigmas) {
  if (!(sigmas > 0.0)) throw Error(expected_found("--sigmas", "> 0", cat(sigmas)));
  std::ifstream in(file);
  if (!in) throw Error(cat("cannot read '", file, "'"));
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw Error(cat(file, ": not JSON: ", e.what()));
  }
  const auto missing = [&](const std::string& what) {
    return Error(expected_found(file, cat(what, " (splitloop identify --json writes it)"), "none"));
  };
  if (!j.is_object() || !j.contains("joints") || !j["joints"].is_array())
    throw missing("\"joints\"");
  if (static_cast<int>(j["joints"].size()) != joints)
    throw Error(expected_found(cat(file, ": joints"), cat(joints, " (the model's)"),
                               cat(j["joints"].size())));
  std::vector<double> out;
  for (const nlohmann::json& joint : j["joints"]) {
    if (!joint.is_object() || !joint.contains("relative_std_pct") ||
        !joint["relative_std_pct"].is_number())
      throw missing("each joint's relative_std_pct");
    const double pct = sigmas * joint["relative_std_pct"].get<double>();
    if (!(pct >= 0.0 && pct < 100.0))
      throw Error(expected_found(cat(file, ": ", joint.value("name", std::string("a joint")),
                                     "'s error box (", sigmas, " sigma)"),
                                 "a percentage below 100", cat(pct)));
    out.push_back(pct);
  }
  return out;
}

Vec round_up(const Vec& w, int digits) {
  Vec out = w;
  for (int i = 0; i < w.size(); ++i) {
    if (!(w[i] > 0.0) || !std::isfinite(w[i])) continue;
    const double unit = std::pow(10.0, std::floor(std::log10(w[i])) - (digits - 1));
    char text[32];
    std::snprintf(text, sizeof text, "%.*g", digits, std::ceil(w[i] / unit) * unit);
    out[i] = std::strtod(text, nullptr);
  }
  return out;
}

TuneOutcome tune_scenario(const TuningInput& in, const std::vector<double>& error_box,
                          const tuning::TuningOptions& options) {
  const scenario::Scenario& sc = in.scenario;
  const auto t0 = std::chrono::steady_clock::now();
  TuneOutcome out;
  out.problem = tuning_problem(sc, error_box);
  out.result = tuning::tune(out.problem, options);
  out.w_max = round_up(out.result.w_max);
  out.margin = out.result.margin_of(out.w_max);
  if (in.given_w_max.size() == sc.model->nv())
    out.given_margin = out.result.margin_of(in.given_w_max);
  // the one robot the scenario simulates, for its own margin
  tuning::TuningOptions one = options;
  one.samples = 1;
  try {
    out.own_margin = tuning::tune(tuning_problem(sc), one).margin_of(out.w_max);
  } catch (const Error& e) {  // the box may be certified where the simulated robot is not
    out.own_error = e.what();
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

bool box_passes(const TuningInput& in, const std::vector<double>& error_box, double scale,
                const tuning::TuningOptions& options) {
  std::vector<double> box = error_box;
  for (double& x : box) x *= scale;
  try {
    (void)tuning::tune(tuning_problem(in.scenario, box), options);
    return true;
  } catch (const tuning::BoxTooLarge&) {
    return false;
  }
}

double largest_passing_scale(const TuningInput& in, const std::vector<double>& error_box,
                             const tuning::TuningOptions& options) {
  // the very test of the verdict (the same samples and seed): an advice
  // computed with another would recede as the user follows it
  double lo = 0.01, hi = 1.0;
  if (!box_passes(in, error_box, lo, options)) return 0.0;
  while (hi - lo > 0.02 * hi) {
    const double mid = std::sqrt(lo * hi);  // the coupling grows like the box: bisect its log
    (box_passes(in, error_box, mid, options) ? lo : hi) = mid;
  }
  return lo;
}

std::string tuned_scenario(const scenario::Scenario& sc, const std::string& path,
                           const std::vector<scenario::Override>& overrides, const Vec& w_max,
                           const std::string& out, const std::vector<std::string>& comment) {
  if (w_max.size() != sc.model->nv())
    throw Error(expected_found("tuned W_max", cat(sc.model->nv(), " values"), cat(w_max.size())));
  YAML::Node root = with_overrides(path, overrides);
  // every path of the file (and of --set), read from its folder, rebased to where it goes
  scenario::rebase_scenario_paths(root, scenario::folder_of(path), scenario::folder_of(out));
  std::string list = "[";
  for (int i = 0; i < w_max.size(); ++i) list += (i ? ", " : "") + scenario::yaml_number(w_max[i]);
  scenario::set_path(root, "controller.law", "sosm");
  scenario::set_path(root, "controller.w_max", list + "]");
  scenario::set_path(root, "controller.beta", scenario::yaml_number(sc.law.sosm.beta));
  scenario::set_path(root, "controller.alpha_star", scenario::yaml_number(sc.law.sosm.alpha_star));
  // what the gains are for: a run of another reference is warned about
  scenario::set_path(root, "controller.tuned_for", scenario::yaml_quoted(scenario::tuning_key(sc)));
  YAML::Emitter emitter;
  emitter << root;
  std::string text;
  for (const std::string& line : comment) text += "# " + line + "\n";
  return text + emitter.c_str() + "\n";
}

namespace {

std::string fixed(double x, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, x);
  return buf;
}

}  // namespace

std::string ErrorBox::text() const {
  if (pct.empty()) return "the uncertainty profile and corners of its box";
  if (from.empty()) return cat("the model with every parameter off by up to ", flat_pct, " %");
  std::string s = cat("the model off by up to ", sigmas, " sigma of ", from, " per joint (");
  for (std::size_t i = 0; i < pct.size(); ++i) s += cat(i ? ", " : "", fixed(pct[i], 2), " %");
  return s + ")";
}

ErrorBox error_box(double model_error_pct, const std::string& from, double sigmas, int joints) {
  if (model_error_pct > 0 && !from.empty())
    throw Error(
        expected_found("tune", "one error box: --model-error-pct or --model-error-from", "both"));
  ErrorBox b;
  b.flat_pct = model_error_pct;
  b.from = from;
  b.sigmas = sigmas;
  if (!from.empty())
    b.pct = model_error_from_identification(from, joints, sigmas);
  else if (model_error_pct > 0)
    b.pct.assign(static_cast<std::size_t>(joints), model_error_pct);
  return b;
}

TuneOutcome tune_with_box(const TuningInput& in, const ErrorBox& box,
                          const tuning::TuningOptions& options) {
  try {
    return tune_scenario(in, box.pct, options);
  } catch (const tuning::BoxTooLarge& too_large) {
    // a box too large for the arm: say so, for which link, and what would pass
    const dynamics::Model& m = *in.scenario.model;
    const std::string name =
        cat("joint ", too_large.joint + 1, " ('", m.joint(too_large.joint).name, "')");
    std::string msg = cat(
        "tune: ", box.pct.empty() ? std::string("the scenario's uncertainty profile") : box.text(),
        " is too large an error box for this arm at margin ", options.margin, ": ");
    if (const auto* e = dynamic_cast<const tuning::CouplingError*>(&too_large))
      msg += cat(name, " feels joint ", e->by + 1, "'s error through G = B^-1 B^ (|G_",
                 e->joint + 1, e->by + 1, "| up to ", fixed(e->coupling, 3), "; spectral radius ",
                 fixed(e->radius, 2),
                 " of margin k C, which must be below 1): its link is light beside the others, "
                 "so a parameter error of that size elsewhere is a large acceleration error "
                 "there");
    else  // its own message without its "tune: "
      msg += std::string(too_large.what())
                 .substr(std::string(too_large.what()).rfind("tune: ", 0) == 0 ? 6 : 0);
    if (!box.pct.empty()) {
      const double scale = largest_passing_scale(in, box.pct, options);
      // the advice, rounded down to what is printed, and checked as tune will
      // check it when rerun: it passes
      const double given = box.from.empty() ? box.flat_pct : box.sigmas;
      double advice = std::floor(given * scale * 100.0) / 100.0;
      while (advice > 0 && !box_passes(in, box.pct, advice / given, options))
        advice = std::floor((advice * 0.98) * 100.0) / 100.0;
      if (advice > 0)
        msg += cat(". About ", fixed(100 * advice / given, 0), " % of this box passes",
                   box.from.empty() ? cat(" (--model-error-pct ", fixed(advice, 2), ")")
                                    : cat(" (--sigmas ", fixed(advice, 2), ")"));
      else
        msg += ". Not even 1 % of this box passes";
    }
    msg +=
        "; an identified model's own error box (identify --json, then tune --model-error-from) is "
        "usually far smaller than a flat percentage; or lower --margin (docs/controller.md, "
        "\"Choosing W_max\")";
    throw Error(msg);
  }
}

nlohmann::json tune_json(const TuningInput& in, const ErrorBox& box, const TuneOutcome& t) {
  const auto list = [](const Vec& v) {
    nlohmann::json j = nlohmann::json::array();
    for (int i = 0; i < v.size(); ++i) j.push_back(v[i]);
    return j;
  };
  const tuning::TuningResult& r = t.result;
  const scenario::Scenario& sc = in.scenario;
  nlohmann::json coupling = nlohmann::json::array();
  for (int i = 0; i < r.coupling.rows(); ++i)
    coupling.push_back(list(r.coupling.row(i).transpose()));
  nlohmann::json j = {{"scenario", sc.name},
                      {"reference", control::to_string(sc.reference.type)},
                      {"placement", node::to_string(sc.placement)},
                      {"model_term_age_s", t.problem.model_term_age_s},
                      {"alpha_star", t.problem.alpha_star},
                      {"beta", t.problem.beta},
                      {"form", control::to_string(t.problem.form)},
                      {"error_box", box.text()},
                      {"error_box_pct", box.pct},
                      {"samples", r.samples},
                      {"grid_points", r.grid_points},
                      {"excluded_points", r.excluded_points},
                      {"w_max", list(t.w_max)},
                      {"margin", list(t.margin)},
                      {"w_required", list(r.w_required)},
                      {"f", list(r.f)},
                      {"f_fresh", list(r.f_model)},
                      {"g_min", list(r.g_min)},
                      {"g_max", list(r.g_max)},
                      {"eta_jump", list(r.eta_jump)},
                      {"age_jump", list(r.age_jump)},
                      {"coupling", coupling},
                      {"seconds", t.seconds}};
  if (in.given_w_max.size() != 0) {
    j["given_w_max"] = list(in.given_w_max);
    j["given_margin"] = list(t.given_margin);
  }
  if (t.own_error.empty())
    j["plant_margin"] = list(t.own_margin);
  else
    j["plant_not_certified"] = t.own_error;
  return j;
}

}  // namespace splitloop::study
