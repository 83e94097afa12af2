// splitloop's Python bindings: run, sweep and table2 (docs/python.md).

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <map>
#include <memory>
#include <string>

#include <yaml-cpp/yaml.h>

#include "bindings.hpp"
#include "splitloop/results/outputs.hpp"
#include "splitloop/scenario/scenario.hpp"
#include "splitloop/scenario/scenario_yaml.hpp"
#include "splitloop/study/runner.hpp"
#include "splitloop/study/sweep.hpp"
#include "splitloop/study/table2.hpp"

namespace splitloop::python {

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

}  // namespace splitloop::python
