#!/usr/bin/python3
"""Integration tests of powdem-compact (CTest label `example`), one case per call:

    check_compact.py CASE --exe powdem-compact --sweep sweep.py --dir SCRATCH

Each case runs the tool at a small size (150-200 particles, D0 = 0.75) in a fresh folder and checks
its exit code, its files and the physics of its summary. The physical checks are order-of-magnitude
bounds on purpose (a 150-particle compact is noisy); the sizes that reproduce the paper are in
docs/validation.md. What each check proves is said next to it.
"""
import argparse
import csv
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

# The constant-rate protocol with its gas phase (the defaults before issue 15): 10x faster than the quasi-static
# default; the quasi-static protocol is checked by onset.py --quick (label validation).
FAST_PROTOCOL = "--compaction-control constant --gas-rate-factor 10"
SMALL = ["--particles", "150", "--relative-density", "0.75", "--seed", "3", "--quiet", "--compaction-control", "constant", "--gas-rate-factor", "10"]
HISTORY_COLUMNS = ["step", "relative_density", "mean_pressure", "coordination", "elastic_contact_fraction",
                   "snapped_contacts", "strain_xx", "strain_yy", "strain_zz", "stress_xx", "stress_yy", "stress_zz",
                   "kinetic_energy_ratio"]
SUMMARY_KEYS = ["relative_density_initial", "relative_density_unloaded", "springback", "springback_eq18",
                "springback_eq19", "springback_eq21", "cbar", "coordination_before_unloading", "coordination_unloaded",
                "contact_loss", "contact_radius_ratio_unloaded", "tensile_failure_pressure", "pf_over_p0",
                "first_plastic_density", "quasi_static_worst", "inputs", "law"]
failures = []


def check(condition, what):
    print(("ok    " if condition else "FAIL  ") + what)
    if not condition:
        failures.append(what)


def run(exe, out, *options, expect=0):
    cmd = [exe, *SMALL, "--out", str(out), *options]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != expect:
        print(r.stdout[-3000:], r.stderr[-3000:], sep="\n")
        sys.exit(f"FAIL  {' '.join(cmd)} exited with {r.returncode}, expected {expect}")
    return r


def summary(out):
    return json.loads((Path(out) / "summary.json").read_text())


def history(out):
    with open(Path(out) / "history.csv", newline="") as f:
        return list(csv.DictReader(f))


def check_files(out, plots):
    rows = history(out)
    check(len(rows) > 20, f"history.csv has {len(rows)} rows")
    check(all(c in rows[0] for c in HISTORY_COLUMNS), "history.csv has every required column")
    j = summary(out)
    check(all(k in j for k in SUMMARY_KEYS), "summary.json has every required key")
    check((Path(out) / "scene.toml").is_file(), "scene.toml echoes the resolved options")
    # The compaction never decompacts: D rises monotonically through gas and compaction rows.
    d = [float(r["relative_density"]) for r in rows if r["stage"] in ("gas", "compaction")]
    check(all(b >= a for a, b in zip(d, d[1:])), "relative density rises monotonically during compaction")
    for p in plots:
        # The plots need matplotlib (a scripts/ dependency); they are checked when it is importable.
        if importable("matplotlib"):
            check((Path(out) / p).is_file() and (Path(out) / p).stat().st_size > 10000, f"{p} written")
    return j


def importable(module):
    return subprocess.run([sys.executable, "-c", f"import {module}"], capture_output=True).returncode == 0


