// splitloop's Python bindings (docs/python.md): the dynamics and the motion
// generator, numpy in and out. Arrays must be float64 and of the joint count:
// anything else raises ValueError naming what was expected and found.
// splitloop::Error becomes RuntimeError with the C++ message.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>

#include "bindings.hpp"
#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/data.hpp"
#include "splitloop/dynamics/urdf.hpp"

namespace splitloop::python {

/// Model, Data and the algorithms (numpy in and out).
void bind_dynamics(py::module_& mod) {
  namespace dyn = sl::dynamics;
  py::class_<dyn::Model, std::shared_ptr<dyn::Model>>(mod, "Model",
                                                      "A serial arm's dynamic model (from a URDF).")
      .def_property_readonly("nv", &dyn::Model::nv, "the number of joints")
      .def_property_readonly("name", &dyn::Model::name)
      .def_property_readonly(
          "joint_names",
          [](const dyn::Model& m) {
            std::vector<std::string> out;
            for (int i = 0; i < m.nv(); ++i) out.push_back(m.joint(i).name);
            return out;
          },
          "the joints' names, in order")
      .def_property_readonly(
          "limits",
          [](const dyn::Model& m) {
            py::dict out;
            std::vector<double> lo, hi, v, e;
            for (int i = 0; i < m.nv(); ++i) {
              const auto& l = m.joint(i).limits;
              lo.push_back(l.lower);
              hi.push_back(l.upper);
              v.push_back(l.velocity);
              e.push_back(l.effort);
            }
            out["lower"] = py::array_t<double>(lo.size(), lo.data());
            out["upper"] = py::array_t<double>(hi.size(), hi.data());
            out["velocity"] = py::array_t<double>(v.size(), v.data());
            out["effort"] = py::array_t<double>(e.size(), e.data());
            return out;
          },
          "per joint: lower, upper [rad or m], velocity, effort (inf where the URDF gives none)")
      .def("__repr__", [](const dyn::Model& m) {
        return sl::cat("<splitloop.Model '", m.name(), "', ", m.nv(), " joints>");
      });

  mod.def(
      "load_urdf",
      [](const std::string& path) { return std::make_shared<dyn::Model>(dyn::load_urdf(path)); },
      py::arg("path"), "Loads a serial arm from a URDF file (RuntimeError naming what is wrong).");

  py::class_<dyn::Data>(mod, "Data", "The workspace of the algorithms for one model.")
      .def(py::init<const dyn::Model&>(), py::arg("model"))
      .def_property_readonly("nv", [](const dyn::Data& d) { return d.nv; })
      .def_property_readonly("tau", [](const dyn::Data& d) { return array(d.tau); })
      .def_property_readonly("g", [](const dyn::Data& d) { return array(d.g); })
      .def_property_readonly("n", [](const dyn::Data& d) { return array(d.n); })
      .def_property_readonly("qdd", [](const dyn::Data& d) { return array(d.qdd); })
      .def_property_readonly("B", [](const dyn::Data& d) { return array(d.B); });

  mod.def(
      "rnea",
      [](const dyn::Model& m, dyn::Data& d, const py::handle& q, const py::handle& v,
         const py::handle& a) {
        check_data(m, d);
        const int n = m.nv();
        return array(dyn::rnea(m, d, vec(q, n, "q"), vec(v, n, "v"), vec(a, n, "a")));
      },
      py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("a"),
      "Inverse dynamics: tau = B(q) a + C(q, v) v + g(q) (writes data.tau).");
  mod.def(
      "crba",
      [](const dyn::Model& m, dyn::Data& d, const py::handle& q) {
        check_data(m, d);
        return array(dyn::crba(m, d, vec(q, m.nv(), "q")));
      },
      py::arg("model"), py::arg("data"), py::arg("q"),
      "The joint-space inertia matrix B(q) (writes data.B).");
  mod.def(
      "bias",
      [](const dyn::Model& m, dyn::Data& d, const py::handle& q, const py::handle& v) {
        check_data(m, d);
        const int n = m.nv();
        return array(dyn::bias(m, d, vec(q, n, "q"), vec(v, n, "v")));
      },
      py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"),
      "n(q, v) = C(q, v) v + g(q) (writes data.n).");
  mod.def(
      "gravity",
      [](const dyn::Model& m, dyn::Data& d, const py::handle& q) {
        check_data(m, d);
        return array(dyn::gravity(m, d, vec(q, m.nv(), "q")));
      },
      py::arg("model"), py::arg("data"), py::arg("q"), "g(q) (writes data.g).");
  mod.def(
      "friction",
      [](const dyn::Model& m, dyn::Data& d, const py::handle& v) {
        check_data(m, d);
        return array(dyn::friction_torque(m, d, vec(v, m.nv(), "v")));
      },
      py::arg("model"), py::arg("data"), py::arg("v"),
      "The joints' friction torque at velocity v (viscous, Coulomb, Stribeck).");
  mod.def(
      "forward_dynamics",
      [](const dyn::Model& m, dyn::Data& d, const py::handle& q, const py::handle& v,
         const py::handle& u) {
        check_data(m, d);
        const int n = m.nv();
        const sl::Status s =
            dyn::forward_dynamics(m, d, vec(q, n, "q"), vec(v, n, "v"), vec(u, n, "u"));
        if (s != sl::Status::kOk)
          throw std::runtime_error(sl::cat("forward_dynamics: ", sl::to_string(s)));
        return array(d.qdd);
      },
      py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("u"),
      "Joint accelerations under torque u: B^-1 (u - n - friction) (writes data.qdd).");
}

}  // namespace splitloop::python

using namespace splitloop::python;

PYBIND11_MODULE(_splitloop, mod) {
  mod.doc() = "splitloop: robot dynamics and time-optimal motion (docs/python.md)";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const sl::Error& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });
  bind_dynamics(mod);
  bind_runs(mod);
  bind_excite(mod);
  bind_identify(mod);
  bind_tune(mod);
  bind_motion(mod);
  bind_goals(mod);
}
