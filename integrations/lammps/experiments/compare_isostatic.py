#!/usr/bin/python3
"""The isostatic experiment in LAMMPS (isostatic.in, pair_style powdem) against powdem-compact.

For each seed: powdem-compact runs the experiment at each --time-step-safety (the first run also
writes its starting packing as a LAMMPS data file, --write-lammps-data); LAMMPS runs isostatic.in
once from that packing with the same material, rates and damping, at the smallest time step of
powdem's first run (its step at D0). Each quantity's LAMMPS mean must lie within the scatter of
the difference of the two means:

    |mean_lammps - mean_powdem| <= 2 sqrt(s_powdem^2 / n_powdem + s_lammps^2 / n_lammps)

(s: the standard deviation over the runs; 2: about a 95 % two-sided bound for the difference of
two means). powdem's runs are its answers over the seeds and the time steps: the springback, the
contact loss and a/a0 hardly move with the step, but pf does (the tension of a few thousand steps
near failure is chaotic: at one seed, halving the step moves pf by up to 20 %, more than the
seed-to-seed scatter), so pf's own scatter needs both. The springback, the contact loss
Z(D0) - Z(unloaded), a/a0 unloaded and the tensile failure pressure pf are compared. Writes
<out>/comparison.json and comparison.md; exit 0 when every quantity is within its scatter, 1
otherwise, 2 on bad input or a failed run.

  compare_isostatic.py --powdem-compact build/bin/powdem-compact --lmp <prefix>/bin/lmp \
      --plugin build/integrations/lammps/powdemplugin.so --particles 400 --seeds 1 2 3 --out cmp
"""

import argparse
import csv
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
DECK = os.path.join(HERE, "isostatic.in")

# name in both summaries, label, unit scale for the table
QUANTITIES = [
    ("springback", "springback ln(D0/Du)", 1.0),
    ("contact_loss", "contact loss Z0 - Zu", 1.0),
    ("contact_radius_ratio_unloaded", "a/a0 unloaded", 1.0),
    ("tensile_failure_pressure", "pf, kPa", 1e-3),
    ("coordination_before_unloading", "Z at D0", 1.0),
]
COMPARED = {"springback", "contact_loss", "contact_radius_ratio_unloaded", "tensile_failure_pressure"}

# powdem-compact options that isostatic.in takes as -var of the same name (underscored)
SHARED = {"relative-density": "0.80", "strain-rate": "300", "work-of-adhesion": "0.5",
          "youngs-modulus": "1.2e11", "poisson-ratio": "0.34", "yield-stress": "4e8", "friction": "0.1",
          "damping": "0.3", "final-rate-factor": "0.01"}


def fail(message, code=2):
    print(f"compare_isostatic.py: error: {message}", file=sys.stderr)
    sys.exit(code)


def smallest_time_step(history_csv):
    """The smallest dt between consecutive history rows (the step at D0: contacts stiffen)."""
    with open(history_csv, newline="") as f:
        rows = [(int(r["step"]), float(r["time"])) for r in csv.DictReader(f)]
    steps = [(t1 - t0) / (s1 - s0) for (s0, t0), (s1, t1) in zip(rows, rows[1:]) if s1 > s0]
    if not steps:
        fail(f"{history_csv}: no two rows to read the time step from")
    return min(steps)


