"""`splitloop plan --cases` against an independent reference: a linear program.

For a fixed duration T, the jerk-limited motions of one joint sampled as N
pieces of constant jerk are a polytope in the N jerks: the position at T is
linear in them, and the limits and the end velocity and acceleration are
linear constraints. Its largest and smallest end positions (scipy's HiGHS)
bound what the joint can reach in T. The planned duration is the smallest
common one: at 0.999 T at least one joint must be unable to reach its
target, or the plan was more than 0.1 % slower than it had to be. (The
sampled polytope is a subset of all motions, so the LP can only err towards
"unreachable"; a fine N keeps that small.) The profiles the command writes
are checked against the limits and the target.

Run by CTest (tests/CMakeLists.txt) with SPLITLOOP_BIN pointing at the program.
"""
import csv
import math
import os
import random
import subprocess

import numpy as np
import pytest
from scipy.optimize import linprog

BIN = os.environ.get("SPLITLOOP_BIN", "build/release/apps/splitloop")
N = 240  # pieces of constant jerk in the linear program


def lp_reach(T, v0, a0, v1, V, A, J):
    """(smallest, largest) displacement reachable in T, or None if none is."""
    h = T / N
    # a_k, v_k, p_k after k pieces, linear in the jerks: rows of these matrices
    Aa = np.zeros((N + 1, N))
    Av = np.zeros((N + 1, N))
    Ap = np.zeros((N + 1, N))
    ca = np.zeros(N + 1)
    cv = np.zeros(N + 1)
    cp = np.zeros(N + 1)
    ca[0], cv[0] = a0, v0
    for k in range(N):
        Aa[k + 1] = Aa[k]
        Aa[k + 1, k] += h
        ca[k + 1] = ca[k]
        Av[k + 1] = Av[k] + h * Aa[k]
        Av[k + 1, k] += h * h / 2
        cv[k + 1] = cv[k] + h * ca[k]
        Ap[k + 1] = Ap[k] + h * Av[k] + h * h / 2 * Aa[k]
        Ap[k + 1, k] += h ** 3 / 6
        cp[k + 1] = cp[k] + h * cv[k] + h * h / 2 * ca[k]
    A_ub = np.vstack([Aa[1:], -Aa[1:], Av[1:], -Av[1:]])
    b_ub = np.concatenate([A - ca[1:], A + ca[1:], V - cv[1:], V + cv[1:]])
    A_eq = np.vstack([Aa[N], Av[N]])
    b_eq = np.array([-ca[N], v1 - cv[N]])
    out = []
    for sign in (1, -1):
        r = linprog(sign * Ap[N], A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_eq,
                    bounds=[(-J, J)] * N, method="highs")
        if r.status == 2:  # infeasible: the end velocity cannot be had in T
            return None
        assert r.status == 0, r.message
        out.append(Ap[N] @ r.x + cp[N])
    return out[0], out[1]


def random_cases(rng, count, joints):
    cases = []
    for k in range(count):
        row = {}
        for i in range(1, joints + 1):
            V, A, J = rng.uniform(0.3, 3), rng.uniform(0.5, 10), rng.uniform(2, 60)
            while True:
                v, a = rng.uniform(-V, V), rng.uniform(-A, A)
                if abs(v + a * abs(a) / (2 * J)) <= V:
                    break
            q0 = rng.uniform(-1, 1)
            near = k % 2 == 0  # targets a joint moving the wrong way must turn back for
            row.update({f"q0_{i}": q0, f"v0_{i}": v, f"a0_{i}": a,
                        f"q1_{i}": q0 + rng.uniform(-1, 1) * (V * V / A if near else 2),
                        f"v1_{i}": rng.uniform(-V, V) if k % 3 == 0 else 0.0,
                        f"vmax_{i}": V, f"amax_{i}": A, f"jmax_{i}": J})
        cases.append(row)
    return cases


def plan(tmp_path, cases, dt=None):
    src = tmp_path / "cases.csv"
    with open(src, "w", newline="") as f:
        names = list(cases[0].keys())
        random.Random(1).shuffle(names)  # the columns in any order
        w = csv.DictWriter(f, fieldnames=names)
        w.writeheader()
        for c in cases:
            w.writerow({k: repr(v) for k, v in c.items()})
    out = tmp_path / "out.csv"
    cmd = [BIN, "plan", "--cases", str(src), "--out", str(out)]
    if dt:
        cmd += ["--profiles", str(tmp_path / "profiles"), "--dt", str(dt)]
    subprocess.run(cmd, check=True, capture_output=True)
    with open(out) as f:
        return list(csv.DictReader(f))


