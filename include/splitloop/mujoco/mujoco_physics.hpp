#pragma once
// The true plant stepped by MuJoCo (Debian's libmujoco 2.2.2) instead of
// splitloop's own integrators: `plant.engine: mujoco` in a scenario. MuJoCo
// loads the true robot's spec as URDF (dynamics::to_urdf) and integrates it
// with its own integrator and friction: viscous friction is its joint
// `damping` (implicit in its Euler integrator), Coulomb friction its
// `frictionloss` (a constraint, not splitloop's smoothed sign); the
// Stribeck peak has no MuJoCo counterpart and is left out. Joint limits are
// MuJoCo's limit constraints. Contacts are off (URDF collision geometry is
// not carried over). The robot's sensors and actuators stay
// plant::SimulatedRobot's.
//
// Built when SPLITLOOP_WITH_MUJOCO is ON (the default).

#include <memory>

#include "splitloop/dynamics/model.hpp"
#include "splitloop/plant/simulated_robot.hpp"

namespace splitloop::mujoco {

/// MuJoCo physics for the arm `spec` (the true plant), with MuJoCo's Euler
/// (kSemiImplicitEuler) or RK4 (kRk4) integrator. Throws splitloop::Error
/// with MuJoCo's message when it refuses the model (e.g. an inertia that
/// violates the triangle inequality) or when its joints do not match the spec's.
/// `end_stops`: the joints' position limits as MuJoCo's limit constraints
/// (off: free).
std::unique_ptr<plant::ExternalPhysics> make_physics(const dynamics::ModelSpec& spec,
                                                     plant::Integrator integrator,
                                                     bool end_stops = false);

}  // namespace splitloop::mujoco
