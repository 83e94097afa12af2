#!/usr/bin/python3
"""Plot of `splitloop plan`: q, q', q'' and q''' of every joint against time,
from the profile CSV the command wrote (columns t, q_i, v_i, a_i, j_i).

    /usr/bin/python3 plots/plot_profile.py plan.csv plan.png
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(path, png):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    t = [float(r["t"]) for r in rows]
    n = sum(1 for k in rows[0] if k.startswith("q_"))
    quantities = [("q", "q [rad]"), ("v", "q' [rad/s]"), ("a", "q'' [rad/s^2]"), ("j", "q''' [rad/s^3]")]
    fig, axes = plt.subplots(len(quantities), 1, figsize=(8, 9), sharex=True)
    for ax, (key, label) in zip(axes, quantities):
        for i in range(1, n + 1):
            ax.plot(t, [float(r[f"{key}_{i}"]) for r in rows], label=f"joint {i}",
                    drawstyle="steps-post" if key == "j" else "default")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best", fontsize="small")
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(f"time-optimal motion, {t[-1]:.6g} s")
    fig.tight_layout()
    fig.savefig(png, dpi=110)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
