#pragma once
// What the binding files share (docs/python.md): numpy arrays to and from
// splitloop's vectors, each refusal a ValueError naming what was expected
// and found; and the functions that bind each part of the module.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "splitloop/core/error.hpp"
#include "splitloop/core/types.hpp"
#include "splitloop/dynamics/data.hpp"
#include "splitloop/dynamics/model.hpp"

namespace splitloop::python {

namespace py = pybind11;
namespace sl = splitloop;

/// A float64 vector of n values from Python, or ValueError.
inline sl::Vec vec(const py::handle& obj, int n, const char* what) {
  if (!py::isinstance<py::array>(obj))
    throw py::value_error(sl::cat(what, ": expected a numpy float64 array of ", n,
                                  " values, found ", std::string(py::str(py::type::of(obj)))));
  const py::array a = py::reinterpret_borrow<py::array>(obj);
  if (!a.dtype().is(py::dtype::of<double>()))
    throw py::value_error(
        sl::cat(what, ": expected dtype float64, found ", std::string(py::str(a.dtype()))));
  if (a.ndim() != 1 || a.shape(0) != n)
    throw py::value_error(sl::cat(
        what, ": expected shape (", n, ",), found ",
        std::string(py::str(py::cast(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim()))))));
  sl::Vec out(n);
  const auto r = a.unchecked<double, 1>();
  for (int i = 0; i < n; ++i) out[i] = r(i);
  return out;
}

inline py::array_t<double> array(const sl::Vec& v) {
  py::array_t<double> out(v.size());
  std::copy(v.data(), v.data() + v.size(), out.mutable_data());
  return out;
}

inline py::array_t<double> array(const sl::Mat& m) {
  py::array_t<double> out({m.rows(), m.cols()});
  auto w = out.mutable_unchecked<2>();
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c) w(r, c) = m(r, c);
  return out;
}

inline void check_data(const sl::dynamics::Model& m, const sl::dynamics::Data& d) {
  if (d.nv != m.nv())
    throw py::value_error(
        sl::cat("data: expected a Data of this model (", m.nv(), " joints), found one of ", d.nv));
}

/// Model, Data and the algorithms (numpy in and out): module.cpp.
void bind_dynamics(py::module_& mod);
/// run, sweep and table2: bind_runs.cpp.
void bind_runs(py::module_& mod);
/// excite, identify, tune: bind_study.cpp.
void bind_excite(py::module_& mod);
void bind_identify(py::module_& mod);
void bind_tune(py::module_& mod);
/// plan, Trajectory and the goal client: bind_motion.cpp.
void bind_motion(py::module_& mod);
void bind_goals(py::module_& mod);

}  // namespace splitloop::python
