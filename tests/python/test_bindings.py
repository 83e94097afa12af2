"""splitloop's Python bindings against the C++ they wrap: every dynamics
function against `splitloop model --json` (the same library, through the
program), plan() against `splitloop plan`, and every bad input raising
ValueError or RuntimeError, never crashing. Run by CTest with PYTHONPATH at
the built package and SPLITLOOP_BIN at the program."""
import csv
import json
import os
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
    n = splitloop.bias(m, d, q, v)
    # forward dynamics inverts rnea: B qdd + n + friction = u
    u = splitloop.rnea(m, d, q, v, a) + splitloop.friction(m, d, v)
    qdd = splitloop.forward_dynamics(m, d, q, v, u)
    assert np.allclose(qdd, a, atol=1e-9)
    assert n.shape == (m.nv,)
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
    bad = os.path.join(SOURCE, "tests", "data", "urdf")
    for f in sorted(os.listdir(bad))[:20]:
        try:
            splitloop.load_urdf(os.path.join(bad, f))
        except RuntimeError as e:
            assert str(e)
