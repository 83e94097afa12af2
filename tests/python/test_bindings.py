"""splitloop's Python bindings against the C++ they wrap: every dynamics
function against `splitloop model --json` (the same library, through the
program), plan() against `splitloop plan`, and every bad input raising
ValueError or RuntimeError, never crashing. Run by CTest with PYTHONPATH at
the built package and SPLITLOOP_BIN at the program."""
import csv
import json
import os
import re
import subprocess

import numpy as np
import pytest

import splitloop

BIN = os.environ["SPLITLOOP_BIN"]
SOURCE = os.environ["SPLITLOOP_SOURCE_DIR"]
ROBOTS = ["smart3s2_planar.urdf", "panda.urdf", "ur5e.urdf"]


def robot(name):
    return os.path.join(SOURCE, "config", "robots", name)


def cli_model(path, q, v, a):
    out = subprocess.run([BIN, "model", path, "--json", "--q", *map(repr, q), "--v", *map(repr, v),
                          "--a", *map(repr, a)], check=True, capture_output=True, text=True).stdout
    return json.loads(out)


@pytest.mark.parametrize("name", ROBOTS)
def test_dynamics_equal_the_programs(name):
    m = splitloop.load_urdf(robot(name))
    d = splitloop.Data(m)
    rng = np.random.default_rng(3)
    q, v, a = (rng.uniform(-1, 1, m.nv) for _ in range(3))
    ref = cli_model(robot(name), q, v, a)
    assert np.array_equal(splitloop.rnea(m, d, q, v, a), ref["tau"])
    assert np.array_equal(d.tau, ref["tau"])  # written into data, as in C++
    assert np.array_equal(splitloop.crba(m, d, q), np.array(ref["B"]))
    assert np.array_equal(splitloop.gravity(m, d, q), ref["g"])
    assert np.array_equal(splitloop.friction(m, d, v), ref["friction"])
    assert np.array_equal(splitloop.bias(m, d, q, v), ref["n"])
    # forward dynamics inverts rnea: B qdd + n + friction = u
    u = splitloop.rnea(m, d, q, v, a) + splitloop.friction(m, d, v)
    qdd = splitloop.forward_dynamics(m, d, q, v, u)
    assert np.allclose(qdd, a, atol=1e-9)
    assert m.joint_names == [j["name"] for j in ref["model"]["joint_list"]]
    assert m.nv == ref["model"]["joints"]


def test_limits_and_names():
    m = splitloop.load_urdf(robot("smart3s2_planar.urdf"))
    assert m.name == "smart3s2_planar"
    assert m.limits["velocity"].tolist() == [2.5, 2.5, 5.0]
    assert "3 joints" in repr(m)


def test_plan_equals_the_program(tmp_path):
    args = dict(q0=np.array([0.0, 0.5, 1.0]), v0=np.array([0.3, 0.0, -0.2]), a0=np.zeros(3),
                q1=np.array([1.0, -0.5, 1.2]), v1=np.array([0.0, 0.0, 0.1]),
                vmax=np.ones(3), amax=np.full(3, 2.0), jmax=np.full(3, 10.0))
    t = splitloop.plan(**args)
    out = tmp_path / "p.csv"
    printed = subprocess.run([BIN, "plan", "--from-q", "0", "0.5", "1", "--from-v", "0.3", "0", "-0.2",
                              "--to-q", "1", "-0.5", "1.2", "--to-v", "0", "0", "0.1", "--vmax", "1",
                              "--amax", "2", "--jmax", "10", "--no-plot", "--dt", "0.01", "--out", str(out)],
                             check=True, capture_output=True, text=True).stdout
    assert f"duration: {t.duration:.9g} s" in printed
    with open(out) as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        q, v, a, j = t.sample(float(r["t"]))
        assert np.array_equal(q, [float(r[f"q_{i}"]) for i in (1, 2, 3)])
        assert np.array_equal(v, [float(r[f"v_{i}"]) for i in (1, 2, 3)])
    with pytest.raises(ValueError, match="target-too-fast"):
        splitloop.plan(**{**args, "v1": np.array([5.0, 0.0, 0.0])})


