#!/usr/bin/python3
"""The particle-count effect on the paper's figures: two seed_scatter.py tables of the same plan,
a small size with several seeds and a large one, run by run and figure by figure.

    size_effect.py --small scatter400/scatter.csv --large scatter4000/scatter.csv --out size_effect.md

For each figure's quantity and run: the small size's mean +- std over its seeds, the large size's
mean, their relative difference, and z = (large - small) / std_small, the difference in units of
the small size's seed scatter (|z| < 2: within it). A summary line per figure gives the range of
the relative difference and the largest |z|. Writes the Markdown (a temporary file renamed into
place) and prints the summary.
"""
import argparse
import csv
import math
import os
import sys
import tempfile

# figure -> (quantity in scatter.csv, label, the runs it covers: a predicate on the run name)
W05 = lambda r: r.startswith("isostatic_") and "_f0_" in r and r.endswith("_w0.5")
FIG3_080 = lambda r: r.startswith("isostatic_fig3_D0.80_f0_w")
FIGURES = [
    ("Fig. 5", "springback_over_eq18", "e_u/e0u", lambda r: W05(r) or FIG3_080(r)),
    ("Fig. 5", "springback_over_eq21", "e_u/Eq. 21", lambda r: W05(r) or FIG3_080(r)),
    ("Fig. 6", "contact_loss", "Delta Z", lambda r: W05(r) or FIG3_080(r)),
    ("Fig. 7", "contact_radius_ratio_unloaded", "a/a0", lambda r: W05(r) or FIG3_080(r)),
    ("Fig. 8", "pf_over_p0", "pf/p0", lambda r: W05(r) or FIG3_080(r)),
    ("Fig. 10", "springback_axial_over_transverse", "axial/transverse", lambda r: r.startswith("closed-die_")),
    ("Fig. 11", "springback", "e_u", lambda r: r.startswith("isostatic_fig3") and "_f0_" not in r),
    ("Fig. 12", "pf_over_homogeneous_same_seed", "pf / homogeneous", lambda r: r.startswith("isostatic_fig3") and "_f0_" not in r),
    ("onset", "jamming_density", "D_J", lambda r: W05(r)),
]


def read(path):
    if not os.path.isfile(path):
        sys.exit(f"size_effect.py: {path} does not exist (seed_scatter.py writes it)")
    out = {}
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            out[(r["run"], r["quantity"])] = (int(r["n"]), float(r["mean"]), float(r["std"]))
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--small", required=True, help="seed_scatter.py's scatter.csv at the small size")
    p.add_argument("--large", required=True, help="the same at the large size")
    p.add_argument("--small-label", default="400")
    p.add_argument("--large-label", default="4000")
    p.add_argument("--out", required=True, help="the Markdown file to write")
    a = p.parse_args()
    small, large = read(a.small), read(a.large)
    md, summary = [], []
    for figure, quantity, label, covers in FIGURES:
        rows, rel, zs = [], [], []
        for (run, q), (n, m, s) in sorted(small.items()):
            if q != quantity or not covers(run) or (run, q) not in large:
                continue
            nl, ml, _ = large[(run, q)]
            r = ml / m - 1 if m else float("nan")
            z = (ml - m) / s if s > 0 else float("nan")
            rel.append(r)
            if math.isfinite(z):
                zs.append(z)
            rows.append(f"| {run} | {m:.4g} +- {s:.2g} ({n}) | {ml:.4g} ({nl}) | {r:+.1%} | {z:+.1f} |")
        if not rows:
            continue
        worst = max(zs, key=abs) if zs else float("nan")
        line = (f"{figure} {label}: {len(rows)} runs, {a.large_label}/{a.small_label} - 1 from {min(rel):+.1%} to "
                f"{max(rel):+.1%}, largest |z| {abs(worst):.1f}")
        summary.append(line)
        md += [f"### {figure}: {label}", "", line, "",
               f"| run | {a.small_label}: mean +- std (seeds) | {a.large_label} (seeds) | relative | z |", "|---|---|---|---|---|"]
        md += rows + [""]
    text = "\n".join([f"# {a.large_label} against {a.small_label} particles, figure by figure", "",
                      "z = (large - small) / std_small: the difference in units of the small size's seed scatter.", "",
                      "## Summary", ""] + [f"- {s}" for s in summary] + [""] + md)
    folder = os.path.dirname(os.path.abspath(a.out))
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".size_effect")
    with os.fdopen(fd, "w") as f:
        f.write(text + "\n")
    os.replace(tmp, a.out)
    print("\n".join(summary))


if __name__ == "__main__":
    main()
