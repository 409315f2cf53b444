#!/usr/bin/python3
"""powdem against LAMMPS and LIGGGHTS on the peers' dense Hertz-Mindlin scene, in one run.

Scene (shared/peers/RESULTS.md, reproduced by the decks in this folder): N monosize spheres,
d = 300 um, E = 70 GPa, nu = 0.3, rho = 2700 kg/m^3, Hertz + Mindlin/Coulomb mu = 0.1,
dt = 2e-8 s, skin 0.1 d, triply periodic cube, compressed isotropically from a random
sequential addition packing at phi = 0.30 to the solid fraction D, then a timed segment of
slow compression (strain -1e-7 per step) with the contact history kept.

What this script does, in order:
  1. finds `lmp` and `liggghts`, installing the Debian packages `lammps` and `liggghts` with
     apt-get if absent; if neither can be had it says why and exits 0 ("peers skipped"),
     or 2 with --require;
  2. prepares, once per (N, D) and per code, the compressed state (a restart file kept in
     --states, reused by later runs with the same protocol);
  3. runs the timed segments, repetitions interleaved (rep 1 of every configuration and code,
     then rep 2, ...; the order of the codes rotates), and powdem_scene_bench on the same
     (N, D, threads = ranks) in the same loop;
  4. reports each code's own 'Loop time' of the timed run as microseconds per particle-step
     and nanoseconds per contact-step (contacts per particle = Z/2), median and min/max over
     the repetitions, and the ratios powdem/LAMMPS and powdem/LIGGGHTS of the median
     microseconds per particle-step; writes runs.csv, summary.csv and summary.md into --out.

The machine this was written on is a shared, noisy 2-core VM: only ratios from one run count.
Exit status: 0 done (or peers skipped), 1 a run failed, 2 bad arguments or --require unmet.
"""

import argparse
import csv
import datetime
import json
import math
import os
import platform
import re
import shlex
import shutil
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent

PEERS = {
    # code: (binary, Debian package, compression deck, timed deck, newton pair)
    "lammps": ("lmp", "lammps", "lmp_compress.in", "lmp_bench.in", "on"),
    "liggghts": ("liggghts", "liggghts", "lig_compress.in", "lig_bench.in", "off"),
}
CODES = ("lammps", "liggghts", "powdem")
LABEL = {"lammps": "LAMMPS", "liggghts": "LIGGGHTS", "powdem": "powdem"}

DIAMETER = 300e-6
RSA_FRACTION = 0.30
# The peers' compression protocol (RESULTS.md section 2): 0.30 -> 0.60 in 30000 steps, then
# 0.60 -> 0.70 in 70000 steps. A target above 0.70 adds a third stage at the log-strain rate
# of the second one.
STAGE1_STEPS = 30000
STAGE2_STEPS = 70000
STAGE2_TARGET = 0.70
QUICK_COMPRESSION = 0.1        # --quick compresses 10x faster (a smoke test, not a figure)
# RSA seeds of the baseline record for its three sizes; other sizes use 4242.
RSA_SEEDS = {500: 4243, 4000: 4242, 32000: 4244}
POWDEM_KEYS = ("us_per_particle_step", "ns_per_contact_step", "coordination",
               "mean_pressure", "threads")

LOOP_RE = re.compile(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms",
                     re.M)
MARK_RE = {tag: re.compile(r"^%s N=(\d+) .*phi_end=(\S+) Z_end=(\S+) P_end=(\S+)" % tag, re.M)
           for tag in ("PREP", "BENCH")}
# Share of the loop in the pair (contact) kernel. LAMMPS: "Pair | min | avg | max | %varavg | %total";
# LIGGGHTS: "Pair  time (%) = 0.33 (92.1)".
PAIR_RE = (re.compile(r"^Pair\s*\|.*\|\s*([\d.]+)\s*$", re.M),
           re.compile(r"^Pair\s+time \(%\) = \S+ \(([\d.]+)\)", re.M))


WARNED = []        # warnings already given once


class RunError(RuntimeError):
    """A run that started and did not give a usable figure: the message says which and why."""


def say(msg=""):
    print(msg, flush=True)


# --------------------------------------------------------------------------------------------
# arguments

