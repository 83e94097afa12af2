// 01: a robot's dynamics from its URDF.
//
//   dynamics_example [ROBOT.urdf [q1 q2 ...]]
//
// Loads the arm, and at the joint state given (default: all zero, at rest)
// prints B(q), g(q), n(q, q') = C q' + g, the torque tau = B q'' + n for a
// chosen acceleration, and back: the acceleration forward dynamics finds
// for that torque.
#include <cstdlib>
#include <iostream>
#include <splitloop/core/error.hpp>
#include <splitloop/dynamics/algorithms.hpp>
#include <splitloop/dynamics/urdf.hpp>

namespace sl = splitloop;

int main(int argc, char** argv) {
  const std::string urdf =
      argc > 1 ? argv[1] : std::string(SPLITLOOP_DATA_DIR) + "/config/robots/smart3s2_planar.urdf";
  try {
    const sl::dynamics::Model model = sl::dynamics::load_urdf(urdf);
    sl::dynamics::Data data(model);  // the workspace: allocated once, reused by every call
    const int n = model.nv();
    sl::Vec q = sl::Vec::Zero(n), v = sl::Vec::Constant(n, 0.5), a = sl::Vec::Constant(n, 1.0);
    for (int i = 0; i < n && i + 2 < argc; ++i) q[i] = std::atof(argv[i + 2]);

    std::cout << "robot '" << model.name() << "', " << n << " joints, " << model.total_mass()
              << " kg moving\n";
    std::cout << "q = " << q.transpose() << " rad, q' = " << v.transpose() << " rad/s\n\n";
    std::cout << "B(q) [kg m^2] =\n" << sl::dynamics::crba(model, data, q) << "\n\n";
    std::cout << "g(q) [N m] = " << sl::dynamics::gravity(model, data, q).transpose() << "\n";
    std::cout << "n(q, q') = C q' + g [N m] = " << sl::dynamics::bias(model, data, q, v).transpose()
              << "\n";
    const sl::Vec tau = sl::dynamics::rnea(model, data, q, v, a);  // a copy: data.tau is reused
    std::cout << "tau = B q'' + n for q'' = " << a.transpose() << " [N m] = " << tau.transpose()
              << "\n";
    // forward dynamics subtracts the model's friction too: add it to get a back
    const sl::Vec u = tau + sl::dynamics::friction_torque(model, data, v);
    if (sl::dynamics::forward_dynamics(model, data, q, v, u) != sl::Status::kOk) {
      std::cerr << "forward dynamics failed\n";
      return 1;
    }
    std::cout << "forward dynamics of tau + friction: q'' = " << data.qdd.transpose() << "\n";
    return (data.qdd - a).cwiseAbs().maxCoeff() < 1e-9 ? 0 : 1;
  } catch (const sl::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
}
