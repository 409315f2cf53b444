#!/usr/bin/python3
"""Tests of powdem-sweep without a simulation (CTest label `example`, seconds each), one case per call:

    check_sweep.py CASE --sweep sweep.py --built build/bin/powdem-sweep --dir SCRATCH

A fake powdem-compact (a Python script written into SCRATCH) takes the sweep's job options and writes
a summary.json with every key powdem-sweep reads, or fails on request (the runs listed in fake.json
beside it). Like the real tool with output-folder protection, it refuses (exit 2) a folder that
holds a run's files unless --force or --resume is given, and it logs each call, so a case can tell
which jobs were rerun and how. The real quick sweep is check_compact.py's case_sweep.
"""
import argparse
import csv
import json
import os
import shutil
import stat
import subprocess
import sys
from pathlib import Path

failures = []
QUICK_RUNS = ["closed-die_fig3_D0.75_f0_non-proportional_w0.5", "closed-die_fig3_D0.75_f0_proportional_w0.5",
              "isostatic_fig3_D0.75_f0.2_w0.5", "isostatic_fig3_D0.75_f0_w0.5", "isostatic_fig3_D0.75_f0_w5"]
FAKE = r'''#!/usr/bin/env python3
"""A stand-in for powdem-compact: the options the sweep passes, a summary, failures on request."""
import json, sys
from pathlib import Path

here = Path(__file__).resolve().parent
argv = sys.argv[1:]
opt = {}
for k, a in enumerate(argv):
    if a.startswith("--"):
        opt[a] = argv[k + 1] if k + 1 < len(argv) and not argv[k + 1].startswith("--") else True
out = Path(opt["--out"])
run = out.name
with open(here / "calls.jsonl", "a") as f:
    f.write(json.dumps({"run": run, "argv": argv}) + "\n")
failing = json.loads((here / "fake.json").read_text()) if (here / "fake.json").exists() else []

def refuse(message):
    print(f"powdem-compact: {message}", file=sys.stderr)
    sys.exit(2)


if out.is_dir() and any(out.iterdir()) and "--force" not in opt and "--resume" not in opt:
    refuse(f"--out {out} holds a run's files; --resume continues it, --force replaces it")
if "--from-compacted" in opt and not Path(opt["--from-compacted"]).is_file():
    refuse(f"--from-compacted: {opt['--from-compacted']} does not exist")
out.mkdir(parents=True, exist_ok=True)
(out / "scene.toml").write_text("# fake\n")
for step in range(1, 16):
    print(f"fake step {step * 100}", flush=True)
if run in failing:
    print("powdem-compact: fake divergence at step 1600", file=sys.stderr)
    sys.exit(3)
if "--save-compacted" in opt:
    Path(opt["--save-compacted"]).write_text("fake compacted state\n")
w, d0, f2 = float(opt["--work-of-adhesion"]), float(opt["--relative-density"]), float(opt.get("--hard-fraction", 0))
die = opt["--experiment"] == "closed-die"
j = {"experiment": opt["--experiment"], "law": "fake", "relative_density_initial": d0, "relative_density_unloaded": d0 - 0.02,
     "springback": 0.026, "springback_eq18": 0.022, "springback_eq19": 0.022, "springback_eq21": 0.021,
     "springback_over_eq18": 1.18, "cbar": 1e-4 * w, "coordination_before_unloading": 8.0, "coordination_unloaded": 4.8,
     "contact_loss": 3.2, "contact_radius_ratio_unloaded": 0.17, "contact_radius_ratio_eq20": 0.18,
     "tensile_failure_pressure": None if die else 2e4, "pf_over_p0": None if die else 2e-5, "first_plastic_density": 0.5,
     "compaction_pressure": 2.5e8, "hard_fraction": f2, "hard_volume_fraction_phi2": f2 * d0, "contacts_outside_model_at_d0": 0,
     "quasi_static_worst": {"unloading_above_0.1_p0": {"observations": 125, "unbalanced_force_ratio": 0.01, "inertial_number": 0.0015}},
     "inputs": {"experiment": opt["--experiment"], "particles": int(opt["--particles"]), "seed": int(opt["--seed"]),
                "relative_density": d0, "youngs_modulus": float(opt.get("--youngs-modulus", 1.2e11)),
                "yield_stress": float(opt.get("--yield-stress", 4e8)), "radius": float(opt.get("--radius", 1.5e-4)),
                "strain_rate": float(opt.get("--strain-rate", 300)), "work_of_adhesion": w,
                "unloading": opt.get("--unloading", "proportional"), "hard_fraction": f2},
     "performance": {"wall_time": 0.5}}
if die:
    j.update(unloading=opt["--unloading"], springback_axial=0.0103, springback_transverse=0.0077, springback_axial_over_transverse=1.33)
(out / "summary.json").write_text(json.dumps(j, indent=2) + "\n")
'''


