#!/usr/bin/python3
"""Kill test of powdem-compact (CTest labels faults, unit):

    kill_resume.py --exe powdem-compact --dir SCRATCH [--kills 8] [--seed S] [--modes timer,checkpoint,...]

Runs a small scene once without interruption into SCRATCH/A, then into SCRATCH/B: starts it,
kills it with SIGKILL, restarts it (`--resume` when B holds checkpoint.ckpt, otherwise `--force`),
--kills times, then lets it finish. B's summary.json must then equal A's key for key (the timing
keys of faultlib.TIMING_KEYS aside) and its history.csv byte for byte. After every kill no file in
B may be truncated (faultlib.folder_problems), and the temporaries a kill leaves must be gone once
the next start has got going.

Each kill's moment is drawn with a seeded generator (the seed is printed, and a failed run's is
appended to SCRATCH/../kill_resume.failed-seeds; --seed repeats a run):
  timer       a random time after the start, at most (uninterrupted wall time) / kills, so that
              the kills cannot add up to a finished run
  checkpoint  as soon as a checkpoint write is seen (a temporary or a new checkpoint.ckpt)
  scene       as soon as scene.toml is being written (falls back to the timer if it is not); the
              first kill, so that the first restart finds no checkpoint and needs --force
  history     as soon as history.csv is being written (the end of the run; twice from 6 kills on)
  summary     as soon as summary.json is being written (the very end; listed last)
The write-triggered kills poll the folder in a busy loop, so they land inside or just after the
write: exactly the moments at which a non-atomic writer leaves a cut file.
"""
import argparse
import json
import os
import random
import shutil
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import faultlib  # noqa: E402
from faultlib import check  # noqa: E402

CHECKPOINT_EVERY = "2000"  # steps: about 16 checkpoints over the 31591 steps of the small run
WATCHED = {"checkpoint": "checkpoint.ckpt", "scene": "scene.toml", "history": "history.csv", "summary": "summary.json"}
END_OF_RUN = ["history", "summary"]  # moments that only come at the end: scheduled last, in this order
RUN_TIMEOUT = 120.0  # s; the small run takes under 1 s alone, so this only catches a hung tool


def entries(out):
    try:
        with os.scandir(out) as it:
            return {e.name: (e.inode(), e.stat().st_size, e.stat().st_mtime_ns) for e in it}
    except FileNotFoundError:
        return {}


def write_seen(before, now, target):
    """Whether target is being (or has just been) written: a new temporary for it, or the file
    itself new or changed since the start of this run."""
    if any(faultlib.is_temporary(n) and target in n and n not in before for n in now):
        return True
    return target in now and before.get(target) != now[target]


class Runner:
    def __init__(self, exe, scratch):
        self.exe, self.scratch, self.count = exe, scratch, 0

    def start(self, out, *extra):
        self.count += 1
        log = open(self.scratch / f"run-{self.count:02d}.log", "w")
        cmd = [self.exe, *faultlib.SMALL_RUN, "--checkpoint-every", CHECKPOINT_EVERY, "--out", str(out), *extra]
        log.write(" ".join(cmd) + "\n")
        log.flush()
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
        proc.log_path, proc.cmd, proc.started = log.name, cmd, time.monotonic()
        log.close()
        return proc


def log_tail(proc):
    return Path(proc.log_path).read_text(errors="replace")[-2500:]


def kill_at(proc, out, mode, timer):
    """Kills proc at the moment mode says; returns True if it was killed, False if it exited first."""
    if mode == "timer":
        try:
            proc.wait(timeout=timer)
            return False
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
            return True
    target, before = WATCHED[mode], entries(out)
    # The end-of-run moments always come; the others fall back to the timer.
    deadline = None if mode in END_OF_RUN else proc.started + timer
    while proc.poll() is None:
        if write_seen(before, entries(out), target) or (deadline is not None and time.monotonic() >= deadline):
            proc.kill()
            proc.wait()
            return True
        if time.monotonic() - proc.started > RUN_TIMEOUT:
            proc.kill()
            sys.exit(f"FAIL  the run hung: {' '.join(proc.cmd)}")
    return False


