#pragma once
// The one place that turns a Scenario into the parts of a run, as Drake's
// DiagramBuilder does: the true plant, each node's configuration, the
// co-simulation's, and the setups of the real RC and MC processes. The
// co-simulation (runner.hpp) and the real runtimes (deploy.hpp) both build
// from here, so that a loopback run and its virtual-time twin drive the same
// plant with the same controller. The controller's model is the scenario's
// own, loaded once with it.

#include <cstdint>
#include <memory>

#include "splitloop/cosim/cosim.hpp"
#include "splitloop/runtime/mc_runtime.hpp"
#include "splitloop/runtime/rc_runtime.hpp"
#include "splitloop/scenario/scenario.hpp"

namespace splitloop::scenario {

/// The random streams of a run, each derived from the scenario's seed and
/// its own number, so that no two draw the same numbers.
enum class Stream : std::uint64_t {
  kPlantParameters = 10,     // the uncertainty profile's random part
  kSensorNoise = 11,         // the plant's position noise
  kQuantisationOffset = 12,  // where the resolver grid sits (when random)
  kNetwork = 13,             // the co-simulation's two channels
  kUplink = 14,              // a real RC's sender-side impairment, one per robot id
  kDownlink = 15,            // a real MC's, one per robot id
};
/// The seed of `stream` for this scenario (and robot, for the per-robot streams).
std::uint64_t seed_of(const Scenario& sc, Stream stream, std::uint32_t robot_id = 0);
/// The seed of the true robot's random parameter errors: `uncertainty.seed`
/// when the scenario pins it, else its kPlantParameters stream.
std::uint64_t plant_parameter_seed(const Scenario& sc);

/// The true plant: the true robot (plant.urdf, or the identified model) with
/// the scenario's parameter errors, its sensor, its actuators, its start
/// state, stepped by the scenario's engine (splitloop's or MuJoCo's).
std::unique_ptr<plant::SimulatedRobot> make_plant(const Scenario& sc);
/// The controller of a node running at `period`.
control::ControllerConfig controller_config(const Scenario& sc, TimeNs period);
node::RcNodeConfig rc_node_config(const Scenario& sc);
/// Central or split only.
node::McNodeConfig mc_node_config(const Scenario& sc);
cosim::CosimConfig cosim_config(const Scenario& sc);

/// One robot of an RC process running `sc` (plant, node, reference, uplink
/// impairment); the caller sets its MC address and key.
runtime::RcRobotSetup rc_robot_setup(const Scenario& sc, std::uint32_t robot_id);
/// The same with `driver` as the robot the RC drives (a real arm's driver,
/// robot::Robot): no simulated plant is made, and `truth` is null unless
/// the caller knows one (a simulated stand-in: `truth` = it, so the log
/// shows the true positions). Throws splitloop::Error on a null driver.
runtime::RcRobotSetup rc_robot_setup(const Scenario& sc, std::uint32_t robot_id,
                                     std::unique_ptr<robot::Robot> driver,
                                     const plant::SimulatedRobot* truth = nullptr);
/// One robot of an MC (model, node, downlink impairment, watchdog bound);
/// the caller sets its key.
runtime::McRobotSetup mc_robot_setup(const Scenario& sc, std::uint32_t robot_id);

}  // namespace splitloop::scenario