def run(command, log):
    with open(log, "w") as out:
        r = subprocess.run(command, stdout=out, stderr=subprocess.STDOUT)
    if r.returncode != 0:
        with open(log) as f:
            tail = "".join(f.readlines()[-15:])
        fail(f"{command[0]} exited with {r.returncode} (log {log}):\n{tail}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--powdem-compact", required=True)
    ap.add_argument("--lmp", required=True)
    ap.add_argument("--plugin", required=True)
    ap.add_argument("--particles", type=int, default=400)
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--ranks", type=int, default=1, help="MPI ranks of each LAMMPS run (mpirun -np)")
    ap.add_argument("--time-step-safeties", type=float, nargs="+", default=[0.2, 0.1, 0.4],
                    help="powdem-compact's --time-step-safety values per seed (the first sets LAMMPS's step)")
    ap.add_argument("--out", required=True)
    for name, default in SHARED.items():
        ap.add_argument("--" + name, default=default)
    a = ap.parse_args()
    if len(a.seeds) < 2 or len(set(a.seeds)) != len(a.seeds):
        fail(f"--seeds = {a.seeds}: at least two distinct seeds are needed for a scatter")
    if a.particles < 20:
        fail(f"--particles = {a.particles} is outside the allowed range [20, inf)")
    if len(set(a.time_step_safeties)) != len(a.time_step_safeties):
        fail(f"--time-step-safeties = {a.time_step_safeties}: the values must be distinct")
    if any(not 0 < f <= 1 for f in a.time_step_safeties):
        fail(f"--time-step-safeties = {a.time_step_safeties}: each is outside the allowed range (0, 1]")
    if a.ranks < 1:
        fail(f"--ranks = {a.ranks} is outside the allowed range [1, inf)")
    for path, option in ((a.powdem_compact, "--powdem-compact"), (a.lmp, "--lmp"), (a.plugin, "--plugin")):
        if not os.path.isfile(path):
            fail(f"{option} = {path}: no such file")
    os.makedirs(a.out, exist_ok=True)
    shared = {name: getattr(a, name.replace("-", "_")) for name in SHARED}

    results = {"powdem": [], "lammps": []}
    for seed in a.seeds:
        run_dir = os.path.join(a.out, f"seed{seed}")
        os.makedirs(run_dir, exist_ok=True)
        data = os.path.join(run_dir, "packing.data")
        for k, safety in enumerate(a.time_step_safeties):
            powdem_out = os.path.join(run_dir, f"powdem_safety{safety:g}")
            command = [a.powdem_compact, "--experiment", "isostatic", "--particles", str(a.particles), "--seed", str(seed),
                       "--compaction-control", "constant", "--time-step-safety", repr(safety), "--quiet", "--no-plot",
                       "--force", "--out", powdem_out]
            if k == 0:
                command += ["--write-lammps-data", data]
            for name, value in shared.items():
                command += ["--" + name, value]
            run(command, os.path.join(run_dir, f"powdem_safety{safety:g}.log"))
            with open(os.path.join(powdem_out, "summary.json")) as f:
                results["powdem"].append(json.load(f))
            if k == 0:
                first = powdem_out
        dt = smallest_time_step(os.path.join(first, "history.csv"))

        result = os.path.join(run_dir, "lammps.json")
        command = ([] if a.ranks == 1 else ["mpirun", "-np", str(a.ranks)]) + [
            a.lmp, "-in", DECK, "-log", os.path.join(run_dir, "log.lammps"), "-screen", "none",
            "-var", "plugin", a.plugin, "-var", "data", data, "-var", "result", result, "-var", "dt", repr(dt)]
        for name, value in shared.items():
            command += ["-var", name.replace("-", "_"), value]
        run(command, os.path.join(run_dir, "lammps.out"))
        with open(result) as f:
            results["lammps"].append(json.load(f))
        print(f"seed {seed}: dt {dt:.4g} s; springback powdem {results['powdem'][-len(a.time_step_safeties)]['springback']:.5f}, "
              f"LAMMPS {results['lammps'][-1]['springback']:.5f}", flush=True)

    table, ok = [], True
    for key, label, scale in QUANTITIES:
        p = [r[key] for r in results["powdem"]]
        q = [r[key] for r in results["lammps"]]
        mp, ml = statistics.mean(p), statistics.mean(q)
        sp, sl = statistics.stdev(p), statistics.stdev(q)
        bound = 2 * math.sqrt(sp * sp / len(p) + sl * sl / len(q))
        compared = key in COMPARED
        within = abs(ml - mp) <= bound
        ok = ok and (within or not compared)
        table.append({"quantity": key, "label": label, "powdem_mean": mp, "powdem_std": sp, "lammps_mean": ml,
                      "lammps_std": sl, "difference": ml - mp, "bound": bound, "compared": compared,
                      "within": within, "powdem": p, "lammps": q, "scale": scale})

    report = {"particles": a.particles, "seeds": a.seeds, "ranks": a.ranks, "inputs": shared,
              "time_step_safeties": a.time_step_safeties,
              "criterion": "|mean_lammps - mean_powdem| <= 2 sqrt(s_powdem^2/n_powdem + s_lammps^2/n_lammps)",
              "quantities": table, "all_within": ok}
    lines = [f"Isostatic experiment, {a.particles} particles, seeds {' '.join(map(str, a.seeds))}; powdem-compact at "
             f"time-step safeties {' '.join(f'{x:g}' for x in a.time_step_safeties)}, LAMMPS on {a.ranks} rank(s) at the "
             f"first one's step: mean +- standard deviation over the runs.", "",
             "| quantity | powdem-compact | LAMMPS + pair_style powdem | difference | bound (2 s.e.) | |",
             "|---|---|---|---|---|---|"]
    for t in table:
        s = t["scale"]
        verdict = ("within" if t["within"] else "OUTSIDE") if t["compared"] else "(not compared)"
        lines.append(f"| {t['label']} | {t['powdem_mean'] * s:.5g} +- {t['powdem_std'] * s:.2g} | "
                     f"{t['lammps_mean'] * s:.5g} +- {t['lammps_std'] * s:.2g} | {t['difference'] * s:+.3g} | "
                     f"{t['bound'] * s:.3g} | {verdict} |")
    for name, text in (("comparison.json", json.dumps(report, indent=2) + "\n"), ("comparison.md", "\n".join(lines) + "\n")):
        # Written whole or not at all: a temporary file renamed into place.
        fd, tmp = tempfile.mkstemp(dir=a.out, prefix="." + name)
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, os.path.join(a.out, name))
    print("\n".join(lines))
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