def check_unloading_physics(j, adhesive=True):
    e, e18 = j["springback"], j["springback_eq18"]
    # Springback is an expansion, of the order of Eq. 18's (the paper and docs/validation.md: within
    # ~25 % at 400 particles; a factor 2 either way is far outside what a working run gives).
    check(e > 0, f"springback {e:.4g} > 0")
    if e18 is not None:
        check(0.5 < e / e18 < 2, f"springback / Eq. 18 = {e / e18:.3f} within (0.5, 2)")
    check(j["relative_density_unloaded"] < j["relative_density_initial"], "the compact is less dense once unloaded")
    # Unloading loses contacts (Z0 - Z > 0): the elastic recovery opens the weakest contacts.
    check(j["coordination_unloaded"] < j["coordination_before_unloading"],
          f"Z after unloading {j['coordination_unloaded']:.3f} below Z0 {j['coordination_before_unloading']:.3f}")
    check(abs(j["contact_loss"] - (j["coordination_before_unloading"] - j["coordination_unloaded"])) < 1e-12,
          "contact_loss = Z0 - Z_unloaded")
    if adhesive:
        x = j["contact_radius_ratio_unloaded"]
        check(x is not None and 0 < x < 1, f"a/a0 after unloading {x} in (0, 1)")
        check(j["cbar"] > 0, f"c-bar {j['cbar']:.3g} > 0 with adhesion")
    check(j["first_plastic_density"] is None or j["first_plastic_density"] < j["relative_density_initial"],
          "the first plastic contact forms before D0")


def check_vtk(out):
    particles = sorted((out / "vtk").glob("particles_*.vtk"))
    contacts = sorted((out / "vtk").glob("contacts_*.vtk"))
    check(len(particles) >= 2 and len(particles) == len(contacts), f"{len(particles)} VTK snapshots of particles and contacts")
    text = particles[-1].read_text().split("\n")
    check(text[0].startswith("# vtk DataFile") and "POINTS 150 double" in text, "particles file: legacy VTK with 150 points")
    for field in ("SCALARS radius", "SCALARS species", "SCALARS coordination", "SCALARS image", "VECTORS velocity",
                  "VECTORS fluctuating_velocity", "VECTORS force"):
        check(any(line.startswith(field) for line in text), f"particles file has {field}")
    lines = contacts[-1].read_text()
    check("CELL_TYPES" in lines and "SCALARS normal_force" in lines and "SCALARS state" in lines, "contacts file: lines with force and state")
    # The LAMMPS-style dumps (tests/readers reads one back with ASE): one per VTK snapshot.
    dumps = sorted((out / "dump").glob("dump_*.lammpstrj"))
    check(len(dumps) == len(particles), f"{len(dumps)} dump snapshots beside the {len(particles)} VTK ones")
    if dumps:
        d = dumps[-1].read_text().split("\n")
        check(d[2] == "ITEM: NUMBER OF ATOMS" and d[3] == "150", "dump: 150 atoms")
        check(any(line.startswith("ITEM: ATOMS id type radius mass x y z ix iy iz vx vy vz") for line in d),
              "dump: ids, positions, image counters and velocities")


def case_isostatic(a):
    out = a.dir / "run"
    run(a.exe, out, "--vtk-every", "10000", "--dump-every", "10000")
    check_vtk(out)
    j = check_files(out, ["pressure_density.png", "onset.png"])
    check("ElasticPlasticAdhesive<paper>" in j["law"] and "CoulombFriction" in j["law"], "the full law was assembled")
    check_unloading_physics(j)
    # Adhesive necks give the compact a tensile strength: pf > 0, far below p0 (pf/p0 ~ 1e-5 - 1e-4).
    check(j["tensile_failure_pressure"] > 0, f"pf = {j['tensile_failure_pressure']:.4g} Pa > 0")
    check(1e-7 < j["pf_over_p0"] < 1e-2, f"pf/p0 = {j['pf_over_p0']:.3g} within (1e-7, 1e-2)")
    rows = history(out)
    check(any(float(r["mean_pressure"]) < 0 for r in rows if r["stage"] == "tension"), "tension rows are tensile")


