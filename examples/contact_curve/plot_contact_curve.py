#!/usr/bin/python3
"""Plots the CSV files written by contact_curve (powdem examples/contact_curve).

  contact_curve.png       the paper's Fig. 3: N/N0 against h/h0 along the driven path, with an
                          inset that zooms on the tensile part of the last unloading branch
  contact_curve_fig2.png  the paper's Fig. 2: N/N0 (Eq. 12) against the normalised recovered
                          indentation h_u/h_u(0) (Eq. 10), one curve per c, each down to its snap

Usage: plot_contact_curve.py --fig3 contact_curve.csv --fig2 contact_curve_fig2.csv [--out-dir DIR]
Exit codes: 0 written, 3 matplotlib is not available (contact_curve reports it and goes on),
1 anything else.
"""

import argparse
import csv
import os
import secrets
import sys
from pathlib import Path


def save_atomically(fig, path, **options):
    """savefig to a temporary beside path, then rename: a kill never leaves a truncated PNG (the
    temporary is named as powdem's own, so a later run into the folder removes a stale one)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.partial-{os.getpid()}-{secrets.token_hex(8)}")
    try:
        fig.savefig(tmp, format="png", **options)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()

MATPLOTLIB_MISSING = 3


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"plot_contact_curve.py: {path} has no data rows")
    return rows


def column(rows, name, kind=float):
    return [kind(r[name]) for r in rows]


def tensile_window(h, n, state):
    """Index range [first, last] of the last run of unloading rows with N < 0, or None."""
    last = None
    for i in range(len(n) - 1, -1, -1):
        if state[i] == "unloading" and n[i] < 0:
            last = i
            break
    if last is None:
        return None
    first = last
    while first > 0 and state[first - 1] == "unloading" and n[first - 1] < 0:
        first -= 1
    return first, last


def plot_fig3(plt, path, out):
    from matplotlib.ticker import MaxNLocator

    rows = read_csv(path)
    h = column(rows, "h_over_h0")
    n = column(rows, "N_over_N0")
    state = column(rows, "state", str)

    fig, ax = plt.subplots(figsize=(7.5, 5.2), constrained_layout=True)
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.plot(h, n, color="tab:blue", lw=1.4, label="driven path")
    # Mark where the law changes branch.
    markers = {"plastic": ("tab:orange", "onset of plastic loading (h = h_y)"),
               "unloading": ("tab:green", "onset of unloading (adhesion step, Eq. 11)"),
               "detached": ("tab:red", "snap / separation (Eq. 13)"),
               "reformed": ("tab:purple", "re-contact, no adhesion")}
    seen = set()
    for i in range(1, len(state)):
        if state[i] != state[i - 1] and state[i] in markers:
            color, label = markers[state[i]]
            j = i - 1 if state[i] == "detached" else i  # the snap: last point still in contact
            ax.plot(h[j], n[j], "o", color=color, ms=5, label=None if state[i] in seen else label, zorder=3)
            seen.add(state[i])
    ax.set_xlabel("h / h0")
    ax.set_ylabel("N / N0")
    ax.set_title("Fig. 3: normal load along the path of overlaps")
    ax.legend(loc="upper left", fontsize=8)

    window = tensile_window(h, n, state)
    if window is not None:
        first, last = window
        # From a little above N = 0 to a little past the snap.
        zero = first - 1 if first > 0 else first
        x_lo, x_hi = sorted((h[zero], h[last]))
        width = max(x_hi - x_lo, 1e-12)
        x_lo -= 0.4 * width
        x_hi += 0.4 * width
        n_min = min(n[first:last + 1])
        ins = ax.inset_axes([0.40, 0.10, 0.36, 0.30])
        ins.axhline(0.0, color="0.6", lw=0.8)
        ins.plot(h, n, color="tab:blue", lw=1.2, marker=".", ms=2)
        ins.plot(h[last], n[last], "o", color="tab:red", ms=5)
        ins.set_xlim(x_lo, x_hi)
        ins.set_ylim(1.5 * n_min, -0.8 * n_min)
        ins.xaxis.set_major_locator(MaxNLocator(4))
        ins.tick_params(labelsize=7)
        ins.ticklabel_format(axis="both", style="sci", scilimits=(-3, 3), useOffset=False)
        ins.xaxis.get_offset_text().set_fontsize(7)
        ins.yaxis.get_offset_text().set_fontsize(7)
        # The paper's law snaps at the load minimum (Eq. 13); the displacement-consistent variant goes
        # past it and is lost where dh/da = 0.
        at_minimum = abs(n[last] - n_min) <= 1e-6 * abs(n_min)
        text = f"tensile part ({last - first + 1} points)\npull-off N/N0 = {n_min:.4g}"
        if not at_minimum:
            text += f"\ncontact lost at N/N0 = {n[last]:.4g}"
        ins.text(0.03, 0.95, text, transform=ins.transAxes, va="top", fontsize=7)
        ins.annotate("snap" if at_minimum else "contact lost", (h[last], n[last]), xytext=(6, -10),
                     textcoords="offset points", fontsize=7, color="tab:red")
        ax.indicate_inset_zoom(ins, edgecolor="0.3")
    save_atomically(fig, out, dpi=130)
    plt.close(fig)


def plot_fig2(plt, path, out):
    rows = read_csv(path)
    curves = {}
    for r in rows:
        curves.setdefault(float(r["c"]), []).append((float(r["hu_over_hu0"]), float(r["N_over_N0"]), r["snap"] == "1"))

    fig, (ax, zoom) = plt.subplots(1, 2, figsize=(11.0, 4.8), constrained_layout=True,
                                   gridspec_kw={"width_ratios": [1.3, 1.0]})
    y_min = 0.0
    x_zero_min = 1.0  # the smallest h_u/h_u(0) where a curve turns tensile
    for k, c in enumerate(sorted(curves)):
        pts = curves[c]
        u = [p[0] for p in pts]
        v = [p[1] for p in pts]
        color = "0.3" if c == 0 else f"C{k}"
        style = "--" if c == 0 else "-"
        label = "c = 0 (no adhesion)" if c == 0 else f"c = {c:g}"
        snaps = [p for p in pts if p[2]]
        for target in (ax, zoom):
            target.plot(u, v, style, color=color, lw=1.4, label=label)
            if snaps:
                target.plot(snaps[-1][0], snaps[-1][1], "o", color=color, ms=5)
        if snaps:
            y_min = min(y_min, snaps[-1][1])
        tensile = [p[0] for p in pts if p[1] < 0]
        if tensile:
            x_zero_min = min(x_zero_min, min(tensile))
    for target in (ax, zoom):
        target.axhline(0.0, color="0.6", lw=0.8)
        target.set_xlabel("h_u / h_u(0)   (normalised recovered indentation, Eq. 10)")
    ax.set_ylabel("N / N0   (Eq. 12)")
    ax.set_title("Fig. 2: Mesarovic-Johnson unloading, down to the snap (dots)", fontsize=10)
    ax.legend(loc="upper right", fontsize=8)
    zoom.set_xlim(max(0.0, x_zero_min - 0.05), 1.005)
    zoom.set_ylim(1.3 * y_min if y_min < 0 else -0.05, max(0.05, -1.0 * y_min))
    zoom.set_title("zoom on the tensile part", fontsize=10)
    save_atomically(fig, out, dpi=130)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--fig3", required=True, help="contact_curve.csv")
    parser.add_argument("--fig2", required=True, help="contact_curve_fig2.csv")
    parser.add_argument("--out-dir", default=".", help="where to write the PNG files")
    args = parser.parse_args()
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        print(f"plot_contact_curve.py: matplotlib is not available to {sys.executable}: {e}", file=sys.stderr)
        return MATPLOTLIB_MISSING
    plot_fig3(plt, args.fig3, os.path.join(args.out_dir, "contact_curve.png"))
    plot_fig2(plt, args.fig2, os.path.join(args.out_dir, "contact_curve_fig2.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
