#pragma once
// The identification path's steps as library calls (docs/identification.md):
// what `splitloop excite` and `splitloop identify` do, and what the Python
// bindings call, with their results as data. The commands only print them.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "splitloop/dynamics/model.hpp"
#include "splitloop/identification/excitation.hpp"
#include "splitloop/identification/identify.hpp"
#include "splitloop/identification/realise.hpp"
#include "splitloop/study/identification_io.hpp"

namespace splitloop::study {

struct ExciteRequest {
  std::string urdf;
  std::string out;   // the folder of excitation.yaml ("": not written)
  std::string base;  // a scenario whose plant, sensors, ... the excitation runs on ("": the model)
  double duration_s = 30.0;
  identification::ExcitationOptions options;
};

struct ExciteOutcome {
  dynamics::Model model;
  identification::ExcitationOptions options;  // period_s: a whole number of periods in duration_s
  double periods = 1;
  identification::Excitation excitation;
  double seconds = 0;         // the search's wall-clock time
  std::string scenario_text;  // the scenario that runs it (YAML)
  std::string scenario_file;  // where it was written ("": not)
};

/// Designs the excitation (whole periods in the duration) and, with `out`,
/// writes OUT/excitation.yaml and loads it back (it must run as written).
/// Throws splitloop::Error on a bad duration, URDF or base scenario.
ExciteOutcome excite(const ExciteRequest& r, std::vector<std::string>* warnings = nullptr);
/// The outcome as data: its harmonics, period, condition numbers, and per
/// joint the range reached, the limits and the peaks (SI units).
nlohmann::json excite_json(const ExciteOutcome& e);

struct IdentifyRequest {
  std::string log;       // the run's CSV
  std::string robot;     // the prior URDF
  std::string validate;  // a second log to validate on ("": none)
  std::string truth;     // a simulated run's scenario: its true base parameters ("": none)
  LogColumns columns;
  identification::IdentifyOptions options;
};

struct IdentifyOutcome {
  std::string prior_text;  // the prior URDF's text (the identified one keeps the rest of it)
  dynamics::Model prior;
  std::string used{};  // the columns read
  std::size_t log_rows = 0;
  identification::Prepared data{};
  identification::Estimate estimate{};
  identification::Realisation realisation{};
  identification::Validation self{};                       // the identified model on the log
  std::optional<identification::Validation> validation{};  // on the second log
  std::optional<identification::Validation> prior_on_validation{};
  Eigen::VectorXd truth{};  // the true base parameters (empty without a truth scenario)
  double seconds = 0;
};

/// Reads the log, estimates the base parameters with their standard
/// deviations, realises a physically consistent model near the prior and
/// validates it. Throws splitloop::Error naming the file or what is wrong.
IdentifyOutcome identify(const IdentifyRequest& r, std::vector<std::string>* warnings = nullptr);
/// `identify --json`'s content: base parameters with their certainty, each
/// joint's relative standard deviation (what tune --model-error-from
/// reads), the realisation, the validations.
nlohmann::json identify_json(const IdentifyRequest& r, const IdentifyOutcome& o);
/// The identified model as URDF: the prior's text with every moving link's
/// inertial and joint's dynamics replaced, headed by a comment saying so.
std::string identified_urdf(const IdentifyRequest& r, const IdentifyOutcome& o);
/// t, q_i, v_i, a_i, tau_i (logged, filtered), predicted_i per sample (CSV).
std::string residuals_csv(const IdentifyOutcome& o);

}  // namespace splitloop::study
