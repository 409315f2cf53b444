#!/usr/bin/python3
"""powdem and LAMMPS on the identical scene: the same packing, the same laws, then the cost.

The peers' scene (run_peers.py) has each code compact its own packing; here every code starts
from one packing and models what the peers' deck models, so that the states after the timed
steps can be compared before the cost is:

  1. the packing: random sequential addition (gen_rsa.py) compressed by LAMMPS with the peers'
     deck (lmp_compress.in), which also writes it as a data file (write_data: positions,
     velocities, spins; no contact history). Kept in --states and reused.
  2. the timed runs, all from that file: lmp_bench.in with `-var data` (read_data) for each
     LAMMPS build given with --lammps (Debian's `lmp`, the -O3 -march=native build of
     integrations/lammps/build-lammps), and powdem_scene_bench --lammps-data, which builds
     Hertz + Tsuji's dashpot + Coulomb friction with LAMMPS's Mindlin spring, rotations and
     no other damping. The remaining differences are removed on one side or the other:
       - the dashpot's alpha(e): powdem is given the alpha of LAMMPS's polynomial fit
         (--tsuji-fit), so both damp alike (the fit's e is not 0.5; docs/theory.md section 9);
       - the tangential dashpot of `tangential mindlin NULL 1.0 mu`: 0 in LAMMPS (-var xgammat 0),
         as powdem's friction has none;
       - the spin's lever arm in the sliding velocity: LAMMPS takes r, powdem r - h/2; powdem is
         run with LAMMPS's (--spin-lever-arm radius) and, once per repetition, with its own, to
         show what the choice changes.
     Repetitions are interleaved (rep 1 of every code, then rep 2, ...; the order rotates).
  3. the state after the timed steps: Z, mean pressure P, translational kinetic energy KE (LAMMPS's
     `ke`) and rotational energy of every run against the first LAMMPS build's; Z, P and KE must be
     within --tolerance (1 %), the spin energy is shown beside the LAMMPS builds' own spread
     (it is the most sensitive to rounding: at 32000 particles the two LAMMPS builds differ by
     1 % in it); then the cost, median us per particle-step, and the ratios.

Writes runs.csv and summary.md into --out. Exit status: 0 all states agree, 1 a run failed or a
state disagrees, 2 bad arguments.
"""

import argparse
import csv
import json
import os
import shlex
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import run_peers  # noqa: E402  (the peers' protocol, deck runner and load probe)

STATE_FIELDS = ("Z", "P", "KE", "EROT")
CHECKED_FIELDS = ("Z", "P", "KE")  # the spin energy is shown beside the LAMMPS builds' own spread
RUN_FIELDS = ("code", "N", "rep", "steps", "warmup", "us_per_particle_step", "Z", "P", "KE", "EROT",
              "others_busy_cores", "log")


