#!/usr/bin/python3
"""The closed-die study of docs/validation.md: the axial over transverse springback after
closed-die compaction, proportional (Eq. 22) against non-proportional (Eq. 23) unloading, and how
Eq. 23's second phase (x3 "strained very slowly" while x1, x2 unload) decides it; converged in
particle count, rate and seeds.

    closed_die.py --exe build/bin/powdem-compact --out closed_die [--jobs 2] [--quick]

Every compaction (D0, N, seed, rate) is run once and saved (--save-compacted); each unloading starts
from it (--from-compacted). Writes closed_die.csv and closed_die.md into --out, and
closed_die_ratio.png. Exits non-zero unless, in every group, the capped non-proportional ratio is
above the proportional one (the paper's finding, which the study claims powdem now reproduces).
--quick: one group at 150 particles (a smoke test of the script).
"""
import csv
import json
import sys

import study_jobs

UNLOADINGS = {  # label: options
    "proportional": ["--unloading", "proportional"],
    "capped": ["--unloading", "non-proportional", "--eq23-second-phase", "capped"],
    "slow0": ["--unloading", "non-proportional", "--eq23-second-phase", "slow", "--eq23-axial-fraction", "0"],
    "slow0.05": ["--unloading", "non-proportional", "--eq23-second-phase", "slow", "--eq23-axial-fraction", "0.05"],
    "slow0.2": ["--unloading", "non-proportional", "--eq23-second-phase", "slow", "--eq23-axial-fraction", "0.2"],
    "capped_w5": ["--unloading", "non-proportional", "--eq23-second-phase", "capped", "--work-of-adhesion", "5"],
    "proportional_w5": ["--unloading", "proportional", "--work-of-adhesion", "5"],
}


def groups(quick):
    """[(group label, study, compaction options, [unloading labels])]"""
    if quick:
        return [("N150_D0.80_seed1", "quick", ["--particles", "150", "--relative-density", "0.80", "--seed", "1"],
                 ["proportional", "capped", "slow0.05"])]
    out = []
    every = list(UNLOADINGS)
    for d0 in ("0.70", "0.80", "0.90"):
        out.append((f"N400_D{d0}_seed1", "D0 and second phase", ["--particles", "400", "--relative-density", d0, "--seed", "1"], every))
        for seed in (2, 3):
            out.append((f"N400_D{d0}_seed{seed}", "seeds", ["--particles", "400", "--relative-density", d0, "--seed", str(seed)],
                        ["proportional", "capped", "slow0.05"]))
    for d0 in ("0.80", "0.90"):
        out.append((f"N4000_D{d0}_seed1", "particle count", ["--particles", "4000", "--relative-density", d0, "--seed", "1"],
                    ["proportional", "capped", "slow0.05"]))
    out.append(("N400_D0.80_seed1_rate100", "rate", ["--particles", "400", "--relative-density", "0.80", "--seed", "1",
                                                     "--strain-rate", "100", "--approach-rate", "10"],
                ["proportional", "capped", "slow0.05"]))
    return out


