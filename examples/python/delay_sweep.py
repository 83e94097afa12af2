#!/usr/bin/python3
"""Sweeps the network's delay bound for the central and the split placement
and plots the tracking error against it, from Python (docs/python.md): the
shape of the paper's Table 2, one point per delay.

    PYTHONPATH=PREFIX/lib/python3/dist-packages /usr/bin/python3 delay_sweep.py \
        PREFIX/share/splitloop/config/experiments/table2.yaml out.png [--quick]

Debian's matplotlib belongs to the system python3 (/usr/bin/python3)."""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import splitloop  # noqa: E402


def main():
    if len(sys.argv) < 3:
        print(__doc__)
        return 2
    scenario, png = sys.argv[1], sys.argv[2]
    quick = "--quick" in sys.argv[3:]
    delays = [0, 10, 20, 30] if quick else list(range(0, 61, 5))
    fixed = {"duration_s": 4, "settling_s": 1} if quick else {}
    result = splitloop.sweep(scenario, {"network.t_max_ms": delays,
                                        "placement": ["central", "split"], **fixed},
                             seeds=1 if quick else 3)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharex=True)
    for placement, style in (("central", "o-"), ("split", "s--")):
        points = [p for p in result["points"] if p["values"][1] == placement]
        x = np.array([float(p["values"][0]) for p in points])
        rms = np.array([p["rms_deg"] for p in points])  # the seeds' mean: a row per delay, a column per joint
        for joint in range(rms.shape[1]):
            axes[0 if placement == "central" else 1].plot(x, rms[:, joint], style,
                                                          label=f"joint {joint + 1}")
    for ax, placement in zip(axes, ("central", "split")):
        ax.set_title(placement)
        ax.set_xlabel("delay bound T_max [ms]")
        ax.set_ylabel("RMS tracking error [deg]")
        ax.set_yscale("log")
        ax.legend()
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    worst = max(max(p["rms_deg"]) for p in result["points"])
    print(f"{result['runs']} runs, {len(result['points'])} points; worst mean RMS {worst:.3f} deg; "
          f"wrote {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
