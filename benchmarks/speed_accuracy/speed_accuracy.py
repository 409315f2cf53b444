#!/usr/bin/python3
"""Speed against accuracy for the isostatic experiment of powdem-compact (issue 5, item 4).

    speed_accuracy.py --exe build/bin/powdem-compact --out speed_accuracy [--jobs 1] [--quick]

The quantities: the springback e_u of the Fig. 3 material compacted isostatically to D0 = 0.80
(the tool's default scene) and its tensile failure pressure pf. Each knob of the tool is varied
alone from the defaults (strain rate, mass scaling, time-step safety, damping, neighbour skin, the
unloading taper, particle count, float against double); every run's springback and pf are
compared with a converged reference and plotted against the run's wall time.

The reference: the slowest strain rate of the study (30 1/s) with mass scaling 1 and time-step
safety 0.1, at 400 particles and seed 1 -- the seed every knob run uses, so that an error measures
the numerics and not the sampling. The sampling error of a 400-particle answer is measured beside
it: the scatter of springback and pf over seeds 1-5 at the default settings. An error below that
scatter is as good as a 400-particle compact can be (and below the trajectory floor, the
difference two runs make that differ only in rounding, e.g. the neighbour skin, it is noise).

A stability map classifies (time-step safety, mass scaling) pairs on a short, small compaction
(100 particles to D0 = 0.70, unloading and tension at the full rate): stable and quasi-static,
stable but dynamic, or failed (powdem-compact exits 1; the cause is parsed from its message).

Every run is one powdem-compact call run through GNU parallel (--jobs, default 1: the machine is
shared); a run whose summary (or, for a failed run, exit code file) exists is not rerun. Writes
runs.csv, stability.csv, speed_accuracy.png, stability_map.png and results.md into --out.
--quick: tiny sizes (100 particles, D0 = 0.70), a smoke test of the script (ctest label validation).
"""
import argparse
import csv
import json
import math
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

# The target: 1 % springback error in under 2 minutes at 400 particles on 2 cores.
TARGET_ERROR = 0.01
TARGET_WALL = 120.0

# Stability map thresholds on the worst indicators of the compaction above random close packing
# and of the unloading above 0.1 P0 (summary.json quasi_static_worst). The default scene (rate
# 300 1/s, mass scaling 1) has I ~ 1e-3 and an unbalanced force ratio ~ 2e-3 - 7e-3 and its
# springback is within ~1 % of the reference (the rate series); half a decade above that in I
# (mass scaling 10 at the same rate) is still called quasi-static, more is dynamic.
QS_INERTIAL = 3e-3
QS_UNBALANCED = 2e-2

# powdem-compact's defaults of the options the study sets: runs that differ only by restating a
# default are one run (the default scene appears in every series).
CONSTANT_RATE = ["--compaction-control", "constant", "--gas-rate-factor", "10"]
DEFAULTS = {"--particles": "400", "--relative-density": "0.8", "--strain-rate": "300", "--mass-scaling": "1",
            "--time-step-safety": "0.2", "--damping": "0.3", "--skin": "0.2", "--final-rate-factor": "0.01",
            "--precision": "double", "--seed": "1"}

FAILURE = re.compile(r"simulation stopped at step (\d+)[^:]*: ([a-z -]+?)(?: \(|$)", re.M)
STAGE = re.compile(r"stage '(\w+)'")


