// splitloop's Python bindings: plan, Trajectory and goals (docs/python.md).

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

#include "bindings.hpp"
#include "splitloop/link/commander.hpp"
#include "splitloop/motion/otg.hpp"
#include "splitloop/net/auth.hpp"
#include "splitloop/net/udp.hpp"
#include "splitloop/rt/periodic.hpp"

namespace splitloop::python {

/// plan and Trajectory.
void bind_motion(py::module_& mod) {
  // ------------------------------------------------------------ motion
  namespace mo = sl::motion;
  py::class_<mo::Trajectory>(mod, "Trajectory", "A planned motion (splitloop.plan).")
      .def_property_readonly("duration", &mo::Trajectory::duration, "[s]")
      .def_property_readonly("size", &mo::Trajectory::size, "joints")
      .def(
          "sample",
          [](const mo::Trajectory& t, double at) {
            sl::Vec q, v, a, j;
            t.sample(at, q, v, a, j);
            return py::make_tuple(array(q), array(v), array(a), array(j));
          },
          py::arg("t"), "(q, q', q'', q''') at t seconds from the start");
  mod.def(
      "plan",
      [](const py::handle& q0, const py::handle& v0, const py::handle& a0, const py::handle& q1,
         const py::handle& v1, const py::handle& vmax, const py::handle& amax,
         const py::handle& jmax) {
        if (!py::isinstance<py::array>(q0))
          throw py::value_error("q0: expected a numpy float64 array, one value per joint");
        const int n = static_cast<int>(py::reinterpret_borrow<py::array>(q0).size());
        if (n < 1 || n > sl::kMaxJoints)
          throw py::value_error(
              sl::cat("q0: expected 1 to ", sl::kMaxJoints, " joints, found ", n));
        const mo::State from{vec(q0, n, "q0"), vec(v0, n, "v0"), vec(a0, n, "a0")};
        const mo::Target to{vec(q1, n, "q1"), vec(v1, n, "v1")};
        const mo::Limits lim{vec(vmax, n, "vmax"), vec(amax, n, "amax"), vec(jmax, n, "jmax")};
        mo::Trajectory t;
        const mo::Status s = mo::plan(from, to, lim, t);
        if (s != mo::Status::kOk)
          throw py::value_error(sl::cat("plan: ", sl::name_of(mo::kStatusNames, s)));
        return t;
      },
      py::arg("q0"), py::arg("v0"), py::arg("a0"), py::arg("q1"), py::arg("v1"), py::arg("vmax"),
      py::arg("amax"), py::arg("jmax"),
      "The time-optimal jerk-limited motion from (q0, v0, a0) to (q1, v1, 0), every joint "
      "finishing together (docs/motion.md). ValueError with the status word when refused.");
}

/// Commander: goals and streams for a running robot.
void bind_goals(py::module_& mod) {
  // ------------------------------------------------------------ goals at run time
  namespace lk = sl::link;
  const auto status_dict = [](const lk::Commander& c, const sl::net::GoalStatus& s) {
    py::dict d;
    d["verdict"] = std::string(sl::name_of(sl::net::kGoalVerdictNames, s.verdict));
    d["accepted"] = s.verdict == sl::net::GoalVerdict::kAccepted;
    d["detail"] = s.detail;
    d["duration_s"] = s.duration_s;
    d["remaining_s"] = s.remaining_s;
    d["safe"] = (s.state & sl::net::kGoalStateSafe) != 0;
    d["moving"] = (s.state & sl::net::kGoalStateMoving) != 0;
    d["commanded"] = (s.state & sl::net::kGoalStateCommanded) != 0;
    d["q"] = array(s.q);
    d["q_ref"] = array(s.q_ref);
    d["explain"] = c.explain(s);
    return d;
  };
  py::class_<lk::Commander>(mod, "Commander",
                            "Goals for a running robot, to the command port of the node that "
                            "generates its reference (docs/motion.md, \"Goals at run time\").")
      .def(py::init([](const std::string& at, const std::string& key, std::uint32_t robot) {
             lk::CommanderConfig c;
             c.node = sl::net::resolve(at);
             c.key = sl::net::load_key_file(key);
             c.robot_id = robot;
             return std::make_unique<lk::Commander>(c);
           }),
           py::arg("at"), py::arg("key"), py::arg("robot") = 1,
           "at: 'host:port' of the command port; key: the commander key file")
      .def("joints", &lk::Commander::joints, "the robot's joint count (asked)")
      .def(
          "move",
          [status_dict](lk::Commander& c, const py::handle& q, double min_duration) {
            return status_dict(c, c.move(vec(q, c.joints(), "q"), min_duration));
          },
          py::arg("q"), py::arg("min_duration") = 0.0,
          "to rest at q, taking at least min_duration [s]; the answer as a dict")
      .def(
          "stop", [status_dict](lk::Commander& c) { return status_dict(c, c.stop()); },
          "to rest now, as fast as the limits allow")
      .def(
          "query", [status_dict](lk::Commander& c) { return status_dict(c, c.query()); },
          "the robot's state: q, q_ref, moving, safe, remaining_s")
      .def(
          "stream",
          [](lk::Commander& c, const py::handle& q) {
            return c.stream(vec(q, c.joints(), "q"), sl::rt::realtime_now());
          },
          py::arg("q"), "one setpoint of a stream, stamped now; never answered");
}

}  // namespace splitloop::python