def read(path):
    """A file's text, or '' when it is not there (a check then fails, rather than this script)."""
    return Path(path).read_text() if Path(path).is_file() else ""


def check(condition, what):
    print(("ok    " if condition else "FAIL  ") + what)
    if not condition:
        failures.append(what)


class Sweep:
    """The sweep under test, its fake powdem-compact and one sweep folder in a scratch directory."""

    def __init__(self, a):
        self.script, self.dir = a.sweep, a.dir
        self.fake = a.dir / "fake" / "powdem-compact"
        self.fake.parent.mkdir(parents=True)
        self.fake.write_text(FAKE)
        self.fake.chmod(0o755)
        self.out = a.dir / "sweep"

    def __call__(self, *options, out=None):
        cmd = [sys.executable, str(self.script), *options]
        if "--out" not in options:
            cmd += ["--out", str(out or self.out)]
        r = subprocess.run(cmd, capture_output=True, text=True)
        print(f"$ {' '.join(cmd[1:])}  -> exit {r.returncode}")
        return r

    def planned(self, *options, command="run"):
        return self(command, "--exe", str(self.fake), "--set", "quick", "--particles", "150", "--jobs", "2", *options)

    def failing(self, runs):
        (self.fake.parent / "fake.json").write_text(json.dumps(runs))

    def calls(self):
        path = self.fake.parent / "calls.jsonl"
        calls = [json.loads(line) for line in path.read_text().splitlines()] if path.exists() else []
        path.unlink(missing_ok=True)
        return calls

    def lines(self, name):
        return read(self.out / "jobs" / name).splitlines()

    def rows(self):
        with open(self.out / "sweep.csv", newline="") as f:
            return list(csv.DictReader(f))

    def failed(self):
        path = self.out / "failed.json"
        return {f["run"]: f for f in json.loads(path.read_text())["failed"]} if path.exists() else {"(no failed.json)": {}}

    def summary(self, run):
        return self.out / "runs" / run / "summary.json"


def no_traceback(r, what):
    check("Traceback" not in r.stdout + r.stderr, f"{what}: no Python traceback")


def one_line_error(r, option, what):
    """Exit 2, one line on stderr naming the option, no traceback."""
    lines = r.stderr.strip().splitlines()
    check(r.returncode == 2, f"{what}: exit code 2 ({r.returncode})")
    check(len(lines) == 1 and lines[0].startswith("powdem-sweep: ") and option in lines[0],
          f"{what}: one line naming {option} ({r.stderr.strip()[:300]!r})")
    no_traceback(r, what)


def full_run(s):
    r = s.planned()
    check(r.returncode == 0, f"a sweep whose jobs all succeed exits 0 ({r.stderr.strip()[-300:]})")
    check(sorted(c["run"] for c in s.calls()) == QUICK_RUNS, "every job of --set quick ran once")
    return r


