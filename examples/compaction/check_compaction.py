#!/usr/bin/env python3
"""CTest checks of compaction_demo (powdem examples/compaction, label `example`).

  check_compaction.py run --exe EXE --dir DIR [--cohesionless] [-- extra demo arguments]
      runs the demo in a fresh DIR and checks its exit code, history.csv, summary.json, the plot
      (when matplotlib is importable and --no-plot was not passed) and the physics of the summary.
  check_compaction.py arguments --exe EXE --dir DIR
      bad arguments exit with 2 and name the option; --help documents the rate and the mass scaling.
"""

import argparse
import csv
import json
import os
import shutil
import subprocess
import sys

FAILURES = []


def check(condition, message):
    print(("ok    " if condition else "FAIL  ") + message)
    if not condition:
        FAILURES.append(message)


def fresh_dir(path):
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(path)


def run_checks(args, extra):
    fresh_dir(args.dir)
    command = [args.exe, "--quiet", "--out-dir", args.dir] + extra
    print("running: " + " ".join(command))
    proc = subprocess.run(command, cwd=args.dir, capture_output=True, text=True, timeout=1200)
    sys.stdout.write(proc.stdout)
    sys.stderr.write(proc.stderr)
    check(proc.returncode == 0, f"exit code 0 (got {proc.returncode})")
    if proc.returncode != 0:
        return
    check(proc.stderr.strip() == "" or "plot skipped" in proc.stderr, "--quiet: no progress on stderr")
    for needle in ("Springback e_u", "Eq. 18", "Eq. 21", "Coordination Z", "Eq. 20", "Tensile failure pressure pf",
                   "Worst quasi-static indicators", "Wall time"):
        check(needle in proc.stdout, f"the printout reports '{needle}'")

    with open(os.path.join(args.dir, "history.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    columns = ["step", "stage", "relative_density", "mean_pressure", "sigma_xx", "sigma_yy", "sigma_zz", "sigma_xy",
               "coordination", "elastic_contact_fraction", "detached_pairs", "unbalanced_force_ratio",
               "kinetic_elastic_ratio", "inertial_number"]
    check(rows and all(c in rows[0] for c in columns), "history.csv has the documented columns")
    steps = [int(r["step"]) for r in rows]
    check(all(b > a for a, b in zip(steps, steps[1:])), "history.csv steps increase")
    order = []
    for r in rows:
        if not order or order[-1] != r["stage"]:
            order.append(r["stage"])
    check(order[-3:] == ["compaction", "unloading", "tension"], f"stages in order (got {order})")
    for r in rows:  # mean pressure is the trace / 3 of the written tensor
        p = float(r["mean_pressure"])
        trace = (float(r["sigma_xx"]) + float(r["sigma_yy"]) + float(r["sigma_zz"])) / 3
        if abs(p - trace) > 1e-6 * max(abs(p), 1.0) + 1e-3:
            check(False, f"mean_pressure = trace/3 at step {r['step']}")
            break

    with open(os.path.join(args.dir, "summary.json")) as f:
        s = json.load(f)
    target = s["options"]["relative_density"]
    d0 = s["compacted"]["relative_density"]
    check(target <= d0 < target + 1e-3, f"compacted to D0 = {d0:.5f} (target {target})")
    check(s["unloaded"]["mean_pressure"] <= 0 and abs(s["unloaded"]["mean_pressure"]) < 1e-3 * s["compacted"]["mean_pressure"],
          "unloading ends at zero mean pressure")
    sb = s["springback"]
    check(sb["simulation"] > 0, f"positive springback e_u = {sb['simulation']:.4g}")
    # Eq. 18 assumes independent, affinely unloading contacts with the mean indentation of Eq. 16;
    # with 400 particles the paper's own simulations land within some tens of per cent of it.
    ratio = sb["simulation"] / sb["eq18_cohesionless"]
    check(0.6 < ratio < 1.6, f"e_u / Eq. 18 = {ratio:.3f} within [0.6, 1.6]")
    c_bar = s["compacted"]["mean_adhesion_parameter"]
    if args.cohesionless:
        check(c_bar == 0, "w = 0: c-bar = 0")
        check(abs(sb["eq21_adhesive"] - sb["eq18_cohesionless"]) < 1e-12, "w = 0: Eq. 21 equals Eq. 18")
        check(s["tension"]["failure_pressure"] < 1e-3 * s["compacted"]["mean_pressure"],
              "w = 0: no tensile strength to speak of")
    else:
        check(0 < c_bar < 0.1, f"c-bar = {c_bar:.3g} in the elastic-unloading regime (0, 0.1)")
        check(sb["eq21_adhesive"] < sb["eq18_cohesionless"], "adhesion reduces the analytical springback (Eq. 21 < Eq. 18)")
        check(0 < sb["eq20_radius_ratio"] < 1, "Eq. 20 has a root")
        pf = s["tension"]["failure_pressure"]
        check(pf > 0, f"tensile failure pressure pf = {pf:.4g} Pa > 0")
        check(1e-7 < s["tension"]["failure_pressure_over_p0"] < 1e-2, "pf/p0 in (1e-7, 1e-2)")
    check(s["unloaded"]["coordination"] < s["compacted"]["coordination"], "unloading loses contacts")
    if s["unloaded"]["coordination"] > 0:
        check(s["tension"]["coordination_end"] < s["unloaded"]["coordination"], "tension loses contacts")
    else:
        check(args.cohesionless, "contacts are left at zero pressure unless w = 0")
    worst = s["unloaded"]["worst_indicators"]
    # The paper's quasi-static threshold is I ~ 1e-3; the unloading near 10 % of P0 reaches a little above.
    check(worst["inertial_number"] is not None and worst["inertial_number"] < 1e-2,
          f"unloading quasi-static: worst inertial number {worst['inertial_number']}")
    check(worst["unbalanced_force_ratio"] is not None and worst["unbalanced_force_ratio"] < 0.05,
          f"unloading near equilibrium: worst unbalanced force ratio {worst['unbalanced_force_ratio']}")

    if "--no-plot" not in extra:
        have_matplotlib = subprocess.run([sys.executable, "-c", "import matplotlib"], capture_output=True).returncode == 0
        png = os.path.join(args.dir, "pressure_density.png")
        if have_matplotlib:
            check(os.path.isfile(png) and os.path.getsize(png) > 10000, "pressure_density.png written")
        else:
            check("matplotlib is not available" in proc.stderr, "without matplotlib the plot is skipped with a message")


def argument_checks(args):
    fresh_dir(args.dir)
    cases = [
        (["--relative-density", "1.2"], "--relative-density"),
        (["--strain-rate", "-300"], "--strain-rate"),
        (["--particles", "many"], "--particles"),
        (["--mass-scaling", "0.5"], "--mass-scaling"),
        (["--no-such-option"], "--no-such-option"),
    ]
    for argv, name in cases:
        proc = subprocess.run([args.exe] + argv, cwd=args.dir, capture_output=True, text=True, timeout=60)
        check(proc.returncode == 2 and name in (proc.stderr + proc.stdout),
              f"{' '.join(argv)}: exit 2 naming {name} (got {proc.returncode}: {proc.stderr.strip()[:120]})")
    # A run that cannot stay physical stops with the simulation's own message and exit code 1.
    proc = subprocess.run([args.exe, "--quiet", "--no-plot", "--particles", "50", "--strain-rate", "1e6"], cwd=args.dir,
                          capture_output=True, text=True, timeout=120)
    check(proc.returncode == 1 and "simulation stopped at step" in proc.stderr,
          f"an impossible strain rate: exit 1 with the SimulationFailure message (got {proc.returncode}: "
          f"{proc.stderr.strip()[:160]})")
    proc = subprocess.run([args.exe, "--help"], cwd=args.dir, capture_output=True, text=True, timeout=60)
    text = " ".join(proc.stdout.split())
    check(proc.returncode == 0, "--help exits with 0")
    check("magnitude" in text and "isostatic strain rate" in text, "--help: --strain-rate is the magnitude of the isostatic rate")
    check("multiplying every particle's mass" in text and "inertia" in text, "--help: the mass scaling multiplies inertia")
    check(os.listdir(args.dir) == [], "no output written for bad arguments or --help")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("mode", choices=["run", "arguments"])
    parser.add_argument("--exe", required=True)
    parser.add_argument("--dir", required=True)
    parser.add_argument("--cohesionless", action="store_true")
    argv = sys.argv[1:]
    extra = []
    if "--" in argv:  # everything after -- goes to the demo
        extra = argv[argv.index("--") + 1:]
        argv = argv[:argv.index("--")]
    args = parser.parse_args(argv)
    if args.mode == "run":
        run_checks(args, extra)
    else:
        argument_checks(args)
    if FAILURES:
        print(f"{len(FAILURES)} check(s) failed", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
