#!/usr/bin/python3
"""The convergence study of docs/validation.md: how the isostatic results of the Fig. 3 material
depend on particle count, strain rate, mass upscaling, time step and seed.

    convergence.py --exe build/bin/powdem-compact --out convergence [--jobs 2] [--quick]

Every run is one powdem-compact call, run through GNU parallel; a run whose summary exists is not
rerun. Writes convergence.csv and convergence.md (the tables of docs/validation.md) into --out.
--quick runs a reduced set at 150 particles (a smoke test of the script).
"""
import json
import sys

import study_jobs

KEYS = ["tensile_failure_pressure", "springback", "springback_eq18", "springback_over_eq18", "coordination_before_unloading", "contact_loss",
        "contact_radius_ratio_unloaded", "pf_over_p0", "cbar"]


def studies(quick):
    n = 150 if quick else 400
    runs = []  # (study, label, options)
    densities = [0.80] if quick else [0.70, 0.80, 0.90, 0.95]
    sizes = [n] if quick else [400, 4000]
    for size in sizes:
        for d0 in densities:
            runs.append(("fig3", f"N{size}_D{d0:.2f}", ["--particles", str(size), "--relative-density", f"{d0:.2f}"]))
    for rate in ([300, 100] if quick else [1000, 300, 100, 30]):
        # Under the quasi-static protocol the rate caps the compaction; its approach is a tenth of it (auto).
        runs.append(("strain_rate", f"rate{rate}", ["--particles", str(n), "--strain-rate", str(rate)]))
    for m in ([1, 10] if quick else [1, 10, 100]):
        runs.append(("mass_scaling", f"mass{m}", ["--particles", str(n), "--mass-scaling", str(m)]))
    for safety in ([0.2] if quick else [0.1, 0.2, 0.4]):
        runs.append(("time_step_safety", f"dt{safety}", ["--particles", str(n), "--time-step-safety", str(safety)]))
    for seed in ([1] if quick else [1, 2, 3, 4]):
        runs.append(("seed", f"seed{seed}", ["--particles", str(n), "--seed", str(seed)]))
        # The premise "adhesion does not act during compaction" against a compaction that feels w.
        runs.append(("adhesion_during_compaction", f"adc_seed{seed}",
                     ["--particles", str(n), "--seed", str(seed), "--adhesion-during-compaction"]))
    return runs


def main():
    a = study_jobs.arguments(__doc__, "convergence")
    out, runs = a.out, studies(a.quick)
    # The same run may appear in two studies (the defaults): run each folder once.
    unique = {}
    for study, label, options in runs:
        unique.setdefault(" ".join(options), (label, options))
    lines = []
    folder_of = {}
    for key, (label, options) in unique.items():
        folder = folder_of[key] = out / "runs" / label
        # --force: only runs without a summary are rerun
        lines.append(study_jobs.job_line([a.exe, *options, "--quiet", "--no-plot", "--force", "--out", folder], f"{folder}.log",
                                         folder / "summary.json"))
    failed = study_jobs.run_parallel(lines, out / "jobs.txt", a.jobs)
    rows = []
    for study, label, options in runs:
        s = folder_of[" ".join(options)] / "summary.json"
        if not s.is_file():
            print(f"convergence.py: {label} has no summary (see its .log)", file=sys.stderr)
            continue
        j = json.loads(s.read_text())
        row = {"study": study, "run": label, "particles": j["inputs"]["particles"],
               "relative_density": j["inputs"]["relative_density"], "strain_rate": j["inputs"]["strain_rate"],
               "mass_scaling": j["inputs"]["mass_scaling"], "time_step_safety": j["inputs"]["time_step_safety"],
               "seed": j["inputs"]["seed"], "wall_time": j["performance"]["wall_time"],
               "steps": j["performance"]["steps"],
               "worst_inertial_number": j["quasi_static_worst"]["unloading_above_0.1_p0"]["inertial_number"],
               "worst_unbalanced_force_ratio": j["quasi_static_worst"]["unloading_above_0.1_p0"]["unbalanced_force_ratio"]}
        row.update({k: j[k] for k in KEYS})
        rows.append(row)
    if not rows:
        sys.exit("convergence.py: no run finished")
    fmt = lambda v, f="{:.4g}": "-" if v is None else f.format(v)
    md = ["| study | run | N | D0 | rate 1/s | mass scaling | dt/dt_c | seed | e_u | e_u/e0u | Z0 | Delta Z | a/a0 | pf/p0 | "
          "pf kPa | worst I | worst UFR | wall s |", "|" + "---|" * 18]
    for r in rows:
        md.append(f"| {r['study']} | {r['run']} | {r['particles']} | {r['relative_density']:.2f} | {r['strain_rate']:g} | "
                  f"{r['mass_scaling']:g} | {r['time_step_safety']:g} | {r['seed']} | {fmt(r['springback'])} | "
                  f"{fmt(r['springback_over_eq18'], '{:.3f}')} | {fmt(r['coordination_before_unloading'], '{:.2f}')} | "
                  f"{fmt(r['contact_loss'], '{:.2f}')} | {fmt(r['contact_radius_ratio_unloaded'], '{:.3f}')} | "
                  f"{fmt(r['pf_over_p0'], '{:.3g}')} | {fmt(r['tensile_failure_pressure'] / 1e3, '{:.1f}')} | "
                  f"{fmt(r['worst_inertial_number'], '{:.2g}')} | "
                  f"{fmt(r['worst_unbalanced_force_ratio'], '{:.2g}')} | {r['wall_time']:.1f} |")
    study_jobs.write_tables(out, "convergence", rows, md)
    if failed or len(rows) != len(runs):
        sys.exit("convergence.py: some runs failed (see jobs.log)")
    # Every variant is a converged-enough run of the same compact: its springback is of Eq. 18's order
    # (docs/validation.md: within 10-25 %; a factor 2 means a broken run, not a slow one).
    bad = [r["run"] for r in rows if not 0.5 < r["springback_over_eq18"] < 2]
    if bad:
        sys.exit("convergence.py: springback far from Eq. 18 in " + ", ".join(bad))


if __name__ == "__main__":
    main()
