// splitloop's Python bindings: excite, identify and tune (docs/python.md).

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <map>
#include <memory>
#include <string>

#include "bindings.hpp"
#include "splitloop/results/outputs.hpp"
#include "splitloop/scenario/paths.hpp"
#include "splitloop/scenario/scenario.hpp"
#include "splitloop/study/identification_path.hpp"
#include "splitloop/study/tuning_io.hpp"

namespace splitloop::python {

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

}  // namespace splitloop::python