RunError = run_peers.RunError
say = run_peers.say


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--particles", type=int, default=4000)
    p.add_argument("--density", type=float, default=0.70)
    p.add_argument("--steps", type=int, default=20000, help="timed steps")
    p.add_argument("--warmup", type=int, default=1000)
    p.add_argument("--repetitions", type=int, default=3)
    p.add_argument("--lammps", action="append", default=[], metavar="NAME=LMP",
                   help="a LAMMPS build to run (repeatable); the first is the reference state")
    p.add_argument("--powdem-bench", type=Path, default=run_peers.REPO / "build/bin/powdem_scene_bench")
    p.add_argument("--compression", type=float, default=1.0,
                   help="factor on the compression's steps (0.1: ten times faster, a smoke test)")
    p.add_argument("--tolerance", type=float, default=0.01, help="relative agreement of Z, P, KE, EROT")
    p.add_argument("--states", type=Path, default=None, help="folder of packings (default OUT/states)")
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--from-runs", type=Path, default=None, metavar="RUNS_CSV",
                   help="run nothing: summarise this runs.csv of an earlier run into --out")
    a = p.parse_args(argv)
    if a.from_runs:
        if not a.from_runs.is_file():
            p.error("--from-runs = '%s' is not a file" % a.from_runs)
        a.builds, a.states = [], None
        return a
    for name, value, low in (("--particles", a.particles, 50), ("--steps", a.steps, 1),
                             ("--warmup", a.warmup, 0), ("--repetitions", a.repetitions, 1)):
        if value < low:
            p.error("%s = %d is outside the allowed range [%d, inf)" % (name, value, low))
    if not 0.60 < a.density <= 0.90:
        p.error("--density = %g is outside the allowed range (0.60, 0.90]" % a.density)
    if not 0 < a.compression <= 1:
        p.error("--compression = %g is outside the allowed range (0, 1]" % a.compression)
    if not 0 < a.tolerance < 1:
        p.error("--tolerance = %g is outside the allowed range (0, 1)" % a.tolerance)
    builds = []
    for item in a.lammps or ["debian=lmp"]:
        name, sep, binary = item.partition("=")
        found = binary and (os.path.isfile(binary) and os.access(binary, os.X_OK) or
                            (os.sep not in binary and shutil.which(binary)))
        if not sep or not name or not found:
            p.error("--lammps = '%s': give NAME=LMP with LMP an executable (found none)" % item)
        builds.append((name, binary))
    if len({n for n, _ in builds}) != len(builds):
        p.error("--lammps: the names must differ (%s)" % ", ".join(n for n, _ in builds))
    if not (a.powdem_bench.is_file() and os.access(a.powdem_bench, os.X_OK)):
        p.error("--powdem-bench = '%s' is not an executable" % a.powdem_bench)
    a.powdem_bench = a.powdem_bench.resolve()  # the runs start in their log folders
    a.builds = builds
    a.states = a.states or a.out / "states"
    return a


def packing(args, lmp):
    """The compressed packing as a data file, made once per (N, D, protocol) with `lmp`."""
    seed = run_peers.RSA_SEEDS.get(args.particles, 4242)
    plan = run_peers.compression_plan(args.density, args.compression)
    name = run_peers.state_name("lammps", args.particles, args.density, args.compression)
    data, meta = args.states / (name + ".data"), args.states / (name + ".data.json")
    record = {"N": args.particles, "D": args.density, "seed": seed, "plan": plan}
    if data.exists() and meta.exists():
        try:
            if json.loads(meta.read_text()).get("record") == record:
                say("packing: kept %s" % data)
                return data
        except ValueError:
            pass
    args.states.mkdir(parents=True, exist_ok=True)
    rsa = args.states / ("rsa_N%d_seed%d.data" % (args.particles, seed))
    if not rsa.exists():
        subprocess.run([sys.executable, str(HERE / "gen_rsa.py"), str(args.particles), str(run_peers.RSA_FRACTION),
                        str(seed), str(rsa)], check=True, stderr=subprocess.DEVNULL)
    partial = data.with_suffix(".data.partial")  # renamed when complete: never a half-written packing
    log = args.states / (name + ".data.log")
    cmd = run_peers.deck_command(lmp, "lmp_compress.in", dict(plan, data=str(rsa), rst=str(partial) + ".restart",
                                                              datafile=str(partial)), log)
    say("packing: %s" % shlex.join(cmd))
    if subprocess.run(cmd, cwd=args.states, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT).returncode != 0:
        raise RunError("the compression failed; see %s" % log)
    prep = run_peers.parse_mark(log.read_text(errors="replace"), "PREP", "compression (%s)" % log)
    if prep["N"] != args.particles or abs(prep["phi_end"] - args.density) > 2e-3:
        raise RunError("the compression ended at N=%d phi=%.4f; see %s" % (prep["N"], prep["phi_end"], log))
    os.replace(partial, data)
    Path(str(partial) + ".restart").unlink(missing_ok=True)
    meta.write_text(json.dumps({"record": record, "prep": prep}, indent=1) + "\n")
    return data


