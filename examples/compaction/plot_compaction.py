#!/usr/bin/env python3
"""Plots the mean pressure against the relative density of a compaction_demo run (powdem
examples/compaction): history.csv and summary.json in, one PNG with three panels out:

  (a) the whole path: gas phase, compaction to D0, unloading, tension (P in MPa);
  (b) unloading: P against D from D0 down to zero pressure, with the unloaded densities that the
      springback of Eq. 18 (cohesionless) and Eq. 21 (adhesive, c-bar) predict, and the coordination Z;
  (c) the tensile end: P in kPa around zero pressure, through the failure pressure pf, with Z.

Usage: plot_compaction.py --history history.csv --summary summary.json --out pressure_density.png
Exit codes: 0 written, 3 matplotlib is not available (compaction_demo reports it and goes on),
1 anything else.
"""

import argparse
import csv
import json
import math
import sys

MATPLOTLIB_MISSING = 3

STAGE_STYLE = {
    "gas": ("tab:gray", "gas phase (fast rate)"),
    "compaction": ("tab:blue", "compaction"),
    "unloading": ("tab:green", "unloading"),
    "tension": ("tab:red", "tension"),
}


def read_history(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"plot_compaction.py: {path} has no data rows")
    return rows


def series(rows, stage, x="relative_density", y="mean_pressure"):
    picked = [r for r in rows if r["stage"] == stage]
    return [float(r[x]) for r in picked], [float(r[y]) for r in picked]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--history", required=True)
    parser.add_argument("--summary", required=True)
    parser.add_argument("--out", required=True)
    args = parser.parse_args()

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("plot_compaction.py: matplotlib is not available", file=sys.stderr)
        return MATPLOTLIB_MISSING

    rows = read_history(args.history)
    with open(args.summary) as f:
        summary = json.load(f)
    d0 = summary["compacted"]["relative_density"]
    p0_compaction = summary["compacted"]["mean_pressure"]
    springback = summary["springback"]
    pf = summary["tension"]["failure_pressure"]
    d_pf = summary["tension"]["relative_density_at_failure"]
    d_unloaded = summary["unloaded"]["relative_density"]
    c_bar = summary["compacted"]["mean_adhesion_parameter"]
    opts = summary["options"]

    fig, axes = plt.subplots(1, 3, figsize=(16, 5.0), constrained_layout=True)
    title = (f"powdem compaction_demo: {opts['particles']} particles, Fig. 3 material, w = {opts['work_of_adhesion']:g} J/m$^2$, "
             f"$\\mu$ = {opts['friction']:g}, |rate| = {opts['strain_rate']:g} 1/s (gas phase x{opts['gas_rate_factor']:g}, "
             f"final x{opts['final_rate_factor']:g}), mass scaling {opts['mass_scaling']:g}")
    fig.suptitle(title, fontsize=11)

    # (a) the whole path
    ax = axes[0]
    for stage, (color, label) in STAGE_STYLE.items():
        d, p = series(rows, stage)
        if d:
            ax.plot(d, [v / 1e6 for v in p], color=color, lw=1.5, label=label)
    dg, pg = series(rows, "gas")
    if dg:
        ax.annotate("collisions of the\nfast gas phase", xy=(dg[-1], pg[-1] / 1e6), xytext=(dg[-1] - 0.12, 60),
                    fontsize=8, color="0.35", arrowprops=dict(arrowstyle="->", color="0.5"))
    ax.axvline(0.637, color="0.5", ls=":", lw=1)
    ax.text(0.637, 0.97, " $D_i$ = 0.637", transform=ax.get_xaxis_transform(), va="top", fontsize=8, color="0.35")
    ax.axhline(0, color="0.6", lw=0.8)
    ax.set_xlabel("relative density D")
    ax.set_ylabel("mean pressure P (MPa)")
    ax.set_title("(a) compaction, unloading, tension")
    ax.legend(loc="upper left", fontsize=8)

    # (b) unloading, with the closed-form unloaded densities D_u = D0 exp(-e_u)
    ax = axes[1]
    d, p = series(rows, "unloading")
    d = [d0] + d
    p = [p0_compaction] + p
    ax.plot(d, [v / 1e6 for v in p], color="tab:green", lw=1.5, marker=".", ms=3, label="unloading (simulation)")
    dt, pt = series(rows, "tension")
    ax.plot(dt, [v / 1e6 for v in pt], color="tab:red", lw=1.5, label="tension")
    ax.axhline(0, color="0.6", lw=0.8)
    marks = [("simulation", springback["simulation"], "tab:green", "-"),
             ("Eq. 18 (no adhesion)", springback["eq18_cohesionless"], "k", "--")]
    if springback.get("eq21_adhesive") is not None:
        marks.append((f"Eq. 21 ($\\bar c$ = {c_bar:.2g})", springback["eq21_adhesive"], "tab:purple", ":"))
    for label, e, color, ls in marks:
        ax.axvline(d0 * math.exp(-e), color=color, ls=ls, lw=1.1, label=f"$D_u$, {label}: e$_u$ = {e:.4f}")
    ax.set_xlabel("relative density D")
    ax.set_ylabel("mean pressure P (MPa)")
    ax.set_title("(b) unloading from $D_0$ = %.3f to P = 0" % d0)
    ax.invert_xaxis()  # unloading runs from right to left in (a); here left to right
    ax.legend(loc="lower left", fontsize=7.5)
    zx, zy = series(rows, "unloading", y="coordination")
    tz = series(rows, "tension", y="coordination")
    twin = ax.twinx()
    twin.plot(zx + tz[0], zy + tz[1], color="0.45", ls="--", lw=1)
    twin.set_ylabel("coordination Z (dashed)", color="0.35")

    # (c) the tensile end: around zero pressure, in kPa
    ax = axes[2]
    du, pu = series(rows, "unloading")
    window = [(x, y) for x, y in zip(du, pu) if abs(y) <= 20 * pf] if pf > 0 else list(zip(du, pu))[-20:]
    if window:
        ax.plot([x for x, _ in window], [y / 1e3 for _, y in window], color="tab:green", lw=1.5, marker=".", ms=4,
                label="unloading")
    ax.plot(dt, [v / 1e3 for v in pt], color="tab:red", lw=1.5, marker=".", ms=4, label="tension")
    ax.axhline(0, color="0.6", lw=0.8)
    if pf > 0 and d_pf is not None:
        ax.plot([d_pf], [-pf / 1e3], "kv", ms=7, label=f"$p_f$ = {pf / 1e3:.3g} kPa, $p_f/p_0$ = {summary['tension']['failure_pressure_over_p0']:.2g}")
    ax.axvline(d_unloaded, color="tab:green", ls=":", lw=1)
    ax.set_xlabel("relative density D")
    ax.set_ylabel("mean pressure P (kPa)")
    ax.set_title("(c) end of unloading and tensile failure")
    ax.invert_xaxis()
    ax.legend(loc="upper right", fontsize=8)
    twin = ax.twinx()
    zw = [(float(r["relative_density"]), float(r["coordination"])) for r in rows
          if r["stage"] in ("unloading", "tension") and (r["stage"] == "tension" or abs(float(r["mean_pressure"])) <= 20 * pf)]
    twin.plot([x for x, _ in zw], [z for _, z in zw], color="0.45", ls="--", lw=1)
    twin.set_ylabel("coordination Z (dashed)", color="0.35")

    fig.savefig(args.out, dpi=130)
    return 0


if __name__ == "__main__":
    sys.exit(main())
