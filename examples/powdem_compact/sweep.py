#!/usr/bin/env python3
"""powdem-sweep: the paper's parameter sweeps with powdem-compact (docs/theory.md section 8).

    powdem-sweep plan    --exe build/bin/powdem-compact --out sweep   # writes the job lists only
    powdem-sweep run     --exe build/bin/powdem-compact --out sweep   # plan, GNU parallel, collect, plot
    powdem-sweep collect --out sweep                                  # summaries -> sweep/sweep.csv
    powdem-sweep plot    --out sweep                                  # sweep.csv -> sweep/figures/*.png
    powdem-sweep report  --out sweep                                  # sweep.csv -> sweep/report.md (tables)

The sweep (--set paper, the default): the paper's Table 1 material sets (Fig. 3 material; E = 1200 GPa;
R = 15 um) at D0 = 0.70, 0.75, ..., 0.95 and w = 0.01 ... 50 J/m^2, isostatic; closed die with both
unloadings (Eq. 22, 23) over D0; composites f2 = 0.1-0.4 at D0 = 0.80 and 0.90. --set quick is a tiny
version for tests.

Jobs run on an existing engine, not a home-made one. Adhesion does not act during compaction, so
each compaction runs once: phase 1 (jobs/compact.txt) runs the first w of each group to the end and
saves its compacted state; phase 2 (jobs/unload.txt) starts every other w of the group from it
(--from-compacted), bit for bit what a full run would do. Each line of a job list is one shell
command, for
    parallel --jobs 2 :::: sweep/jobs/compact.txt && parallel --jobs 2 :::: sweep/jobs/unload.txt
(`run` does this locally; add --sshloginfile HOSTS --workdir . to spread it over hosts sharing the
folder), or for Slurm: `bash sweep/jobs/slurm_submit.sh` submits two job arrays, the second after the
first (sweep/jobs/slurm_array.sh). The strain rate scales with 1/R so that every material set runs at
the same inertial number.
"""
import argparse
import csv
import json
import math
import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

ADHESION_PAPER = [0.01, 0.1, 0.5, 1, 5, 10, 50]
DENSITIES_PAPER = [0.70, 0.75, 0.80, 0.85, 0.90, 0.95]
# Table 1 material sets: (name, E, Sigma, R)
MATERIALS_PAPER = [("fig3", 120e9, 400e6, 150e-6), ("E1200", 1200e9, 400e6, 150e-6), ("R15", 120e9, 400e6, 15e-6)]
REFERENCE_RADIUS = 150e-6
REFERENCE_RATE = 300.0


def group_name(experiment, material, d0, f2):
    return f"{experiment}_{material}_D{d0:.2f}_f{f2:g}"


def plan_jobs(args):
    """Returns [(phase, run_name, argv list)]."""
    if args.set == "quick":
        materials = [MATERIALS_PAPER[0]]
        densities = [0.75]
        adhesion = [0.5, 5]
        closed_die_densities = [0.75]
        composites = [(0.2, 0.75)]
    else:
        materials = MATERIALS_PAPER
        densities = DENSITIES_PAPER
        adhesion = ADHESION_PAPER
        closed_die_densities = DENSITIES_PAPER
        composites = [(f2, d0) for d0 in (0.80, 0.90) for f2 in (0.1, 0.2, 0.3, 0.4)]
    if args.densities:
        densities = closed_die_densities = [float(x) for x in args.densities.split(",")]
    if args.adhesion:
        adhesion = [float(x) for x in args.adhesion.split(",")]
    out = Path(args.out).resolve()
    common = ["--particles", str(args.particles), "--seed", str(args.seed), "--quiet", "--no-plot"] + shlex.split(args.extra or "")

    groups = []  # (group, options, [(run suffix, extra options)])
    for (name, e, sigma, r) in materials:
        rate = REFERENCE_RATE * REFERENCE_RADIUS / r
        for d0 in densities:
            opts = ["--experiment", "isostatic", "--youngs-modulus", f"{e:g}", "--yield-stress", f"{sigma:g}",
                    "--radius", f"{r:g}", "--strain-rate", f"{rate:g}", "--relative-density", f"{d0:.2f}"]
            groups.append((group_name("isostatic", name, d0, 0), opts, [(f"w{w:g}", ["--work-of-adhesion", f"{w:g}"]) for w in adhesion]))
    if args.set == "quick" or "closed-die" in args.experiments:
        for d0 in closed_die_densities:
            opts = ["--experiment", "closed-die", "--relative-density", f"{d0:.2f}"]
            groups.append((group_name("closed-die", "fig3", d0, 0), opts,
                           [(f"{u}_w0.5", ["--unloading", u, "--work-of-adhesion", "0.5"]) for u in ("proportional", "non-proportional")]))
    if args.set == "quick" or "composite" in args.experiments:
        for (f2, d0) in composites:
            opts = ["--experiment", "isostatic", "--relative-density", f"{d0:.2f}", "--hard-fraction", f"{f2:g}"]
            groups.append((group_name("isostatic", "fig3", d0, f2), opts, [("w0.5", ["--work-of-adhesion", "0.5"])]))

    jobs = []
    for group, opts, runs in groups:
        ckpt = out / "compacted" / f"{group}.ckpt"
        for k, (suffix, extra) in enumerate(runs):
            run = f"{group}_{suffix}"
            argv = [str(Path(args.exe).resolve())] + opts + extra + common + ["--out", str(out / "runs" / run)]
            if k == 0:
                jobs.append((1, run, argv + ["--save-compacted", str(ckpt)]))
            else:
                jobs.append((2, run, argv + ["--from-compacted", str(ckpt)]))
    return jobs