def field(text, key, where):
    for token in text.split():
        if token.startswith(key + "="):
            return float(token[len(key) + 1:])
    raise RunError("%s: no %s= in %r" % (where, key, text))


def run_lammps(args, name, lmp, data, rep):
    logs = args.out / "logs"
    log = logs / ("%s_rep%d.log" % (name, rep))
    cmd = run_peers.deck_command(lmp, "lmp_bench.in", {"data": str(data), "xgammat": "0", "nsteps": str(args.steps),
                                                       "warmup": str(args.warmup)}, log)
    if subprocess.run(cmd, cwd=logs, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT).returncode != 0:
        raise RunError("%s rep %d failed; see %s" % (name, rep, log))
    text = log.read_text(errors="replace")
    where = "%s rep %d (%s)" % (name, rep, log)
    timed = run_peers.parse_peer_log(text, args.particles, args.steps, where)
    state = [line for line in text.splitlines() if line.startswith("STATE ")]
    if not state:
        raise RunError("%s: no STATE line" % where)
    return {"us_per_particle_step": timed["us_per_particle_step"], "Z": timed["Z"], "P": field(state[-1], "P", where),
            "KE": field(state[-1], "KE", where), "EROT": field(state[-1], "EROT", where), "log": str(log)}


def run_powdem(args, name, data, rep):
    logs = args.out / "logs"
    out = logs / ("%s_rep%d.json" % (name, rep))
    arm = "radius" if name == "powdem" else "contact-point"
    cmd = [str(args.powdem_bench), "--lammps-data", str(data), "--tsuji-fit", "--spin-lever-arm", arm,
           "--steps", str(args.steps), "--warmup", str(args.warmup), "--json", str(out)]
    with open(out.with_suffix(".log"), "w") as screen:
        if subprocess.run(cmd, cwd=logs, stdout=screen, stderr=subprocess.STDOUT).returncode != 0:
            raise RunError("%s rep %d failed; see %s" % (name, rep, out.with_suffix(".log")))
    j = json.loads(out.read_text())
    return {"us_per_particle_step": j["us_per_particle_step"], "Z": j["coordination"], "P": j["mean_pressure_pa"],
            "KE": j["kinetic_energy_translational"], "EROT": j["kinetic_energy_rotational"], "log": str(out)}


def relative(a, b):
    return abs(a - b) / abs(b) if b else (0.0 if a == b else float("inf"))


def read_runs(path):
    """runs.csv of an earlier run: the codes in their first repetition's order (the reference first)."""
    with open(path, newline="") as f:
        runs = list(csv.DictReader(f))
    for r in runs:
        for k in ("N", "rep", "steps", "warmup"):
            r[k] = int(r[k])
        for k in ("us_per_particle_step",) + STATE_FIELDS:
            r[k] = float(r[k])
        r["others_busy_cores"] = float(r["others_busy_cores"]) if r["others_busy_cores"] else None
    codes = [r["code"] for r in runs if r["rep"] == 1]
    return codes, runs


