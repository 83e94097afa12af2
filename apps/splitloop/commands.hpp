#pragma once
// The commands of `splitloop`: what each takes (its flags as plain values)
// and the function that does it, returning the exit code. cli.cpp maps the
// command line onto these (CLI11, in that one file: its header alone costs
// seconds per file that includes it); the cmd_*.cpp files do the work.

#include <cstdint>
#include <string>
#include <vector>

#include "splitloop/identification/excitation.hpp"
#include "splitloop/identification/identify.hpp"
#include "splitloop/study/identification_io.hpp"
#include "splitloop/study/init.hpp"
#include "splitloop/study/networks.hpp"
#include "splitloop/tuning/gains.hpp"

namespace splitloop::app {

struct ExciteArgs {
  std::string urdf, out, base;
  double duration_s = 30.0;
  identification::ExcitationOptions options;
};

struct IdentifyArgs {
  std::string log, robot, out, validate, json, truth, residuals;
  study::LogColumns columns;
  identification::IdentifyOptions options;
};

struct InitArgs {
  std::string urdf, out;
  bool force = false;
  study::InitOptions options;
};

struct LoopbackArgs {
  std::string scenario;
  std::string out;
  std::string command_port;  // host:port for goals ("": none)
  std::string command_key;   // the commander key ("": a fresh one in the output folder)
  std::vector<std::string> set;
  int priority = 0;
  bool strict = false;
  bool no_key = false;
};

struct ModelArgs {
  std::string file;
  std::vector<std::string> q, v, a;  // each a number or a value with its unit
  bool degrees = false;
  bool json = false;
};

struct MoveArgs {
  std::string at, key;
  std::uint32_t robot = 1;
  std::vector<std::string> to;  // each a number or a value with its unit
  std::string urdf;             // optional: the robot's model (names, limits)
  double duration = 0.0;        // minimum [s]
  bool stop = false;
  bool degrees = false;
  bool no_wait = false;
  double tolerance = 0;   // [rad or m] for every joint; 0: 0.01 rad, 1 mm
  double timeout = 60.0;  // [s]
};

struct StreamArgs {
  std::string at, key;
  std::uint32_t robot = 1;
  double amplitude = 0.1, frequency = 0.5;  // [rad], [Hz]
  double seconds = 5.0, rate = 1000.0;      // [s], [Hz]
  double jitter_ms = 0.0, loss = 0.0;       // injected impairment
  std::uint64_t seed = 1;
};

struct PlanArgs {
  std::vector<double> from_q, from_v, from_a, to_q, to_v, vmax, amax, jmax;
  std::string cases, out, profiles;
  double dt = 0.001;
  bool no_plot = false;
};

struct RealtimeFlags {
  std::string config;
  bool strict = false;
  std::string metrics;      // serve Prometheus metrics here ("": not at all)
  std::string plotjuggler;  // rc: stream each robot's state here ("": not at all)
  double plotjuggler_hz = 100;
  int dds_domain = -1;  // publish on DDS / ROS 2 topics in this domain (-1: not at all)
  std::string dds_namespace = "splitloop";
  double dds_hz = 50;
};

struct RunArgs {
  std::string scenario;
  std::string out;
  std::vector<std::string> set;
  bool no_csv = false;
};

struct SweepArgs {
  std::string scenario;
  std::vector<std::string> set;
  int seeds = 5;
  std::uint64_t seed = 1;
  int threads = 0;
  std::string out;
  bool no_plot = false;
};

struct NetworksArgs {
  study::NetworksOptions options;
  std::string out = "results/networks";
  int threads = 0;
  bool no_plots = false;
  std::vector<std::string> set;
};

struct TuneArgs {
  std::string scenario, out, errors_from;
  std::vector<std::string> set;
  tuning::TuningOptions options;
  double step_ms = 1.0;
  double model_error_pct = 0.0;
  double sigmas = 3.0;
};

struct Table2Args {
  std::string scenario = "config/experiments/table2.yaml";
  std::string out = "results/table2";
  std::uint64_t seed = 1;
  int seeds = 5;
  int threads = 0;
  bool no_studies = false;
  bool no_plots = false;
  std::vector<std::string> set;
};

int run_init(const InitArgs& args);
int run_model(const ModelArgs& args);
int run_plan(const PlanArgs& args);
int run_move(const MoveArgs& args);
int run_stream(const StreamArgs& args);
int run_run(const RunArgs& args);
int run_table2(const Table2Args& args);
int run_sweep(const SweepArgs& args);
int run_networks(const NetworksArgs& args);
int run_excite(const ExciteArgs& args);
int run_identify(const IdentifyArgs& args);
int run_tune(TuneArgs args);
int run_loopback(const LoopbackArgs& args);
int run_mc(const RealtimeFlags& flags);
int run_rc(const RealtimeFlags& flags);
int run_keygen(const std::string& path);

}  // namespace splitloop::app