def study(quick):
    """(series, value, label, options) of the knob runs; the reference is series 'reference'."""
    if quick:
        base = ["--particles", "100", "--relative-density", "0.70"]
        ref = {"--strain-rate": "100", "--time-step-safety": "0.1"}
        knobs = {"strain_rate": ("--strain-rate", [3000, 1000, 300]),
                 "mass_scaling": ("--mass-scaling", [100]),
                 "time_step_safety": ("--time-step-safety", [0.4]),
                 "damping": ("--damping", [0.1]),
                 "skin": ("--skin", [0.4]),
                 "final_rate_factor": ("--final-rate-factor", [1]),
                 "particles": ("--particles", [200]),
                 "seed": ("--seed", [2, 3])}
        mass_at_slow = []
    else:
        base = ["--particles", "400"]
        ref = {"--strain-rate": "30", "--time-step-safety": "0.1"}
        knobs = {"strain_rate": ("--strain-rate", [3000, 1000, 300, 100, 30]),
                 "mass_scaling": ("--mass-scaling", [1, 10, 100, 1000]),
                 "time_step_safety": ("--time-step-safety", [0.1, 0.2, 0.4, 0.7, 1.0]),
                 "damping": ("--damping", [0.0, 0.1, 0.3, 0.5, 0.7]),
                 "skin": ("--skin", [0.1, 0.2, 0.4, 0.8]),
                 "final_rate_factor": ("--final-rate-factor", [0.01, 0.1, 1]),
                 "particles": ("--particles", [400, 4000]),
                 "seed": ("--seed", [1, 2, 3, 4, 5])}
        # Mass scaling by m at rate L is the run at rate L sqrt(m) with time stretched by sqrt(m)
        # (the laws are rate-independent and the local damping dimensionless): the quick set shows
        # the two bit for bit, so the mass scaling series is not repeated at other rates.
        mass_at_slow = []
    runs = [("reference", 0, "reference", base + [x for kv in ref.items() for x in kv] + ["--seed", "1"])]
    for series, (option, values) in knobs.items():
        for v in values:
            extra = ["--seed", "1"] if option != "--seed" else []
            runs.append((series, v, f"{series}_{v:g}", base + [option, f"{v:g}"] + extra))
    # The larger time step with slower rates: the candidates for the recommended setting.
    for rate in ([] if quick else [100, 150, 200]):
        runs.append(("rate_at_safety_0.4", rate, f"rate_at_safety_0.4_{rate:g}",
                     base + ["--strain-rate", f"{rate:g}", "--time-step-safety", "0.4", "--seed", "1"]))
    for m in mass_at_slow:
        runs.append(("mass_scaling_at_rate_30", m, f"mass_scaling_at_rate_30_{m:g}",
                     base + ["--strain-rate", "30", "--mass-scaling", f"{m:g}", "--seed", "1"]))
    # float against double at the same settings: float needs |L| dt above its resolution, so the
    # unloading taper is off (--final-rate-factor 1) in both (powdem-compact refuses otherwise).
    for prec in ("double", "float"):
        runs.append(("precision", prec, f"precision_{prec}",
                     base + ["--final-rate-factor", "1", "--precision", prec, "--seed", "1"]))
    return runs


def stability_grid(quick):
    safeties = [0.2, 1.0] if quick else [0.1, 0.2, 0.4, 0.6, 0.8, 1.0]
    masses = [1, 1e4] if quick else [1, 10, 100, 1e3, 1e4]
    base = ["--particles", "60" if quick else "100", "--relative-density", "0.70", "--final-rate-factor", "1",
            "--seed", "1", "--max-steps", "2000000"]
    return [(s, m, f"stab_dt{s:g}_m{m:g}", base + ["--time-step-safety", f"{s:g}", "--mass-scaling", f"{m:g}"])
            for s in safeties for m in masses]


def canonical(options):
    """The options as powdem-compact resolves them (the last occurrence wins), defaults left out."""
    resolved = dict(zip(options[::2], options[1::2]))
    return " ".join(f"{k} {v}" for k, v in sorted(resolved.items()) if DEFAULTS.get(k) != v)


def job_line(exe, folder, options):
    """Skips a run with a summary or a recorded exit code (deterministic failures are not rerun)."""
    q = shlex.quote
    # The study is of the constant-rate protocol with its gas phase (powdem-compact's default before issue 15),
    # whose --strain-rate is the rate of every stage; RESULTS.md was measured with it.
    cmd = " ".join(q(c) for c in [exe, *options, *CONSTANT_RATE, "--quiet", "--no-plot", "--force", "--out", str(folder)])  # --force: a run without a summary is redone
    if Path("/usr/bin/time").is_file():  # CPU seconds beside the wall time: the machine may be shared
        cmd = f"/usr/bin/time -f '%U %S' -o {q(str(folder))}.time " + cmd
    return (f"test -f {q(str(folder / 'summary.json'))} || test -f {q(str(folder))}.rc || "
            f"{{ {cmd} > {q(str(folder))}.log 2>&1; echo $? > {q(str(folder))}.rc; }}")