def test_bad_input_raises_never_crashes():
    m = splitloop.load_urdf(robot("smart3s2_planar.urdf"))
    d = splitloop.Data(m)
    z = np.zeros(3)
    with pytest.raises(ValueError, match=r"q: expected shape \(3,\), found \[2\]"):
        splitloop.rnea(m, d, np.zeros(2), z, z)
    with pytest.raises(ValueError, match="expected dtype float64, found int64"):
        splitloop.rnea(m, d, np.zeros(3, dtype=np.int64), z, z)
    with pytest.raises(ValueError, match="expected a numpy float64 array"):
        splitloop.rnea(m, d, [0.0, 0.0, 0.0], z, z)
    with pytest.raises(ValueError, match="shape"):
        splitloop.crba(m, d, np.zeros((3, 1)))
    other = splitloop.Data(splitloop.load_urdf(robot("panda.urdf")))
    with pytest.raises(ValueError, match="a Data of this model"):
        splitloop.gravity(m, other, z)
    with pytest.raises(RuntimeError, match="cannot|URDF|expected"):
        splitloop.load_urdf("/nonexistent/robot.urdf")


# Each malformed file of tests/data/urdf and what its error must say (as
# tests/dynamics/urdf_test.cpp asks of the C++); the folder's valid files
# (load tests of their own) load.
BAD_URDFS = {
    "empty.urdf": "malformed XML",
    "malformed.urdf": "malformed XML",
    "not_a_robot.urdf": "expected a <robot> root element",
    "missing_inertial.urdf": "expected an <inertial>",
    "floating_joint.urdf": "found 'floating'",
    "planar_joint.urdf": "found 'planar'",
    "unknown_joint_type.urdf": "found 'spherical'",
    "branching.urdf": "expected a serial chain",
    "revolute_without_limit.urdf": "not a valid URDF",
    "bad_inertia.urdf": "triangle inequality",
    "negative_mass.urdf": "found -2",
    "zero_axis.urdf": "expected a non-zero vector",
    "no_moving_joint.urdf": "expected at least one moving joint",
    "mimic_joint.urdf": "mimic",
    "massless_tip.urdf": "mass or inertia",
}
GOOD_URDFS = {"fixed_merge_split.urdf"}
BAD_DIR = os.path.join(SOURCE, "tests", "data", "urdf")


@pytest.mark.parametrize("name", sorted(BAD_URDFS))
def test_a_malformed_urdf_raises_naming_the_file_and_the_fault(name):
    path = os.path.join(BAD_DIR, name)
    with pytest.raises(RuntimeError, match=re.escape(BAD_URDFS[name])) as raised:
        splitloop.load_urdf(path)
    assert path in str(raised.value)


def test_every_file_of_the_folder_is_judged():
    assert set(os.listdir(BAD_DIR)) == set(BAD_URDFS) | GOOD_URDFS
    for name in GOOD_URDFS:
        assert splitloop.load_urdf(os.path.join(BAD_DIR, name)).nv > 0


SCENARIO = os.path.join(SOURCE, "config", "experiments", "split_sin_30ms.yaml")


def test_run_summary_equals_the_programs_value_for_value(tmp_path):
    r = splitloop.run(SCENARIO, set={"duration_s": 3, "network.t_max_ms": 12}, seed=2)
    subprocess.run([BIN, "run", SCENARIO, "--set", "duration_s=3", "--set", "network.t_max_ms=12",
                    "--set", "seed=2", "--out", str(tmp_path)], check=True, capture_output=True)
    with open(tmp_path / "summary.json") as f:
        ref = json.load(f)
    assert set(r.summary) == set(ref)
    for key in ref:
        if key != "wall_s":  # the wall-clock time the run took
            assert r.summary[key] == ref[key], key
    # the log: log.csv's columns, by their names, in order; no copies
    with open(tmp_path / "log.csv") as f:
        rows = list(csv.reader(f))
    assert list(r.log) == rows[0]
    assert len(r.log["t"]) == len(rows) - 1
    for c, name in enumerate(rows[0]):
        column = np.array([float(row[c]) for row in rows[1:]])
        assert np.allclose(r.log[name], column, rtol=1e-8, atol=1e-4 if name in ("t", "age_ms") else 1e-12), name
    assert not r.log["q_1"].flags["OWNDATA"]  # a view into the run's own log
    assert r.log["q_1"].dtype == np.float64