def case_closed_die(a, kind):
    out = a.dir / "run"
    run(a.exe, out, "--experiment", "closed-die", "--unloading", kind)
    j = check_files(out, ["pressure_density.png", "stress_strain.png"])
    check_unloading_physics(j)
    # Both directions spring back, and the ratio is defined (axial over transverse).
    check(j["springback_axial"] > 0 and j["springback_transverse"] > 0, "axial and transverse springback > 0")
    r = j["springback_axial_over_transverse"]
    check(r is not None and 0.2 < r < 5, f"axial/transverse = {r} within (0.2, 5)")
    check(j["tensile_failure_pressure"] is None, "no tension stage in the closed die")
    rows = history(out)
    # The die holds x1 and x2: their strains stay zero through the compaction.
    comp = [r for r in rows if r["stage"] == "compaction"]
    check(max(abs(float(r["strain_xx"])) + abs(float(r["strain_yy"])) for r in comp) < 1e-12, "x1, x2 held during compaction")


def case_composite(a):
    out = a.dir / "run"
    run(a.exe, out, "--hard-fraction", "0.2")
    j = check_files(out, ["pressure_density.png"])
    check_unloading_physics(j)
    check(abs(j["hard_volume_fraction_phi2"] - 0.2 * j["relative_density_initial"]) < 1e-12, "Phi2 = f2 D0")
    check(j["tensile_failure_pressure"] > 0, "the composite has a tensile strength")


def case_pair_friction(a):
    # The per-pair table end to end: soft-hard contacts without friction, hard-hard ones at 0.3, and
    # a frictionless compaction (the pairs' friction from D0 on); the scene records all three.
    out = a.dir / "run"
    run(a.exe, out, "--hard-fraction", "0.2", "--friction-soft-hard", "0", "--friction-hard-hard", "0.3",
        "--compaction-friction", "0", "--no-plot")
    j = check_files(out, [])
    check("soft-hard 0, hard-hard 0.3, 0 during compaction" in j["law"], f"the law names the per-pair friction: {j['law']}")
    check_unloading_physics(j)
    scene = (out / "scene.toml").read_text()
    for line in ("friction-soft-hard = 0.0", "friction-hard-hard = 0.3", "compaction-friction = 0.0"):
        check(line in scene, f"scene.toml: {line}")
    # (Where it jams is the physics of docs/validation.md, at the quasi-static protocol; this small
    # run's fast gas phase would not show it. The engine's tests check the friction per pair.)


def case_polydisperse(a):
    # --radius-distribution end to end: a log-normal powder (sigma 0.25 of ln r) compacts, unloads and
    # reports the radii it realised; a bad distribution is refused by name before anything is written.
    out = a.dir / "run"
    run(a.exe, out, "--radius-distribution", "lognormal:0.25", "--no-plot")
    j = check_files(out, [])
    r = j["radii"]
    radius = j["inputs"]["radius"]
    check(j["inputs"]["radius_distribution"] == "lognormal:0.25" and r["distribution"] == "lognormal:0.25",
          "the distribution is recorded in the inputs and beside the realised radii")
    # Truncated at 3 sigma: every radius within R e^(+-0.75); 150 draws of ln r: the median within
    # 0.1 of R in ln (4 standard errors of the median, 1.25 sigma / sqrt(150) = 0.026).
    check(radius * math.exp(-0.75) * (1 - 1e-12) <= r["min"] < r["max"] <= radius * math.exp(0.75) * (1 + 1e-12),
          f"radii in [R e^-0.75, R e^0.75]: [{r['min']:.4g}, {r['max']:.4g}]")
    check(abs(math.log(r["r50"] / radius)) < 0.1, f"the realised median {r['r50']:.4g} is near R = {radius:.4g}")
    check(0.18 < r["standard_deviation"] / r["mean"] < 0.32, f"the spread is sigma ~ 0.25: {r['standard_deviation'] / r['mean']:.3f}")
    check(r["r50_volume"] > r["r50"], "the volume median lies above the number median")
    check_unloading_physics(j)
    run(a.exe, a.dir / "bad", "--radius-distribution", "lognormal:3", expect=2)
    check(not (a.dir / "bad").exists(), "a refused distribution writes nothing")