def run_all(exe, out, jobs, named_options):
    lines = [job_line(exe, out / "runs" / label, options) for label, options in named_options]
    (out / "jobs.txt").write_text("".join(line + "\n" for line in lines))
    subprocess.run(["parallel", "--will-cite", "--jobs", str(jobs), "--joblog", str(out / "jobs.log"), "::::",
                    str(out / "jobs.txt")], check=False)


def read_summary(out, label):
    s = out / "runs" / label / "summary.json"
    return json.loads(s.read_text()) if s.is_file() else None


def failure_of(out, label):
    log = out / "runs" / f"{label}.log"
    text = log.read_text(errors="replace") if log.is_file() else ""
    m = FAILURE.search(text)
    stage = STAGE.search(text)
    if m:
        return m.group(2).strip(), int(m.group(1)), stage.group(1) if stage else "?"
    if "max-steps" in text:
        return "did not finish within --max-steps", -1, stage.group(1) if stage else "?"
    last = text.strip().splitlines()[-1] if text.strip() else "no log"
    return last[:120], -1, stage.group(1) if stage else "?"


def cpu_time(out, label):
    """User + system seconds of the run (/usr/bin/time), None without it."""
    t = out / "runs" / f"{label}.time"
    if not t.is_file():
        return None
    try:
        user, system = t.read_text().split()[-2:]
        return float(user) + float(system)
    except ValueError:
        return None


def rel(a, b):
    return abs(a / b - 1) if a is not None and b else None


def worst(j, key):
    q = j["quasi_static_worst"]
    return max(q["compaction_above_random_close_packing"][key], q["unloading_above_0.1_p0"][key])


def collect(out, runs):
    ref = read_summary(out, "reference")
    if ref is None:
        sys.exit("speed_accuracy.py: the reference run failed (see runs/reference.log)")
    rows = []
    for series, value, label, options in runs:
        j = read_summary(out, label)
        if j is None:
            cause, step, stage = failure_of(out, label)
            print(f"speed_accuracy.py: {label} failed in {stage}: {cause}", file=sys.stderr)
            rows.append({"series": series, "value": value, "run": label, "failed": f"{stage}: {cause}"})
            continue
        pf = j["tensile_failure_pressure"]
        rows.append({"series": series, "value": value, "run": label, "failed": "",
                     "particles": j["inputs"]["particles"], "seed": j["inputs"]["seed"],
                     "strain_rate": j["inputs"]["strain_rate"], "mass_scaling": j["inputs"]["mass_scaling"],
                     "time_step_safety": j["inputs"]["time_step_safety"], "damping": j["inputs"]["damping"],
                     "skin": j["inputs"]["skin"], "final_rate_factor": j["inputs"]["final_rate_factor"],
                     "precision": j["inputs"].get("precision", "double"),
                     "springback": j["springback"], "tensile_failure_pressure": pf, "pf_over_p0": j["pf_over_p0"],
                     "springback_error": rel(j["springback"], ref["springback"]),
                     "pf_error": rel(pf, ref["tensile_failure_pressure"]),
                     "wall_time": j["performance"]["wall_time"], "cpu_time": cpu_time(out, label),
                     "steps": j["performance"]["steps"],
                     "us_per_particle_step": j["performance"]["us_per_particle_step"],
                     "worst_inertial_number": worst(j, "inertial_number"),
                     "worst_unbalanced_force_ratio": worst(j, "unbalanced_force_ratio")})
    return ref, rows


def cost(r):
    """The time a run is charted at: its CPU seconds (on a shared machine the wall time measures the
    other jobs too; a single-threaded run on an idle core takes its CPU time), else its wall time."""
    return r["cpu_time"] if r.get("cpu_time") else r["wall_time"]


def scatter(rows, key):
    """Sample standard deviation over the seed runs, relative to their mean."""
    v = [r[key] for r in rows if r["series"] == "seed" and not r["failed"]]
    if len(v) < 2:
        return None
    mean = sum(v) / len(v)
    return math.sqrt(sum((x - mean) ** 2 for x in v) / (len(v) - 1)) / abs(mean)


