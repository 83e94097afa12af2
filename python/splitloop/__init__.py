"""splitloop from Python: robot dynamics and time-optimal motion, numpy in and out.

    import numpy as np, splitloop
    m = splitloop.load_urdf("config/robots/smart3s2_planar.urdf")
    d = splitloop.Data(m)
    tau = splitloop.rnea(m, d, np.zeros(3), np.zeros(3), np.ones(3))

Arrays are float64 of the model's joint count (anything else: ValueError);
the C++ library's errors are RuntimeError with its message. docs/python.md.
"""
import json as _json
import os as _os

from . import _splitloop
from ._splitloop import (  # noqa: F401
    Commander,
    Data,
    Model,
    Trajectory,
    bias,
    crba,
    forward_dynamics,
    friction,
    gravity,
    load_urdf,
    plan,
    rnea,
)



class RunResult:
    """One run in virtual time: `.summary` (summary.json's content, as a dict,
    the same values) and `.log` (log.csv's columns by their names, each a
    numpy float64 array: views into the run's own log, not copies)."""

    def __init__(self, summary, log, outcome):
        self.summary = summary
        self.log = log
        self._outcome = outcome  # keeps the log's memory alive

    def __repr__(self):
        rows = len(self.log["t"]) if self.log else 0
        return f"<splitloop.RunResult: {rows} log rows, summary keys {sorted(self.summary)[:4]}...>"


def _yaml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple, dict)):
        return _json.dumps(v)
    return str(v)


def run(scenario, set=None, seed=None, log=True):
    """Runs a scenario (a YAML file's path, or the scenario as a dict) in
    virtual time, as `splitloop run` does, with `set` as --set overrides
    ({"network.t_max_ms": 12}) and `seed` as the run's seed. The GIL is
    released while it runs. Errors: RuntimeError with the loader's message."""
    overrides = {str(k): _yaml_value(v) for k, v in (set or {}).items()}
    if seed is not None:
        overrides["seed"] = str(int(seed))
    if isinstance(scenario, dict):
        summary, columns, outcome = _splitloop._run("", _json.dumps(scenario), overrides, bool(log))
    else:
        summary, columns, outcome = _splitloop._run(_os.fspath(scenario), "", overrides, bool(log))
    return RunResult(summary, columns, outcome)


def sweep(scenario, set, seeds=5, first_seed=1, threads=0):
    """Sweeps a scenario (a file's path, or the scenario as a dict, its
    relative paths read from the current folder) as `splitloop sweep` does and returns sweep.json's
    content as a dict (the same values, but the wall-clock time). `set` maps a
    key to its values: a list ([0, 10, 20], ["central", "split"]), a range
    text ("0:10:200": from, step, to) or a list text ("central,split"); a key
    with one value is fixed for every run. Every point runs `seeds` seeds from
    `first_seed`, on `threads` threads (0: every core). The GIL is released."""
    def values(v):
        if isinstance(v, (list, tuple)):
            return ",".join(_yaml_value(x) for x in v)
        return _yaml_value(v)
    sets = [f"{k}={values(v)}" for k, v in set.items()]
    if isinstance(scenario, dict):
        text = _splitloop._sweep("", _json.dumps(scenario), sets, int(seeds), int(first_seed),
                                 int(threads))
    else:
        text = _splitloop._sweep(_os.fspath(scenario), "", sets, int(seeds), int(first_seed),
                                 int(threads))
    return _json.loads(text)


def table2(scenario=None, set=None, seeds=5, first_seed=1, studies=True, threads=0):
    """Reproduces the paper's Table 2 as `splitloop table2` does and returns
    results.json's content as a dict (the same values, but the wall-clock
    timings and the trace files, which only the program writes). `scenario`:
    the base file (default: the package's config/experiments/table2.yaml);
    `set`: overrides for every run, as run()'s; `studies=False` skips the
    studies beyond the table. The GIL is released."""
    if scenario is None:
        scenario = _data_file("config/experiments/table2.yaml")
    sets = [f"{k}={_yaml_value(v)}" for k, v in (set or {}).items()]
    return _json.loads(_splitloop._table2(_os.fspath(scenario), sets, int(seeds), int(first_seed),
                                          bool(studies), int(threads)))


def _path(p):
    return "" if p is None else _os.fspath(p)


def _arrays(d, keys):
    import numpy as np
    for k in keys:
        if k in d and d[k] is not None:
            d[k] = np.asarray(d[k], dtype=float)
    return d