def restart_flags(out):
    return ["--resume"] if (out / "checkpoint.ckpt").exists() else ["--force"]


def scene_values(out):
    """scene.toml as key -> value, without the keys that name the folder or how it was started."""
    lines = (out / "scene.toml").read_text().splitlines()
    pairs = dict(line.split("=", 1) for line in lines if "=" in line and not line.startswith("#"))
    return {k.strip(): v.strip() for k, v in pairs.items() if k.strip() not in ("out", "resume", "force")}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--exe", required=True)
    p.add_argument("--dir", required=True, type=Path)
    p.add_argument("--kills", type=int, default=8)
    p.add_argument("--seed", type=int, default=None, help="default: a fresh one, printed")
    p.add_argument("--modes", default="timer,checkpoint,scene,history,summary")
    a = p.parse_args()
    seed = a.seed if a.seed is not None else random.SystemRandom().randrange(2**32)
    modes = a.modes.split(",")
    unknown = [m for m in modes if m != "timer" and m not in WATCHED]
    if unknown or a.kills < 1:
        sys.exit(f"kill_resume.py: unknown modes {unknown} or --kills {a.kills} < 1")
    print(f"kill_resume.py: seed {seed} (repeat with --seed {seed}), {a.kills} kills, modes {modes}", flush=True)
    FAILED_SEEDS["file"] = a.dir.parent / "kill_resume.failed-seeds"
    FAILED_SEEDS["seed"] = seed
    rng = random.Random(seed)

    shutil.rmtree(a.dir, ignore_errors=True)
    a.dir.mkdir(parents=True)
    ref, out = a.dir / "A", a.dir / "B"
    runner = Runner(a.exe, a.dir)

    t0 = time.monotonic()
    proc = runner.start(ref)
    if proc.wait(timeout=RUN_TIMEOUT) != 0:
        sys.exit(f"FAIL  the uninterrupted run exited with {proc.returncode}:\n{log_tail(proc)}")
    wall = time.monotonic() - t0
    print(f"uninterrupted run: {wall:.2f} s, files {sorted(os.listdir(ref))}", flush=True)

    # The schedule: first the start of the first run (before any checkpoint, so that the restart
    # needs --force), then the other early moments in random order, then the end-of-run ones
    # (history twice: a run restarted near its end rewrites it; summary once, the very last).
    early = [m for m in modes if m not in END_OF_RUN and m != "scene"] or ["timer"]
    late = (["history"] * (2 if a.kills >= 6 else 1) if "history" in modes else []) + \
           (["summary"] if "summary" in modes else [])
    late = late[: max(0, a.kills - 1)]
    first = ["scene"] if "scene" in modes else []
    schedule = first + [rng.choice(early) for _ in range(a.kills - len(late) - len(first))] + late
    timer = wall / max(1, a.kills - len(late))

    proc = runner.start(out)
    landed, stale, missed, landed_modes = 0, [], [], []
    for i, mode in enumerate(schedule, 1):
        delay = rng.uniform(0, timer)
        ckpt_before = entries(out).get("checkpoint.ckpt")
        killed = kill_at(proc, out, mode, delay)
        after = time.monotonic() - proc.started
        if not killed:
            if proc.returncode != 0:
                sys.exit(f"FAIL  run {runner.count} exited with {proc.returncode} before kill {i}:\n{log_tail(proc)}")
            missed.append((mode, f"kill {i} ({mode}): the run finished first"))
            missed += [(m, f"kill {k} ({m}): not tried, the run had finished") for k, m in enumerate(schedule[i:], i + 1)]
            print(f"kill {i} ({mode}): not needed, the run finished after {after:.3f} s", flush=True)
            break
        landed += 1
        landed_modes.append(mode)
        problems = faultlib.folder_problems(out, ref)
        left = faultlib.temporaries(out)
        print(f"kill {i} ({mode}, {after:.3f} s after the start of run {runner.count}): "
              f"files {sorted(os.listdir(out)) if out.is_dir() else []}", flush=True)
        check(not problems, f"after kill {i} no file in B is cut: {problems}")
        # Temporaries of the previous kill must be gone once this run got going, i.e. wrote a checkpoint.
        got_going = entries(out).get("checkpoint.ckpt") not in (None, ckpt_before)
        if stale and got_going:
            still = [n for n in stale if n in left]
            check(not still, f"run {runner.count} removed the temporaries the kill before it left: still {still}")
        stale = left
        if (out / "summary.json").exists() and not problems:
            # The kill came after the summary, which is written last: the run is complete.
            print(f"kill {i} came after the summary was written: the run in B is complete", flush=True)
            proc = None
            break
        proc = runner.start(out, *restart_flags(out))

    # The last start runs to its end.
    if proc is not None:
        try:
            rc = proc.wait(timeout=RUN_TIMEOUT)
        except subprocess.TimeoutExpired:
            proc.kill()
            sys.exit(f"FAIL  the final run hung: {' '.join(proc.cmd)}")
        if not check(rc == 0, f"the final run ({' '.join(proc.cmd[-2:])}) exits with 0 (got {rc})"):
            print(log_tail(proc))
            return faultlib.finish("kill_resume.py")

    # The last moments of a run can be too short to hit: the summary, and the second history write
    # (a run resumed near its end rewrites history.csv within a fraction of a second, and on a loaded
    # machine the poller may not run in between) once a first history kill has landed.
    missed_ok = all(m == "summary" or (m == "history" and "history" in landed_modes) for m, _ in missed)
    check(landed + len(missed) == a.kills and missed_ok,
          f"{landed} of {a.kills} kills landed ({[text for _, text in missed] or 'none missed'})")
    check(not faultlib.folder_problems(out, ref), f"B's files are whole: {faultlib.folder_problems(out, ref)}")
    # The lock file is the one name allowed to differ: a run killed after its summary cannot remove
    # it, and a lock nobody holds is free to take (the restarts above take such locks).
    names = [sorted(n for n in os.listdir(d) if n != faultlib.LOCK_FILE) for d in (out, ref)]
    check(names[0] == names[1], f"B holds the files A holds, no leftover: {names[0]} vs {names[1]}")
    sa, sb = json.loads((ref / "summary.json").read_text()), json.loads((out / "summary.json").read_text())
    check(faultlib.without_timing(sa) == faultlib.without_timing(sb),
          f"B's summary.json equals A's, timing keys {faultlib.TIMING_KEYS} and stages[].{faultlib.STAGE_TIMING_KEYS} "
          f"aside (differing: {faultlib.differing_keys(sa, sb)})")
    check((ref / "history.csv").read_bytes() == (out / "history.csv").read_bytes(),
          "B's history.csv equals A's byte for byte")
    check(scene_values(ref) == scene_values(out), "B's scene.toml holds A's scene")
    print(f"kill_resume.py: seed {seed}, {landed} kills, {runner.count - 1} runs into B")
    return faultlib.finish("kill_resume.py")


# A failed run's seed, appended to SCRATCH/../kill_resume.failed-seeds: the next ctest run
# overwrites LastTest.log and SCRATCH, and a kill moment that fails once in many runs is only
# found again with its seed.
FAILED_SEEDS = {}


def record_failed_seed(code):
    if code in (0, None) or "seed" not in FAILED_SEEDS:
        return
    first_line = str(code).splitlines()[0][:200] if str(code) else "?"
    line = f"{time.strftime('%Y-%m-%d %H:%M:%S')} seed {FAILED_SEEDS['seed']} failed ({first_line}); " \
           f"repeat with --seed {FAILED_SEEDS['seed']}\n"
    FAILED_SEEDS["file"].parent.mkdir(parents=True, exist_ok=True)
    with open(FAILED_SEEDS["file"], "a") as f:
        f.write(line)
    print(f"kill_resume.py: seed recorded in {FAILED_SEEDS['file']}", flush=True)


if __name__ == "__main__":
    try:
        code = main()
    except SystemExit as stop:
        code = stop.code
    record_failed_seed(code)
    sys.exit(code)
