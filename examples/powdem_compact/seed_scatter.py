#!/usr/bin/python3
"""The seed scatter of powdem-sweep results: the same plan run with several seeds (one sweep
folder each, `powdem-sweep run --seed S --out DIR`), every run's quantities as mean and standard
deviation over the seeds (docs/validation.md).

    seed_scatter.py --out scatter SWEEP_DIR [SWEEP_DIR ...]

Writes scatter.csv (run, quantity, n, mean, std, relative std) and scatter.md: the tables of
docs/validation.md, each quantity as mean +- std (n seeds), and the composite strength ratio with
its scatter, the mean of the per-seed ratios pf(f2) / pf(homogeneous) of the same seed.
"""
import argparse
import csv
import math
import statistics
import sys
from pathlib import Path

QUANTITIES = ["springback", "springback_over_eq18", "springback_over_eq18_at_jamming_density", "springback_over_eq21",
              "coordination_before_unloading", "contact_loss", "contact_radius_ratio_unloaded", "pf_over_p0",
              "tensile_failure_pressure", "springback_axial", "springback_transverse", "springback_axial_over_transverse",
              "jamming_density", "first_plastic_density", "cbar"]


def number(row, key):
    try:
        v = float(row[key])
    except (KeyError, TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def derived(row):
    """The quantities of QUANTITIES that sweep.csv holds as parts."""
    out = {k: number(row, k) for k in QUANTITIES}
    e, e18j, e21 = number(row, "springback"), number(row, "springback_eq18_at_jamming_density"), number(row, "springback_eq21")
    out["springback_over_eq18_at_jamming_density"] = e / e18j if e is not None and e18j else None
    out["springback_over_eq21"] = e / e21 if e is not None and e21 else None
    return out


def stats(values):
    values = [v for v in values if v is not None]
    if not values:
        return None
    mean = statistics.fmean(values)
    std = statistics.stdev(values) if len(values) > 1 else float("nan")
    return len(values), mean, std


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", required=True)
    p.add_argument("sweeps", nargs="+")
    a = p.parse_args()
    per_seed = {}  # run -> [derived row per seed]
    composite_ratio = {}  # run -> [pf / pf(homogeneous, same seed)]
    for folder in a.sweeps:
        path = Path(folder) / "sweep.csv"
        if not path.is_file():
            sys.exit(f"seed_scatter.py: {path} does not exist (run `powdem-sweep collect --out {folder}`)")
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
        by_run = {r["run"]: r for r in rows}
        for r in rows:
            per_seed.setdefault(r["run"], []).append(derived(r))
            f2 = number(r, "hard_fraction") or 0
            if f2 > 0:  # the homogeneous run of the same D0 and w: the run name with f0
                name = r["run"].replace(f"_f{f2:g}_", "_f0_")
                ref = by_run.get(name)
                pf, pf0 = number(r, "tensile_failure_pressure"), ref and number(ref, "tensile_failure_pressure")
                if pf is not None and pf0:
                    composite_ratio.setdefault(r["run"], []).append(pf / pf0)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    table = []
    for run, seeds in sorted(per_seed.items()):
        for q in QUANTITIES:
            s = stats([row[q] for row in seeds])
            if s:
                table.append({"run": run, "quantity": q, "n": s[0], "mean": s[1], "std": s[2],
                              "relative_std": s[2] / abs(s[1]) if s[1] else float("nan")})
        s = stats(composite_ratio.get(run, []))
        if s:
            table.append({"run": run, "quantity": "pf_over_homogeneous_same_seed", "n": s[0], "mean": s[1], "std": s[2],
                          "relative_std": s[2] / abs(s[1]) if s[1] else float("nan")})
    with open(out / "scatter.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["run", "quantity", "n", "mean", "std", "relative_std"])
        w.writeheader()
        w.writerows(table)
    by = {}
    for r in table:
        by.setdefault(r["run"], {})[r["quantity"]] = r
    (out / "scatter.md").write_text(tables(by) + "\n")
    print(f"seed_scatter.py: {len(by)} runs over {len(a.sweeps)} sweeps; wrote {out / 'scatter.csv'} and scatter.md")


def tables(by):
    """The tables of docs/validation.md: each cell mean +- std over the seeds (n in the header)."""
    def cell(run, q, digits=3):
        r = by.get(run, {}).get(q)
        if r is None:
            return "-"
        return f"{r['mean']:.{digits}g} +- {r['std']:.2g}" if math.isfinite(r["std"]) else f"{r['mean']:.{digits}g}"

    def seeds(run):
        return max((r["n"] for r in by.get(run, {}).values()), default=0)

    md = ["#### Isostatic, by material set and D0 (w = 0.5 J/m^2)", "",
          "| set | D0 | seeds | e_u | e_u/e0u | D_J | e_u/e0u (D_i = D_J) | e_u/Eq. 21 | Z0 | Delta Z | a/a0 | pf/p0 |",
          "|" + "---|" * 12]
    for material in ("fig3", "E1200", "R15"):
        for d0 in ("0.70", "0.75", "0.80", "0.85", "0.90", "0.95"):
            run = f"isostatic_{material}_D{d0}_f0_w0.5"
            if run in by:
                md.append(f"| {material} | {d0} | {seeds(run)} | {cell(run, 'springback')} | {cell(run, 'springback_over_eq18')} | "
                          f"{cell(run, 'jamming_density', 4)} | {cell(run, 'springback_over_eq18_at_jamming_density')} | "
                          f"{cell(run, 'springback_over_eq21')} | {cell(run, 'coordination_before_unloading')} | {cell(run, 'contact_loss')} | "
                          f"{cell(run, 'contact_radius_ratio_unloaded')} | {cell(run, 'pf_over_p0')} |")
    md += ["", "#### Isostatic, Fig. 3 material at D0 = 0.80, by work of adhesion", "",
           "| w J/m^2 | seeds | c-bar | e_u/e0u | e_u/Eq. 21 | Delta Z | a/a0 | pf/p0 |", "|" + "---|" * 8]
    for w in ("0.01", "0.1", "0.5", "1", "5", "10", "50"):
        run = f"isostatic_fig3_D0.80_f0_w{w}"
        if run in by:
            md.append(f"| {w} | {seeds(run)} | {cell(run, 'cbar')} | {cell(run, 'springback_over_eq18')} | {cell(run, 'springback_over_eq21')} | "
                      f"{cell(run, 'contact_loss')} | {cell(run, 'contact_radius_ratio_unloaded')} | {cell(run, 'pf_over_p0')} |")
    md += ["", "#### Closed die (Fig. 3 material, w = 0.5 J/m^2): axial / transverse springback", "",
           "| D0 | seeds | proportional (Eq. 22) | non-proportional (Eq. 23) |", "|---|---|---|---|"]
    for d0 in ("0.70", "0.75", "0.80", "0.85", "0.90", "0.95"):
        p, n = (f"closed-die_fig3_D{d0}_f0_{u}_w0.5" for u in ("proportional", "non-proportional"))
        if p in by:
            md.append(f"| {d0} | {seeds(p)} | {cell(p, 'springback_axial_over_transverse')} | {cell(n, 'springback_axial_over_transverse')} |")
    md += ["", "#### Composites (hard particles 10 x E, w = 0.5 J/m^2)", "",
           "| D0 | f2 | seeds | e_u | pf/p0 | pf / homogeneous (same seed) |", "|---|---|---|---|---|---|"]
    for d0 in ("0.80", "0.90"):
        for f2 in ("0.1", "0.2", "0.3", "0.4"):
            run = f"isostatic_fig3_D{d0}_f{f2}_w0.5"
            if run in by:
                md.append(f"| {d0} | {f2} | {seeds(run)} | {cell(run, 'springback')} | {cell(run, 'pf_over_p0')} | "
                          f"{cell(run, 'pf_over_homogeneous_same_seed')} |")
    return "\n".join(md)


if __name__ == "__main__":
    main()