def excite(urdf, out=None, base=None, duration_s=30.0, **options):
    """Designs an excitation for identification as `splitloop excite` does: a
    finite Fourier series per joint, optimised for the base regressor's
    condition number within the URDF's limits, at rest at its ends. With
    `out`, writes OUT/excitation.yaml (the scenario that runs it; `base`: a
    scenario whose plant, sensors and network it runs on). Options, as the
    CLI's: period_s, harmonics, position_margin, velocity_fraction,
    acceleration_limit, torque_fraction, samples, random_starts,
    evaluations, offset, seed. Returns a dict: condition, start_condition,
    harmonics, period_s, periods, evaluations, seconds, joints (per joint),
    `scenario` (the YAML text) and per-joint arrays position_min,
    position_max, velocity_peak, acceleration_peak, torque_peak [SI]."""
    text, scenario = _splitloop._excite(_os.fspath(urdf), _path(out), _path(base),
                                        float(duration_s), options)
    r = _json.loads(text)
    r["scenario"] = scenario
    for k in ("position_min", "position_max", "velocity_peak", "acceleration_peak", "torque_peak"):
        r[k] = [j[k] for j in r["joints"]]
    return _arrays(r, ("position_min", "position_max", "velocity_peak", "acceleration_peak",
                       "torque_peak"))


def identify(log, robot, out=None, json=None, residuals=None, validate=None, truth=None,
             **options):
    """Identifies the robot's base parameters from a logged run as `splitloop
    identify` does (`robot`: the prior URDF; `out`, `json`, `residuals`: the
    files the CLI writes, optional here; `validate`: a second log; `truth`: a
    simulated run's scenario). Options, as the CLI's: positions ("auto", "qm",
    "q"), torque ("u", "tau"), cutoff_hz, filter_order, rate_hz, trim_s,
    reversal_window_s, min_speed_fraction, offset, seed. Returns `identify
    --json`'s content as a dict, with `urdf` (the identified model's text),
    arrays `estimate`, `std_dev`, `relative_std_pct` (per base parameter),
    `joint_relative_std_pct` (per joint: what tune's model_error_from reads),
    and `signals`: the samples used (t, and q, v, a, tau, predicted as rows x
    joints arrays, views, not copies; `samples` is their count; `used`
    (bool) says which entered the estimate, `predicted` is NaN where not)."""
    text, urdf, signals = _splitloop._identify(_os.fspath(log), _os.fspath(robot), _path(out),
                                               _path(json), _path(residuals), _path(validate),
                                               _path(truth), options)
    r = _json.loads(text)
    r["urdf"] = urdf
    r["signals"] = signals
    for k in ("estimate", "std_dev", "relative_std_pct"):
        r[k] = [p[k] for p in r["base_parameters"]]
    r["joint_relative_std_pct"] = [j["relative_std_pct"] for j in r["joints"]]
    return _arrays(r, ("estimate", "std_dev", "relative_std_pct", "joint_relative_std_pct",
                       "sigma_nm"))


def tune(scenario, set=None, margin=2.0, step_ms=1.0, samples=64, seed=1, model_error_pct=0.0,
         model_error_from=None, sigmas=3.0, out=None):
    """Chooses the SOSM's W_max for a scenario file as `splitloop tune` does
    (docs/controller.md, "Choosing W_max"): for the scenario's uncertainty
    profile, or the model off by `model_error_pct` % in every parameter, or
    by `sigmas` times an identification's certainty per joint
    (`model_error_from`: identify's JSON file). With `out`, writes the
    scenario with those gains. Returns a dict: w_max, margin, w_required, f,
    f_fresh, g_min, g_max, eta_jump, age_jump (arrays per joint), coupling
    (joints x joints), given_w_max and given_margin (the scenario's own),
    plant_margin (or plant_not_certified), the problem and the box. A box too
    large for the arm raises RuntimeError saying which link and what passes."""
    overrides = {str(k): _yaml_value(v) for k, v in (set or {}).items()}
    r = _json.loads(_splitloop._tune(_os.fspath(scenario), overrides, float(margin), float(step_ms),
                                     int(samples), int(seed), float(model_error_pct),
                                     _path(model_error_from), float(sigmas), _path(out)))
    return _arrays(r, ("w_max", "margin", "w_required", "f", "f_fresh", "g_min", "g_max",
                       "eta_jump", "age_jump", "coupling", "given_w_max", "given_margin",
                       "plant_margin", "error_box_pct"))


def _data_file(relative):
    """A file of the package's data: PREFIX/share/splitloop's (this package installed in
    PREFIX/lib/python3/dist-packages), or $SPLITLOOP_DATA_DIR's."""
    here = _os.path.dirname(_os.path.abspath(__file__))
    for root in (_os.path.join(here, "..", "..", "..", "..", "share", "splitloop"),
                 _os.environ.get("SPLITLOOP_DATA_DIR", "")):
        path = _os.path.join(root, relative)
        if root and _os.path.exists(path):
            return _os.path.normpath(path)
    raise RuntimeError(f"{relative}: expected it in the installed share/splitloop or in "
                       f"$SPLITLOOP_DATA_DIR, found neither (or pass the scenario's path)")


__all__ = ["Commander", "Data", "Model", "RunResult", "Trajectory", "bias", "crba", "excite",
           "forward_dynamics", "friction", "gravity", "identify", "load_urdf", "plan", "rnea", "run",
           "sweep", "table2", "tune"]