def stress_ratio_late(folder):
    """s33 / ((s11 + s22) / 2) at the first unloading row below 0.1 P0: which direction is the more
    loaded one when the unloading nears its end (Eq. 23's intent: the pressing direction less)."""
    with open(folder / "history.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["stage"] == "unloading"]
    if not rows:
        return None
    p0 = float(rows[0]["mean_pressure"])
    for r in rows:
        if float(r["mean_pressure"]) < 0.1 * p0:
            t = 0.5 * (float(r["stress_xx"]) + float(r["stress_yy"]))
            return float(r["stress_zz"]) / t if t else None
    return None


def main():
    a = study_jobs.arguments(__doc__, "closed_die")
    out = a.out
    common = ["--experiment", "closed-die", "--quiet", "--no-plot", "--force"]  # --force: only runs without a summary are rerun
    plan = groups(a.quick)
    compact, unload = [], []
    for label, _, options, variants in plan:
        ckpt = out / "runs" / f"{label}.compacted"
        first = out / "runs" / f"{label}_{variants[0]}"
        cmd = [a.exe, *common, *options, *UNLOADINGS[variants[0]], "--save-compacted", ckpt, "--out", first]
        compact.append(study_jobs.job_line(cmd, f"{first}.log", ckpt))
        for v in variants[1:]:
            folder = out / "runs" / f"{label}_{v}"
            cmd = [a.exe, *common, *options, *UNLOADINGS[v], "--from-compacted", ckpt, "--out", folder]
            unload.append(study_jobs.job_line(cmd, f"{folder}.log", folder / "summary.json"))
    failed = study_jobs.run_parallel(compact, out / "compact.txt", a.jobs) | study_jobs.run_parallel(unload, out / "unload.txt", a.jobs)
    rows = []
    for label, study, options, variants in plan:
        for v in variants:
            s = out / "runs" / f"{label}_{v}" / "summary.json"
            if not s.is_file():
                print(f"closed_die.py: {label}_{v} has no summary (see its .log)", file=sys.stderr)
                failed = 1
                continue
            j = json.loads(s.read_text())
            rows.append({"group": label, "study": study, "unloading": v, "particles": j["inputs"]["particles"],
                         "relative_density": j["inputs"]["relative_density"], "seed": j["inputs"]["seed"],
                         "strain_rate": j["inputs"]["strain_rate"], "work_of_adhesion": j["inputs"]["work_of_adhesion"],
                         "cbar": j["cbar"], "axial": j["springback_axial"], "transverse": j["springback_transverse"],
                         "ratio": j["springback_axial_over_transverse"], "bulk": j["springback"],
                         "axial_over_transverse_stress_at_d0": j["stress_at_d0"][2] / (0.5 * (j["stress_at_d0"][0] + j["stress_at_d0"][1])),
                         "axial_over_transverse_stress_below_0.1_p0": stress_ratio_late(s.parent),
                         "contact_loss": j["contact_loss"], "wall": j["performance"]["wall_time"]})
    if not rows:
        sys.exit("closed_die.py: no run finished")
    md = ["| study | N | D0 | seed | rate 1/s | unloading | w | c-bar | s33/s_t at D0 | s33/s_t below 0.1 P0 | axial | transverse | "
          "axial/transverse | bulk | Delta Z |", "|" + "---|" * 15]
    for r in rows:
        md.append(f"| {r['study']} | {r['particles']} | {r['relative_density']:.2f} | {r['seed']} | {r['strain_rate']:g} | {r['unloading']} | "
                  f"{r['work_of_adhesion']:g} | {r['cbar']:.3g} | {r['axial_over_transverse_stress_at_d0']:.3f} | "
                  f"{'-' if r['axial_over_transverse_stress_below_0.1_p0'] is None else '%.3f' % r['axial_over_transverse_stress_below_0.1_p0']} | "
                  f"{r['axial']:.5f} | "
                  f"{r['transverse']:.5f} | {r['ratio']:.3f} | {r['bulk']:.5f} | {r['contact_loss']:.2f} |")
    study_jobs.write_tables(out, "closed_die", rows, md)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 4))
        for v, style in (("proportional", "ko-"), ("capped", "bs-"), ("slow0.05", "r^--"), ("slow0.2", "mv--"), ("slow0", "gx:")):
            pts = sorted((r["relative_density"], r["ratio"]) for r in rows if r["unloading"] == v and r["particles"] == 400
                         and r["seed"] == 1 and r["strain_rate"] == 300)
            if pts:
                ax.plot(*zip(*pts), style, label={"proportional": "Eq. 22 (proportional)", "capped": "Eq. 23, x3 capped at 0.7 s_t",
                                                   "slow0.05": "Eq. 23, x3 at 0.05 e0", "slow0.2": "Eq. 23, x3 at 0.2 e0",
                                                   "slow0": "Eq. 23, x3 held"}[v])
        ax.set_xlabel("D0")
        ax.set_ylabel("axial / transverse springback")
        ax.set_title("Closed die (400 particles, seed 1)")
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(out / "closed_die_ratio.png", dpi=120)
        plt.close(fig)
    except ImportError:
        print("closed_die.py: matplotlib missing, no figure", file=sys.stderr)
    if failed:
        sys.exit("closed_die.py: some runs failed (see the job logs)")
    bad = []
    for label, _, _, variants in plan:
        by = {r["unloading"]: r["ratio"] for r in rows if r["group"] == label}
        if "capped" in by and not by["capped"] > by["proportional"]:
            bad.append(f"{label}: capped {by['capped']:.3f} <= proportional {by['proportional']:.3f}")
    if bad:
        sys.exit("closed_die.py: the non-proportional ratio is not above the proportional one in " + "; ".join(bad))


if __name__ == "__main__":
    main()