# A single-seed comparison moves by about +-0.5 % in springback when only the trajectory changes
# (the time-step safety series at 300 1/s: 0.4-1.5 % around a trend of ~1 %), so a setting is
# recommended for the 1 % target when its error is at most half of it.
RECOMMEND_ERROR = TARGET_ERROR / 2
# The recommendation is a strain rate, the knob whose error is systematic (the inertial number):
# a rate qualifies when every run at it with the defaults otherwise and a time-step safety of at
# most 0.4 (at least two runs: one could land near the reference by chance) has an error of at
# most RECOMMEND_ERROR; the recommended run is the cheapest at the fastest qualifying rate.
RECOMMEND_SERIES = ("strain_rate", "rate_at_safety_0.4", "time_step_safety")


def recommend(rows):
    runs = [r for r in rows if not r["failed"] and r["series"] in RECOMMEND_SERIES and r["precision"] == "double"
            and r["time_step_safety"] <= 0.4]
    by_rate = {}
    for r in runs:
        by_rate.setdefault(r["strain_rate"], []).append(r)
    good = [rate for rate, rs in by_rate.items() if len(rs) >= 2 and all(r["springback_error"] <= RECOMMEND_ERROR for r in rs)]
    return min(by_rate[max(good)], key=cost) if good else None


def classify(j):
    i = worst(j, "inertial_number")
    u = worst(j, "unbalanced_force_ratio")
    return ("quasi-static" if i < QS_INERTIAL and u < QS_UNBALANCED else "dynamic"), i, u


def plot(out, rows, best, seed_sb, seed_pf, stab, quick):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("speed_accuracy.py: matplotlib missing: no PNG (apt-get install python3-matplotlib)", file=sys.stderr)
        return False
    floor = 1e-4  # a zero error (the reference against itself) drawn at the bottom of the log axis
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), dpi=90)
    series = [s for s in dict.fromkeys(r["series"] for r in rows) if s != "reference"]
    markers = "osD^v<>phX*"
    for ax, key, title, bound in ((axes[0], "springback_error", "springback $e_u$", seed_sb),
                                  (axes[1], "pf_error", "tensile failure pressure $p_f$", seed_pf)):
        for k, s in enumerate(series):
            pts = sorted((cost(r), max(r[key], floor), r["value"]) for r in rows
                         if r["series"] == s and not r["failed"] and r[key] is not None)
            if not pts:
                continue
            line, = ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=markers[k % len(markers)], ms=5,
                            ls="-" if s != "seed" else "none", label=s.replace("_", " "))
            for x, y, v in pts:
                ax.annotate(f"{v:g}" if not isinstance(v, str) else v, (x, y), fontsize=6, xytext=(2, 2),
                            textcoords="offset points", color=line.get_color())
        if key == "springback_error":
            ax.axhline(TARGET_ERROR, color="k", ls="--", lw=0.8)
            ax.axvline(TARGET_WALL, color="k", ls="--", lw=0.8)
            ax.fill_between([1e-1, TARGET_WALL], floor, TARGET_ERROR, color="green", alpha=0.08,
                            label="target: 1 % in < 2 min")
        if bound:
            ax.axhline(bound, color="grey", ls=":", lw=1, label=f"seed scatter {100 * bound:.2g} %")
        if best is not None:
            ax.plot([cost(best)], [max(best[key], floor)], marker="o", ms=14, mfc="none", mec="red", mew=2,
                    ls="none", label=f"recommended: {best['run']}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("CPU time of the 1-thread run (s) = wall time on an idle core")
        ax.set_ylabel("relative error against the reference")
        ax.set_title(title, fontsize=10)
        ax.grid(True, which="both", alpha=0.25)
    axes[1].legend(fontsize=6.5, loc="best")
    fig.suptitle("powdem-compact, isostatic, Fig. 3 material" + (" (quick set)" if quick else ", D0 = 0.80, 400 particles"),
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "speed_accuracy.png")
    plt.close(fig)

    safeties = sorted({s for s, m, _ in stab})
    masses = sorted({m for s, m, _ in stab})
    colour = {"quasi-static": "#4caf50", "dynamic": "#ffc107", "failed": "#e53935"}
    fig, ax = plt.subplots(figsize=(7.5, 4.8), dpi=90)
    for s, m, (kind, note) in ((s, m, v) for s, m, v in stab):
        x, y = safeties.index(s), masses.index(m)
        ax.add_patch(plt.Rectangle((x - 0.5, y - 0.5), 1, 1, color=colour[kind]))
        ax.text(x, y, note, ha="center", va="center", fontsize=6.5)
    ax.set_xlim(-0.5, len(safeties) - 0.5)
    ax.set_ylim(-0.5, len(masses) - 0.5)
    ax.set_xticks(range(len(safeties)), [f"{s:g}" for s in safeties])
    ax.set_yticks(range(len(masses)), [f"{m:g}" for m in masses])
    ax.set_xlabel("time-step safety factor (dt / Gershgorin critical step)")
    ax.set_ylabel("mass scaling factor")
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in colour.values()]
    ax.legend(handles, [f"stable, quasi-static (I < {QS_INERTIAL:g}, UFR < {QS_UNBALANCED:g})", "stable, dynamic",
                        "failed (cause)"], fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=3)
    ax.set_title("stability map: rate 300 1/s, D0 = 0.70, worst I / UFR or failure cause", fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "stability_map.png")
    plt.close(fig)
    return True


