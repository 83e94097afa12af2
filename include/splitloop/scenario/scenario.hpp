#pragma once
// One experiment, as a YAML scenario describes it (docs/scenarios.md lists
// every key): robot, true vs identified parameters, controller and gains,
// placement, rates, network, reference, duration, seed.

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "splitloop/control/laws.hpp"
#include "splitloop/control/reference.hpp"
#include "splitloop/control/velocity_estimator.hpp"
#include "splitloop/cosim/cosim.hpp"
#include "splitloop/dynamics/model.hpp"
#include "splitloop/net/channel.hpp"
#include "splitloop/node/nodes.hpp"
#include "splitloop/plant/simulated_robot.hpp"
#include "splitloop/plant/uncertainty.hpp"

namespace splitloop::scenario {

enum class Start : std::uint8_t {
  kOnReference,  // q(0) = q_d(0), q'(0) = q_d'(0): the arm placed on its reference
  kRest,         // q(0) = q_d(0), q'(0) = 0
  kExplicit,     // q(0) = q0, q'(0) = 0
};
inline constexpr Names<Start, 3> kStartNames{
    {{Start::kOnReference, "on_reference"}, {Start::kRest, "rest"}, {Start::kExplicit, "q0"}}};

/// Who integrates the true plant: splitloop's own integrators or MuJoCo.
enum class Engine : std::uint8_t { kSplitloop, kMujoco };
inline constexpr Names<Engine, 2> kEngineNames{
    {{Engine::kSplitloop, "splitloop"}, {Engine::kMujoco, "mujoco"}}};

struct Scenario {
  std::string name;
  std::string file;  // where it came from ("" if built in code)
  /// What loading found implausible but loaded as written (a URDF value most
  /// likely in another unit): the commands print these, and --strict refuses.
  std::vector<std::string> warnings;
  /// What loading measured that a user should see (a network trace's
  /// figures): the commands print these.
  std::vector<std::string> notes;
  std::string network_profile;  // network.profile ("" if none)
  std::string urdf;             // identified model (resolved path)
  /// The identified model, loaded from `urdf` once, when the scenario was read.
  std::shared_ptr<const dynamics::Model> model;
  Start start = Start::kOnReference;
  Vec q0;  // kExplicit [rad]

  /// The true robot before the uncertainty profile: `plant.urdf` (resolved
  /// path; "" = the model's URDF) loaded once, or the model itself.
  std::string plant_urdf;
  std::shared_ptr<const dynamics::Model> plant_model;
  using Engine = scenario::Engine;
  Engine engine = Engine::kSplitloop;
  plant::PlantConfig plant;
  bool random_quantisation_offset = true;  // grid offset drawn from the seed
  plant::UncertaintyProfile uncertainty;
  /// `uncertainty.seed`: the random parameter errors' own seed, so that every
  /// run seed simulates the same true robot; absent: drawn from `seed`.
  std::optional<std::uint64_t> plant_seed;

  control::ReferenceSpec reference;
  control::LawSpec law;
  /// `controller.tuned_for`: what `splitloop tune` wrote beside the W_max it
  /// chose (tuning_key()); a run of another reference is warned about.
  std::string tuned_for;
  /// The controller's Coulomb sign tanh(v / v_eps), v_eps per joint [rad/s
  /// or m/s]: `controller.sign_smoothing`, by default 1 % of each joint's
  /// velocity limit (0: the exact sign, as the paper).
  Vec sign_smoothing;
  bool friction_on_rc = false;
  control::FrictionVelocity friction_velocity = control::FrictionVelocity::kEstimated;
  double coulomb_fraction = 1.0;
  control::EstimatorSpec estimator;
  node::SafetyConfig safety;
  /// `safety.rejoin_limits`: the offset back onto the reference after a resume
  /// moves within these (defaults from the reference's limits or the URDF's
  /// velocity and safety.rejoin_s; docs/safety.md).
  motion::Limits rejoin_limits;
  /// `goals.velocity`, `.acceleration`, `.jerk`: goals at run time move
  /// within these (docs/motion.md): a trajectory's own limits; otherwise half
  /// the safety velocity limit (tracking error must not reach the trip) and
  /// the rejoin's acceleration and jerk.
  motion::Limits goal_limits;
  /// `goals.stream_timeout_ms`: a stream of setpoints that went quiet this
  /// long brings the reference to rest.
  TimeNs stream_timeout = 100 * kNsPerMs;
  /// `stream`: in virtual time, the reference streamed as setpoints by a
  /// commander over its own link (docs/motion.md, "Streaming").
  struct Stream {
    bool enabled = false;
    double rate_hz = 1000.0;
    net::ChannelSpec link;
  } stream;

  node::Placement placement = node::Placement::kSplit;
  cosim::Timing timing;        // networked placements
  cosim::Timing local_timing;  // the local placement (500 Hz)
  net::ChannelSpec uplink, downlink;
  /// MCs serving the RC at once, each over a path with this network and a
  /// random stream of its own (docs/networks.md, "Replicated MCs").
  int replicas = 1;

  double duration_s = 12.0;
  double settling_s = 2.0;  // metrics are also reported after this time
  std::uint64_t seed = 1;
  double log_rate_hz = 1000.0;
  bool diagnose_model_term = false;  // see cosim::CosimConfig

  /// The timing that applies to this placement.
  const cosim::Timing& active_timing() const {
    return placement == node::Placement::kLocal ? local_timing : timing;
  }
  /// Network T_max of the downlink (the one the tables quote) [ms].
  double t_max_ms() const { return downlink.t_max_ms; }
};

/// What W_max is tuned for, as `controller.tuned_for` records it: the
/// reference's type and the placement in words, and a digest of every value
/// of the reference ("sin reference, split placement (digest 3f2a9c1b0e4d7a65)").
std::string tuning_key(const Scenario& sc);

/// A --set override: dotted key and YAML value text.
using Override = std::pair<std::string, std::string>;
/// Parses "key=value"; throws splitloop::Error otherwise.
Override parse_override(const std::string& text);

/// Loads a scenario file, applies the overrides, validates everything.
/// Relative paths inside are relative to the file's folder.
Scenario load_scenario(const std::string& path, const std::vector<Override>& overrides = {});
/// The same from YAML text; `file` names it in messages and is where
/// relative paths start from (it need not exist).
Scenario scenario_from_text(const std::string& yaml, const std::string& file,
                            const std::vector<Override>& overrides = {});

/// The paper's arm (the SMART3-S2 as shipped, by its URDF's robot name):
/// the only one the paper's defaults (Table 1's W_max, its reference
/// amplitudes) apply to; any other arm must state them.
bool is_paper_arm(const dynamics::Model& model) noexcept;

std::string to_string(Start s);
std::string to_string(Scenario::Engine e);
/// True when this build has splitloop::mujoco (SPLITLOOP_WITH_MUJOCO).
bool mujoco_available() noexcept;

/// The network profiles shipped in config/networks/ (their file names'
/// stems), for `network.profile` (docs/networks.md).
std::vector<std::string> network_profiles();

}  // namespace splitloop::scenario