def case_cohesionless(a):
    out = a.dir / "run"
    run(a.exe, out, "--work-of-adhesion", "0", "--friction", "0", "--no-plot")
    j = check_files(out, [])
    check("ElasticPlasticAdhesive<none>" in j["law"] and "no tangential force" in j["law"], "w = 0, mu = 0: the lean law")
    check(j["cbar"] == 0, "c-bar = 0 without adhesion")
    check(j["springback_eq21"] == j["springback_eq18"], "Eq. 21 reduces to Eq. 18 at c = 0")
    check_unloading_physics(j, adhesive=False)


def case_elastic(a):
    out = a.dir / "run"
    run(a.exe, out, "--yield-stress", "inf", "--friction", "0", "--work-of-adhesion", "0", "--relative-density", "0.68",
        "--no-plot")
    j = check_files(out, [])
    check(j["law"].startswith("Hertz"), f"every particle elastic: Hertz alone ({j['law'][:40]})")
    check(j["springback_eq18"] is None, "no plastic springback formula for an elastic compact")
    # An elastic compact springs back to about random close packing (~0.64): nothing is remembered.
    check(0.60 < j["relative_density_unloaded"] < 0.67, f"unloaded D = {j['relative_density_unloaded']:.4f} near 0.64")


def without_timing(j):
    j = dict(j)
    j.pop("performance")
    j["stages"] = [{k: v for k, v in s.items() if k != "wall"} for s in j["stages"]]
    return j


def case_resume(a):
    ref, cut = a.dir / "reference", a.dir / "interrupted"
    run(a.exe, ref, "--checkpoint-every", "4000", "--no-plot")
    r = run(a.exe, cut, "--checkpoint-every", "4000", "--stop-after", "20000", "--no-plot", expect=4)
    check("--resume" in r.stdout, "a stopped run says how to continue")
    check(not (cut / "summary.json").exists(), "a stopped run writes no summary")
    # A changed physical input is refused, naming the field.
    r = run(a.exe, cut, "--checkpoint-every", "4000", "--resume", "--friction", "0.2", expect=2)
    check("friction" in r.stderr, "resuming with another scene names the field")
    run(a.exe, cut, "--checkpoint-every", "4000", "--resume", "--no-plot")
    # Bit-identical continuation: every number of the summary (timings aside) is equal.
    check(without_timing(summary(ref)) == without_timing(summary(cut)), "the resumed run's summary equals the uninterrupted one")
    check((ref / "history.csv").read_text() == (cut / "history.csv").read_text(), "and so does history.csv")


def case_threads(a):
    one, two = a.dir / "one", a.dir / "two"
    run(a.exe, one, "--threads", "1", "--no-plot")
    run(a.exe, two, "--threads", "2", "--no-plot")
    # The engine sums forces per particle in a fixed order whatever the thread count: the two
    # runs are the same run, number for number.
    check(without_timing(summary(one)) == without_timing(summary(two)), "2 threads give the 1-thread summary exactly")
    check((one / "history.csv").read_text() == (two / "history.csv").read_text(), "and the same history.csv")


def case_compacted_reuse(a):
    first, reused, alone = a.dir / "first", a.dir / "reused", a.dir / "alone"
    ckpt = a.dir / "compacted.ckpt"
    run(a.exe, first, "--work-of-adhesion", "0.5", "--save-compacted", str(ckpt), "--no-plot")
    run(a.exe, reused, "--work-of-adhesion", "5", "--from-compacted", str(ckpt), "--no-plot")
    run(a.exe, alone, "--work-of-adhesion", "5", "--no-plot")
    # Adhesion does not act during compaction: a w = 5 run from the w = 0.5 compaction is the w = 5 run.
    check(without_timing(summary(reused)) == without_timing(summary(alone)), "a run from a shared compaction equals a full run")
    check(summary(reused)["cbar"] > 5 * summary(first)["cbar"], "c-bar scales with w (Eq. 6)")
    # A compaction of another scene is refused, naming the field.
    r = run(a.exe, a.dir / "bad", "--from-compacted", str(ckpt), "--particles", "160", expect=2)
    check("particles" in r.stderr, "a mismatched compacted state names the field")


