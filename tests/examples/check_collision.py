#!/usr/bin/python3
"""Integration checks of the collision example (examples/collision), registered with CTest by
examples/collision/CMakeLists.txt under the label `example`. The references are computed here in
plain Python from docs/theory.md sections 2 and 9, independently of powdem's C++ code.

  check_collision.py hertz           --exe E --dir D   Hertz: e = 1, contact time and overlap (closed forms)
  check_collision.py dashpot         --exe E --dir D   Hertz + Tsuji dashpot: the set e at every speed
  check_collision.py elastic-plastic --exe E --dir D   the paper's law: e = 1 below v_y, below 1 above, v^(-1/4)
  check_collision.py bad-arguments   --exe E --dir D   bad options: exit 2, the option named, nothing written

Standard library only. Exit code 0 when every check passes, 1 otherwise (all failures listed).
"""

import argparse
import csv
import math
import shutil
import subprocess
import sys
from pathlib import Path

E, NU, RHO, R, SIGMA, C2 = 120e9, 0.34, 7800.0, 150e-6, 400e6, 1.43  # the Fig. 3 material (theory.md section 8)
E_PQ = 1.0 / (2 * (1 - NU * NU) / E)
R_PQ = R / 2
M_PQ = RHO * 4.0 / 3.0 * math.pi * R ** 3 / 2

failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def first_line(text):
    lines = text.strip().splitlines()
    return lines[0][:140] if lines else ""


def run(exe, args, out):
    if out.exists():
        shutil.rmtree(out)
    return subprocess.run([exe] + args + ["--out", str(out), "--no-plot"], capture_output=True, text=True)


def rows(out):
    with open(out / "collision.csv", newline="") as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def case_hertz(exe, out):
    speeds = [1e-3, 0.1, 10.0]
    p = run(exe, ["--law", "hertz", "--velocities", ",".join(map(str, speeds))], out)
    check(p.returncode == 0, f"hertz runs (exit {p.returncode}: {p.stderr.strip()})")
    if p.returncode:
        return
    t_const = 0.8 * math.gamma(0.4) * math.gamma(0.5) / math.gamma(0.9)  # (4/5) B(2/5, 1/2)
    for r in rows(out):
        v = r["velocity"]
        h_max = (15 * M_PQ * v * v / (16 * E_PQ * math.sqrt(R_PQ))) ** 0.4
        check(abs(r["restitution"] - 1) < 1e-6, f"v = {v}: e = {r['restitution']} is 1 (elastic)")
        check(abs(r["max_overlap"] / h_max - 1) < 1e-6, f"v = {v}: h_max {r['max_overlap']} against {h_max}")
        check(abs(r["contact_time"] / (t_const * h_max / v) - 1) < 5e-4, f"v = {v}: t_c {r['contact_time']} against {t_const * h_max / v}")


def case_dashpot(exe, out):
    for e in (0.2, 0.7):
        p = run(exe, ["--law", "hertz", "--restitution", str(e), "--velocities", "1e-4,0.01,1,30"], out)
        check(p.returncode == 0, f"hertz + dashpot e = {e} runs (exit {p.returncode}: {p.stderr.strip()})")
        if p.returncode:
            continue
        for r in rows(out):
            # 4000 steps per contact: the half-step velocity's error, measured 5e-5 at e = 0.1.
            check(abs(r["restitution"] - e) < 1e-4, f"e = {e}, v = {r['velocity']}: rebounds at {r['restitution']}")
    # With the elastic-plastic law the dashpot adds to the plastic loss: below the set e above v_y.
    p = run(exe, ["--law", "elastic-plastic", "--restitution", "0.8", "--velocities", "1,30"], out)
    check(p.returncode == 0, "elastic-plastic + dashpot runs")
    if p.returncode == 0:
        below, above = rows(out)
        check(abs(below["restitution"] - 0.8) < 1e-4, f"below v_y: the set e ({below['restitution']})")
        check(above["restitution"] < 0.8 * 0.5, f"at 30 m/s: the plastic loss and the dashpot ({above['restitution']})")