def case_bad_plan(a):
    s = Sweep(a)
    not_executable = a.dir / "fake" / "not-executable"
    not_executable.write_text("#!/bin/sh\n")
    not_executable.chmod(0o644)
    cases = [("--particles", v) for v in ("-5", "19", "2000001", "1.5", "abc", "1e3", "")] + \
            [("--seed", v) for v in ("-1", "1.5", "18446744073709551616", "x")] + \
            [("--densities", v) for v in ("nan", "inf", "0.5", "0.98", "0.75,,0.8", "0.75,0.750", "0.8;0.9")] + \
            [("--adhesion", v) for v in ("0", "-1", "nan", "inf", "1e5", "0.5,0.5", "")] + \
            [("--jobs", v) for v in ("0", "-2", "two")] + \
            [("--experiments", v) for v in ("closed", "isostatic,", "isostatic,triaxial")] + \
            [("--extra", v) for v in ('"unclosed', "--out=elsewhere", "--force", "--seed 2")] + \
            [("--exe", v) for v in (str(a.dir / "missing"), str(not_executable), str(a.dir))]
    for k, (option, value) in enumerate(cases):
        out = a.dir / f"out{k}"
        for command in ("plan", "run") if option in ("--jobs", "--exe") or value in ("-5", "nan", "0") else ("plan",):
            options = [command, "--set", "quick", "--out", str(out)]
            options += ["--exe", str(s.fake)] if option != "--exe" else []
            r = s(*options, f"{option}={value}")
            one_line_error(r, option, f"{command} {option}={value!r}")
            check(not out.exists(), f"{command} {option}={value!r}: nothing written to --out")
    check(s.calls() == [], "no job ran for a bad plan")
    # The message of the brief, word for word.
    r = s("plan", "--exe", str(s.fake), "--particles", "-5", out=a.dir / "out")
    check(r.stderr.strip() == "powdem-sweep: --particles: '-5' is not an integer in [20, 2000000]", "the --particles message")
    # Good values at the bounds pass, exactly as typed.
    r = s("plan", "--exe", str(s.fake), "--particles", "20", "--seed", "0", "--densities", "0.64,0.97,0.751",
          "--adhesion", "1e4,0.1234567", "--jobs", "1", "--experiments", "isostatic", out=a.dir / "good")
    check(r.returncode == 0, f"values at the bounds are accepted ({r.stderr.strip()[:200]})")
    text = "".join((a.dir / "good" / "jobs" / n).read_text() for n in ("compact.txt", "unload.txt")) if r.returncode == 0 else ""
    check("--relative-density 0.751 " in text and "--work-of-adhesion 0.1234567 " in text.replace("\n", " "),
          "a density or w is passed as typed, not rounded to the run name's digits")


def case_bad_folder(a):
    s = Sweep(a)
    missing = a.dir / "missing"
    for command in ("collect", "plot", "report"):
        one_line_error(s(command, out=missing), "--out", f"{command} of a missing sweep folder")
    check(not missing.exists(), "nothing created for a missing sweep folder")
    empty = a.dir / "empty"
    empty.mkdir()
    for command in ("collect", "plot", "report"):
        one_line_error(s(command, out=empty), "--out", f"{command} of a folder that is not a sweep")
    check(list(empty.iterdir()) == [], "nothing written into a folder that is not a sweep")
    plain = a.dir / "plain-file"
    plain.write_text("not a folder\n")
    one_line_error(s("plan", "--exe", str(s.fake), out=plain), "--out", "plan into a file")
    check(plain.read_text() == "not a folder\n", "the file given as --out is untouched")
    broken = a.dir / "broken"
    (broken / "jobs").mkdir(parents=True)
    (broken / "jobs" / "plan.json").write_text('{"jobs": [')
    one_line_error(s("collect", out=broken), "plan.json", "collect of a sweep whose plan.json is truncated")


def case_run_bit(a):
    built = Path(a.built)
    check(built.is_file(), f"{built} is built")
    check(os.access(built, os.X_OK), f"{built} is executable (os.access X_OK)")
    check(built.stat().st_mode & stat.S_IXUSR != 0, f"{built} has the owner's run bit ({stat.filemode(built.stat().st_mode)})")
    if built.is_file():
        check(built.read_bytes() == Path(a.sweep).read_bytes(), "it is a copy of sweep.py (cmake --build copies it again when stale)")
        r = subprocess.run([str(built), "--help"], capture_output=True, text=True) if os.access(built, os.X_OK) else None
        check(r is not None and r.returncode == 0 and "powdem-sweep" in r.stdout, "it runs as a program (its #! line)")