def case_bad_input(a):
    a.dir.mkdir(parents=True, exist_ok=True)
    cases = []
    unknown = a.dir / "unknown.toml"
    unknown.write_text("particles = 100\nyoung-modulus = 1e9\n")
    cases.append((["--scene", str(unknown)], "young-modulus"))
    out_of_range = a.dir / "range.toml"
    out_of_range.write_text("poisson-ratio = 0.7\n")
    cases.append((["--scene", str(out_of_range)], "poisson-ratio"))
    cases.append((["--relative-density", "0.5"], "relative-density"))
    cases.append((["--experiment", "triaxial"], "experiment"))
    cases.append((["--stop-after", "100"], "checkpoint-every"))
    cases.append((["--resume"], "checkpoint"))
    cases.append((["--from-compacted", str(a.dir / "missing.ckpt")], "from-compacted"))
    cases.append((["--precision", "float", "--friction", "0"], "precision"))
    cases.append((["--precision", "half"], "precision"))
    # Impacts at 30 1/s x 2R yield contacts of 1200 GPa particles in the gas (the bound is 3.1 1/s).
    cases.append((["--compaction-control", "inertial", "--youngs-modulus", "1.2e12", "--approach-rate", "30"], "approach-rate"))
    for options, name in cases:
        r = subprocess.run([a.exe, "--out", str(a.dir / "out"), *options], capture_output=True, text=True)
        check(r.returncode == 2 and name in (r.stderr + r.stdout), f"{' '.join(options)}: exit 2 naming '{name}'")
    # The command line overrides the scene file.
    scene = a.dir / "scene.toml"
    scene.write_text("particles = 20000\n")
    out = a.dir / "override"
    run(a.exe, out, "--scene", str(scene), "--particles", "150", "--no-plot")
    check(summary(out)["inputs"]["particles"] == 150, "the command line overrides the scene file")


def case_float(a):
    # --precision float: the same experiment on powdem's laws and Simulation in float. The default
    # taper (0.01 x the rate) moves the cell by |L| dt ~ 4e-8 per step, below float's resolution:
    # the run must stop with an error naming the remedy, not hang at P > 0.
    r = run(a.exe, a.dir / "taper", "--precision", "float", "--no-plot", expect=1)
    check("final-rate-factor" in r.stderr and "precision" in r.stderr, "float at the default taper: exit 1 naming the remedy")
    ref, single = a.dir / "double", a.dir / "float"
    run(a.exe, ref, "--final-rate-factor", "1", "--no-plot")
    run(a.exe, single, "--final-rate-factor", "1", "--precision", "float", "--no-plot")
    jd, jf = summary(ref), summary(single)
    check("in float" in jf["law"] and jf["inputs"]["precision"] == "float", "the float run says so in law and inputs")
    check_unloading_physics(jf)
    # pf is not checked here: with the taper off the packing rings at P = 0 by ~9 kPa (the range
    # of the settling hold), above this 150-particle compact's pf, so both precisions report the
    # tension as unresolved rather than a minimum of the ringing (docs/validation.md).
    check(jf["tension"]["stopped_because"] == jd["tension"]["stopped_because"], "float and double end the tension alike")
    # The float run starts from the double run's packing (rounded) and its trajectory diverges from
    # the double one as any perturbation does in a packing: its springback differs by trajectory
    # scatter, measured at 0.2-0.3 % at 400 particles and below the seed-to-seed scatter (~1 % at
    # 400 particles, ~2 % at 150 by 1/sqrt(N)). 5 % is about twice that scatter at this size; a
    # float run whose cell loses increments (the error case above) is off by far more.
    rel = abs(jf["springback"] / jd["springback"] - 1)
    check(rel < 0.05, f"float springback {jf['springback']:.5g} within 5 % of double {jd['springback']:.5g} ({100 * rel:.2f} %)")
    # The compaction stops at the first step with D >= D0: one step's overshoot is 3 |L| dt ~ 1e-5.
    check(abs(jf["relative_density_initial"] - jd["relative_density_initial"]) < 1e-4, "both compacted to the same D0")