def int_list(text):
    try:
        values = [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError("expected comma-separated integers, got %r" % text)
    if not values or min(values) < 1:
        raise argparse.ArgumentTypeError("expected positive integers, got %r" % text)
    return values


def density_list(text):
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError("expected comma-separated solid fractions, got %r" % text)
    bad = [v for v in values if not 0.60 < v < 1.0]
    if not values or bad:
        raise argparse.ArgumentTypeError(
            "solid fraction must be in (0.60, 1.0) (the compression's first stage ends at 0.60), "
            "got %r" % text)
    return values


def code_list(text):
    values = [v.strip().lower() for v in text.split(",") if v.strip()]
    bad = [v for v in values if v not in CODES]
    if not values or bad:
        raise argparse.ArgumentTypeError("codes are %s, got %r" % (",".join(CODES), text))
    return values


def parse_args(argv):
    p = argparse.ArgumentParser(
        prog="run_peers.py",
        description="Time powdem_scene_bench, LAMMPS and LIGGGHTS on the same dense "
                    "Hertz-Mindlin scene in one run and print the ratios.",
        epilog="Exit status: 0 done or peers skipped, 1 a run failed, 2 bad arguments or "
               "--require unmet. See benchmarks/peers/README.md for wall times.")
    p.add_argument("--sizes", type=int_list, default=None,
                   help="particle counts (default 500,4000,32000)")
    p.add_argument("--densities", type=density_list, default=[0.70],
                   help="solid fractions D of the timed state (default 0.70; 0.90 adds a "
                        "third compression stage, see README.md)")
    p.add_argument("--ranks", type=int_list, default=[1, 2],
                   help="MPI ranks of the peers = threads of powdem (default 1,2; ranks > 1 "
                        "need mpirun)")
    p.add_argument("--steps", type=int, default=None,
                   help="timed steps per run (default 20000, 10000 for N >= 32000)")
    p.add_argument("--warmup", type=int, default=None,
                   help="untimed steps before the timed ones (default 1000)")
    p.add_argument("--repetitions", type=int, default=None,
                   help="interleaved repetitions per configuration (default 3)")
    p.add_argument("--codes", type=code_list, default=list(CODES),
                   help="which codes to run (default lammps,liggghts,powdem)")
    p.add_argument("--powdem-bench", type=Path, default=REPO / "build/bin/powdem_scene_bench",
                   help="powdem's scene benchmark (default <repo>/build/bin/powdem_scene_bench)")
    p.add_argument("--out", type=Path, default=Path("peers-output"),
                   help="output folder: runs.csv, summary.csv, summary.md, logs/ "
                        "(default ./peers-output)")
    p.add_argument("--states", type=Path, default=None,
                   help="where compressed states are kept and reused (default OUT/states)")
    p.add_argument("--fresh", action="store_true",
                   help="re-make the compressed states even if kept ones match")
    p.add_argument("--quick", action="store_true",
                   help="smoke test: N=500 only, 2000 timed steps, 200 warm-up, compression "
                        "10x faster (seconds, not a figure to quote)")
    p.add_argument("--require", action="store_true",
                   help="make missing peers an error (exit 2) instead of 'peers skipped'")
    p.add_argument("--no-install", action="store_true",
                   help="do not apt-get install missing peers")
    p.add_argument("--dry-run", action="store_true",
                   help="print the plan and the commands, run nothing, install nothing")
    p.add_argument("--timeout", type=float, default=7200.0,
                   help="seconds before one run is given up (default 7200)")
    a = p.parse_args(argv)
    if a.quick:
        a.sizes = [500] if a.sizes is None else a.sizes
        a.steps = 2000 if a.steps is None else a.steps
        a.warmup = 200 if a.warmup is None else a.warmup
    a.sizes = [500, 4000, 32000] if a.sizes is None else a.sizes
    a.warmup = 1000 if a.warmup is None else a.warmup
    a.repetitions = 3 if a.repetitions is None else a.repetitions
    for name in ("steps", "warmup", "repetitions"):
        value = getattr(a, name)
        if value is not None and value < (0 if name == "warmup" else 1):
            p.error("--%s must be %s, got %d" % (name, ">= 0" if name == "warmup" else ">= 1",
                                                  value))
    a.compression = QUICK_COMPRESSION if a.quick else 1.0
    a.out = a.out.resolve()
    a.powdem_bench = a.powdem_bench.resolve()
    a.states = (a.states or a.out / "states").resolve()
    return a


def timed_steps(args, n):
    if args.steps is not None:
        return args.steps
    return 10000 if n >= 32000 else 20000


# --------------------------------------------------------------------------------------------
# finding and installing the peers, MPI

def find_peers(args, wanted):
    """Binary path for each wanted peer, installing missing Debian packages; None if absent."""
    found = {c: shutil.which(PEERS[c][0]) for c in wanted}
    missing = [c for c in wanted if not found[c]]
    if not missing or args.no_install or args.dry_run:
        for c in missing:
            say("%s: `%s` not on PATH%s" % (LABEL[c], PEERS[c][0],
                " (not installing: %s)" % ("--dry-run" if args.dry_run else "--no-install")))
        return found
    packages = [PEERS[c][1] for c in missing]
    why = None
    if not shutil.which("apt-get") or not Path("/etc/debian_version").exists():
        why = "this is not a Debian system with apt-get"
    elif os.geteuid() != 0:
        why = "installing needs root (run: apt-get install -y --no-install-recommends %s)" % (
            " ".join(packages))
    else:
        log = args.out / "logs" / "apt.log"
        say("installing %s with apt-get (log: %s) ..." % (" ".join(packages), log))
        env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
        install = ["apt-get", "install", "-y", "--no-install-recommends"] + packages
        with open(log, "w") as f:
            ok = subprocess.call(install, stdout=f, stderr=subprocess.STDOUT, env=env) == 0
            if not ok:      # a fresh machine may have no package lists yet
                ok = (subprocess.call(["apt-get", "update"], stdout=f, stderr=subprocess.STDOUT,
                                      env=env) == 0
                      and subprocess.call(install, stdout=f, stderr=subprocess.STDOUT,
                                          env=env) == 0)
        if not ok:
            tail = log.read_text(errors="replace").strip().splitlines()[-3:]
            why = "apt-get install %s failed: %s" % (" ".join(packages), " / ".join(tail))
    for c in missing:
        found[c] = shutil.which(PEERS[c][0])
        if not found[c]:
            say("%s: not available (%s)" % (LABEL[c], why or "package installed but `%s` is "
                                            "still not on PATH" % PEERS[c][0]))
    return found


def mpi_launcher():
    """Command prefix to start R ranks, as a function of R, or None if there is no mpirun."""
    mpirun = shutil.which("mpirun")
    if not mpirun:
        return None, "no mpirun on PATH (Debian: package mpi-default-bin, which lammps pulls in)"
    try:
        version = subprocess.run([mpirun, "--version"], capture_output=True, text=True,
                                 timeout=60).stdout
    except (OSError, subprocess.SubprocessError) as e:
        return None, "mpirun --version failed: %s" % e
    if "Open MPI" in version:
        # Debian's default MPI. It refuses root without these; binding is left to the OS because
        # the machine is shared.
        return (lambda r: [mpirun, "-np", str(r), "--bind-to", "none"]), version.splitlines()[0]
    return (lambda r: [mpirun, "-np", str(r)]), version.splitlines()[0] if version else mpirun


def mpi_env():
    return dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")


def others_busy_cores(interval=0.5):
    """Cores kept busy by other processes, sampled from /proc/stat while this script is idle.

    The machine is shared: a figure taken while someone else computes is slower, and a 2-rank
    MPI run, whose ranks spin while they wait for each other, suffers most. None if unknown.
    """
    def sample():
        with open("/proc/stat") as f:
            fields = [int(v) for v in f.readline().split()[1:]]
        idle = fields[3] + (fields[4] if len(fields) > 4 else 0)
        return sum(fields[:8]), idle
    try:
        total0, idle0 = sample()
        time.sleep(interval)
        total1, idle1 = sample()
    except (OSError, ValueError, IndexError):
        return None
    if total1 <= total0:
        return None
    return (os.cpu_count() or 1) * (1 - (idle1 - idle0) / (total1 - total0))


# --------------------------------------------------------------------------------------------
# compressed states

def compression_plan(density, factor):
    """Deck variables for the compression to `density` (RESULTS.md protocol, stages scaled)."""
    n1 = max(1, round(STAGE1_STEPS * factor))
    n2 = max(1, round(STAGE2_STEPS * factor))
    d2 = min(density, STAGE2_TARGET)
    # Stage 2's steps were chosen for 0.60 -> 0.70; a lower target keeps the same strain rate.
    n2 = max(1, round(n2 * math.log(d2 / 0.60) / math.log(STAGE2_TARGET / 0.60)))
    n3 = 0
    if density > STAGE2_TARGET:
        n3 = round(STAGE2_STEPS * factor * math.log(density / STAGE2_TARGET)
                   / math.log(STAGE2_TARGET / 0.60))
    v = {"D2": "%.4f" % d2, "n1": str(n1), "n2": str(n2)}
    if n3:
        v.update(D3="%.4f" % density, n3=str(n3))
    return v


def state_name(code, n, density, factor):
    tag = "" if factor == 1.0 else "_fast%g" % (1.0 / factor)
    return "%s_N%d_D%.2f%s" % (code, n, density, tag)


def deck_command(binary, deck, variables, log):
    cmd = [binary, "-in", str(HERE / deck), "-log", str(log), "-screen", "none"]
    for k, v in variables.items():
        cmd += ["-var", k, v]
    return cmd


def parse_mark(text, tag, where):
    m = MARK_RE[tag].findall(text)
    if not m:
        raise RunError("%s: no '%s' line (the deck did not finish); see its log" % (where, tag))
    n, phi, z, p = m[-1]
    return {"N": int(n), "phi_end": float(phi), "Z": float(z), "P": float(p)}


def prepare_states(args, peers, plan_only):
    """Compressed restart per (code, N, D); runs the missing ones, two at a time."""
    states = {}
    jobs = []
    for n in args.sizes:
        seed = RSA_SEEDS.get(n, 4242)
        rsa = args.states / ("rsa_N%d_seed%d.data" % (n, seed))
        for density in args.densities:
            for code, binary in peers.items():
                name = state_name(code, n, density, args.compression)
                restart = args.states / (name + ".restart")
                meta = args.states / (name + ".json")
                plan = compression_plan(density, args.compression)
                log = args.states / (name + ".log")
                cmd = deck_command(binary, PEERS[code][2],
                                   dict(plan, data=str(rsa), rst=str(restart)), log)
                record = {"code": code, "N": n, "D": density, "seed": seed, "plan": plan,
                          "deck": PEERS[code][2]}
                states[(code, n, density)] = restart
                kept = None
                if restart.exists() and meta.exists() and not args.fresh:
                    try:
                        kept = json.loads(meta.read_text())
                    except ValueError:
                        kept = None
                if kept and all(kept.get(k) == v for k, v in record.items()):
                    say("  kept   %s (phi %.4f, Z %.2f, P %.0f MPa)" % (
                        restart.name, kept["phi_end"], kept["Z"], kept["P"] / 1e6))
                    continue
                jobs.append((code, n, density, rsa, seed, cmd, log, meta, record))
    if plan_only:
        for code, n, density, rsa, seed, cmd, log, meta, record in jobs:
            say("  make   %s" % shlex.join(cmd))
        return states, len(jobs)
    if not jobs:
        return states, 0
    args.states.mkdir(parents=True, exist_ok=True)
    for rsa, n, seed in sorted({(j[3], j[1], j[4]) for j in jobs}):
        if not rsa.exists():
            say("  RSA packing N=%d phi=%.2f seed=%d ..." % (n, RSA_FRACTION, seed))
            subprocess.run([sys.executable, str(HERE / "gen_rsa.py"), str(n), str(RSA_FRACTION),
                            str(seed), str(rsa)], check=True, stderr=subprocess.DEVNULL)
    # One rank each, two jobs side by side: cheaper than MPI on 2 cores and needs no mpirun.
    parallel = max(1, min(2, os.cpu_count() or 1))
    pending = list(jobs)
    running = []
    started = time.monotonic()
    failures = []
    try:
        wait_for_jobs(args, pending, running, parallel, started, failures)
    finally:            # interrupted: leave no compression running
        for _, proc in running:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    if failures:
        raise RunError("; ".join(failures))
    return states, len(jobs)


def wait_for_jobs(args, pending, running, parallel, started, failures):
    while pending or running:
        while pending and len(running) < parallel:
            job = pending.pop(0)
            say("  make   %s" % state_name(job[0], job[1], job[2], args.compression))
            running.append((job, subprocess.Popen(job[5], cwd=args.states,
                                                  stdout=subprocess.DEVNULL,
                                                  stderr=subprocess.STDOUT)))
        time.sleep(0.5)
        for item in list(running):
            job, proc = item
            if proc.poll() is None:
                if time.monotonic() - started > args.timeout:
                    proc.kill()
                    proc.wait()
                else:
                    continue
            running.remove(item)
            code, n, density, rsa, seed, cmd, log, meta, record = job
            try:
                if proc.returncode != 0:
                    raise RunError("%s compression N=%d D=%.2f exited %d; see %s" % (
                        LABEL[code], n, density, proc.returncode, log))
                result = parse_mark(log.read_text(errors="replace"), "PREP",
                                    "%s compression N=%d D=%.2f (%s)" % (LABEL[code], n, density, log))
                if result["N"] != n or abs(result["phi_end"] - density) > 2e-3:
                    raise RunError("%s compression N=%d D=%.2f ended at N=%d phi=%.4f (lost "
                                   "atoms or the box did not reach the target); see %s" % (
                                       LABEL[code], n, density, result["N"], result["phi_end"],
                                       log))
                record.update(result)
                meta.write_text(json.dumps(record, indent=1) + "\n")
                say("  done   %s: phi %.4f, Z %.2f, P %.0f MPa (%.0f s since start)" % (
                    state_name(code, n, density, args.compression), result["phi_end"],
                    result["Z"], result["P"] / 1e6, time.monotonic() - started))
            except RunError as e:
                failures.append(str(e))
                say("  FAILED " + str(e))


# --------------------------------------------------------------------------------------------
# timed runs

def parse_peer_log(text, n, steps, where):
    """Figures of the timed run (the second 'Loop time') from a LAMMPS or LIGGGHTS log."""
    loops = LOOP_RE.findall(text)
    if len(loops) < 2:
        raise RunError("%s: %d 'Loop time' lines, expected warm-up, timed run and run 0 "
                       "(the run stopped early?)" % (where, len(loops)))
    loop_s, procs, nsteps, atoms = float(loops[1][0]), int(loops[1][1]), int(loops[1][2]), \
        int(loops[1][3])
    if nsteps != steps or atoms != n:
        raise RunError("%s: timed 'Loop time' is for %d steps with %d atoms, expected %d steps "
                       "with %d atoms" % (where, nsteps, atoms, steps, n))
    mark = parse_mark(text, "BENCH", where)
    pair = None
    for rx in PAIR_RE:
        shares = rx.findall(text)
        if len(shares) >= 2:
            pair = float(shares[1])
            break
    us = loop_s / (n * steps) * 1e6
    return {"loop_s": loop_s, "procs": procs, "us_per_particle_step": us,
            "ns_per_contact_step": us * 1e3 / (mark["Z"] / 2) if mark["Z"] > 0 else float("nan"),
            "Z": mark["Z"], "P": mark["P"], "phi_end": mark["phi_end"], "pair_percent": pair}


def parse_powdem_json(text, threads, where):
    try:
        data = json.loads(text)
    except ValueError as e:
        raise RunError("%s: JSON output is not valid JSON (%s)" % (where, e))
    if not isinstance(data, dict):
        raise RunError("%s: JSON output is not an object" % where)
    if "mean_pressure" not in data and "mean_pressure_pa" in data:
        # Seen in a development build of powdem_scene_bench; the agreed key is mean_pressure.
        if not WARNED:
            say("  warning: %s: JSON has mean_pressure_pa but not the agreed key mean_pressure; "
                "using it (said once)" % where)
            WARNED.append(where)
        data["mean_pressure"] = data["mean_pressure_pa"]
    missing = [k for k in POWDEM_KEYS if k not in data]
    if missing:
        raise RunError("%s: JSON lacks %s (interface: %s)" % (where, ", ".join(missing),
                                                             ", ".join(POWDEM_KEYS)))
    try:
        values = {k: float(data[k]) for k in POWDEM_KEYS}
    except (TypeError, ValueError):
        raise RunError("%s: non-numeric value among %s" % (where, ", ".join(POWDEM_KEYS)))
    if not values["us_per_particle_step"] > 0:
        raise RunError("%s: us_per_particle_step = %r is not a positive time" % (
            where, data["us_per_particle_step"]))
    if int(values["threads"]) != threads:
        raise RunError("%s: asked for %d threads, the JSON says it ran %g" % (
            where, threads, values["threads"]))
    return {"loop_s": None, "procs": threads,
            "us_per_particle_step": values["us_per_particle_step"],
            "ns_per_contact_step": values["ns_per_contact_step"], "Z": values["coordination"],
            "P": values["mean_pressure"], "phi_end": data.get("density_end"),
            "pair_percent": None}


def run_one(args, code, n, density, ranks, rep, peers, states, launcher, dry):
    steps = timed_steps(args, n)
    tag = "%s_N%d_D%.2f_r%d_rep%d" % (code, n, density, ranks, rep)
    logs = args.out / "logs"
    env = None
    if code == "powdem":
        out_json = logs / (tag + ".json")
        cmd = [str(args.powdem_bench), "--particles", str(n), "--density", "%.4f" % density,
               "--law", "hertz", "--threads", str(ranks), "--steps", str(steps),
               "--warmup", str(args.warmup), "--seed", str(RSA_SEEDS.get(n, 4242)),
               "--json", str(out_json)]
        if args.powdem_cache:
            cmd += ["--cache-dir", str(args.powdem_cache)]
        log = logs / (tag + ".log")
    else:
        log = logs / (tag + ".log")
        cmd = deck_command(peers[code], PEERS[code][3],
                           {"restart": str(states[(code, n, density)]), "nsteps": str(steps),
                            "warmup": str(args.warmup)}, log)
        if ranks > 1:
            cmd = launcher(ranks) + cmd
            env = mpi_env()
    if dry:
        say("  run    %s" % shlex.join(cmd))
        return None
    where = "%s N=%d D=%.2f ranks=%d rep %d" % (LABEL[code], n, density, ranks, rep)
    busy = others_busy_cores()
    started = time.monotonic()
    try:
        with open(log if code == "powdem" else logs / (tag + ".screen"), "w") as screen:
            proc = subprocess.run(cmd, cwd=logs, stdout=screen, stderr=subprocess.STDOUT,
                                  env=env, timeout=args.timeout)
    except subprocess.TimeoutExpired:
        raise RunError("%s: no result after %.0f s (--timeout); see %s" % (where, args.timeout,
                                                                          log))
    wall = time.monotonic() - started
    if proc.returncode != 0:
        tail = log.read_text(errors="replace").strip().splitlines()[-5:] if log.exists() else []
        raise RunError("%s: exited %d; see %s%s" % (where, proc.returncode, log,
                                                    "".join("\n    " + t for t in tail)))
    if code == "powdem":
        if not out_json.exists():
            raise RunError("%s: exited 0 but wrote no %s" % (where, out_json))
        result = parse_powdem_json(out_json.read_text(), ranks, where)
    else:
        result = parse_peer_log(log.read_text(errors="replace"), n, steps, where)
        if result["procs"] != ranks:
            raise RunError("%s: the log says %d procs" % (where, result["procs"]))
    result.update(code=code, N=n, D=density, ranks=ranks, rep=rep, steps=steps,
                  warmup=args.warmup, wall_s=wall, others_busy_cores=busy,
                  log=str(log.relative_to(args.out)))
    return result


# --------------------------------------------------------------------------------------------
# report

RUN_FIELDS = ("code", "N", "D", "ranks", "rep", "steps", "warmup", "loop_s", "wall_s",
              "us_per_particle_step", "ns_per_contact_step", "Z", "P", "phi_end",
              "pair_percent", "others_busy_cores", "log")


def fmt(v, spec):
    return "" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def summarise(runs, configs, codes):
    """Per configuration and code: median/min/max; per configuration: ratios to powdem."""
    rows = []
    ratios = []
    for n, density, ranks in configs:
        by_code = {}
        for code in codes:
            mine = [r for r in runs if (r["code"], r["N"], r["D"], r["ranks"]) ==
                    (code, n, density, ranks)]
            if not mine:
                continue
            us = [r["us_per_particle_step"] for r in mine]
            row = {"code": code, "N": n, "D": density, "ranks": ranks, "runs": len(mine),
                   "us_median": statistics.median(us), "us_min": min(us), "us_max": max(us),
                   "ns_contact_median": statistics.median(r["ns_per_contact_step"] for r in mine),
                   "Z": statistics.median(r["Z"] for r in mine),
                   "P_MPa": statistics.median(r["P"] for r in mine) / 1e6}
            rows.append(row)
            by_code[code] = (row, {r["rep"]: r["us_per_particle_step"] for r in mine})
        if "powdem" not in by_code:
            continue
        for peer in ("lammps", "liggghts"):
            if peer not in by_code:
                continue
            p_row, p_reps = by_code["powdem"]
            q_row, q_reps = by_code[peer]
            per_rep = [p_reps[k] / q_reps[k] for k in p_reps if k in q_reps]
            ratios.append({"N": n, "D": density, "ranks": ranks, "peer": peer,
                           "ratio": p_row["us_median"] / q_row["us_median"],
                           "rep_min": min(per_rep), "rep_max": max(per_rep)})
    return rows, ratios


def machine_info():
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    osname = platform.platform()
    try:
        for line in Path("/etc/os-release").read_text().splitlines():
            if line.startswith("PRETTY_NAME="):
                osname = line.split("=", 1)[1].strip('"')
    except OSError:
        pass
    versions = {}
    for code in PEERS:
        try:
            versions[code] = subprocess.run(
                ["dpkg-query", "-W", "-f", "${Version}", PEERS[code][1]], capture_output=True,
                text=True, timeout=30).stdout.strip() or "not a Debian package"
        except (OSError, subprocess.SubprocessError):
            versions[code] = "unknown"
    try:
        commit = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"],
                                capture_output=True, text=True, timeout=30).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        commit = ""
    return {"cpu": cpu, "cores": os.cpu_count(), "os": osname, "versions": versions,
            "commit": commit or "unknown"}