def broken(path, mode):
    """A good summary.json made into what a full disk, a kill or another tool version leaves."""
    text = path.read_text()
    j = json.loads(text)
    if mode == "empty":
        text = ""
    elif mode == "truncated":
        text = text[: len(text) // 2]
    elif mode == "key-missing":
        del j["performance"]
        text = json.dumps(j, indent=2)
    elif mode == "nan":
        j["springback"] = float("nan")
        text = json.dumps(j, indent=2)  # Python writes NaN, which is not JSON; nlohmann writes null
    path.write_text(text)


def case_broken_summary(a):
    s = Sweep(a)
    full_run(s)
    damage = {"isostatic_fig3_D0.75_f0_w0.5": ("empty", "empty (0 bytes)"),
              "isostatic_fig3_D0.75_f0_w5": ("truncated", "not JSON"),
              "closed-die_fig3_D0.75_f0_proportional_w0.5": ("key-missing", "lacks the key 'performance.wall_time'"),
              "isostatic_fig3_D0.75_f0.2_w0.5": ("nan", "'springback' is NaN, not a finite number")}
    for run, (mode, _) in damage.items():
        broken(s.summary(run), mode)
    # Planning again: the broken jobs, and only they, are listed, each with --force (a rerun replaces
    # the attempt; the fake refuses its folder otherwise); the done job is in no list.
    r = s.planned(command="plan")
    check(r.returncode == 0, "plan of a sweep with broken summaries")
    lines = s.lines("compact.txt") + s.lines("unload.txt")
    listed = sorted(run for run in QUICK_RUNS for line in lines if f"/runs/{run} " in line)
    check(listed == sorted(damage), f"exactly the jobs with a broken summary are planned ({listed})")
    check(len(lines) == 4 and all(" --force " in line for line in lines), "each with --force")
    check(any("/runs/isostatic_fig3_D0.75_f0_w5 " in line for line in s.lines("unload.txt")),
          "w = 5 still starts from the shared compaction")
    # collect: the done job in sweep.csv, each broken one reported naming its file and what is wrong.
    r = s("collect")
    check(r.returncode == 1, f"collect exits 1 when jobs failed ({r.returncode})")
    no_traceback(r, "collect with broken summaries")
    rows = s.rows() if (s.out / "sweep.csv").exists() else []
    check([row["run"] for row in rows] == ["closed-die_fig3_D0.75_f0_non-proportional_w0.5"], "sweep.csv holds the done job")
    failed = s.failed()
    check(sorted(failed) == sorted(damage), "failed.json lists the four broken jobs")
    for run, (mode, why) in damage.items():
        path = str(s.summary(run))
        check(run in failed and path in failed[run]["why"] and why in failed[run]["why"], f"{mode}: failed.json says {why!r} of {path}")
        check(any(path in line and why in line for line in r.stdout.splitlines()), f"{mode}: collect prints it")
        check(run in failed and failed[run]["exit_status"] == 0, f"{mode}: the exit status 0 from the joblog is reported")
    # run reruns the four (with --force: the fake refuses their folders otherwise) and the sweep is whole.
    r = s.planned()
    check(r.returncode == 0, f"the rerun of the broken jobs completes the sweep ({r.stderr.strip()[-300:]})")
    calls = s.calls()
    check(sorted(c["run"] for c in calls) == sorted(damage) and all("--force" in c["argv"] for c in calls),
          "the rerun ran the broken jobs, each with --force")
    check(len(s.rows()) == 5 and s.failed() == {}, "sweep.csv has all 5 runs, failed.json none")
    r = s.planned()
    check(r.returncode == 0 and s.calls() == [], "a finished sweep runs no job again")
    # A plan of other densities into the folder, not run yet: the earlier runs stay in the table, the
    # new jobs are reported without an exit status (no joblog has them).
    r = s.planned("--densities", "0.8", command="plan")
    r = s("collect")
    check(r.returncode == 1 and [row["run"] for row in s.rows()] == QUICK_RUNS, "the runs of the earlier plan stay in sweep.csv")
    failed = s.failed()
    check(len(failed) == 4 and all("_D0.80_" in run and "no summary" in f["why"] and f["exit_status"] is None
                                   for run, f in failed.items()), "the 4 jobs at D0 = 0.80 are not done, with no exit status")
    check(r.stdout.count("exit status not recorded") == 4, "collect says their exit status is not recorded")


def case_failed_job(a):
    s = Sweep(a)
    s.failing(["isostatic_fig3_D0.75_f0_w0.5"])
    r = s.planned()
    check(r.returncode == 1, f"run exits 1 when a job failed ({r.returncode})")
    no_traceback(r, "run with a failed job")
    last = r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ""
    check("isostatic_fig3_D0.75_f0_w0.5" in last and "isostatic_fig3_D0.75_f0_w5" in last, f"run names the failed jobs ({last})")
    failed = s.failed()
    check(sorted(failed) == ["isostatic_fig3_D0.75_f0_w0.5", "isostatic_fig3_D0.75_f0_w5"],
          "failed.json: the failed compaction and the job that needed it")
    f = failed.get("isostatic_fig3_D0.75_f0_w0.5", {})
    check("no summary" in f.get("why", ""), "the failed job has no summary")
    check(f.get("exit_status") == 3, f"its exit status 3, from GNU parallel's joblog ({f.get('exit_status')})")
    tail = f.get("log_tail") or []
    check(len(tail) == 10 and tail[-1] == "powdem-compact: fake divergence at step 1600" and tail[0] == "fake step 700",
          "the last 10 lines of its log")
    g = failed.get("isostatic_fig3_D0.75_f0_w5", {})
    check(g.get("exit_status") == 2 and any("--from-compacted" in t for t in g.get("log_tail") or []),
          "the job whose compaction failed: exit 2, its log naming --from-compacted")
    check("powdem-compact: fake divergence at step 1600" in r.stdout and "exit status 3" in r.stdout, "run prints the report")
    check(len(s.rows()) == 3, "sweep.csv holds the 3 jobs that succeeded")
    r = s("collect")
    check(r.returncode == 1 and "FAILED isostatic_fig3_D0.75_f0_w0.5" in r.stdout, "collect alone reports it too, exit 1")


def case_lost_compaction(a):
    s = Sweep(a)
    full_run(s)
    (s.out / "compacted" / "isostatic_fig3_D0.75_f0.ckpt").unlink()
    s.summary("isostatic_fig3_D0.75_f0_w5").write_text("")
    r = s.planned(command="plan")
    compact, unload = s.lines("compact.txt"), s.lines("unload.txt")
    check(r.returncode == 0 and unload == [], "nothing starts from the lost compacted state")
    check(len(compact) == 1 and "/runs/isostatic_fig3_D0.75_f0_w5 " in compact[0] and "--save-compacted" in compact[0]
          and "--from-compacted" not in compact[0], "the pending w = 5 job computes the compaction again itself")
    r = s.planned()
    check(r.returncode == 0 and [c["run"] for c in s.calls()] == ["isostatic_fig3_D0.75_f0_w5"],
          "the done w = 0.5 job is not rerun for it")
    check((s.out / "compacted" / "isostatic_fig3_D0.75_f0.ckpt").is_file(), "the compacted state is there again")


def case_other_inputs(a):
    s = Sweep(a)
    full_run(s)
    before = s.lines("compact.txt"), read(s.out / "jobs" / "plan.json")
    for option, value in (("--particles", "400"), ("--seed", "2")):
        r = s("plan", "--exe", str(s.fake), "--set", "quick", "--particles", "150", option, value)
        one_line_error(r, option, f"a plan with {option} {value} over a sweep of other {option}")
        check(str(s.out / "runs") in r.stderr, "the message names the done run's summary")
    check(before[1] != "" and (s.lines("compact.txt"), read(s.out / "jobs" / "plan.json")) == before, "the plan is not rewritten")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("case")
    p.add_argument("--sweep", required=True, type=Path)
    p.add_argument("--built", required=True, help="build/bin/powdem-sweep, for run_bit")
    p.add_argument("--dir", required=True, type=Path)
    a = p.parse_args()
    shutil.rmtree(a.dir, ignore_errors=True)
    a.dir.mkdir(parents=True)
    cases = {"bad_plan": case_bad_plan, "bad_folder": case_bad_folder, "run_bit": case_run_bit,
             "broken_summary": case_broken_summary, "failed_job": case_failed_job, "lost_compaction": case_lost_compaction,
             "other_inputs": case_other_inputs}
    if shutil.which("parallel") is None and a.case in ("broken_summary", "failed_job", "lost_compaction", "other_inputs"):
        sys.exit("FAIL  GNU parallel is not installed (scripts/test installs Debian's `parallel`)")
    cases[a.case](a)
    if failures:
        sys.exit(f"{len(failures)} check(s) failed")
    print("all checks passed")


if __name__ == "__main__":
    main()