def write_plan(args):
    out = Path(args.out)
    (out / "jobs").mkdir(parents=True, exist_ok=True)
    (out / "compacted").mkdir(exist_ok=True)
    (out / "runs").mkdir(exist_ok=True)
    jobs = plan_jobs(args)
    for phase, fname in ((1, "compact.txt"), (2, "unload.txt")):
        # A job whose summary exists is skipped: an interrupted sweep reruns only what is missing.
        runs = Path(args.out).resolve() / "runs"
        lines = [f"test -f {shlex.quote(str(runs / run / 'summary.json'))} || " + " ".join(shlex.quote(a) for a in argv) +
                 f" > {shlex.quote(str(runs / (run + '.log')))} 2>&1" for p, run, argv in jobs if p == phase]
        (out / "jobs" / fname).write_text("".join(line + "\n" for line in lines))
    jobs_dir = Path(args.out).resolve() / "jobs"
    (out / "jobs" / "slurm_array.sh").write_text(f"""#!/bin/bash
# One line of a job list per array task: sbatch --array=1-N slurm_array.sh LIST
#SBATCH --job-name=powdem-sweep
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
#SBATCH --output={jobs_dir}/slurm-%A_%a.out
set -euo pipefail
line=$(sed -n "${{SLURM_ARRAY_TASK_ID}}p" "$1")
bash -c "$line"
""")
    n1 = sum(1 for j in jobs if j[0] == 1)
    n2 = sum(1 for j in jobs if j[0] == 2)
    (out / "jobs" / "slurm_submit.sh").write_text(f"""#!/bin/bash
# Phase 1 (compactions, {n1} tasks), then phase 2 ({n2} tasks) once all of phase 1 succeeded.
set -euo pipefail
cd {shlex.quote(str(jobs_dir))}
first=$(sbatch --parsable --array=1-{n1} slurm_array.sh {jobs_dir}/compact.txt)
{"sbatch --dependency=afterok:$first --array=1-" + str(n2) + f" slurm_array.sh {jobs_dir}/unload.txt" if n2 else "true"}
""")
    print(f"powdem-sweep: {n1} compaction jobs in {out}/jobs/compact.txt, {n2} in {out}/jobs/unload.txt; "
          f"Slurm: bash {out}/jobs/slurm_submit.sh")
    return jobs