@pytest.mark.parametrize("joints", [1, 2, 3])
def test_no_shorter_common_duration_exists(tmp_path, joints):
    rng = random.Random(joints)
    cases = random_cases(rng, 24 if joints == 1 else 12, joints)
    rows = plan(tmp_path, cases)
    assert len(rows) == len(cases)
    for k, (c, r) in enumerate(zip(cases, rows)):
        assert r["status"] == "ok", (k, r)
        T = float(r["duration_s"])
        assert float(r["compute_us"]) > 0
        if T < 1e-3:
            continue
        shorter = 0.999 * T
        blocked = []
        for i in range(1, joints + 1):
            reach = lp_reach(shorter, c[f"v0_{i}"], c[f"a0_{i}"], c[f"v1_{i}"],
                             c[f"vmax_{i}"], c[f"amax_{i}"], c[f"jmax_{i}"])
            dp = c[f"q1_{i}"] - c[f"q0_{i}"]
            blocked.append(reach is None or not (reach[0] - 1e-9 <= dp <= reach[1] + 1e-9))
        assert any(blocked), f"case {k + 1}: every joint can reach its target in {shorter} s < {T} s"


def test_profiles_keep_the_limits_and_end_at_the_target(tmp_path):
    rng = random.Random(7)
    cases = random_cases(rng, 10, 3)
    rows = plan(tmp_path, cases, dt=0.002)
    for k, (c, r) in enumerate(zip(cases, rows)):
        with open(tmp_path / "profiles" / f"case_{k + 1}.csv") as f:
            samples = list(csv.DictReader(f))
        T = float(r["duration_s"])
        assert float(samples[-1]["t"]) == T  # the last row exactly at the duration
        assert float(samples[0]["t"]) == 0.0
        assert len(samples) == math.ceil(T / 0.002 - 1e-9) + 1
        for i in range(1, 4):
            for key, limit in (("v", c[f"vmax_{i}"]), ("a", c[f"amax_{i}"]), ("j", c[f"jmax_{i}"])):
                worst = max(abs(float(s[f"{key}_{i}"])) for s in samples)
                assert worst <= limit * (1 + 1e-9), (k, key, i, worst, limit)
            assert float(samples[0][f"q_{i}"]) == c[f"q0_{i}"]
            assert float(samples[-1][f"q_{i}"]) == pytest.approx(c[f"q1_{i}"], abs=1e-12)
            assert float(samples[-1][f"v_{i}"]) == pytest.approx(c[f"v1_{i}"], abs=1e-12)
            # consecutive samples agree with the sampled derivatives (a real motion)
            for s0, s1 in zip(samples, samples[1:]):
                dt = float(s1["t"]) - float(s0["t"])
                mid_v = (float(s0[f"v_{i}"]) + float(s1[f"v_{i}"])) / 2
                dq = float(s1[f"q_{i}"]) - float(s0[f"q_{i}"])
                assert abs(dq - mid_v * dt) <= c[f"jmax_{i}"] * dt ** 3 + c[f"amax_{i}"] * dt ** 2


def test_refused_rows_say_why_in_one_word(tmp_path):
    rows = plan(tmp_path, [
        {"q0_1": 0, "v0_1": 0, "a0_1": 0, "q1_1": 1, "v1_1": 0, "vmax_1": 1, "amax_1": 1, "jmax_1": 1},
        {"q0_1": 0, "v0_1": 0, "a0_1": 0, "q1_1": 1, "v1_1": 2, "vmax_1": 1, "amax_1": 1, "jmax_1": 1},
        {"q0_1": 0, "v0_1": 0, "a0_1": 0, "q1_1": 1, "v1_1": 0, "vmax_1": 1, "amax_1": -1, "jmax_1": 1},
        {"q0_1": float("nan"), "v0_1": 0, "a0_1": 0, "q1_1": 1, "v1_1": 0, "vmax_1": 1, "amax_1": 1, "jmax_1": 1},
    ])
    assert [r["status"] for r in rows] == ["ok", "target-too-fast", "bad-limits", "not-finite"]
    assert math.isnan(float(rows[1]["duration_s"]))
