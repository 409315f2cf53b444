#!/usr/bin/python3
"""Tests of powdem-compact as a careless or hostile user meets it (CTest label `example`):

    check_reliability.py CASE --exe powdem-compact --dir SCRATCH

    values      every number checked: NaN, signs, octal, overflow, impossible combinations
    scene_file  scene files are TOML: file:line:column errors, duplicates, types, size limit
    folder      output folders as transactions: lock, refusal of another run, --force, partials

Each check is one finding of the reliability review (issue 11 of the project's tracker) and fails
on the tool before it was fixed. Runs are tiny (60 particles, D0 = 0.72: seconds each).
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

# The constant-rate protocol with its gas phase (the defaults before issue 15): these checks are about input and
# folders, and it is 10x faster than the quasi-static default.
TINY = ["--particles", "60", "--relative-density", "0.72", "--seed", "3", "--quiet", "--no-plot", "--compaction-control", "constant", "--gas-rate-factor", "10"]
failures = []


def check(condition, what):
    print(("ok    " if condition else "FAIL  ") + what)
    if not condition:
        failures.append(what)


def tool(a, *options, timeout=600):
    return subprocess.run([a.exe, *options], capture_output=True, text=True, timeout=timeout)


def refused(a, out, options, name, why=""):
    """The run exits 2 naming `name`, writes nothing into (or creates) `out`."""
    before = snapshot(out)
    r = tool(a, *options, "--out", str(out))
    msg = r.stderr + r.stdout
    check(r.returncode == 2 and name in msg, f"{' '.join(options)}: exit 2 naming '{name}' {why}(got {r.returncode}: {msg.strip()[-160:]!r})")
    check(snapshot(out) == before, f"{' '.join(options)}: --out left as it was")
    # Readable bounds: no 309-digit numbers (a bound printed with std::to_string(DBL_MAX) had them).
    check(not re.search(r"\d{25,}", msg), f"{' '.join(options)}: the message prints readable numbers")
    return msg


def snapshot(folder):
    """Names and bytes of every file under folder (None if it does not exist)."""
    if not folder.exists():
        return None
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def dry_run_scene(a, *options):
    r = tool(a, *options, "--dry-run", "--out", "unused")
    check(r.returncode == 0, f"--dry-run {' '.join(options)} exits 0 (got {r.returncode}: {r.stderr.strip()[-200:]})")
    return {m.group(1): m.group(2) for m in re.finditer(r"^([a-z-]+) = (.*)$", r.stdout, re.M)}


def case_values(a):
    out = a.dir / "never"
    # NaN passed CLI11's range checks and was replaced: mu = 0, f2 = 0, E2 = default, no gas stage.
    for name in ["friction", "hard-fraction", "hard-youngs-modulus", "gas-density", "yield-stress", "youngs-modulus",
                 "strain-rate", "mass-scaling", "damping", "radius", "work-of-adhesion", "relative-density"]:
        refused(a, out, [f"--{name}", "nan"], f"--{name}")
    # The message named the wrong field ('relative_density' for a NaN initial density).
    msg = refused(a, out, ["--initial-density", "nan"], "--initial-density")
    check("relative" not in msg, "--initial-density nan: the message does not name another field")
    # Unsigned options wrapped (-1 = 2^64 - 1) or read octal; overflow and exponents refused.
    for options, name in [(["--seed", "-1"], "--seed"), (["--checkpoint-every", "-1"], "--checkpoint-every"),
                          (["--particles", "1e3"], "--particles"), (["--particles", "99999999999999999999999"], "--particles"),
                          (["--max-steps", "0"], "--max-steps"), (["--threads", "-1"], "--threads"),
                          (["--vtk-every", "1.5"], "--vtk-every"), (["--dump-every", "-3"], "--dump-every"), (["--friction", "inf"], "--friction"),
                          (["--radius", "1e308"], "--radius"), (["--friction", "0x1p-3"], "--friction")]:
        refused(a, out, options, name)
    check(dry_run_scene(a, "--particles", "040").get("particles") == "40", "--particles 040 is forty, not octal 32")
    check(dry_run_scene(a, "--yield-stress", "inf").get("yield-stress") == "inf", "--yield-stress inf (elastic) is accepted")
    # Combinations that cannot work, refused before the run (no soft particle left; no hard one).
    refused(a, out, ["--hard-fraction", "0.9999"], "--hard-fraction", "(no soft particle) ")
    refused(a, out, ["--hard-fraction", "0.001", "--particles", "150"], "--hard-fraction", "(no hard particle) ")
    # --skin 0 was advertised as allowed and always failed in the gas stage.
    refused(a, out, ["--skin", "0"], "--skin")
    # Per-pair friction: -1 (unset) or [0, 10]; the pairs with hard particles need some.
    for name in ["friction-soft-hard", "friction-hard-hard", "compaction-friction"]:
        refused(a, out, [f"--{name}", "nan"], f"--{name}")
        refused(a, out, [f"--{name}", "-0.5", "--hard-fraction", "0.2"], f"--{name}")
    refused(a, out, ["--friction-soft-hard", "0.2"], "--friction-soft-hard", "needs --hard-fraction")
    check(dry_run_scene(a, "--compaction-friction", "0").get("compaction-friction") == "0.0",
          "--compaction-friction 0 (frictionless compaction) is accepted")
    refused(a, out, ["--resume", "--force"], "--force")
    refused(a, out, ["--save-compacted", str(a.dir / "c.ckpt"), "--from-compacted", str(a.dir / "c.ckpt")], "--save-compacted")
    # The LAMMPS data file is of the starting packing, which a resumed or compacted start lacks.
    refused(a, out, ["--write-lammps-data", str(a.dir / "p.data"), "--from-compacted", str(a.dir / "c.ckpt")],
            "--write-lammps-data")
    refused(a, out, ["--write-lammps-data", str(a.dir / "no_such_folder" / "p.data")], "--write-lammps-data")
    check(not (a.dir / "p.data").exists(), "a refused --write-lammps-data wrote no file")
    check(out.exists() is False, "no refused run created --out")


def case_scene_file(a):
    out = a.dir / "never"

    def scene(name, text):
        path = a.dir / name
        path.write_text(text)
        return path

    # CLI11's INI reader kept the last of duplicate keys and took arrays for scalars, silently.
    msg = refused(a, out, ["--scene", str(scene("dup.toml", "particles = 100\nparticles = 200\n"))], "dup.toml:2")
    check("particles" in msg, "a duplicate key is named with its line")
    refused(a, out, ["--scene", str(scene("array.toml", "friction = 0.1\nparticles = [100, 200]\n"))], "array.toml:2:1")
    refused(a, out, ["--scene", str(scene("type.toml", 'friction = "high"\n'))], "type.toml:1:1: friction")
    refused(a, out, ["--scene", str(scene("float.toml", "particles = 150.5\n"))], "float.toml:1:1: particles")
    refused(a, out, ["--scene", str(scene("syntax.toml", "seed = 3\nparticles = = 3\n"))], "syntax.toml:2:")
    refused(a, out, ["--scene", str(scene("unknown.toml", "seed = 3\nyoung-modulus = 1e9\n"))], "unknown.toml:2:1: young-modulus")
    refused(a, out, ["--scene", str(scene("nan.toml", "friction = nan\n"))], "nan.toml:1:1: friction")
    refused(a, out, ["--scene", str(scene("control.toml", "resume = true\n"))], "control.toml:1:1: resume")
    # Arrays parsed in quadratic time (4 MB in 168 s): a file above the size limit is refused unread.
    big = a.dir / "big.toml"
    big.write_text("x = [" + ",".join(["1"] * 2_000_000) + "]\n")
    t0 = time.monotonic()
    refused(a, out, ["--scene", str(big)], "limit")
    # 30 s: far above a refusal that reads 1 MiB (milliseconds) and far below the 168 s of before.
    check(time.monotonic() - t0 < 30, f"a 4 MB scene file is refused in {time.monotonic() - t0:.1f} s")
    # The resolved scene a run writes reads back to the same scene; the command line wins over a file.
    first = dry_run_scene(a, "--friction", "0.25", "--yield-stress", "inf", "--python", 'odd "name"\\x')
    resolved = a.dir / "resolved.toml"
    r = tool(a, "--friction", "0.25", "--yield-stress", "inf", "--python", 'odd "name"\\x', "--dry-run", "--out", "unused")
    resolved.write_text(r.stdout.split("The resolved scene:\n", 1)[-1])
    check(dry_run_scene(a, "--scene", str(resolved)) == first, "the resolved scene reads back to the same values")
    check(dry_run_scene(a, "--scene", str(scene("over.toml", "particles = 20000\n")), "--particles", "150")["particles"] == "150",
          "the command line overrides the scene file")


def case_folder(a):
    out = a.dir / "run"
    r = tool(a, *TINY, "--checkpoint-every", "3000", "--out", str(out))
    check(r.returncode == 0 and (out / "summary.json").is_file(), f"a first run completes (exit {r.returncode})")
    done = snapshot(out)
    # A second run into a folder holding a run replaced its checkpoint; now it is refused.
    refused(a, out, TINY, "--force", "(a fresh run into a folder holding a run) ")
    refused(a, out, TINY + ["--relative-density", "0.74", "--checkpoint-every", "3000", "--resume"], "relative_density",
            "(resume of another scene) ")
    refused(a, out, TINY + ["--friction", "nan", "--force"], "--friction", "(a bad value with --force) ")
    check(snapshot(out) == done, "refused runs left every file of the first run byte for byte (scene.toml included)")
    # A checkpoint that is not a compacted state is bad input (exit 2), not a failed run (exit 1).
    refused(a, a.dir / "never", TINY + ["--from-compacted", str(out / "checkpoint.ckpt")], "--from-compacted")
    # A checkpoint whose stage position is corrupt ('entered' = 2 under a correct checksum:
    # fuzz/regressions/fuzz_checkpoint/stage_position_entered_2.ckpt, of the default scene at 20
    # particles) is refused when it is restored, naming it, before the rows journal is cut or made anew.
    corrupt = a.dir / "corrupt"
    small = ["--particles", "20", "--observe-every", "2000", "--checkpoint-every", "500", "--quiet", "--no-plot"]
    r = tool(a, *small, "--stop-after", "1000", "--out", str(corrupt))
    check(r.returncode == 4 and (corrupt / "rows.journal").is_file(), f"a run stopped for resume (exit {r.returncode})")
    shutil.copy(Path(__file__).resolve().parents[2] / "fuzz/regressions/fuzz_checkpoint/stage_position_entered_2.ckpt",
                corrupt / "checkpoint.ckpt")
    with open(corrupt / "rows.journal", "ab") as journal:
        journal.write(b"torn")  # a record cut short after the checkpoint: a resume would cut it off
    msg = refused(a, corrupt, small + ["--resume"], "StagePosition::entered", "(a corrupt checkpoint) ")
    check("--resume" in msg, f"the refusal names --resume and its file ({msg.strip()[-160:]!r})")
    # --out naming a file, or a folder that cannot be created, is refused before any compute.
    refused(a, out / "summary.json", TINY, "--out")
    refused(a, Path("/proc/powdem-no-such-folder"), TINY, "--out")
    refused(a, a.dir / "never", TINY + ["--save-compacted", "/proc/powdem.ckpt"], "--save-compacted")
    # Stale temporaries of killed writers are removed; --force replaces the run (vtk/ too).
    (out / "vtk").mkdir()
    (out / "vtk" / "particles_0.vtk").write_text("old")
    dead = subprocess.Popen(["true"])
    dead.wait()  # its PID names no live process now
    for stale in (f".summary.json.partial-{dead.pid}-0123456789abcdef", ".checkpoint.ckpt.partial-0123456789abcdef"):
        (out / stale).write_text("half")
    r = tool(a, *TINY, "--seed", "4", "--force", "--out", str(out))
    check(r.returncode == 0, f"--force replaces the run (exit {r.returncode}: {r.stderr.strip()[-200:]})")
    names = {p.name for p in out.iterdir()}
    check(not any(".partial-" in n for n in names), f"stale partial files removed (left: {sorted(names)})")
    check(not (out / "vtk").exists(), "--force removed the old run's vtk/")
    check(json.loads((out / "summary.json").read_text())["inputs"]["seed"] == 4, "the summary is the new run's")
    check("checkpoint.ckpt" not in names, "the old run's checkpoint went with it")
    # Two runs on one --out: the second is refused naming the first one's PID; the first completes.
    shared = a.dir / "shared"
    first = subprocess.Popen([a.exe, *TINY, "--particles", "300", "--out", str(shared)], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    lock = shared / ".powdem.lock"
    for _ in range(600):  # up to 60 s for the first run to take its lock
        if lock.exists() and lock.read_text().strip():
            break
        time.sleep(0.1)
    r = tool(a, *TINY, "--force", "--out", str(shared))
    check(r.returncode == 2 and f"PID {first.pid}" in r.stderr, f"a second run on the same --out is refused naming PID {first.pid} "
          f"(got {r.returncode}: {r.stderr.strip()[-200:]})")
    first.communicate(timeout=900)
    check(first.returncode == 0, f"the first run completes (exit {first.returncode})")
    s = json.loads((shared / "summary.json").read_text())
    check(s["inputs"]["particles"] == 300 and "particles = 300" in (shared / "scene.toml").read_text(),
          "scene.toml and summary.json are the same run's")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("case", choices=["values", "scene_file", "folder"])
    p.add_argument("--exe", required=True)
    p.add_argument("--dir", required=True, type=Path)
    a = p.parse_args()
    shutil.rmtree(a.dir, ignore_errors=True)
    a.dir.mkdir(parents=True)
    os.chdir(a.dir)
    {"values": case_values, "scene_file": case_scene_file, "folder": case_folder}[a.case](a)
    if failures:
        sys.exit(f"{len(failures)} check(s) failed")
    print("all checks passed")


if __name__ == "__main__":
    main()