def run_parallel(args, list_file, log):
    parallel = shutil.which("parallel")
    if parallel is None:
        sys.exit("powdem-sweep: GNU parallel is not installed (Debian: apt-get install parallel); "
                 "the job lists are in " + str(Path(args.out) / "jobs"))
    if Path(list_file).stat().st_size == 0:
        return 0
    # Every job runs even if one fails (a phase-2 job of a failed compaction fails at once, naming
    # the missing file); the failures are listed at the end.
    cmd = [parallel, "--will-cite", "--jobs", str(args.jobs), "--joblog", str(log)]
    if args.sshloginfile:
        cmd += ["--sshloginfile", args.sshloginfile, "--workdir", "."]
    cmd += ["::::", str(list_file)]
    print("powdem-sweep: " + " ".join(shlex.quote(c) for c in cmd), flush=True)
    r = subprocess.run(cmd)
    if r.returncode != 0:
        with open(log) as f:
            failed = [line.rstrip("\n").split("\t")[-1] for line in f if line.split("\t")[6:7] not in (["0"], ["Exitval"])]
        for command in failed:
            print("powdem-sweep: FAILED: " + command, file=sys.stderr)
        return len(failed) or 1
    return 0


FIELDS = ["run", "experiment", "unloading", "material", "youngs_modulus", "yield_stress", "radius", "work_of_adhesion",
          "hard_fraction", "particles", "seed", "strain_rate", "relative_density_initial", "relative_density_unloaded",
          "springback", "springback_eq18", "springback_eq19", "springback_eq21", "springback_over_eq18", "cbar",
          "coordination_before_unloading", "coordination_unloaded", "contact_loss", "contact_radius_ratio_unloaded",
          "contact_radius_ratio_eq20", "tensile_failure_pressure", "pf_over_p0", "compaction_pressure",
          "first_plastic_density", "springback_axial", "springback_transverse", "springback_axial_over_transverse",
          "hard_volume_fraction_phi2", "contacts_outside_model_at_d0", "worst_inertial_number_unloading",
          "worst_unbalanced_force_ratio_unloading", "wall_time"]


