#!/usr/bin/python3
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

A job is done when its summary.json parses and holds every key collect reads (numbers finite where a
result must be one). `plan` lists only the jobs that are not done, a job whose folder holds a broken
attempt with --force (the attempt is replaced; a done job is never listed, so never forced). The whole
plan is in jobs/plan.json. `collect` writes sweep.csv from the done jobs and failed.json (also printed)
for the others: why, the exit status from GNU parallel's joblog, the end of the log; it exits 1 if any.
Bad options exit 2 with one line naming the option, before anything is written.
"""
import argparse
import csv
import io
import json
import math
import os
import re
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
EXPERIMENTS = ("isostatic", "closed-die", "composite")
# Options the sweep sets itself for each job: in --extra they would clash with its bookkeeping.
OWN_OPTIONS = ("--out", "--force", "--resume", "--save-compacted", "--from-compacted", "--particles", "--seed")
LOG_TAIL_LINES = 10


class BadInput(Exception):
    """A bad option or sweep folder: one line on stderr, exit code 2."""


# ---- option values, checked as argparse parses them -------------------------------------------
def integer_in(lo, hi=None, what=None):
    """Plain decimal digits only (no sign, no '1e3', no '2.0'), within [lo, hi]."""
    what = what or (f"an integer in [{lo}, {hi}]" if hi is not None else f"an integer >= {lo}")

    def parse(text):
        if re.fullmatch(r"[0-9]+", text) and int(text) >= lo and (hi is None or int(text) <= hi):
            return int(text)
        raise argparse.ArgumentTypeError(f"'{text}' is not {what}")
    return parse


def exact_text(value, fmt):
    """fmt if it gives the value back exactly (run names and the job's option keep their old spelling),
    else the shortest exact text: a value is never rounded on its way to powdem-compact."""
    text = format(value, fmt)
    return text if float(text) == value else repr(value)


def number_list(lo, hi, lo_open, unit="", at_lo=""):
    """A comma-separated list of finite, distinct numbers within [lo, hi] (or (lo, hi]); at_lo: why lo is out."""
    bounds = f"{'(' if lo_open else '['}{lo:g}, {hi:g}]{unit}"

    def parse(text):
        values = []
        for item in text.split(","):
            try:
                v = float(item)
            except ValueError:
                v = math.nan
            if not (math.isfinite(v) and (v > lo if lo_open else v >= lo) and v <= hi):
                raise argparse.ArgumentTypeError(f"'{item}' is not a number in {bounds}" + (at_lo if v == lo else ""))
            if v in values:
                raise argparse.ArgumentTypeError(f"'{item}' is given twice in '{text}'")
            values.append(v)
        return values
    return parse


def experiment_set(text):
    names = text.split(",")
    for name in names:
        if name not in EXPERIMENTS:
            raise argparse.ArgumentTypeError(f"'{name}' is not one of {', '.join(EXPERIMENTS)}")
    return set(names)


def extra_options(text):
    try:
        words = shlex.split(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(f"'{text}' cannot be split into options ({e})")
    for w in words:
        if w.split("=")[0] in OWN_OPTIONS:
            raise argparse.ArgumentTypeError(f"'{w}' is set by powdem-sweep for each job ({', '.join(OWN_OPTIONS)})")
    return words


class Parser(argparse.ArgumentParser):
    def error(self, message):
        # argparse's "argument --particles: ..." as the one line "powdem-sweep: --particles: ...", exit 2.
        raise BadInput(re.sub(r"^argument ([^:]+): ", r"\1: ", message))


def check_paths(args):
    """What argparse cannot see: the executable, the folders. Before anything is written."""
    out = Path(args.out)
    if args.command in ("plan", "run"):
        exe = Path(args.exe)
        if not exe.is_file():
            raise BadInput(f"--exe: '{args.exe}' " + ("is not a file" if exe.exists() else "does not exist") +
                           " (the powdem-compact executable)")
        if not os.access(exe, os.X_OK):
            raise BadInput(f"--exe: '{args.exe}' is not executable")
        if out.exists() and not out.is_dir():
            raise BadInput(f"--out: '{args.out}' exists and is not a folder")
        existing = next(p for p in [out.absolute(), *out.absolute().parents] if p.exists())
        if not existing.is_dir() or not os.access(existing, os.W_OK | os.X_OK):
            raise BadInput(f"--out: '{args.out}' cannot be written ({existing} is not a writable folder)")
        if args.command == "run" and args.sshloginfile and not Path(args.sshloginfile).is_file():
            raise BadInput(f"--sshloginfile: '{args.sshloginfile}' does not exist")
    else:
        if not out.is_dir():
            raise BadInput(f"--out: '{args.out}' is not a sweep folder (it does not exist)")
        needed = out / ("jobs/plan.json" if args.command == "collect" else "sweep.csv")
        if not needed.is_file():
            hint = "plan the sweep first" if args.command == "collect" else "run `powdem-sweep collect` first"
            raise BadInput(f"--out: '{args.out}' has no {needed.relative_to(out)} ({hint})")
        if not os.access(needed, os.R_OK):
            raise BadInput(f"--out: '{needed}' is not readable")


def write_atomically(path, text):
    """A reader never sees a half-written list, plan or table: write a temporary file, then rename."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        with open(tmp, "w", newline="") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)  # a full disk leaves the old file, not a stray temporary
        raise


# ---- the plan ----------------------------------------------------------------------------------
def group_name(experiment, material, d0, f2):
    return f"{experiment}_{material}_D{exact_text(d0, '.2f')}_f{f2:g}"


def plan_groups(args):
    """[(group, options, [(run suffix, extra options)])]: the runs of a group share one compaction."""
    if args.set == "quick":
        materials = [MATERIALS_PAPER[0]]
        densities = [0.75]
        adhesion = [0.5, 5]
        closed_die_densities = [0.75]
        composites = [(0.2, 0.75)]
        experiments = set(EXPERIMENTS)
    else:
        materials = MATERIALS_PAPER
        densities = DENSITIES_PAPER
        adhesion = ADHESION_PAPER
        closed_die_densities = DENSITIES_PAPER
        composites = [(f2, d0) for d0 in (0.80, 0.90) for f2 in (0.1, 0.2, 0.3, 0.4)]
        experiments = args.experiments
    if args.densities:
        densities = closed_die_densities = args.densities
    if args.adhesion:
        adhesion = args.adhesion
    d = lambda d0: exact_text(d0, ".2f")
    w = lambda x: exact_text(x, "g")
    groups = []
    for (name, e, sigma, r) in materials:
        rate = REFERENCE_RATE * REFERENCE_RADIUS / r
        for d0 in densities:
            opts = ["--experiment", "isostatic", "--youngs-modulus", f"{e:g}", "--yield-stress", f"{sigma:g}",
                    "--radius", f"{r:g}", "--strain-rate", f"{rate:g}", "--relative-density", d(d0)]
            groups.append((group_name("isostatic", name, d0, 0), opts, [(f"w{w(x)}", ["--work-of-adhesion", w(x)]) for x in adhesion]))
    if "closed-die" in experiments:
        for d0 in closed_die_densities:
            opts = ["--experiment", "closed-die", "--relative-density", d(d0)]
            groups.append((group_name("closed-die", "fig3", d0, 0), opts,
                           [(f"{u}_w0.5", ["--unloading", u, "--work-of-adhesion", "0.5"]) for u in ("proportional", "non-proportional")]))
    if "composite" in experiments:
        for (f2, d0) in composites:
            opts = ["--experiment", "isostatic", "--relative-density", d(d0), "--hard-fraction", f"{f2:g}"]
            groups.append((group_name("isostatic", "fig3", d0, f2), opts, [("w0.5", ["--work-of-adhesion", "0.5"])]))
    return groups


def plan_jobs(args):
    """Every job of the sweep: dicts with run, group, argv (without --out's protection flag), phase and
    done (read from the folder).

    Phase 1 computes a group's compaction (--save-compacted), phase 2 starts from it. A group whose
    first run is done but whose compacted state is gone has its first pending run compute it again:
    no done run is repeated for it."""
    out = Path(args.out).resolve()
    common = ["--particles", str(args.particles), "--seed", str(args.seed), "--quiet", "--no-plot"] + (args.extra or [])
    jobs = []
    for group, opts, runs in plan_groups(args):
        ckpt = out / "compacted" / f"{group}.ckpt"
        compaction_pending = True
        for k, (suffix, extra) in enumerate(runs):
            run = f"{group}_{suffix}"
            status = job_status(out / "runs" / run)
            argv = [str(Path(args.exe).resolve())] + opts + extra + common + ["--out", str(out / "runs" / run)]
            job = {"run": run, "group": group, "done": status is None}
            if k == 0 and job["done"] and ckpt.is_file():
                compaction_pending = False
            if job["done"]:
                job.update(phase=None, argv=argv)
            elif compaction_pending:
                job.update(phase=1, argv=argv + ["--save-compacted", str(ckpt)])
                compaction_pending = False
            else:
                job.update(phase=2, argv=argv + ["--from-compacted", str(ckpt)])
            jobs.append(job)
    return jobs


def job_line(job, runs):
    """The shell command of a job; --force only where a broken attempt left files to replace (a
    fresh folder needs none, so a powdem-compact without folder protection runs a fresh sweep)."""
    folder = runs / job["run"]
    force = ["--force"] if folder.is_dir() and any(folder.iterdir()) else []
    return " ".join(shlex.quote(a) for a in job["argv"] + force) + f" > {shlex.quote(str(runs / (job['run'] + '.log')))} 2>&1"


def check_done_inputs(args, jobs):
    """A done run of other --particles or --seed would mix two sweeps in one table: refuse the plan."""
    runs = Path(args.out) / "runs"
    for job in jobs:
        if job["done"]:
            inputs = read_summary(runs / job["run"] / "summary.json")["inputs"]
            for key, want in (("particles", args.particles), ("seed", args.seed)):
                if inputs[key] != want:
                    raise BadInput(f"--{key}: {want}, but {runs / job['run'] / 'summary.json'} was run with {key} = "
                                   f"{inputs[key]} (plan this sweep into another --out)")


def write_plan(args):
    out = Path(args.out)
    jobs = plan_jobs(args)
    check_done_inputs(args, jobs)
    for sub in ("jobs", "compacted", "runs"):
        (out / sub).mkdir(parents=True, exist_ok=True)
    runs = out.resolve() / "runs"
    for job in jobs:
        job["line"] = job_line(job, runs) if not job["done"] else None
    for phase, fname in ((1, "compact.txt"), (2, "unload.txt")):
        write_atomically(out / "jobs" / fname, "".join(j["line"] + "\n" for j in jobs if j["phase"] == phase))
    write_atomically(out / "jobs" / "plan.json", json.dumps({"jobs": [{k: j[k] for k in ("run", "group", "phase", "argv", "line")}
                                                                    for j in jobs]}, indent=1) + "\n")
    jobs_dir = out.resolve() / "jobs"
    write_atomically(out / "jobs" / "slurm_array.sh", f"""#!/bin/bash
# One line of a job list per array task: sbatch --array=1-N slurm_array.sh LIST
#SBATCH --job-name=powdem-sweep
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
#SBATCH --output={jobs_dir}/slurm-%A_%a.out
set -euo pipefail
line=$(sed -n "${{SLURM_ARRAY_TASK_ID}}p" "$1")
bash -c "$line"
""")
    n1 = sum(1 for j in jobs if j["phase"] == 1)
    n2 = sum(1 for j in jobs if j["phase"] == 2)
    first = f"first=$(sbatch --parsable --array=1-{n1} slurm_array.sh {jobs_dir}/compact.txt)" if n1 else "true  # nothing to compact"
    after = "--dependency=afterok:$first " if n1 else ""
    second = f"sbatch {after}--array=1-{n2} slurm_array.sh {jobs_dir}/unload.txt" if n2 else "true  # nothing to unload"
    write_atomically(out / "jobs" / "slurm_submit.sh", f"""#!/bin/bash
# Phase 1 (compactions, {n1} tasks), then phase 2 ({n2} tasks) once all of phase 1 succeeded.
set -euo pipefail
cd {shlex.quote(str(jobs_dir))}
{first}
{second}
""")
    done = sum(1 for j in jobs if j["done"])
    forced = sum(1 for j in jobs if j["line"] and " --force " in j["line"])
    print(f"powdem-sweep: {len(jobs)} jobs, {done} done; {n1} compaction jobs in {out}/jobs/compact.txt, {n2} in "
          f"{out}/jobs/unload.txt ({forced} replace a broken attempt); Slurm: bash {out}/jobs/slurm_submit.sh")
    return jobs


def run_parallel(args, list_file, joblog):
    if Path(list_file).stat().st_size == 0:
        return
    # Every job runs even if one fails (a phase-2 job of a failed compaction fails at once, naming
    # the missing file); collect reports the failures, with the exit status from the joblog.
    cmd = [shutil.which("parallel"), "--will-cite", "--jobs", str(args.jobs), "--joblog", str(joblog)]
    if args.sshloginfile:
        cmd += ["--sshloginfile", args.sshloginfile, "--workdir", "."]
    cmd += ["::::", str(list_file)]
    print("powdem-sweep: " + " ".join(shlex.quote(c) for c in cmd), flush=True)
    subprocess.run(cmd)


# ---- done or not: the summary, parsed ----------------------------------------------------------
class BrokenSummary(Exception):
    pass


FINITE = "finite"          # a finite number (not a bool, not null)
NUMBER_OR_NULL = "number"  # a finite number or null (a result the run may not define)
TEXT = "text"
# Every key collect reads, and what it must hold. A result a run may lack (Eq. 18 without plasticity,
# pf in the closed die) is null in the summary; the rest must be numbers for a row to mean anything.
REQUIRED = {
    "experiment": TEXT, "relative_density_initial": FINITE, "relative_density_unloaded": FINITE, "springback": FINITE,
    "springback_eq18": NUMBER_OR_NULL, "springback_eq19": NUMBER_OR_NULL, "springback_eq21": NUMBER_OR_NULL,
    "springback_over_eq18": NUMBER_OR_NULL, "cbar": FINITE, "coordination_before_unloading": FINITE,
    "coordination_unloaded": FINITE, "contact_loss": FINITE, "contact_radius_ratio_unloaded": NUMBER_OR_NULL,
    "contact_radius_ratio_eq20": NUMBER_OR_NULL, "tensile_failure_pressure": NUMBER_OR_NULL, "pf_over_p0": NUMBER_OR_NULL,
    "compaction_pressure": FINITE, "first_plastic_density": NUMBER_OR_NULL, "hard_fraction": FINITE,
    "hard_volume_fraction_phi2": FINITE, "contacts_outside_model_at_d0": FINITE,
    "inputs.unloading": TEXT, "inputs.youngs_modulus": FINITE, "inputs.yield_stress": NUMBER_OR_NULL,  # null: elastic
    "inputs.radius": FINITE, "inputs.work_of_adhesion": FINITE, "inputs.particles": FINITE, "inputs.seed": FINITE,
    "inputs.strain_rate": FINITE,
    "quasi_static_worst.unloading_above_0.1_p0.inertial_number": NUMBER_OR_NULL,
    "quasi_static_worst.unloading_above_0.1_p0.unbalanced_force_ratio": NUMBER_OR_NULL,
    "performance.wall_time": FINITE,
}
REQUIRED_CLOSED_DIE = {"springback_axial": FINITE, "springback_transverse": FINITE, "springback_axial_over_transverse": NUMBER_OR_NULL}


def lookup(j, dotted):
    """j["a"]["b.c"]... for the dotted key "a.b.c" (a key may itself hold a dot: "unloading_above_0.1_p0")."""
    node, rest = j, dotted
    while True:
        if not isinstance(node, dict):
            raise KeyError(dotted)
        if rest in node:
            return node[rest]
        for k in sorted((k for k in node if rest.startswith(k + ".")), key=len, reverse=True):
            node, rest = node[k], rest[len(k) + 1:]
            break
        else:
            raise KeyError(dotted)


def read_summary(path):
    """The parsed summary.json, or BrokenSummary saying what is wrong with it (naming the file)."""
    try:
        text = Path(path).read_text()
    except FileNotFoundError:
        raise BrokenSummary(f"no summary: {path} does not exist")
    except (OSError, UnicodeDecodeError) as e:
        raise BrokenSummary(f"unreadable summary {path}: {e}")
    try:
        j = json.loads(text)  # NaN or Infinity (not JSON) parse as floats and fail the finite checks below
    except ValueError as e:
        what = "empty (0 bytes)" if not text else f"not JSON ({e})"
        raise BrokenSummary(f"unparsable summary {path}: {what}")
    if not isinstance(j, dict):
        raise BrokenSummary(f"unparsable summary {path}: not a JSON object")
    required = dict(REQUIRED)
    if j.get("experiment") == "closed-die":
        required.update(REQUIRED_CLOSED_DIE)
    for key, kind in required.items():
        try:
            v = lookup(j, key)
        except KeyError:
            raise BrokenSummary(f"summary {path} lacks the key '{key}'")
        number = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
        ok = {TEXT: isinstance(v, str), FINITE: number, NUMBER_OR_NULL: number or v is None}[kind]
        if not ok:
            want = {TEXT: "a string", FINITE: "a finite number", NUMBER_OR_NULL: "a finite number or null"}[kind]
            raise BrokenSummary(f"summary {path}: '{key}' is {json.dumps(v)[:40]}, not {want}")
    return j


def job_status(run_dir):
    """None when the run is done, else why not (one line naming the file)."""
    try:
        read_summary(Path(run_dir) / "summary.json")
        return None
    except BrokenSummary as e:
        return str(e)


# ---- collect -----------------------------------------------------------------------------------
FIELDS = ["run", "experiment", "unloading", "material", "youngs_modulus", "yield_stress", "radius", "work_of_adhesion",
          "hard_fraction", "particles", "seed", "strain_rate", "relative_density_initial", "relative_density_unloaded",
          "springback", "springback_eq18", "springback_eq19", "springback_eq21", "springback_over_eq18", "cbar",
          "coordination_before_unloading", "coordination_unloaded", "contact_loss", "contact_radius_ratio_unloaded",
          "contact_radius_ratio_eq20", "tensile_failure_pressure", "pf_over_p0", "compaction_pressure",
          "first_plastic_density", "springback_axial", "springback_transverse", "springback_axial_over_transverse",
          "hard_volume_fraction_phi2", "contacts_outside_model_at_d0", "worst_inertial_number_unloading",
          "worst_unbalanced_force_ratio_unloading", "wall_time", "jamming_density", "springback_eq18_at_jamming_density",
          "springback_eq21_at_jamming_density"]


def row_of(run, j):
    inp = j["inputs"]
    row = {k: j.get(k) for k in FIELDS}
    worst = j["quasi_static_worst"]["unloading_above_0.1_p0"]
    row.update({"run": run, "unloading": inp["unloading"] if j["experiment"] == "closed-die" else "isostatic",
                "material": (run.split("_") + [""])[1], "youngs_modulus": inp["youngs_modulus"],
                "yield_stress": inp["yield_stress"], "radius": inp["radius"], "work_of_adhesion": inp["work_of_adhesion"],
                "particles": inp["particles"], "seed": inp["seed"], "strain_rate": inp["strain_rate"],
                "worst_inertial_number_unloading": worst["inertial_number"],
                "worst_unbalanced_force_ratio_unloading": worst["unbalanced_force_ratio"],
                "wall_time": j["performance"]["wall_time"]})
    return row


def exit_statuses(jobs_dir):
    """run -> (exit value, signal) from GNU parallel's joblogs (the last attempt of each run)."""
    statuses = {}
    for name in ("compact.log", "unload.log"):
        try:
            lines = (jobs_dir / name).read_text().splitlines()[1:]
        except (OSError, UnicodeDecodeError):
            continue
        for line in lines:
            cols = line.split("\t")
            if len(cols) < 9:
                continue
            try:
                words = shlex.split(cols[8])
                run = Path(words[words.index("--out") + 1]).name
                statuses[run] = (int(cols[6]), int(cols[7]))
            except (ValueError, IndexError):
                continue
    return statuses


def log_tail(log):
    try:
        with open(log, errors="replace") as f:
            return [line.rstrip("\n") for line in f][-LOG_TAIL_LINES:]
    except OSError:
        return None


def collect(args):
    """sweep.csv from the done jobs; failed.json and the printed report for the others. Returns them."""
    out = Path(args.out)
    try:
        plan = json.loads((out / "jobs" / "plan.json").read_text())["jobs"]
        names = [j["run"] for j in plan]
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise BadInput(f"--out: {out / 'jobs' / 'plan.json'} is not a plan written by powdem-sweep ({e})")
    # The runs of earlier plans into this folder (other densities, say) stay in the table, as before plan.json.
    runs = out / "runs"
    earlier = {d.name for d in runs.iterdir() if d.is_dir()} - set(names) if runs.is_dir() else set()
    exits = exit_statuses(out / "jobs")
    rows, failed = [], []
    for run in sorted(set(names) | earlier):  # by name, as the folders list
        try:
            rows.append(row_of(run, read_summary(runs / run / "summary.json")))
        except BrokenSummary as e:
            log = runs / f"{run}.log"
            exit_value, signal = exits.get(run, (None, None))
            failed.append({"run": run, "why": str(e), "planned": run not in earlier, "exit_status": exit_value,
                           "signal": signal or None, "log": str(log), "log_tail": log_tail(log)})
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=FIELDS, lineterminator="\n")
    w.writeheader()
    w.writerows({k: ("" if v is None else v) for k, v in r.items()} for r in rows)
    write_atomically(out / "sweep.csv", buf.getvalue())
    total = len(names) + len(earlier)
    write_atomically(out / "failed.json", json.dumps({"planned": len(names), "earlier": len(earlier), "done": len(rows),
                                                      "failed": failed}, indent=1) + "\n")
    print(f"powdem-sweep: {len(rows)} of {total} jobs done ({len(earlier)} of earlier plans) -> {out / 'sweep.csv'}")
    lines = []
    for f in failed:
        status = ("exit status not recorded (no GNU parallel joblog for it)" if f["exit_status"] is None else
                  f"exit status {f['exit_status']}" + (f", signal {f['signal']}" if f["signal"] else "") + " (GNU parallel joblog)")
        lines.append(f"powdem-sweep: FAILED {f['run']}: {f['why']}; {status}" +
                     ("" if f["planned"] else "; not in jobs/plan.json (a run of an earlier plan: plan it again or remove it)"))
        if f["log_tail"] is None:
            lines.append(f"    no log: {f['log']}")
        else:
            n = len(f["log_tail"])
            lines.append(f"    last {n} line{'s' if n != 1 else ''} of {f['log']}:")
            lines += ["    | " + t for t in f["log_tail"]]
    if failed:
        lines.append(f"powdem-sweep: {len(failed)} of {total} jobs failed (listed in {out / 'failed.json'}); "
                     f"`powdem-sweep run` with the same options reruns them")
        print("\n".join(lines), flush=True)
    return rows, failed


