#!/usr/bin/python3
"""Figure of `splitloop networks`: per profile, the worst joint's RMS error
against the mean burst length laid over it, one line per configuration
(placement, watchdog, replicas); a burst length of 0 (the profile as shipped)
is drawn at 1 ms on the log axis.

    /usr/bin/python3 plots/plot_networks.py results/networks/results.json results/networks/networks.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(path, png):
    with open(path) as f:
        s = json.load(f)
    profiles = s["profiles"]
    fig, axes = plt.subplots(1, len(profiles), figsize=(4.2 * len(profiles), 4), squeeze=False,
                             sharey=True)
    for k, profile in enumerate(profiles):
        ax = axes[0][k]
        lines = {}
        for p in s["points"]:
            if p["profile"] != profile:
                continue
            rms = [x for x in p["rms_deg"] if x is not None]
            lines.setdefault(p["label"], []).append((max(p["burst_ms"], 1.0), max(rms) if rms else float("nan")))
        for label, pts in sorted(lines.items()):
            pts.sort()
            ax.plot([t[0] for t in pts], [t[1] for t in pts], "o-", label=label)
        ideal = max(s["ideal_central_rms_deg"])
        ax.axhline(ideal, color="k", lw=0.8, ls=":", label="central, ideal network")
        ax.axhline(1.5 * ideal, color="k", lw=0.8, ls="--", label="1.5x that")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(profile)
        ax.set_xlabel("mean burst length [ms] (1: as shipped)")
        ax.grid(alpha=0.3, which="both")
    axes[0][0].set_ylabel(f"worst joint's RMS [deg], mean of {s['seeds']} seeds")
    axes[0][-1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(png, dpi=110)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: plot_networks.py results.json networks.png")
    main(sys.argv[1], sys.argv[2])