def summarise(args, argv, codes, runs, packing_name):
    """summary.md's lines and the codes whose state disagrees."""
    reference = codes[0]
    reps = sorted({r["rep"] for r in runs})
    first = runs[0]
    by = {(r["code"], r["rep"]): r for r in runs}
    lmp_codes = [c for c in codes if not c.startswith("powdem")]
    lines = ["# powdem and LAMMPS on the identical scene", "",
             "`%s`" % shlex.join([sys.argv[0]] + argv), "",
             "N = %d, D = %.2f, %d warm-up and %d timed steps, %d repetitions; packing %s." % (
                 first["N"], args.density, first["warmup"], first["steps"], len(reps), packing_name), "",
             "## State after the timed steps, against %s (largest relative difference over the repetitions)" % reference,
             "", "Checked: Z, P and KE within %g %%. The spin energy is shown: it is the most sensitive to rounding, "
             "and the LAMMPS builds' own difference is its scale." % (100 * args.tolerance), "",
             "| code | Z | P | KE | EROT | Z, P, KE within %g %% |" % (100 * args.tolerance), "|---|---|---|---|---|---|"]
    failures = []
    for code in codes:
        if code == reference:
            continue
        worst = {k: max(relative(by[(code, rep)][k], by[(reference, rep)][k]) for rep in reps) for k in STATE_FIELDS}
        checked = code != "powdem-own-arm"  # shown, not required: it models the spin otherwise
        ok = all(worst[k] <= args.tolerance for k in CHECKED_FIELDS)
        if checked and not ok:
            failures.append("%s: %s" % (code, ", ".join("%s %.2g" % (k, worst[k]) for k in CHECKED_FIELDS)))
        lines.append("| %s | %s | %s |" % (code, " | ".join("%.2g" % worst[k] for k in STATE_FIELDS),
                                            ("yes" if ok else "**no**") if checked else ("(yes)" if ok else "(no: shown only)")))
    if len(lmp_codes) > 1:
        lines += ["", "Spread of the LAMMPS builds' spin energy: %.2g." % max(
            relative(by[(c, rep)]["EROT"], by[(reference, rep)]["EROT"]) for c in lmp_codes[1:] for rep in reps)]
    lines += ["", "## Cost (us per particle-step: median, min-max; ratio: median over the repetitions of peer / powdem)", "",
              "| code | us per particle-step | peer / powdem |", "|---|---|---|"]
    for code in codes:
        t = [by[(code, rep)]["us_per_particle_step"] for rep in reps]
        ratio = statistics.median(by[(code, rep)]["us_per_particle_step"] / by[("powdem", rep)]["us_per_particle_step"]
                                  for rep in reps)
        lines.append("| %s | %.4f (%.4f-%.4f) | %.2fx |" % (code, statistics.median(t), min(t), max(t), ratio))
    busy = [r["others_busy_cores"] for r in runs if r["others_busy_cores"] is not None]
    if busy:
        lines += ["", "Other processes kept %.2f cores busy at most before a run." % max(busy)]
    return lines, failures


def main(argv):
    args = parse_args(argv)
    if args.from_runs:
        codes, runs = read_runs(args.from_runs)
        args.out.mkdir(parents=True, exist_ok=True)
        return report(args, argv, codes, runs, "(from %s)" % args.from_runs)
    (args.out / "logs").mkdir(parents=True, exist_ok=True)
    codes = [n for n, _ in args.builds] + ["powdem", "powdem-own-arm"]
    lmp_of = dict(args.builds)
    data = packing(args, args.builds[0][1])
    runs = []
    for rep in range(1, args.repetitions + 1):
        shift = (rep - 1) % len(codes)
        for code in codes[shift:] + codes[:shift]:
            busy = run_peers.others_busy_cores()
            r = run_lammps(args, code, lmp_of[code], data, rep) if code in lmp_of else run_powdem(args, code, data, rep)
            r.update(code=code, N=args.particles, rep=rep, steps=args.steps, warmup=args.warmup, others_busy_cores=busy)
            runs.append(r)
            say("  %-15s rep %d: %.4f us/particle-step  Z %.4f  P %.6g  KE %.6g  EROT %.6g" % (
                code, rep, r["us_per_particle_step"], r["Z"], r["P"], r["KE"], r["EROT"]))
    with open(args.out / "runs.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=RUN_FIELDS, extrasaction="ignore")
        w.writeheader()
        w.writerows(runs)

    return report(args, argv, codes, runs, data.name)


def report(args, argv, codes, runs, packing_name):
    lines, failures = summarise(args, argv, codes, runs, packing_name)
    (args.out / "summary.md").write_text("\n".join(lines) + "\n")
    say("\n".join(lines))
    if failures:
        say("identical_scene: the states disagree beyond %g: %s" % (args.tolerance, "; ".join(failures)))
        return 1
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except RunError as e:
        print("identical_scene: " + str(e), file=sys.stderr)
        sys.exit(1)
