#!/usr/bin/python3
"""One splitloop.rnea call from Python on the SMART3-S2 beside one numpy.add
of two 3-vectors into an output array, measured in the same run: 30
repetitions of 10^5 calls each, per-call time median / p99 / max over the
repetitions, and the ratio of medians (rnea / add: the binding's cost in
units of the cheapest numpy call).

    PYTHONPATH=build/release/python /usr/bin/python3 bench/python_bench.py [--quick]

--quick (the smoke test): 3 repetitions of 2000 calls.
"""
import os
import sys
import timeit

import numpy as np

import splitloop

here = os.path.dirname(os.path.abspath(__file__))
m = splitloop.load_urdf(os.path.join(here, "..", "config", "robots", "smart3s2_planar.urdf"))
d = splitloop.Data(m)
q, v, a = np.array([0.1, 0.2, 0.3]), np.array([0.5, -0.4, 0.3]), np.array([1.0, 2.0, 3.0])
out = np.empty(3)
calls, reps = (2000, 3) if "--quick" in sys.argv[1:] else (100000, 30)
rows = {}
for name, stmt in (("splitloop.rnea (smart3s2)", lambda: splitloop.rnea(m, d, q, v, a)),
                   ("numpy.add(x, y, out=z)", lambda: np.add(q, a, out=out))):
    t = sorted(timeit.timeit(stmt, number=calls) / calls * 1e6 for _ in range(reps))
    rows[name] = t
    print(f"{name:28s} median {t[reps // 2]:.3f} us  p99 {t[int(0.99 * (reps - 1))]:.3f}  max {t[-1]:.3f}")
r, n = rows["splitloop.rnea (smart3s2)"], rows["numpy.add(x, y, out=z)"]
print(f"ratio rnea / add: {r[reps // 2] / n[reps // 2]:.2f}x (median)")