def case_elastic_plastic(exe, out):
    h_y = R_PQ * (9 * math.pi * C2 * SIGMA / (2 * E_PQ)) ** 2
    v_y = math.sqrt(16 * E_PQ * math.sqrt(R_PQ) * h_y ** 2.5 / (15 * M_PQ))  # 1/2 m v^2 = Hertz's work to h_y
    speeds = [0.5 * v_y, 0.99 * v_y, 2 * v_y, 10 * v_y, 30 * v_y]
    p = run(exe, ["--law", "elastic-plastic", "--work-of-adhesion", "0", "--velocities", ",".join(f"{v:.10g}" for v in speeds)], out)
    check(p.returncode == 0, f"elastic-plastic runs (exit {p.returncode}: {p.stderr.strip()})")
    if p.returncode:
        return
    rs = rows(out)
    for r in rs:
        check(abs(r["velocity_over_yield_speed"] * v_y / r["velocity"] - 1) < 1e-9, f"v_y = {v_y:.6g} m/s as theory.md gives it")
    check(all(abs(r["restitution"] - 1) < 1e-6 for r in rs[:2]), "below v_y the law is Hertz: e = 1")
    check(rs[2]["restitution"] > rs[3]["restitution"] > rs[4]["restitution"], "above v_y e falls with the speed")
    slope = math.log(rs[4]["restitution"] / rs[3]["restitution"]) / math.log(3)
    check(abs(slope + 0.25) < 0.03, f"d ln e / d ln v between 10 and 30 v_y = {slope:.4f}, towards Thornton's -1/4")
    check(all(r["separation_overlap"] > 0 for r in rs[2:]), "plastic impacts leave a permanent dent")


def case_bad_arguments(exe, out):
    cases = [
        (["--velocities", "1"], "--law"),
        (["--law", "hertz"], "--velocities"),
        (["--law", "hertz", "--velocities", "1,-2"], "--velocities"),
        (["--law", "hertz", "--velocities", "1,nan"], "--velocities"),
        (["--law", "hertz", "--velocities", "1", "--restitution", "0"], "--restitution"),
        (["--law", "hertz", "--velocities", "1", "--restitution", "1.5"], "--restitution"),
        (["--law", "hertz", "--velocities", "1", "--work-of-adhesion", "1"], "--work-of-adhesion"),
        (["--law", "elastic-plastic", "--velocities", "1", "--poisson-ratio", "0.5"], "--poisson-ratio"),
        (["--law", "plastic", "--velocities", "1"], "--law"),
        (["--law", "hertz", "--velocities", "1", "--steps-per-contact", "2"], "--steps-per-contact"),
    ]
    for args, option in cases:
        p = run(exe, args, out)
        check(p.returncode == 2 and option in p.stderr, f"{' '.join(args)}: exit {p.returncode}, names {option}: {first_line(p.stderr)}")
        check(not (out / "collision.csv").exists(), f"{' '.join(args)}: nothing written")
    # Overlaps beyond the laws' range stop the run (exit 1) and write nothing.
    p = run(exe, ["--law", "hertz", "--youngs-modulus", "1e6", "--velocities", "1,100"], out)
    check(p.returncode == 1 and "100" in p.stderr and not (out / "collision.csv").exists(),
          f"an overlap beyond 0.5 R: exit {p.returncode}, says where, nothing written: {first_line(p.stderr)}")
    # A folder holding a run is refused without --force, and replaced with it.
    p = subprocess.run([exe, "--law", "hertz", "--velocities", "1", "--out", str(out), "--no-plot"], capture_output=True, text=True)
    first = (out / "collision.csv").read_text() if p.returncode == 0 else None
    p = subprocess.run([exe, "--law", "hertz", "--velocities", "2", "--out", str(out), "--no-plot"], capture_output=True, text=True)
    check(p.returncode == 2 and "--force" in p.stderr and (out / "collision.csv").read_text() == first,
          "a second run into the folder is refused, the first run's file kept")
    p = subprocess.run([exe, "--law", "hertz", "--velocities", "2", "--out", str(out), "--no-plot", "--force"], capture_output=True, text=True)
    check(p.returncode == 0 and rows(out)[0]["velocity"] == 2, "--force replaces it")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("case", choices=["hertz", "dashpot", "elastic-plastic", "bad-arguments"])
    ap.add_argument("--exe", required=True)
    ap.add_argument("--dir", required=True)
    a = ap.parse_args()
    out = Path(a.dir)
    out.parent.mkdir(parents=True, exist_ok=True)
    {"hertz": case_hertz, "dashpot": case_dashpot, "elastic-plastic": case_elastic_plastic,
     "bad-arguments": case_bad_arguments}[a.case](a.exe, out)
    if failures:
        print(f"{len(failures)} check(s) failed", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