def test_run_from_a_dict_and_its_errors():
    sc = {"robot": {"urdf": robot("smart3s2_planar.urdf")}, "placement": "local", "duration_s": 1,
          "settling_s": 0.5, "reference": {"type": "sin"}}
    r = splitloop.run(sc, log=False)
    assert r.log == {}
    assert r.summary["metrics"]["finite"] is True
    with pytest.raises(RuntimeError, match="controler"):
        splitloop.run({**sc, "controler": {}})
    with pytest.raises(RuntimeError, match="t_max_ms"):
        splitloop.run(SCENARIO, set={"network.t_max_ms": "fast"})
    with pytest.raises(RuntimeError):
        splitloop.run("/nonexistent/scenario.yaml")


def test_commander_moves_a_running_robot(tmp_path):
    """splitloop.Commander against real `splitloop mc` and `splitloop rc` processes (split: the
    RC's command port): a goal accepted and reached, one outside the limits refused naming the
    joint, a stop, and a commander with another key unanswered (RuntimeError)."""
    import socket
    import time

    def free_port():
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            s.bind(("127.0.0.1", 0))
            return s.getsockname()[1]

    for name in ("robot.key", "cmd.key", "other.key"):
        subprocess.run([BIN, "keygen", str(tmp_path / name)], check=True, capture_output=True)
    port, cmd = free_port(), free_port()
    scenario = os.path.join(SOURCE, "config", "experiments", "split_sin_30ms.yaml")
    over = "duration_s=6;network.t_max_ms=0;safety.stale_ms=200"
    (tmp_path / "mc.yaml").write_text(
        f"bind: 127.0.0.1:{port}\naddress_file: mc.address\nout: mc\nrobots:\n"
        f"  - {{id: 1, key: robot.key, scenario: {scenario}, scenario_set: \"{over}\"}}\n")
    (tmp_path / "rc.yaml").write_text(
        f"scenario: {scenario}\nscenario_set: \"{over}\"\nmc: 127.0.0.1:{port}\nkey: robot.key\n"
        f"out: rc\ncommand: {{listen: 127.0.0.1:{cmd}, key: cmd.key}}\n")
    mc = subprocess.Popen([BIN, "mc", "--config", str(tmp_path / "mc.yaml")],
                          stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    try:
        for _ in range(100):
            if (tmp_path / "mc.address").exists():
                break
            time.sleep(0.05)
        rc = subprocess.Popen([BIN, "rc", "--config", str(tmp_path / "rc.yaml")],
                              stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
        c = splitloop.Commander(f"127.0.0.1:{cmd}", str(tmp_path / "cmd.key"))
        for _ in range(50):
            if c.query()["accepted"]:
                break
            time.sleep(0.1)
        assert c.joints() == 3
        goal = np.array([0.2, -0.3, 0.4])
        a = c.move(goal)
        assert a["accepted"] and a["duration_s"] > 0, a["explain"]
        for _ in range(60):
            s = c.query()
            if not s["moving"] and np.max(np.abs(s["q"] - goal)) < 0.01:
                break
            time.sleep(0.05)
        assert np.max(np.abs(s["q"] - goal)) < 0.01
        assert np.allclose(s["q_ref"], goal)
        r = c.move(np.array([0.2, 50.0, 0.4]))
        assert r["verdict"] == "outside-limits" and r["detail"] == 2 and "joint 2" in r["explain"]
        assert c.stop()["accepted"]
        with pytest.raises(ValueError):
            c.move(np.zeros(2))
        stranger = splitloop.Commander(f"127.0.0.1:{cmd}", str(tmp_path / "other.key"))
        with pytest.raises(RuntimeError, match="no answer"):
            stranger.query()
        assert rc.wait(timeout=30) == 0
    finally:
        mc.terminate()
        mc.wait(timeout=10)


def test_sweep_equals_the_programs_value_for_value(tmp_path):
    """splitloop.sweep against `splitloop sweep`'s sweep.json: the same axes, points, means and
    per-seed figures (all but the wall-clock time); and its bad input."""
    r = splitloop.sweep(SCENARIO, {"network.t_max_ms": [0, 30], "duration_s": 3}, seeds=2)
    subprocess.run([BIN, "sweep", SCENARIO, "--set", "network.t_max_ms=0,30", "--set", "duration_s=3",
                    "--seeds", "2", "--out", str(tmp_path), "--no-plot"], check=True,
                   capture_output=True)
    with open(tmp_path / "sweep.json") as f:
        ref = json.load(f)
    assert set(r) == set(ref)
    for key in ref:
        if key != "wall_s":
            assert r[key] == ref[key], key
    assert [p["values"] for p in r["points"]] == [["0"], ["30"]]
    # a scenario as a dict sweeps as the same scenario written to a file (JSON is YAML)
    cell = {"robot": {"urdf": robot("smart3s2_planar.urdf")}, "placement": "split",
            "network": {"t_max_ms": 10}, "duration_s": 2, "settling_s": 1}
    (tmp_path / "cell.yaml").write_text(json.dumps(cell))
    from_file = splitloop.sweep(tmp_path / "cell.yaml", {"network.t_max_ms": [0, 20]}, seeds=2)
    from_dict = splitloop.sweep(cell, {"network.t_max_ms": [0, 20]}, seeds=2)
    assert without(from_file, "wall_s", "scenario") == without(from_dict, "wall_s", "scenario")
    assert "scenario" not in from_dict
    with pytest.raises(RuntimeError, match="several values"):
        splitloop.sweep(SCENARIO, {"duration_s": 3})
    with pytest.raises(ValueError):
        splitloop.sweep(SCENARIO, {"network.t_max_ms": [0, 30]}, seeds=0)


def test_table2_equals_the_programs_value_for_value(tmp_path):
    """splitloop.table2 against `splitloop table2`'s results.json (one seed, no studies): every
    case's figures equal; only the program's wall-clock timings and trace files are not there."""
    table = os.path.join(SOURCE, "config", "experiments", "table2.yaml")
    r = splitloop.table2(table, seeds=1, studies=False)
    subprocess.run([BIN, "table2", "--scenario", table, "--seeds", "1", "--no-studies", "--no-plots",
                    "--out", str(tmp_path)], check=True, capture_output=True)
    with open(tmp_path / "results.json") as f:
        ref = json.load(f)
    assert set(r) == set(ref)
    for key in ref:
        if key == "timing":
            continue
        if key == "cases":
            for mine, theirs in zip(r["cases"], ref["cases"], strict=True):
                theirs = dict(theirs)
                theirs.pop("trace")
                assert mine == theirs
        else:
            assert r[key] == ref[key], key
    with pytest.raises(ValueError):
        splitloop.table2(table, seeds=0)


# ---------------------------------------------------------------- identification and tuning


def cli(*args):
    return subprocess.run([BIN, *map(str, args)], check=True, capture_output=True, text=True).stdout


def without(d, *keys):
    return {k: v for k, v in d.items() if k not in keys}


def test_excite_identify_tune_equal_the_programs(tmp_path):
    urdf = robot("smart3s2_planar.urdf")
    opts = dict(period_s=5.0, harmonics=3, evaluations=300, seed=4)
    flags = ["--period-s", 5, "--harmonics", 3, "--evaluations", 300, "--seed", 4]
    # excite: the same scenario, written by both
    e = splitloop.excite(urdf, out=tmp_path / "py", duration_s=10, **opts)
    cli("excite", urdf, "--out", tmp_path / "cli", "--duration-s", 10, *flags)
    written = (tmp_path / "py" / "excitation.yaml").read_text()
    assert written == (tmp_path / "cli" / "excitation.yaml").read_text()
    assert e["scenario"] == written
    assert e["harmonics"] == 3 and e["periods"] == 2 and e["condition"] > 1
    assert e["position_min"].shape == (3,)
    lim = splitloop.load_urdf(urdf).limits
    assert np.all(e["position_min"] >= lim["lower"]) and np.all(e["position_max"] <= lim["upper"])
    # run it (the CLI), then identify from its log: the same JSON and URDF
    cli("run", tmp_path / "cli" / "excitation.yaml", "--out", tmp_path / "run")
    log = tmp_path / "run" / "log.csv"
    r = splitloop.identify(log, urdf, out=tmp_path / "py.urdf", json=tmp_path / "py.json",
                           cutoff_hz=8.0)
    cli("identify", log, "--robot", urdf, "--out", tmp_path / "cli.urdf", "--json",
        tmp_path / "cli.json", "--cutoff-hz", 8)
    theirs = json.loads((tmp_path / "cli.json").read_text())
    ours = json.loads((tmp_path / "py.json").read_text())
    assert without(ours, "seconds") == without(theirs, "seconds")
    assert without(r, "seconds", "urdf", "signals", "warnings", "estimate", "std_dev",
                   "relative_std_pct", "joint_relative_std_pct", "sigma_nm") == \
        without(theirs, "seconds", "sigma_nm")
    assert np.array_equal(r["sigma_nm"], theirs["sigma_nm"])
    assert r["urdf"] == (tmp_path / "cli.urdf").read_text() == (tmp_path / "py.urdf").read_text()
    assert r["estimate"].tolist() == [p["estimate"] for p in theirs["base_parameters"]]
    s = r["signals"]
    assert len(s["t"]) == theirs["samples"]
    assert s["q"].shape == (len(s["t"]), 3) and s["predicted"].shape == s["tau"].shape
    assert not s["tau"].flags.owndata  # a view into the C++ result
    assert s["used"].dtype == bool and s["used"].shape == s["q"].shape
    assert np.all(np.isnan(s["predicted"][~s["used"]]))
    err = np.where(s["used"], s["predicted"] - s["tau"], 0.0)
    rms = np.sqrt(np.sum(err ** 2, axis=0) / np.sum(s["used"], axis=0))
    assert np.allclose(rms, theirs["self_validation"]["rms_error_nm"], rtol=1e-6)
    # tune with the identification's certainty: the same gains as the program's
    scenario = os.path.join(SOURCE, "config", "experiments", "table2.yaml")
    t = splitloop.tune(scenario, model_error_from=tmp_path / "cli.json", out=tmp_path / "py.yaml")
    out = cli("tune", scenario, "--model-error-from", tmp_path / "cli.json", "--out",
              tmp_path / "cli.yaml")
    body = lambda p: [l for l in p.read_text().splitlines() if not l.startswith("#")]
    assert body(tmp_path / "py.yaml") == body(tmp_path / "cli.yaml")
    row = {line.split()[0]: line.split() for line in out.splitlines() if line[:1].isdigit()}
    for i, w in enumerate(t["w_max"]):
        assert f"{w:.0f}" == row[str(i + 1)][6]  # the table's W_max column
    assert t["w_max"].shape == (3,) and np.all(t["margin"] >= 2.0 - 1e-9)
    assert t["coupling"].shape == (3, 3) and t["placement"] == "split"
    assert t["given_w_max"].tolist() == [230, 1330, 10220]


def test_identification_and_tuning_refuse_what_the_programs_refuse(tmp_path):
    urdf = robot("smart3s2_planar.urdf")
    scenario = os.path.join(SOURCE, "config", "experiments", "table2.yaml")
    with pytest.raises(TypeError, match="unknown option 'harmonix'"):
        splitloop.excite(urdf, harmonix=3)
    with pytest.raises(RuntimeError, match="duration"):
        splitloop.excite(urdf, duration_s=-1)
    with pytest.raises(RuntimeError, match="cannot read"):
        splitloop.identify(tmp_path / "none.csv", urdf)
    with pytest.raises(TypeError, match="unknown option 'cutoff'"):
        splitloop.identify(tmp_path / "none.csv", urdf, cutoff=3)
    with pytest.raises(RuntimeError, match="one error box"):
        splitloop.tune(scenario, model_error_pct=5, model_error_from=tmp_path / "x.json")
    with pytest.raises(RuntimeError, match="error box is too large|too large an error box"):
        splitloop.tune(scenario, model_error_pct=80)