def collect(args):
    out = Path(args.out)
    rows = []
    for summary in sorted((out / "runs").glob("*/summary.json")):
        j = json.loads(summary.read_text())
        inp = j["inputs"]
        row = {k: j.get(k) for k in FIELDS}
        row.update({"run": summary.parent.name, "unloading": inp["unloading"] if j["experiment"] == "closed-die" else "isostatic",
                    "material": summary.parent.name.split("_")[1], "youngs_modulus": inp["youngs_modulus"],
                    "yield_stress": inp["yield_stress"], "radius": inp["radius"], "work_of_adhesion": inp["work_of_adhesion"],
                    "particles": inp["particles"], "seed": inp["seed"], "strain_rate": inp["strain_rate"],
                    "worst_inertial_number_unloading": j["quasi_static_worst"]["unloading_above_0.1_p0"]["inertial_number"],
                    "worst_unbalanced_force_ratio_unloading": j["quasi_static_worst"]["unloading_above_0.1_p0"]["unbalanced_force_ratio"],
                    "wall_time": j["performance"]["wall_time"]})
        rows.append(row)
    with open(out / "sweep.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if v is None else v) for k, v in r.items()})
    print(f"powdem-sweep: {len(rows)} summaries -> {out / 'sweep.csv'}")
    return rows


# ---- analytical curves, written independently of the C++ (a cross-check of both) ----------------
def eq20_root(c):
    """(a/a0)_0 of Eq. 20, or None where it has no root (c > 0.540)."""
    if c <= 0:
        return 0.0
    s = math.sqrt(2 * c * (2 * math.pi - 4))
    g = lambda x: (math.asin(x) - x * math.sqrt(1 - x * x)) / x ** 1.5 - s
    if g(1.0) <= 0:
        return None
    lo, hi = 1e-12, 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if g(mid) < 0 else (lo, mid)
    return 0.5 * (lo + hi)


def snap_ratio_approx(c):
    return (9 * (math.pi - 2) / 4 * c) ** (1 / 3)  # Eq. 13, small c


def plot(args):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("powdem-sweep: plots skipped: matplotlib is not installed (apt-get install python3-matplotlib)")
        return
    out = Path(args.out)
    figs = out / "figures"
    figs.mkdir(exist_ok=True)
    with open(out / "sweep.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    num = lambda r, k: float(r[k]) if r.get(k) not in (None, "") else float("nan")
    iso = [r for r in rows if r["experiment"] == "isostatic" and num(r, "hard_fraction") == 0]
    cs = [10 ** (k / 20) for k in range(-120, 1)]  # 1e-6 .. 1
    markers = {"fig3": "o", "E1200": "s", "R15": "^"}

    def scatter_by_density(ax, key, transform=lambda r, v: v):
        for r in iso:
            d0 = num(r, "relative_density_initial")
            v = transform(r, num(r, key))
            if not math.isfinite(v):
                continue
            beyond = d0 > 0.875  # the paper doubts independent contacts beyond D ~ 0.85-0.90
            colour = plt.cm.viridis((d0 - 0.70) / 0.25)
            ax.scatter(num(r, "cbar"), v, marker=markers.get(r["material"], "o"), s=28,
                       facecolors="none" if beyond else colour, edgecolors=colour)
        ax.set_xscale("log")
        ax.axvline(0.1, color="r", ls=":", lw=1)
        ax.text(0.1, 1.0, " c = 0.1: beyond the model", color="r", transform=ax.get_xaxis_transform(), va="top", fontsize=8)

    def finish(fig, ax, name, xlabel, ylabel, title):
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_title(title, fontsize=10)
        handles = [plt.Line2D([], [], marker=m, ls="", color="k", label=k, markerfacecolor="none") for k, m in markers.items()]
        handles.append(plt.Line2D([], [], marker="o", ls="", color="0.5", markerfacecolor="none", label="D0 > 0.875 (hollow)"))
        ax.legend(handles=handles + ax.get_legend_handles_labels()[0], fontsize=7)
        sm = plt.cm.ScalarMappable(cmap="viridis", norm=plt.Normalize(0.70, 0.95))
        fig.colorbar(sm, ax=ax, label="D0")
        fig.tight_layout()
        fig.savefig(figs / name, dpi=110)
        plt.close(fig)

    if iso:
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        scatter_by_density(ax, "springback_over_eq18")
        xs = [(c, eq20_root(c)) for c in cs]
        ax.plot([c for c, x in xs if x is not None], [math.sqrt(1 - x * x) for c, x in xs if x is not None], "k-", label="Eq. 21 / Eq. 18")
        finish(fig, ax, "fig5_springback.png", "c-bar", "e_u / e0u", "Fig. 5: normalised springback")

        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        scatter_by_density(ax, "contact_loss")
        finish(fig, ax, "fig6_contact_loss.png", "c-bar", "contact loss Z0 - Z_u", "Fig. 6: loss of contacts on unloading")

        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        scatter_by_density(ax, "contact_radius_ratio_unloaded")
        xs = [(c, eq20_root(c)) for c in cs]
        ax.plot([c for c, x in xs if x is not None], [x for c, x in xs if x is not None], "k-", label="Eq. 20")
        ax.plot(cs, [min(1.0, snap_ratio_approx(c)) for c in cs], "k--", label="snap, Eq. 13 (small c)")
        ax.set_yscale("log")
        finish(fig, ax, "fig7_radius_ratio.png", "c-bar", "a/a0 at the end of unloading", "Fig. 7: contact size after unloading")

        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        scatter_by_density(ax, "pf_over_p0")
        ax.set_yscale("log")
        finish(fig, ax, "fig8_tensile_strength.png", "c-bar", "pf / p0", "Fig. 8: isostatic tensile strength")

    die = [r for r in rows if r["experiment"] == "closed-die"]
    if die:
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        for kind, m in (("proportional", "o-"), ("non-proportional", "s--")):
            sel = sorted((num(r, "relative_density_initial"), num(r, "springback_axial_over_transverse")) for r in die if r["unloading"] == kind)
            if sel:
                ax.plot([d for d, _ in sel], [v for _, v in sel], m, label=f"{kind} (Eq. {22 if kind == 'proportional' else 23})")
        ax.axvspan(0.875, 0.96, color="0.9", label="D0 > 0.875: beyond independent contacts")
        ax.set_xlabel("D0")
        ax.set_ylabel("axial / transverse springback")
        ax.set_title("Fig. 10: closed-die springback anisotropy", fontsize=10)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(figs / "fig10_axial_transverse.png", dpi=110)
        plt.close(fig)

    comp = [r for r in rows if r["experiment"] == "isostatic" and num(r, "hard_fraction") > 0]
    if comp:
        def reference(r):
            for h in iso:
                if h["material"] == "fig3" and abs(num(h, "relative_density_initial") - num(r, "relative_density_initial")) < 0.01 \
                        and num(h, "work_of_adhesion") == num(r, "work_of_adhesion"):
                    return h
            return None
        for key, name, label, title in (("springback", "fig11_composite_springback.png", "e_u / e_u(homogeneous)", "Fig. 11: composite springback"),
                                        ("tensile_failure_pressure", "fig12_composite_strength.png", "pf / pf(homogeneous)", "Fig. 12: composite tensile strength")):
            fig, ax = plt.subplots(figsize=(6.4, 4.4))
            for d0 in sorted({round(num(r, "relative_density_initial"), 2) for r in comp}):
                pts = []
                for r in comp:
                    ref = reference(r)
                    if ref is not None and round(num(r, "relative_density_initial"), 2) == d0 and num(ref, key) > 0:
                        pts.append((num(r, "hard_volume_fraction_phi2"), num(r, key) / num(ref, key)))
                if pts:
                    pts = [(0.0, 1.0)] + sorted(pts)
                    ax.plot([p for p, _ in pts], [v for _, v in pts], "o-", label=f"D0 = {d0:.2f}")
            ax.set_xlabel("Phi2 = f2 D0")
            ax.set_ylabel(label)
            ax.set_title(title, fontsize=10)
            ax.legend(fontsize=8)
            fig.tight_layout()
            fig.savefig(figs / name, dpi=110)
            plt.close(fig)
    print(f"powdem-sweep: figures in {figs}")


def report(args):
    """Markdown tables of sweep.csv (docs/validation.md quotes them)."""
    out = Path(args.out)
    with open(out / "sweep.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    num = lambda r, k: float(r[k]) if r.get(k) not in (None, "") else float("nan")
    f3 = lambda v, p=3: "-" if not math.isfinite(v) else f"{v:.{p}g}"
    lines = ["### Isostatic, by material set and D0 (w = 0.5 J/m^2)", "",
             "| set | D0 | e_u | e_u/e0u | Eq. 21/Eq. 18 | c-bar | Z0 | Delta Z | a/a0 | Eq. 20 | pf/p0 | wall s |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    iso = [r for r in rows if r["experiment"] == "isostatic" and num(r, "hard_fraction") == 0]
    for r in sorted(iso, key=lambda r: (r["material"], round(num(r, "relative_density_initial"), 2), num(r, "work_of_adhesion"))):
        if num(r, "work_of_adhesion") != 0.5:
            continue
        e18 = num(r, "springback_eq18")
        lines.append(f"| {r['material']} | {num(r, 'relative_density_initial'):.2f} | {f3(num(r, 'springback'), 4)} | "
                     f"{f3(num(r, 'springback_over_eq18'))} | {f3(num(r, 'springback_eq21') / e18)} | {f3(num(r, 'cbar'))} | "
                     f"{f3(num(r, 'coordination_before_unloading'))} | {f3(num(r, 'contact_loss'))} | "
                     f"{f3(num(r, 'contact_radius_ratio_unloaded'))} | {f3(num(r, 'contact_radius_ratio_eq20'))} | "
                     f"{f3(num(r, 'pf_over_p0'))} | {num(r, 'wall_time'):.0f} |")
    lines += ["", "### Isostatic, Fig. 3 material at D0 = 0.80, by work of adhesion", "",
              "| w J/m^2 | c-bar | e_u/e0u | Eq. 21/Eq. 18 | Delta Z | a/a0 | Eq. 20 | pf/p0 |", "|---|---|---|---|---|---|---|---|"]
    for r in sorted(iso, key=lambda r: num(r, "work_of_adhesion")):
        if r["material"] != "fig3" or abs(num(r, "relative_density_initial") - 0.80) > 0.01:
            continue
        e18 = num(r, "springback_eq18")
        lines.append(f"| {num(r, 'work_of_adhesion'):g} | {f3(num(r, 'cbar'))} | {f3(num(r, 'springback_over_eq18'))} | "
                     f"{f3(num(r, 'springback_eq21') / e18)} | {f3(num(r, 'contact_loss'))} | "
                     f"{f3(num(r, 'contact_radius_ratio_unloaded'))} | {f3(num(r, 'contact_radius_ratio_eq20'))} | "
                     f"{f3(num(r, 'pf_over_p0'))} |")
    die = [r for r in rows if r["experiment"] == "closed-die"]
    if die:
        lines += ["", "### Closed die (Fig. 3 material, w = 0.5 J/m^2)", "",
                  "| D0 | unloading | axial | transverse | axial/transverse | e_u (bulk) | Delta Z |", "|---|---|---|---|---|---|---|"]
        for r in sorted(die, key=lambda r: (round(num(r, "relative_density_initial"), 2), r["unloading"])):
            lines.append(f"| {num(r, 'relative_density_initial'):.2f} | {r['unloading']} | {f3(num(r, 'springback_axial'))} | "
                         f"{f3(num(r, 'springback_transverse'))} | {f3(num(r, 'springback_axial_over_transverse'))} | "
                         f"{f3(num(r, 'springback'))} | {f3(num(r, 'contact_loss'))} |")
    comp = [r for r in rows if r["experiment"] == "isostatic" and num(r, "hard_fraction") > 0]
    if comp:
        lines += ["", "### Composites (hard particles 10 x E, w = 0.5 J/m^2)", "",
                  "| D0 | f2 | Phi2 | e_u | e_u / homogeneous | pf/p0 | pf / homogeneous |", "|---|---|---|---|---|---|---|"]
        for r in sorted(comp, key=lambda r: (round(num(r, "relative_density_initial"), 2), num(r, "hard_fraction"))):
            ref = [h for h in iso if h["material"] == "fig3" and num(h, "work_of_adhesion") == 0.5
                   and abs(num(h, "relative_density_initial") - num(r, "relative_density_initial")) < 0.01]
            e0 = num(ref[0], "springback") if ref else float("nan")
            p0 = num(ref[0], "tensile_failure_pressure") if ref else float("nan")
            lines.append(f"| {num(r, 'relative_density_initial'):.2f} | {num(r, 'hard_fraction'):g} | "
                         f"{f3(num(r, 'hard_volume_fraction_phi2'))} | {f3(num(r, 'springback'))} | {f3(num(r, 'springback') / e0)} | "
                         f"{f3(num(r, 'pf_over_p0'))} | {f3(num(r, 'tensile_failure_pressure') / p0)} |")
    total = sum(num(r, "wall_time") for r in rows)
    lines += ["", f"{len(rows)} runs, {total / 60:.1f} min of summed run wall time."]
    (out / "report.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("command", choices=["plan", "run", "collect", "plot", "report"])
    p.add_argument("--exe", default="build/bin/powdem-compact", help="powdem-compact executable")
    p.add_argument("--out", default="sweep", help="sweep folder")
    p.add_argument("--set", choices=["paper", "quick"], default="paper")
    p.add_argument("--experiments", default="isostatic,closed-die,composite",
                   help="with --set paper: which of isostatic,closed-die,composite (isostatic always runs)")
    p.add_argument("--particles", type=int, default=400)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--densities", help="comma-separated D0 list overriding the set's")
    p.add_argument("--adhesion", help="comma-separated w list overriding the set's (J/m^2, all > 0)")
    p.add_argument("--extra", help="more powdem-compact options for every job, one string")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 2, help="parallel jobs (run)")
    p.add_argument("--sshloginfile", help="GNU parallel --sshloginfile: run on these hosts (shared folder)")
    args = p.parse_args()
    if args.adhesion and any(float(w) <= 0 for w in args.adhesion.split(",")):
        sys.exit("powdem-sweep: --adhesion values must be > 0 (w = 0 assembles another law, whose compacted state "
                 "cannot be shared; run it with powdem-compact directly)")
    if args.command in ("plan", "run"):
        if not Path(args.exe).exists():
            sys.exit(f"powdem-sweep: --exe {args.exe} does not exist")
        write_plan(args)
    if args.command == "run":
        jobs = Path(args.out) / "jobs"
        failed = run_parallel(args, jobs / "compact.txt", jobs / "compact.log")
        failed += run_parallel(args, jobs / "unload.txt", jobs / "unload.log")
    if args.command in ("run", "collect"):
        collect(args)
    if args.command in ("run", "plot"):
        plot(args)
    if args.command in ("run", "report"):
        report(args)
    if args.command == "run" and failed:
        sys.exit(f"powdem-sweep: {failed} job(s) failed (their .log files are in {Path(args.out) / 'runs'})")


if __name__ == "__main__":
    main()