def fmt(v, f="{:.3g}"):
    return "-" if v is None or v == "" else f.format(v)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--exe", default="build/bin/powdem-compact")
    p.add_argument("--out", default="speed_accuracy")
    p.add_argument("--jobs", type=int, default=1, help="parallel runs (default 1: a shared 2-core machine)")
    p.add_argument("--quick", action="store_true", help="tiny sizes: a smoke test of the script")
    p.add_argument("--fresh", action="store_true", help="delete --out first (no reuse of earlier runs; the ctest)")
    a = p.parse_args()
    if a.jobs < 1:
        sys.exit(f"speed_accuracy.py: --jobs = {a.jobs} is outside the allowed range [1, inf)")
    if shutil.which("parallel") is None:
        sys.exit("speed_accuracy.py: GNU parallel is not installed (Debian: apt-get install parallel)")
    exe = Path(a.exe).resolve()
    if not exe.is_file():
        sys.exit(f"speed_accuracy.py: --exe '{a.exe}' is not a file (build the powdem-compact target)")
    out = Path(a.out).resolve()
    if a.fresh:
        shutil.rmtree(out, ignore_errors=True)
    (out / "runs").mkdir(parents=True, exist_ok=True)
    runs = study(a.quick)
    grid = stability_grid(a.quick)
    # The same physics under two labels (the defaults appear in several series) runs once, in the
    # folder of its first label.
    unique = {}
    for _, _, label, options in runs:
        unique.setdefault(canonical(options), (label, options))
    run_all(str(exe), out, a.jobs, list(unique.values()) + [(label, options) for _, _, label, options in grid])
    alias = {label: unique[canonical(options)][0] for _, _, label, options in runs}
    ref, rows = collect(out, [(s, v, alias[label], o) for s, v, label, o in runs])
    for r, (_, _, label, _) in zip(rows, runs):
        r["run"] = label
    seed_sb, seed_pf = scatter(rows, "springback"), scatter(rows, "tensile_failure_pressure")
    best = recommend(rows)

    stab, stab_rows = [], []
    for s, m, label, _ in grid:
        j = read_summary(out, label)
        if j is None:
            cause, step, stage = failure_of(out, label)
            stab.append((s, m, ("failed", f"{cause}\n({stage}, step {step})" if step >= 0 else cause)))
            stab_rows.append({"time_step_safety": s, "mass_scaling": m, "class": "failed", "cause": cause, "stage": stage,
                              "step": step})
        else:
            kind, i, u = classify(j)
            stab.append((s, m, (kind, f"I {i:.1e}\nUFR {u:.1e}\n{j['performance']['wall_time']:.1f} s")))
            stab_rows.append({"time_step_safety": s, "mass_scaling": m, "class": kind, "worst_inertial_number": i,
                              "worst_unbalanced_force_ratio": u, "springback": j["springback"],
                              "wall_time": j["performance"]["wall_time"], "steps": j["performance"]["steps"]})

    fields = ["series", "value", "run", "failed", "particles", "seed", "strain_rate", "mass_scaling", "time_step_safety",
              "damping", "skin", "final_rate_factor", "precision", "springback", "tensile_failure_pressure", "pf_over_p0",
              "springback_error", "pf_error", "wall_time", "cpu_time", "steps", "us_per_particle_step", "worst_inertial_number",
              "worst_unbalanced_force_ratio"]
    with open(out / "runs.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, restval="")
        w.writeheader()
        w.writerows(rows)
    sfields = ["time_step_safety", "mass_scaling", "class", "cause", "stage", "step", "worst_inertial_number",
               "worst_unbalanced_force_ratio", "springback", "wall_time", "steps"]
    with open(out / "stability.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=sfields, restval="")
        w.writeheader()
        w.writerows(stab_rows)
    plotted = plot(out, rows, best, seed_sb, seed_pf, stab, a.quick)

    md = [f"Reference: {ref['inputs']['particles']} particles, seed 1, rate {ref['inputs']['strain_rate']:g} 1/s, "
          f"mass scaling {ref['inputs']['mass_scaling']:g}, dt = {ref['inputs']['time_step_safety']:g} x critical: "
          f"e_u = {ref['springback']:.6g}, pf = {ref['tensile_failure_pressure'] / 1e3:.4g} kPa, "
          f"wall {ref['performance']['wall_time']:.1f} s.",
          f"Seed-to-seed scatter (relative standard deviation over the seed series): springback {fmt(seed_sb and 100 * seed_sb)} %, "
          f"pf {fmt(seed_pf and 100 * seed_pf)} %.", "",
          "| series | value | e_u | error e_u % | pf kPa | error pf % | CPU s | wall s | steps | worst I | worst UFR |",
          "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["failed"]:
            md.append(f"| {r['series']} | {r['value']} | failed: {r['failed']} | | | | | | | | |")
            continue
        md.append(f"| {r['series']} | {r['value']} | {r['springback']:.5g} | {100 * r['springback_error']:.2f} | "
                  f"{r['tensile_failure_pressure'] / 1e3:.4g} | {fmt(r['pf_error'] and 100 * r['pf_error'], '{:.1f}')} | "
                  f"{fmt(r['cpu_time'], '{:.1f}')} | {r['wall_time']:.1f} | {r['steps']} | {r['worst_inertial_number']:.2g} | "
                  f"{r['worst_unbalanced_force_ratio']:.2g} |")
    md += ["", f"Recommended (the fastest strain rate whose runs at time-step safety <= 0.4 all have a springback error "
           f"<= {100 * RECOMMEND_ERROR:g} %, its cheapest run): " + (f"{best['run']} ({cost(best):.1f} CPU s, e_u error {100 * best['springback_error']:.2f} %, "
                           f"pf error {100 * best['pf_error']:.1f} %)" if best else "none"), "",
           "| dt safety | mass scaling | class | worst I | worst UFR | cause |", "|---|---|---|---|---|---|"]
    for r in stab_rows:
        md.append(f"| {r['time_step_safety']:g} | {r['mass_scaling']:g} | {r['class']} | "
                  f"{fmt(r.get('worst_inertial_number'), '{:.2g}')} | {fmt(r.get('worst_unbalanced_force_ratio'), '{:.2g}')} | "
                  f"{r.get('cause', '') + (' (' + r['stage'] + ', step ' + str(r['step']) + ')' if r.get('cause') else '')} |")
    (out / "results.md").write_text("\n".join(md) + "\n")
    print("\n".join(md))

    # What the study must show to be trusted (the quick ctest asserts these too).
    problems = []
    refrow = next(r for r in rows if r["series"] == "reference")
    if refrow["springback_error"] != 0 or refrow["pf_error"] != 0:
        problems.append("the reference's error against itself is not 0 (the reference row is not the reference run)")
    rates = sorted(((r["value"], r["springback_error"]) for r in rows if r["series"] == "strain_rate" and not r["failed"]))
    if len(rates) >= 2 and not rates[-1][1] > rates[0][1]:
        problems.append(f"the springback error at the fastest rate ({rates[-1]}) is not above the slowest's ({rates[0]})")
    if seed_sb is None or not seed_sb > 0:
        problems.append("no seed scatter measured")
    if not any(r["class"] == "quasi-static" for r in stab_rows):
        problems.append("no (safety, mass scaling) pair of the stability map is stable and quasi-static")
    if plotted and not all((out / f).stat().st_size > 5000 for f in ("speed_accuracy.png", "stability_map.png")):
        problems.append("a PNG is missing or empty")
    if problems:
        sys.exit("speed_accuracy.py: " + "; ".join(problems))


if __name__ == "__main__":
    main()
