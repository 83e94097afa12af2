#!/usr/bin/python3
"""Figures of `splitloop table2`, from OUT/results.json and OUT/traces/*.csv.

Run with the system python3 (Debian's matplotlib lives there):
    /usr/bin/python3 plots/plot_table2.py results/table2
Writes each figure of results.json's "figures" (id -> file name: the
report's manifest, study::report_figures): fig7, fig8, fig9, fig10 and, when
the studies ran, sweep_t_max, sweep_loss, beta.
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DEG = 180.0 / math.pi


def load_trace(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    header, data = rows[0], rows[1:]
    cols = {name: [float(r[i]) for r in data] for i, name in enumerate(header)}
    n = sum(1 for h in header if h.startswith("qd_"))
    return cols, n


def trace(out, results, ref, placement, t_max):
    for c in results["cases"]:
        if c["reference"] == ref and c["placement"] == placement and c["t_max_ms"] == t_max:
            return load_trace(os.path.join(out, c["trace"]))
    raise SystemExit(f"no trace for {ref} {placement} {t_max}")


def tracking(ax_column, cols, n, title):
    for j in range(n):
        ax = ax_column[j]
        ax.plot(cols["t"], [x * DEG for x in cols[f"qd_{j + 1}"]], "k--", lw=1, label="reference")
        ax.plot(cols["t"], [x * DEG for x in cols[f"q_{j + 1}"]], "C0", lw=1, label="actual")
        ax.set_ylabel(f"joint {j + 1} [deg]")
        ax.grid(alpha=0.3)
    ax_column[0].set_title(title)
    ax_column[-1].set_xlabel("t [s]")
    ax_column[0].legend(loc="best", fontsize=8)


def main(out):
    with open(os.path.join(out, "results.json")) as f:
        results = json.load(f)
    files = results["figures"]

    # Figure 7: step, central with jitter (left) vs split (right)
    c12, n = trace(out, results, "step", "central", 12)
    s30, _ = trace(out, results, "step", "split", 30)
    fig, axes = plt.subplots(n, 2, figsize=(11, 7), sharex=True)
    tracking([axes[j][0] for j in range(n)], c12, n, "central, jitter <= 12 ms")
    tracking([axes[j][1] for j in range(n)], s30, n, "split, jitter <= 30 ms")
    for j in range(n):
        axes[j][0].set_xlim(0, 3)
    fig.suptitle("Step reference (like the paper's Figure 7)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, files["fig7"]), dpi=110)
    plt.close(fig)

    # Figures 8, 9: sin and spline tracked by split
    for ref, name, fig_no in (("sin", files["fig8"], 8), ("spline", files["fig9"], 9)):
        cols, n = trace(out, results, ref, "split", 30)
        fig, axes = plt.subplots(n, 1, figsize=(9, 7), sharex=True)
        tracking(list(axes), cols, n, f"{ref} reference, split, jitter <= 30 ms (like Figure {fig_no})")
        fig.tight_layout()
        fig.savefig(os.path.join(out, name), dpi=110)
        plt.close(fig)

    # Figure 10: error of split (bold) vs central with delay (thin), sin
    c12, n = trace(out, results, "sin", "central", 12)
    s30, _ = trace(out, results, "sin", "split", 30)
    fig, axes = plt.subplots(n, 1, figsize=(9, 7), sharex=True)
    for j in range(n):
        ax = axes[j]
        ax.plot(c12["t"], c12[f"e_deg_{j + 1}"], "C3", lw=0.6, label="central, 12 ms")
        ax.plot(s30["t"], s30[f"e_deg_{j + 1}"], "k", lw=1.8, label="split, 30 ms")
        ax.set_ylabel(f"e{j + 1} [deg]")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle("Tracking error, sinusoidal reference (like Figure 10)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, files["fig10"]), dpi=110)
    plt.close(fig)

    studies = results.get("studies")
    if not studies:
        return

    def series(sweep, fixed_prefix):
        xs, ys = [], []
        for p in sweep["points"]:
            if p["values"][:-1] == fixed_prefix:
                xs.append(float(p["values"][-1]))
                ys.append(p["rms_deg"])
        order = sorted(range(len(xs)), key=lambda i: xs[i])
        return [xs[i] for i in order], [ys[i] for i in order]

    def rms_plot(ax, xs, ys, j, label, style):
        ax.plot(xs, [y[j] if y[j] is not None else float("nan") for y in ys], style, label=label)

    limits = studies["split_limits"]
    refs = [("step", "C2^-"), ("sin", "C0s-"), ("spline", "C1o-")]

    def ratio_panels(sweep, lifted, scale, xlabel, title, png, central=None):
        # solid: with the scenario's watchdog; dashed: its bound lifted (the law alone)
        fig, axes = plt.subplots(1, n, figsize=(13, 4.5))
        for ref, style in refs:
            c0 = limits[ref]["central_0ms_rms_deg"]
            for sw, ls, what in ((sweep, "-", "watchdog"), (lifted, "--", "watchdog lifted")):
                xs, ys = series(sw, [ref])
                for j in range(n):
                    axes[j].plot([x * scale for x in xs],
                                 [y[j] / c0[j] if y[j] is not None else float("nan") for y in ys],
                                 style.rstrip("-") + ls, label=f"split, {ref}, {what}",
                                 alpha=1.0 if ls == "-" else 0.7)
        if central is not None:
            xs, ys = series(central, [])
            c0 = limits["sin"]["central_0ms_rms_deg"]
            for j in range(n):
                axes[j].plot(xs, [y[j] / c0[j] for y in ys], "C3x--", label="central, sin")
        for j in range(n):
            axes[j].axhline(1.5, color="grey", ls=":", label="1.5 x")
            axes[j].set_yscale("log")
            axes[j].set_xlabel(xlabel)
            axes[j].set_title(f"joint {j + 1}")
            axes[j].grid(alpha=0.3, which="both")
        axes[0].set_ylabel("RMS / RMS(central, 0 ms)")
        axes[0].legend(fontsize=6)
        fig.suptitle(title)
        fig.tight_layout()
        fig.savefig(os.path.join(out, png), dpi=110)
        plt.close(fig)

    ratio_panels(studies["t_max"], studies["t_max_unguarded"], 1.0, "T_max [ms]",
                 "Split (and central) against central at 0 ms, vs T_max", files["sweep_t_max"],
                 central=studies["t_max_central"])
    ratio_panels(studies["loss"], studies["loss_unguarded"], 100.0, "loss [%]",
                 "Split at T_max 30 ms against central at 0 ms, vs loss", files["sweep_loss"])

    # beta
    fig, axes = plt.subplots(1, n, figsize=(13, 4))
    for form, style in (("paper", "C3o-"), ("compensated", "C0s-")):
        xb, yb = series(studies["beta"], [form])
        for j in range(n):
            ys_j = [min(y[j], 1e3) if y[j] is not None else float("nan") for y in yb]
            axes[j].plot(xb, ys_j, style, label=f"{form} form")
    for j in range(n):
        axes[j].axhline(5.0, color="grey", ls=":", label="unstable above ~5 deg")
        axes[j].set_yscale("log")
        axes[j].set_xscale("log")
        axes[j].set_xlabel("beta [1/s]")
        axes[j].set_title(f"joint {j + 1}")
        axes[j].grid(alpha=0.3, which="both")
    axes[0].set_ylabel("RMS error [deg] (central, 0 ms)")
    axes[0].legend(fontsize=8)
    fig.suptitle("Stability in beta of the two SOSM forms")
    fig.tight_layout()
    fig.savefig(os.path.join(out, files["beta"]), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit("usage: plot_table2.py OUT_FOLDER")
    main(sys.argv[1])
