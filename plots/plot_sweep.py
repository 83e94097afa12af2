#!/usr/bin/python3
"""Plot of `splitloop sweep`: mean RMS per joint against the first swept key,
one line per combination of the other keys.

    /usr/bin/python3 plots/plot_sweep.py results/sweep/sweep.json results/sweep/sweep.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(path, png):
    with open(path) as f:
        s = json.load(f)
    x_key = s["axes"][0]["key"]
    lines = {}
    for p in s["points"]:
        label = ", ".join(f"{a['key']}={v}" for a, v in zip(s["axes"][1:], p["values"][1:]))
        try:
            x = float(p["values"][0])
        except ValueError:
            x = p["values"][0]
        lines.setdefault(label, []).append((x, p["rms_deg"]))
    n = len(next(iter(lines.values()))[0][1])
    fig, axes = plt.subplots(1, n, figsize=(4.3 * n, 4), squeeze=False)
    for label, pts in lines.items():
        pts.sort(key=lambda t: t[0] if isinstance(t[0], float) else str(t[0]))
        for j in range(n):
            axes[0][j].plot([t[0] for t in pts], [t[1][j] if t[1][j] is not None else float("nan") for t in pts],
                            "o-", label=label or "RMS")
    for j in range(n):
        axes[0][j].set_title(f"joint {j + 1}")
        axes[0][j].set_xlabel(x_key)
        axes[0][j].set_yscale("log")
        axes[0][j].grid(alpha=0.3, which="both")
    axes[0][0].set_ylabel(f"RMS error [deg], mean of {s['seeds']} seeds")
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=110)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        raise SystemExit("usage: plot_sweep.py SWEEP_JSON OUT_PNG")
    main(sys.argv[1], sys.argv[2])