def write_report(args, runs, configs, codes, info, notes, started):
    rows, ratios = summarise(runs, configs, codes)
    args.out.mkdir(parents=True, exist_ok=True)
    with open(args.out / "runs.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=RUN_FIELDS, extrasaction="ignore")
        w.writeheader()
        for r in runs:
            w.writerow({k: (fmt(r[k], ".6g") if isinstance(r[k], float) else r[k])
                        for k in RUN_FIELDS})
    with open(args.out / "summary.csv", "w", newline="") as f:
        fields = ["N", "D", "ranks", "code", "runs", "us_median", "us_min", "us_max",
                  "ns_contact_median", "Z", "P_MPa", "powdem_ratio"]
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        for row in rows:
            ratio = next((q["ratio"] for q in ratios if (q["N"], q["D"], q["ranks"], q["peer"])
                          == (row["N"], row["D"], row["ranks"], row["code"])), None)
            w.writerow(dict({k: (fmt(v, ".6g") if isinstance(v, float) else v)
                             for k, v in row.items()}, powdem_ratio=fmt(ratio, ".4g")))

    lines = ["# powdem against LAMMPS and LIGGGHTS: dense Hertz-Mindlin scene", ""]
    lines.append("Run %s on %s (%d cores), %s. LAMMPS `%s`, LIGGGHTS `%s`, powdem tree at %s."
                 % (started.strftime("%Y-%m-%d %H:%M"), info["cpu"], info["cores"], info["os"],
                    info["versions"].get("lammps", "-"), info["versions"].get("liggghts", "-"),
                    info["commit"]))
    lines.append("")
    lines.append("Command: `%s`" % shlex.join(["benchmarks/peers/run_peers.py"] + sys.argv[1:]))
    lines.append("")
    lines.append("Each figure is the median of %d interleaved repetition(s) (min/max beside it) "
                 "of the code's own loop time for the timed steps (peers: `Loop time` of the "
                 "timed `run`; powdem: its JSON), divided by N x steps; wall time for ranks > 1. "
                 "ns per contact-step uses Z/2 contacts per particle. Scene: d = 300 um, "
                 "E = 70 GPa, nu = 0.3, rho = 2700, Hertz + Mindlin mu = 0.1, dt = 2e-8 s, "
                 "skin 0.1 d, continued compression at strain rate -5 /s from the compressed "
                 "state%s." % (args.repetitions,
                               " (--quick: compression 10x faster, short runs: a smoke test, "
                               "not figures to quote)" if args.quick else ""))
    lines.append("")
    lines.append("| N | D | ranks/threads | code | us/particle-step (median, min-max) | "
                 "ns/contact-step | Z | P [MPa] | runs |")
    lines.append("|---|---|---|---|---|---|---|---|---|")
    for row in rows:
        lines.append("| %d | %.2f | %d | %s | %.4f (%.4f-%.4f) | %.1f | %.2f | %.0f | %d |" % (
            row["N"], row["D"], row["ranks"], LABEL[row["code"]], row["us_median"],
            row["us_min"], row["us_max"], row["ns_contact_median"], row["Z"], row["P_MPa"],
            row["runs"]))
    lines.append("")
    if ratios:
        lines.append("Ratio of median us per particle-step, powdem / peer (below 1: powdem "
                     "faster). The range is the ratio within each "
                     "repetition.")
        lines.append("")
        lines.append("| N | D | ranks/threads | powdem / LAMMPS | powdem / LIGGGHTS |")
        lines.append("|---|---|---|---|---|")
        for n, density, ranks in configs:
            cells = []
            for peer in ("lammps", "liggghts"):
                q = next((q for q in ratios if (q["N"], q["D"], q["ranks"], q["peer"]) ==
                          (n, density, ranks, peer)), None)
                cells.append("%.3f (%.3f-%.3f): powdem %.2fx %s" % (
                    q["ratio"], q["rep_min"], q["rep_max"],
                    1 / q["ratio"] if q["ratio"] <= 1 else q["ratio"],
                    "faster" if q["ratio"] <= 1 else "slower") if q else "-")
            if cells != ["-", "-"]:
                lines.append("| %d | %.2f | %d | %s | %s |" % (n, density, ranks, *cells))
        lines.append("")
    if notes:
        lines.append("Notes:")
        lines.append("")
        lines.extend("- " + n for n in notes)
        lines.append("")
    (args.out / "summary.md").write_text("\n".join(lines))
    return lines


# --------------------------------------------------------------------------------------------

def main(argv):
    args = parse_args(argv)
    started = datetime.datetime.now()
    codes = list(args.codes)
    peers_wanted = [c for c in codes if c in PEERS]
    notes = []
    say("powdem peers benchmark: sizes %s, D %s, ranks %s, %d repetition(s), warm-up %d, timed "
        "steps %s%s" % (",".join(map(str, args.sizes)),
                        ",".join("%.2f" % d for d in args.densities),
                        ",".join(map(str, args.ranks)), args.repetitions, args.warmup,
                        ",".join(str(timed_steps(args, n)) for n in args.sizes),
                        " (--quick)" if args.quick else ""))
    if not args.dry_run:
        (args.out / "logs").mkdir(parents=True, exist_ok=True)

    peers = {c: p for c, p in find_peers(args, peers_wanted).items() if p}
    for c in peers_wanted:
        if c not in peers:
            notes.append("%s not run: `%s` is not available." % (LABEL[c], PEERS[c][0]))
    if peers_wanted and not peers and not args.dry_run:
        say("peers skipped: neither %s could be found or installed%s." % (
            " nor ".join(PEERS[c][0] for c in peers_wanted),
            "" if not args.require else " (--require)"))
        return 2 if args.require else 0
    if args.require and len(peers) < len(peers_wanted) and not args.dry_run:
        say("--require: %s missing" % ", ".join(LABEL[c] for c in peers_wanted if c not in peers))
        return 2
    if args.dry_run:
        peers = {c: peers.get(c) or PEERS[c][0] for c in peers_wanted}

    if "powdem" in codes and not (args.powdem_bench.is_file()
                                  and os.access(args.powdem_bench, os.X_OK)):
        msg = ("powdem's scene benchmark %s is missing (build it with: cmake --build build "
               "--target powdem_scene_bench, or pass --powdem-bench PATH); reporting the peers "
               "alone" % args.powdem_bench)
        say(msg)
        notes.append(msg + ".")
        codes.remove("powdem")
    args.powdem_cache = None
    if "powdem" in codes:
        # Not part of the agreed interface: used only if this build offers it (its packings are
        # then compacted once, not once per repetition).
        try:
            usage = subprocess.run([str(args.powdem_bench), "--help"], capture_output=True,
                                   text=True, timeout=60).stdout
        except (OSError, subprocess.SubprocessError):
            usage = ""
        if "--cache-dir" in usage:
            args.powdem_cache = args.states / "powdem"
    if not [c for c in codes if c in PEERS or c == "powdem"]:
        say("nothing to run")
        return 0

    launcher, mpi_text = mpi_launcher()
    ranks = list(args.ranks)
    if max(ranks) > (os.cpu_count() or 1):
        say("warning: %d ranks on %d cores: the figures measure oversubscription" % (
            max(ranks), os.cpu_count() or 1))
    if launcher is None and max(ranks) > 1 and peers:
        msg = "peers not run with more than 1 rank: %s" % mpi_text
        say(msg)
        notes.append(msg + ".")
    elif max(ranks) > 1 and peers:
        say("MPI launcher: %s" % mpi_text)

    configs = [(n, d, r) for n in args.sizes for d in args.densities for r in ranks]
    # Peers' compressed states (not timed).
    states = {}
    if peers:
        say("compressed states in %s:" % args.states)
        try:
            states, made = prepare_states(args, peers, args.dry_run)
        except (RunError, subprocess.CalledProcessError) as e:
            say("FAILED: %s" % e)
            return 1

    say("timed runs (%d configurations x %d repetitions):" % (len(configs), args.repetitions))
    runs = []
    failures = []
    info = machine_info() if not args.dry_run else None
    for rep in range(1, args.repetitions + 1):
        for index, (n, density, r) in enumerate(configs):
            order = [c for c in codes]
            shift = (rep - 1 + index) % len(order)
            order = order[shift:] + order[:shift]        # nobody always runs first
            for code in order:
                if code in PEERS and r > 1 and launcher is None:
                    continue
                try:
                    res = run_one(args, code, n, density, r, rep, peers, states, launcher,
                                  args.dry_run)
                except RunError as e:
                    failures.append(str(e))
                    say("  FAILED %s" % e)
                    continue
                if res is None:
                    continue
                runs.append(res)
                say("  rep %d  N=%-6d D=%.2f ranks=%d  %-8s %.4f us/particle-step  "
                    "%6.1f ns/contact-step  Z %.2f  P %.0f MPa  (others busy: %s cores)" % (
                        rep, n, density, r, LABEL[code], res["us_per_particle_step"],
                        res["ns_per_contact_step"], res["Z"], res["P"] / 1e6,
                        fmt(res["others_busy_cores"], ".2f") or "?"))
            if not args.dry_run:
                write_report(args, runs, configs, codes, info, notes + failures, started)
    if args.dry_run:
        say("dry run: nothing was run")
        return 0

    # Same scene? powdem makes its own packing; a very different Z says it is not the same state.
    for n, density, r in configs:
        z = {c: statistics.median(x["Z"] for x in runs if (x["code"], x["N"], x["D"],
                                                           x["ranks"]) == (c, n, density, r))
             for c in codes if any((x["code"], x["N"], x["D"], x["ranks"]) == (c, n, density, r)
                                   for x in runs)}
        peer_z = [z[c] for c in PEERS if c in z]
        if "powdem" in z and peer_z and abs(z["powdem"] / statistics.median(peer_z) - 1) > 0.15:
            notes.append("N=%d D=%.2f ranks=%d: powdem's coordination %.2f differs from the "
                         "peers' %.2f by more than 15 %%: not the same packing state, the "
                         "per-particle ratio is not like for like (compare ns per contact-step)"
                         % (n, density, r, z["powdem"], statistics.median(peer_z)))
    busy = [x["others_busy_cores"] for x in runs if x["others_busy_cores"] is not None]
    if busy and max(busy) > 0.3:
        notes.append("Other processes kept %.2f cores busy on average (up to %.2f) just before "
                     "the runs (column others_busy_cores of runs.csv): absolute figures are "
                     "slowed, ratios from this run are the figure to use, and 2-rank runs "
                     "suffer most." % (statistics.mean(busy), max(busy)))
    lines = write_report(args, runs, configs, codes, info, notes + failures, started)
    say("")
    say("\n".join(lines))
    say("wrote %s/runs.csv, summary.csv, summary.md (logs in %s/logs)" % (args.out, args.out))
    if failures:
        say("%d run(s) FAILED (listed above and in summary.md)" % len(failures))
        return 1
    return 0


if __name__ == "__main__":
    # SIGTERM as Ctrl-C, so that subprocess.run and the compressions kill the run in progress.
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    try:
        sys.exit(main(sys.argv[1:]))
    except KeyboardInterrupt:
        sys.exit("interrupted")
