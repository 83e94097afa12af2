// splitloop's Python bindings (docs/python.md): the dynamics and the motion
// generator, numpy in and out. Arrays must be float64 and of the joint count:
// anything else raises ValueError naming what was expected and found.
// splitloop::Error becomes RuntimeError with the C++ message.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

#include <yaml-cpp/yaml.h>
#include <map>
#include <memory>
#include "splitloop/core/error.hpp"
#include "splitloop/dynamics/algorithms.hpp"
#include "splitloop/dynamics/data.hpp"
#include "splitloop/dynamics/urdf.hpp"
#include "splitloop/link/commander.hpp"
#include "splitloop/motion/otg.hpp"
#include "splitloop/results/outputs.hpp"
#include "splitloop/rt/periodic.hpp"
#include "splitloop/scenario/paths.hpp"
#include "splitloop/scenario/scenario.hpp"
#include "splitloop/scenario/scenario_yaml.hpp"
#include "splitloop/study/identification_path.hpp"
#include "splitloop/study/runner.hpp"
#include "splitloop/study/sweep.hpp"
#include "splitloop/study/table2.hpp"
#include "splitloop/study/tuning_io.hpp"

namespace py = pybind11;
namespace sl = splitloop;

namespace {

/// A float64 vector of n values from Python, or ValueError.
sl::Vec vec(const py::handle& obj, int n, const char* what) {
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

py::array_t<double> array(const sl::Vec& v) {
  py::array_t<double> out(v.size());
  std::copy(v.data(), v.data() + v.size(), out.mutable_data());
  return out;
}

py::array_t<double> array(const sl::Mat& m) {
  py::array_t<double> out({m.rows(), m.cols()});
  auto w = out.mutable_unchecked<2>();
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c) w(r, c) = m(r, c);
  return out;
}

void check_data(const sl::dynamics::Model& m, const sl::dynamics::Data& d) {
  if (d.nv != m.nv())
    throw py::value_error(
        sl::cat("data: expected a Data of this model (", m.nv(), " joints), found one of ", d.nv));
}

}  // namespace