def case_sweep(a):
    if shutil.which("parallel") is None:
        sys.exit("FAIL  GNU parallel is not installed (scripts/test installs Debian's `parallel`)")
    out = a.dir / "sweep"
    r = subprocess.run([sys.executable, a.sweep, "run", "--exe", a.exe, "--out", str(out), "--set", "quick", "--particles", "150",
                        "--jobs", "2", "--extra", FAST_PROTOCOL], capture_output=True, text=True)
    print(r.stdout[-2000:], r.stderr[-2000:])
    check(r.returncode == 0, "the quick sweep runs through GNU parallel")
    with open(out / "sweep.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    check(len(rows) == 5, f"sweep.csv has the 5 runs of --set quick ({len(rows)})")
    lines = (out / "jobs" / "unload.txt").read_text().splitlines()
    check(len(lines) == 2 and all("--from-compacted" in line for line in lines), "phase 2 reuses the compacted states")
    check("sbatch" in (out / "jobs" / "slurm_submit.sh").read_text(), "a Slurm submission script is written")
    iso = {float(r["work_of_adhesion"]): r for r in rows if r["experiment"] == "isostatic" and float(r["hard_fraction"]) == 0}
    # Ten times the work of adhesion, ten times c-bar (Eq. 6 is linear in w) on the shared compaction.
    check(abs(float(iso[5.0]["cbar"]) / float(iso[0.5]["cbar"]) - 10) < 1e-9, "c-bar is linear in w on a shared compaction")
    # The real tool's summaries count as done (every key the sweep reads, as it reads them): a second
    # run plans no job and collects the same table.
    r = subprocess.run([sys.executable, a.sweep, "run", "--exe", a.exe, "--out", str(out), "--set", "quick", "--particles", "150",
                        "--jobs", "2", "--extra", FAST_PROTOCOL], capture_output=True, text=True)
    check(r.returncode == 0 and (out / "jobs" / "compact.txt").read_text() == "" and (out / "jobs" / "unload.txt").read_text() == "",
          f"a second run of the finished sweep plans no job ({r.stderr.strip()[-300:]})")
    with open(out / "sweep.csv", newline="") as f:
        check(list(csv.DictReader(f)) == rows, "and collects the same sweep.csv")
    if importable("matplotlib"):
        for name in ("fig5_springback.png", "fig7_radius_ratio.png", "fig8_tensile_strength.png", "fig10_axial_transverse.png",
                     "fig11_composite_springback.png"):
            check((out / "figures" / name).is_file(), f"figure {name}")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("case")
    p.add_argument("--exe", required=True)
    p.add_argument("--sweep", required=True)
    p.add_argument("--dir", required=True, type=Path)
    a = p.parse_args()
    shutil.rmtree(a.dir, ignore_errors=True)
    a.dir.mkdir(parents=True)
    cases = {"isostatic": case_isostatic, "closed_die_proportional": lambda a: case_closed_die(a, "proportional"),
             "closed_die_non_proportional": lambda a: case_closed_die(a, "non-proportional"), "composite": case_composite,
             "pair_friction": case_pair_friction,
             "polydisperse": case_polydisperse,
             "cohesionless": case_cohesionless, "elastic": case_elastic, "resume": case_resume,
             "compacted_reuse": case_compacted_reuse, "threads": case_threads, "bad_input": case_bad_input, "sweep": case_sweep,
             "float": case_float}
    cases[a.case](a)
    if failures:
        sys.exit(f"{len(failures)} check(s) failed")
    print("all checks passed")


if __name__ == "__main__":
    main()
