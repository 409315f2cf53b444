#!/usr/bin/python3
"""Plots of one powdem-compact run folder.

    plot_compact.py OUT_DIR

pressure_density.png: mean pressure against relative density through loading, unloading and tension
(the paper's Fig. 4). onset.png: the compaction near jamming, the mean pressure (log), Z and the
never-yielded contact fraction against D, with the jamming and first-plastic densities. Closed die also stress_strain.png: sigma_33 and sigma_11 against the axial
strain through loading and unloading (Fig. 9). Exit code 3: matplotlib is not installed.
"""
import csv
import json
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

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.exit(3)


def read_history(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k, v in r.items():
            if k != "stage":
                r[k] = float(v)
    return rows


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: plot_compact.py OUT_DIR")
    out = Path(sys.argv[1])
    rows = read_history(out / "history.csv")
    summary = json.loads((out / "summary.json").read_text())
    colours = {"gas": "0.6", "compaction": "C0", "unloading": "C1", "settle": "C2", "tension": "C3"}

    fig, (ax, inset) = plt.subplots(1, 2, figsize=(10, 4.2))
    for stage, colour in colours.items():
        sel = [r for r in rows if r["stage"] == stage]
        if sel:
            for a in (ax, inset):
                a.plot([r["relative_density"] for r in sel], [r["mean_pressure"] / 1e6 for r in sel], color=colour, label=stage)
    ax.set_xlabel("relative density D")
    ax.set_ylabel("mean pressure P (MPa)")
    ax.set_title(f"{summary['experiment']}: D0 = {summary['relative_density_initial']:.3f} (Fig. 4)")
    ax.legend()
    # The unloaded end at the scale of the tensile strength: |P| below a few pf.
    pf = summary.get("tensile_failure_pressure") or 0.0
    scale = max(4 * pf, 1e-4 * summary["compaction_pressure"])
    tail = [r for r in rows if r["stage"] in ("unloading", "settle", "tension") and abs(r["mean_pressure"]) < scale]
    if tail:
        inset.set_xlim(min(r["relative_density"] for r in tail), max(r["relative_density"] for r in tail))
        lo = min(r["mean_pressure"] for r in tail) / 1e6
        hi = max(r["mean_pressure"] for r in tail) / 1e6
        inset.set_ylim(lo - 0.1 * (hi - lo + 1e-9), hi + 0.1 * (hi - lo + 1e-9))
    inset.axhline(0, color="k", lw=0.5)
    inset.set_xlabel("relative density D")
    inset.set_title("near zero pressure: springback and pf")
    fig.tight_layout()
    save_atomically(fig, out / "pressure_density.png", dpi=110)

    comp = [r for r in rows if r["stage"] in ("gas", "compaction")]
    if comp:
        fig, (top, bottom) = plt.subplots(2, 1, figsize=(6, 6), sharex=True)
        loaded = [r for r in comp if r["mean_pressure"] > 0]
        top.semilogy([r["relative_density"] for r in loaded], [r["mean_pressure"] for r in loaded], color="C0")
        top.set_ylabel("mean pressure P (Pa)")
        bottom.plot([r["relative_density"] for r in comp], [r["elastic_contact_fraction"] for r in comp], color="C1",
                    label="never-yielded contact fraction")
        z = bottom.twinx()
        z.plot([r["relative_density"] for r in comp], [r["coordination"] for r in comp], color="C2", label="Z")
        z.set_ylabel("coordination Z")
        for key, style, text in (("jamming_density", "--", "jamming"), ("first_plastic_density", ":", "first plastic")):
            if summary.get(key):
                for a in (top, bottom):
                    a.axvline(summary[key], color="k", ls=style, lw=0.8)
                top.text(summary[key], top.get_ylim()[1], f" {text} {summary[key]:.3f}", fontsize=7, va="top", rotation=90)
        bottom.axvline(0.637, color="0.5", lw=0.8)
        bottom.set_xlabel("relative density D (grey: D_i = 0.637 of Eq. 16)")
        bottom.set_ylabel("never-yielded fraction")
        lo = (summary.get("jamming_density") or 0.6) - 0.04
        bottom.set_xlim(lo, min(summary["relative_density_initial"], lo + 0.16))
        top.set_title("compaction through jamming")
        fig.tight_layout()
        save_atomically(fig, out / "onset.png", dpi=110)
        plt.close(fig)

    if summary["experiment"] == "closed-die":
        fig, ax = plt.subplots(figsize=(6, 4.2))
        sel = [r for r in rows if r["stage"] in ("compaction", "unloading")]
        e33 = [-r["strain_zz"] for r in sel]
        ax.plot(e33, [r["stress_zz"] / 1e6 for r in sel], label="sigma_33 (axial)")
        ax.plot(e33, [0.5 * (r["stress_xx"] + r["stress_yy"]) / 1e6 for r in sel], label="(sigma_11 + sigma_22)/2")
        ax.set_xlabel("axial compressive strain -E_33")
        ax.set_ylabel("stress (MPa)")
        ax.set_title(f"closed die, {summary['unloading']} unloading (Fig. 9)")
        ax.legend()
        fig.tight_layout()
        save_atomically(fig, out / "stress_strain.png", dpi=110)


if __name__ == "__main__":
    main()