namespace {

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

/// run, sweep and table2 (their results as JSON text, dicts in __init__.py).
void bind_runs(py::module_& mod) {
  // ------------------------------------------------------------ runs
  // a run's outcome stays alive as long as any of its log's arrays does
  using Outcome = std::shared_ptr<const sl::results::RunOutcome>;
  py::class_<sl::results::RunOutcome, std::shared_ptr<sl::results::RunOutcome>>(mod, "_Outcome");
  mod.def(
      "_run",
      [](const std::string& path, const std::string& json_text,
         const std::map<std::string, std::string>& set, bool keep_log) {
        std::vector<sl::scenario::Override> overrides;
        for (const auto& [k, v] : set) overrides.push_back({k, v});
        std::shared_ptr<sl::results::RunOutcome> out;
        {
          py::gil_scoped_release free;  // a run takes a while: other Python threads go on
          const sl::scenario::Scenario sc =
              path.empty() ? sl::scenario::parse_scenario(YAML::Load(json_text), "", overrides)
                           : sl::scenario::load_scenario(path, overrides);
          out = std::make_shared<sl::results::RunOutcome>(sl::study::run_scenario(sc, keep_log));
        }
        const py::object holder = py::cast(out);
        py::dict log;
        if (keep_log) {
          const std::size_t rows = out->result.log.rows();
          for (sl::results::LogColumn& c : sl::results::log_columns(out->result.log)) {
            if (c.computed.empty()) {  // a view into the log: no copy
              log[py::str(c.name)] =
                  py::array_t<double>({rows}, {c.stride * sizeof(double)}, c.data, holder);
            } else {
              auto* values = new std::vector<double>(std::move(c.computed));
              const py::capsule owner(values,
                                      [](void* p) { delete static_cast<std::vector<double>*>(p); });
              log[py::str(c.name)] =
                  py::array_t<double>({rows}, {sizeof(double)}, values->data(), owner);
            }
          }
        }
        const py::object loads = py::module_::import("json").attr("loads");
        return py::make_tuple(loads(sl::results::summary_json(*out).dump()), log, holder);
      },
      py::arg("path"), py::arg("json_text"), py::arg("set"), py::arg("keep_log"));

  mod.def(
      "_sweep",
      [](const std::string& path, const std::string& json_text,
         const std::vector<std::string>& sets, int seeds, std::uint64_t first_seed, int threads) {
        if (seeds < 1) throw py::value_error(sl::cat("seeds: expected >= 1, found ", seeds));
        if (threads < 0) throw py::value_error(sl::cat("threads: expected >= 0, found ", threads));
        sl::study::SweepOptions opt;
        opt.seeds = seeds;
        opt.first_seed = first_seed;
        opt.batch.threads = threads;
        const std::vector<sl::study::SweepAxis> axes = sl::study::sweep_axes(sets, opt);
        std::string text;
        {
          py::gil_scoped_release unlocked;
          nlohmann::json j = sl::study::sweep_json(
              path.empty() ? sl::study::run_sweep(YAML::Load(json_text), "", axes, opt)
                           : sl::study::run_sweep(path, axes, opt));
          if (!path.empty()) j["scenario"] = path;
          j["seeds"] = seeds;
          text = j.dump();
        }
        return text;
      },
      py::arg("path"), py::arg("json_text"), py::arg("sets"), py::arg("seeds"),
      py::arg("first_seed"), py::arg("threads"));

  mod.def(
      "_table2",
      [](const std::string& path, const std::vector<std::string>& sets, int seeds,
         std::uint64_t first_seed, bool studies, int threads) {
        if (seeds < 1) throw py::value_error(sl::cat("seeds: expected >= 1, found ", seeds));
        if (threads < 0) throw py::value_error(sl::cat("threads: expected >= 0, found ", threads));
        sl::study::Table2Options opt;
        opt.seeds = seeds;
        opt.first_seed = first_seed;
        opt.studies = studies;
        opt.batch.threads = threads;
        for (const std::string& kv : sets)
          opt.overrides.push_back(sl::scenario::parse_override(kv));
        std::string text;
        {
          py::gil_scoped_release unlocked;
          text = sl::study::results_json(sl::study::run_table2(path, opt)).dump();
        }
        return text;
      },
      py::arg("path"), py::arg("sets"), py::arg("seeds"), py::arg("first_seed"), py::arg("studies"),
      py::arg("threads"));
}

/// excite (with identify and tune: the CLI's options as keyword arguments).
void bind_excite(py::module_& mod) {
  // ------------------------------------------------------------ identification and tuning
  // (each returns its result as JSON text, made a dict in __init__.py; the
  // options are the CLI's, as keyword arguments there)
  mod.def(
      "_excite",
      [](const std::string& urdf, const std::string& out, const std::string& base,
         double duration_s, const py::dict& kw) {
        sl::study::ExciteRequest r{urdf, out, base, duration_s, {}};
        sl::identification::ExcitationOptions& o = r.options;
        for (const auto& [k, v] : kw) {
          const std::string key = py::str(k);
          if (key == "period_s")
            o.period_s = v.cast<double>();
          else if (key == "harmonics")
            o.harmonics = v.cast<int>();
          else if (key == "position_margin")
            o.position_margin = v.cast<double>();
          else if (key == "velocity_fraction")
            o.velocity_fraction = v.cast<double>();
          else if (key == "acceleration_limit")
            o.acceleration_limit = v.cast<double>();
          else if (key == "torque_fraction")
            o.torque_fraction = v.cast<double>();
          else if (key == "samples")
            o.samples = v.cast<int>();
          else if (key == "random_starts")
            o.random_starts = v.cast<int>();
          else if (key == "evaluations")
            o.evaluations = v.cast<int>();
          else if (key == "offset")
            o.offset = v.cast<bool>();
          else if (key == "seed")
            o.seed = v.cast<std::uint64_t>();
          else
            throw py::type_error(sl::cat("excite: unknown option '", key,
                                         "' (expected period_s, harmonics, position_margin, "
                                         "velocity_fraction, acceleration_limit, torque_fraction, "
                                         "samples, random_starts, evaluations, offset, seed)"));
        }
        std::vector<std::string> warnings;
        std::string text, scenario;
        {
          py::gil_scoped_release unlocked;
          const sl::study::ExciteOutcome e = sl::study::excite(r, &warnings);
          nlohmann::json j = sl::study::excite_json(e);
          j["warnings"] = warnings;
          text = j.dump();
          scenario = e.scenario_text;
        }
        return py::make_tuple(text, scenario);
      },
      py::arg("urdf"), py::arg("out"), py::arg("base"), py::arg("duration_s"), py::arg("options"));
}

/// identify: its JSON, the URDF, and the samples used as views.
void bind_identify(py::module_& mod) {
  mod.def(
      "_identify",
      [](const std::string& log, const std::string& robot, const std::string& out,
         const std::string& json, const std::string& residuals, const std::string& validate,
         const std::string& truth, const py::dict& kw) {
        sl::study::IdentifyRequest r{log, robot, validate, truth, {}, {}};
        sl::identification::IdentifyOptions& o = r.options;
        for (const auto& [k, v] : kw) {
          const std::string key = py::str(k);
          if (key == "positions")
            r.columns.positions = v.cast<std::string>();
          else if (key == "torque")
            r.columns.torque = v.cast<std::string>();
          else if (key == "cutoff_hz")
            o.cutoff_hz = v.cast<double>();
          else if (key == "filter_order")
            o.filter_order = v.cast<int>();
          else if (key == "rate_hz")
            o.rate_hz = v.cast<double>();
          else if (key == "trim_s")
            o.trim_s = v.cast<double>();
          else if (key == "reversal_window_s")
            o.reversal_window_s = v.cast<double>();
          else if (key == "min_speed_fraction")
            o.min_speed_fraction = v.cast<double>();
          else if (key == "offset")
            o.offset = v.cast<bool>();
          else if (key == "seed")
            o.seed = v.cast<std::uint64_t>();
          else
            throw py::type_error(sl::cat("identify: unknown option '", key,
                                         "' (expected positions, torque, cutoff_hz, filter_order, "
                                         "rate_hz, trim_s, reversal_window_s, min_speed_fraction, "
                                         "offset, seed)"));
        }
        for (const std::string* f : {&out, &json, &residuals})
          if (!f->empty()) sl::scenario::prepare_output_file(*f);
        std::vector<std::string> warnings;
        std::string text, urdf;
        std::shared_ptr<sl::study::IdentifyOutcome> o_ptr;
        {
          py::gil_scoped_release unlocked;
          o_ptr = std::make_shared<sl::study::IdentifyOutcome>(sl::study::identify(r, &warnings));
          nlohmann::json j = sl::study::identify_json(r, *o_ptr);
          urdf = sl::study::identified_urdf(r, *o_ptr);
          if (!out.empty()) sl::results::write_file(out, urdf);
          if (!json.empty()) sl::results::write_file(json, j.dump(1) + "\n");
          if (!residuals.empty())
            sl::results::write_file(residuals, sl::study::residuals_csv(*o_ptr));
          j["warnings"] = warnings;
          text = j.dump();
        }
        // the samples the estimate used, and the identified model's torque on them
        const sl::identification::Prepared& d = o_ptr->data;
        const auto rows = static_cast<py::ssize_t>(d.rows());
        const auto n = static_cast<py::ssize_t>(d.n);
        constexpr auto kSize = static_cast<py::ssize_t>(sizeof(double));
        const py::object holder = py::capsule(
            new std::shared_ptr<sl::study::IdentifyOutcome>(o_ptr),
            [](void* p) { delete static_cast<std::shared_ptr<sl::study::IdentifyOutcome>*>(p); });
        const auto matrix = [&](const std::vector<double>& v) {
          return py::array_t<double>(std::vector<py::ssize_t>{rows, n},
                                     std::vector<py::ssize_t>{n * kSize, kSize}, v.data(), holder);
        };
        py::dict samples;
        samples["t"] = py::array_t<double>(std::vector<py::ssize_t>{rows},
                                           std::vector<py::ssize_t>{kSize}, d.t.data(), holder);
        samples["q"] = matrix(d.q);
        samples["v"] = matrix(d.v);
        samples["a"] = matrix(d.a);
        samples["tau"] = matrix(d.tau);
        samples["predicted"] = matrix(o_ptr->self.predicted);
        // which (sample, joint) entered the estimate (predicted is NaN where not)
        samples["used"] = py::array(py::dtype::of<bool>(), std::vector<py::ssize_t>{rows, n},
                                    std::vector<py::ssize_t>{n, 1}, d.use.data(), holder);
        return py::make_tuple(text, urdf, samples);
      },
      py::arg("log"), py::arg("robot"), py::arg("out"), py::arg("json"), py::arg("residuals"),
      py::arg("validate"), py::arg("truth"), py::arg("options"));
}

/// tune.
void bind_tune(py::module_& mod) {
  mod.def(
      "_tune",
      [](const std::string& path, const std::map<std::string, std::string>& set, double margin,
         double step_ms, int samples, std::uint64_t seed, double model_error_pct,
         const std::string& model_error_from, double sigmas, const std::string& out) {
        std::vector<sl::scenario::Override> overrides;
        for (const auto& [k, v] : set) overrides.push_back({k, v});
        sl::tuning::TuningOptions o;
        o.margin = margin;
        o.step_s = step_ms * 1e-3;
        o.samples = samples;
        o.seed = seed;
        std::string text;
        {
          py::gil_scoped_release unlocked;
          const sl::study::TuningInput in = sl::study::load_for_tuning(path, overrides);
          const sl::study::ErrorBox box = sl::study::error_box(model_error_pct, model_error_from,
                                                               sigmas, in.scenario.model->nv());
          if (!out.empty()) sl::scenario::prepare_output_file(out);
          const sl::study::TuneOutcome t = sl::study::tune_with_box(in, box, o);
          nlohmann::json j = sl::study::tune_json(in, box, t);
          j["warnings"] = in.scenario.warnings;
          if (!out.empty()) {
            sl::results::write_file(
                out,
                sl::study::tuned_scenario(in.scenario, path, overrides, t.w_max, out,
                                          {sl::cat("W_max written by splitloop.tune from ", path,
                                                   " (docs/controller.md, \"Choosing W_max\")")}));
            (void)sl::scenario::load_scenario(out);  // it must load as written
            j["written"] = out;
          }
          text = j.dump();
        }
        return text;
      },
      py::arg("path"), py::arg("set"), py::arg("margin"), py::arg("step_ms"), py::arg("samples"),
      py::arg("seed"), py::arg("model_error_pct"), py::arg("model_error_from"), py::arg("sigmas"),
      py::arg("out"));
}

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

}  // namespace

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