def read_rows(out):
    try:
        with open(Path(out) / "sweep.csv", newline="") as f:
            return list(csv.DictReader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise BadInput(f"--out: cannot read {Path(out) / 'sweep.csv'} ({e})")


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
    rows = read_rows(out)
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

        # The same with Eq. 18 at the measured jamming density as D_i (docs/theory.md section 8).
        if any(math.isfinite(num(r, "springback_eq18_at_jamming_density")) for r in iso):
            fig, ax = plt.subplots(figsize=(6.4, 4.4))
            scatter_by_density(ax, "springback", lambda r, v: v / num(r, "springback_eq18_at_jamming_density"))
            ax.plot([c for c, x in xs if x is not None], [math.sqrt(1 - x * x) for c, x in xs if x is not None], "k-", label="Eq. 21 / Eq. 18")
            finish(fig, ax, "fig5_springback_measured_di.png", "c-bar", "e_u / e0u (Eq. 18 with D_i = D_J measured)",
                   "Fig. 5 with the measured jamming density")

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
    rows = read_rows(out)
    num = lambda r, k: float(r[k]) if r.get(k) not in (None, "") else float("nan")
    f3 = lambda v, p=3: "-" if not math.isfinite(v) else f"{v:.{p}g}"
    lines = ["### Isostatic, by material set and D0 (w = 0.5 J/m^2)", "",
             "| set | D0 | e_u | e_u/e0u | Eq. 21/Eq. 18 | D_J | e_u/e0u (D_i = D_J) | c-bar | Z0 | Delta Z | a/a0 | Eq. 20 | pf/p0 | wall s |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    iso = [r for r in rows if r["experiment"] == "isostatic" and num(r, "hard_fraction") == 0]
    for r in sorted(iso, key=lambda r: (r["material"], round(num(r, "relative_density_initial"), 2), num(r, "work_of_adhesion"))):
        if num(r, "work_of_adhesion") != 0.5:
            continue
        e18 = num(r, "springback_eq18")
        lines.append(f"| {r['material']} | {num(r, 'relative_density_initial'):.2f} | {f3(num(r, 'springback'), 4)} | "
                     f"{f3(num(r, 'springback_over_eq18'))} | {f3(num(r, 'springback_eq21') / e18)} | {f3(num(r, 'jamming_density'), 4)} | "
                     f"{f3(num(r, 'springback') / num(r, 'springback_eq18_at_jamming_density'))} | {f3(num(r, 'cbar'))} | "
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
    write_atomically(out / "report.md", "\n".join(lines) + "\n")
    print("\n".join(lines))


def main():
    p = Parser(prog="powdem-sweep", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("command", choices=["plan", "run", "collect", "plot", "report"])
    p.add_argument("--exe", default="build/bin/powdem-compact", help="powdem-compact executable (plan, run)")
    p.add_argument("--out", default="sweep", help="sweep folder")
    p.add_argument("--set", choices=["paper", "quick"], default="paper")
    p.add_argument("--experiments", type=experiment_set, default=set(EXPERIMENTS),
                   help="with --set paper: which of isostatic,closed-die,composite (isostatic always runs)")
    p.add_argument("--particles", type=integer_in(20, 2_000_000), default=400, help="particles per run, in [20, 2000000]")
    p.add_argument("--seed", type=integer_in(0, 2**64 - 1, "a non-negative integer below 2^64"), default=1,
                   help="seed of every run's packing, a non-negative integer")
    p.add_argument("--densities", type=number_list(0.64, 0.97, False),
                   help="comma-separated D0 list overriding the set's, each in [0.64, 0.97]")
    p.add_argument("--adhesion", type=number_list(0, 1e4, True, " J/m^2", " (w = 0 assembles another law, whose compacted "
                                                                         "state cannot be shared: run it with powdem-compact)"),
                   help="comma-separated w list overriding the set's, each in (0, 1e4] J/m^2")
    p.add_argument("--extra", type=extra_options, help="more powdem-compact options for every job, one string")
    p.add_argument("--jobs", type=integer_in(1), default=os.cpu_count() or 2, help="parallel jobs (run), >= 1")
    p.add_argument("--sshloginfile", help="GNU parallel --sshloginfile: run on these hosts (shared folder)")
    try:
        args = p.parse_args()
        check_paths(args)
        if args.command == "run" and shutil.which("parallel") is None:
            raise BadInput("GNU parallel is not installed (Debian: apt-get install parallel); "
                           "`powdem-sweep plan` writes the job lists without running them")
        if args.command in ("plan", "run"):
            write_plan(args)
        if args.command == "run":
            jobs = Path(args.out) / "jobs"
            run_parallel(args, jobs / "compact.txt", jobs / "compact.log")
            run_parallel(args, jobs / "unload.txt", jobs / "unload.log")
        failed = []
        if args.command in ("run", "collect"):
            _, failed = collect(args)
        if args.command in ("run", "plot"):
            plot(args)
        if args.command in ("run", "report"):
            report(args)
    except BadInput as e:
        print(f"powdem-sweep: {e}", file=sys.stderr)
        sys.exit(2)
    except OSError as e:  # a folder that cannot be written (full disk, permissions): a failed run, not a traceback
        print(f"powdem-sweep: {e.strerror or e}: {e.filename or ''}".rstrip(": "), file=sys.stderr)
        sys.exit(1)
    if failed:
        names = ", ".join(f["run"] for f in failed)
        sys.exit(f"powdem-sweep: {len(failed)} job(s) failed: {names} (see {Path(args.out) / 'failed.json'})")


if __name__ == "__main__":
    main()
