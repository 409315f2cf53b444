#!/usr/bin/python3
"""Integration checks of the contact_curve example (examples/contact_curve), registered with CTest
by examples/contact_curve/CMakeLists.txt under the label `example`.

The reference numbers are computed here from docs/theory.md alone (Eq. 1-6, 9-13, 20), in plain Python,
independently of powdem's C++ code: the paper's Fig. 3 contact (docs/theory.md section 8) is
E = 120 GPa, nu = 0.34, Sigma = 400 MPa, R = 150 um for both spheres, w = 0.5 J/m^2, h0/R = 0.15.

  check_contact_curve.py default  --dir D                   (D holds the output of a run without arguments)
  check_contact_curve.py partial  --dir D --path P          (a run with --path P)
  check_contact_curve.py bad-arguments --exe E --dir D      (runs E itself with bad arguments)
  check_contact_curve.py range-ends --exe E --dir D         (runs E at both ends of every option's range)
  check_contact_curve.py variants --exe E --dir D           (runs E with the other laws and materials)

Standard library only. Exit code 0 when every check passes, 1 otherwise (all failures listed).
"""

import argparse
import csv
import math
import os
import re
import resource
import shutil
import signal
import subprocess
import sys

# ------------------------------------------------------------------------------------------------
# The model, from docs/theory.md (not from powdem).

E, NU, SIGMA, RADIUS, W, H0_OVER_R, C2 = 120e9, 0.34, 400e6, 150e-6, 0.5, 0.15, 1.43
PI = math.pi


class Contact:
    """Two spheres of one material (E, nu, Sigma) with radii r1, r2 and work of adhesion w."""

    def __init__(self, r1=RADIUS, r2=RADIUS, e1=E, e2=E, sigma=SIGMA, w=W, nu=NU):
        self.r = r1 * r2 / (r1 + r2)                                    # Eq. 1
        self.e = 1.0 / ((1 - nu * nu) / e1 + (1 - nu * nu) / e2)         # Eq. 2
        self.sigma = sigma                                              # Eq. 3 (same yield)
        self.p0 = 3 * sigma
        self.w = w
        self.h_ref = H0_OVER_R * r1

    def hertz(self, h):
        return 4.0 / 3.0 * self.e * math.sqrt(self.r) * h ** 1.5 if h > 0 else 0.0

    def yield_indentation(self):
        return self.r * (9 * PI * C2 * self.sigma / (2 * self.e)) ** 2

    def plastic(self, h):                                               # Eq. 4-5
        return 6 * PI * C2 * self.sigma * self.r * h

    def branch(self, h0):
        return Branch(self, h0)


def circular_segment(x):
    """asin(x) - x sqrt(1 - x^2), by its series below x = 0.3 (the direct form cancels there)."""
    if x < 0.3:
        total, term, n = 0.0, 1.0, 0  # term = binom(2n, n) / 4^n x^(2n)
        while True:
            add = 2 * term / (2 * n + 3)
            total += add
            if add < 1e-17 * total:
                break
            term *= (2 * n + 1) / (2 * n + 2) * x * x
            n += 1
        return x ** 3 * total
    return math.asin(x) - x * math.sqrt(1 - x * x)


def bisect(f, lo, hi, iterations=200):
    f_lo = f(lo)
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        if (f(mid) > 0) == (f_lo > 0):
            lo, f_lo = mid, f(mid)
        else:
            hi = mid
    return 0.5 * (lo + hi)


def cube_ratio_root(k):
    """The root in (0, 1) of x^3 / (1 - x^2) = k."""
    return bisect(lambda x: x ** 3 - k * (1 - x * x), 0.0, 1.0)


class Branch:
    """The elastic unloading branch of a contact plastically loaded to h0 (Eq. 6, 9-13, 20)."""

    def __init__(self, contact, h0):
        self.k = contact
        self.h0 = h0
        self.a0 = math.sqrt(2 * C2 * contact.r * h0)
        self.n0 = PI * contact.p0 * self.a0 ** 2
        self.hu0 = 2 * contact.p0 * self.a0 / contact.e                 # Eq. 10, x = 0
        self.c = PI * contact.w * contact.e / ((2 * PI - 4) * contact.p0 ** 2 * self.a0)   # Eq. 6
        self.x_snap = cube_ratio_root(9.0 / 4.0 * (PI - 2) * self.c)   # Eq. 13
        self.x_fail = cube_ratio_root((PI - 2) / 4.0 * self.c)         # section 3 (i)
        s = math.sqrt(2 * self.c * (2 * PI - 4))                        # Eq. 20
        self.x_zero = bisect(lambda x: circular_segment(x) - s * x ** 1.5, 1e-12, 1.0) if self.c > 0 else 0.0

    def x_of(self, h):                                                  # inverse of Eq. 10
        s = (self.h0 - h) / self.hu0
        return math.sqrt(max(0.0, 1 - s * s))

    def overlap(self, x):                                               # Eq. 9-10
        return self.h0 - self.hu0 * math.sqrt(1 - x * x)

    def consistent_overlap(self, x):                                    # section 3 (i)
        return self.overlap(x) - math.sqrt(2 * PI * self.k.w * x * self.a0 / self.k.e)

    def load_without_adhesion(self, x):
        return 2 * self.k.p0 * self.a0 ** 2 * circular_segment(x)

    def load(self, x):                                                  # Eq. 11
        return self.load_without_adhesion(x) - 2 * math.sqrt(2 * PI * self.k.w * self.k.e) * (x * self.a0) ** 1.5

    def pull_off(self):
        return self.load(self.x_snap)


# ------------------------------------------------------------------------------------------------
# Reporting

class Checks:
    def __init__(self, name):
        self.name = name
        self.failures = []
        self.count = 0

    def require(self, ok, what):
        self.count += 1
        print(("  ok    " if ok else "  FAIL  ") + what)
        if not ok:
            self.failures.append(what)
        return ok

    def finish(self):
        if self.failures:
            print(f"{self.name}: {len(self.failures)} of {self.count} checks FAILED")
            return 1
        print(f"{self.name}: all {self.count} checks passed")
        return 0


REQUIRED_COLUMNS = ["h", "N", "a", "state", "h_over_h0", "N_over_N0", "x"]


def read_rows(checks, path):
    if not checks.require(os.path.isfile(path), f"{path} exists"):
        return None
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        header = reader.fieldnames or []
        rows = list(reader)
    checks.require(all(c in header for c in REQUIRED_COLUMNS),
                   f"header {header} has the columns {REQUIRED_COLUMNS}")
    checks.require(len(rows) > 0, f"{len(rows)} data rows")
    for r in rows:
        for key in ("h", "N", "a", "h_over_h0", "N_over_N0", "x"):
            r[key] = float(r[key])
        r["segment"] = int(r.get("segment", 0))
    return rows


def collapse(states):
    out = []
    for s in states:
        if not out or out[-1] != s:
            out.append(s)
    return out


def relative(a, b):
    return abs(a - b) / abs(b) if b != 0 else abs(a)


def matplotlib_available():
    try:
        import matplotlib  # noqa: F401
        return True
    except ImportError:
        return False


def check_png(checks, path):
    if not matplotlib_available():
        print(f"  skip  {path}: matplotlib is not available to {sys.executable}")
        return
    ok = os.path.isfile(path)
    if ok:
        with open(path, "rb") as f:
            ok = f.read(8) == b"\x89PNG\r\n\x1a\n"
        ok = ok and os.path.getsize(path) > 10000
    checks.require(ok, f"{path} is a PNG image (matplotlib is available)")


def check_model_rows(checks, rows, contact, label):
    """Every row against the model: Hertz, plastic, Eq. 11 on unloading (the branch of the running
    maximum h0), Eq. 11 without adhesion when re-formed, zero when apart."""
    h_max = 0.0
    worst = {"elastic": 0.0, "plastic": 0.0, "unloading": 0.0, "reformed": 0.0, "zero": 0.0}
    h_y = contact.yield_indentation()
    for r in rows:
        h, n, state = r["h"], r["N"], r["state"]
        if state == "plastic":
            h_max = max(h_max, h)
        n0 = contact.plastic(max(h_max, contact.h_ref))
        if state == "elastic":
            worst["elastic"] = max(worst["elastic"], abs(n - contact.hertz(h)) / n0)
        elif state == "plastic":
            worst["plastic"] = max(worst["plastic"], abs(n - contact.plastic(h)) / n0)
            if h <= h_y:
                checks.require(False, f"{label}: plastic row at h = {h} below h_y = {h_y}")
        elif state == "unloading":
            b = contact.branch(h_max)
            worst["unloading"] = max(worst["unloading"], abs(n - b.load(b.x_of(h))) / n0)
        elif state == "reformed":
            b = contact.branch(h_max)
            worst["reformed"] = max(worst["reformed"], abs(n - b.load_without_adhesion(b.x_of(h))) / n0)
        else:
            worst["zero"] = max(worst["zero"], abs(n) / n0)
    # Rounding of h near x -> 1 amplifies in the inverse of Eq. 10; 1e-9 N0 is far below any
    # physical feature (the Fig. 3 pull-off load is 5e-4 N0) and far above double round-off.
    for state, err in worst.items():
        checks.require(err <= 1e-9, f"{label}: {state} rows match the model, max |dN|/N0 = {err:.2e} (<= 1e-9)")


def tensile_run(rows, start):
    """Rows from index start on that are unloading with N < 0, until the branch ends."""
    out = []
    for r in rows[start:]:
        if r["state"] != "unloading":
            break
        if r["N"] < 0:
            out.append(r)
    return out


def check_final_branch(checks, rows, contact, h0, label, x_detach=None, overlap_of=None):
    b = contact.branch(h0)
    last_plastic = max(i for i, r in enumerate(rows) if r["state"] == "plastic")
    tensile = tensile_run(rows, last_plastic + 1)
    checks.require(len(tensile) >= 50,
                   f"{label}: {len(tensile)} rows between zero load and the snap (>= 50)")
    if not tensile:
        return
    n_min = min(r["N"] for r in tensile)
    pull_off = b.pull_off()
    checks.require(relative(n_min, pull_off) <= 0.01,
                   f"{label}: min N = {n_min:.8g} N vs exact pull-off N_u(x_snap) = {pull_off:.8g} N "
                   f"(c = {b.c:.4g}, x_snap = {b.x_snap:.6g}): relative {relative(n_min, pull_off):.2e} (<= 1 %)")
    checks.require(relative(n_min / b.n0, -(3 / PI) * (PI - 2) * b.c) <= 0.02,
                   f"{label}: pull-off / N0 = {n_min / b.n0:.6g} near the small-c limit -(3/pi)(pi-2)c = "
                   f"{-(3 / PI) * (PI - 2) * b.c:.6g} (c < 0.0085: within 2 %)")
    # The snap: the unloading branch ends at the exact snap overlap, the next row is detached.
    x_detach = b.x_snap if x_detach is None else x_detach
    overlap_of = b.overlap if overlap_of is None else overlap_of
    h_detach = overlap_of(x_detach)
    width = b.overlap(b.x_zero) - b.overlap(b.x_snap)
    last = tensile[-1]
    checks.require(abs(last["h"] - h_detach) <= 1e-3 * width,
                   f"{label}: last contact row at h = {last['h']:.10g}, detachment at {h_detach:.10g} "
                   f"(within 1e-3 of the tensile width {width:.3g} m)")
    i_last = rows.index(last)
    checks.require(i_last + 1 < len(rows) and rows[i_last + 1]["state"] == "detached",
                   f"{label}: the row after the snap is detached")


# ------------------------------------------------------------------------------------------------
# Cases

def case_default(args):
    checks = Checks("contact_curve default run")
    contact = Contact()
    rows = read_rows(checks, os.path.join(args.dir, "contact_curve.csv"))
    if rows is None:
        return checks.finish()
    states = collapse(r["state"] for r in rows)
    if states and states[0] == "separated":
        states = states[1:]
    checks.require(states == ["elastic", "plastic", "unloading", "detached"],
                   f"states go elastic -> plastic -> unloading -> detached: {states}")
    h0 = contact.h_ref
    checks.require(relative(max(r["h"] for r in rows), h0) <= 1e-12, f"the path reaches h0 = {h0} m")
    b = contact.branch(h0)
    checks.require(rows[-1]["h"] < b.overlap(b.x_snap), "the path ends past the snap")
    checks.require(relative(max(r["N"] for r in rows), b.n0) <= 1e-9,
                   f"max N = N0 = pi p0 a0^2 = {b.n0:.8g} N")
    checks.require(all(abs(r["N_over_N0"] - r["N"] / b.n0) <= 1e-12 for r in rows), "N_over_N0 = N / N0")
    checks.require(all(abs(r["h_over_h0"] - r["h"] / h0) <= 1e-12 for r in rows), "h_over_h0 = h / h0")
    checks.require(all(abs(r["x"] - r["a"] / b.a0) <= 1e-12 for r in rows), "x = a / a0")
    check_model_rows(checks, rows, contact, "default")
    check_final_branch(checks, rows, contact, h0, "default")

    # Fig. 2 data: Eq. 12 down to the snap of each c.
    fig2 = os.path.join(args.dir, "contact_curve_fig2.csv")
    if checks.require(os.path.isfile(fig2), f"{fig2} exists"):
        with open(fig2, newline="") as f:
            data = list(csv.DictReader(f))
        curves = {}
        for r in data:
            curves.setdefault(float(r["c"]), []).append(r)
        checks.require({0.01, 0.1} <= set(curves), f"Fig. 2 curves for c = 0.01 and 0.1 (have {sorted(curves)})")
        for c, pts in sorted(curves.items()):
            x = [float(p["x"]) for p in pts]
            v = [float(p["N_over_N0"]) for p in pts]
            u = [float(p["hu_over_hu0"]) for p in pts]
            checks.require(x[0] == 1.0 and all(x[i] > x[i + 1] for i in range(len(x) - 1)),
                           f"c = {c:g}: x falls from 1")
            worst = max(abs(vi - ((2 / PI) * circular_segment(xi) - 4 * math.sqrt((1 - 2 / PI) * c / PI) * xi ** 1.5))
                        for xi, vi in zip(x, v))
            checks.require(worst <= 1e-12, f"c = {c:g}: N/N0 is Eq. 12 (max error {worst:.1e})")
            checks.require(max(abs(ui - math.sqrt(1 - xi * xi)) for xi, ui in zip(x, u)) <= 1e-12,
                           f"c = {c:g}: h_u/h_u(0) = sqrt(1 - x^2) (Eq. 10)")
            if c > 0:
                x_snap = cube_ratio_root(9.0 / 4.0 * (PI - 2) * c)
                checks.require(pts[-1]["snap"] == "1" and relative(x[-1], x_snap) <= 1e-9,
                               f"c = {c:g}: ends at the snap x = {x[-1]:.10g} (exact {x_snap:.10g})")
                checks.require(sum(1 for vi in v if vi < 0) >= 50, f"c = {c:g}: >= 50 points in the tensile part")
    check_png(checks, os.path.join(args.dir, "contact_curve.png"))
    check_png(checks, os.path.join(args.dir, "contact_curve_fig2.png"))
    return checks.finish()


def case_partial(args):
    checks = Checks(f"contact_curve --path {args.path}")
    contact = Contact()
    rows = read_rows(checks, os.path.join(args.dir, "contact_curve.csv"))
    if rows is None:
        return checks.finish()
    h0 = contact.h_ref
    waypoints = [t.strip() for t in args.path.split(",")]
    h_max = max(float(t) for t in waypoints if t != "sep") * h0
    states = collapse(r["state"] for r in rows)
    if states and states[0] == "separated":
        states = states[1:]
    expected = args.expect_states.split(",")
    checks.require(states == expected, f"states {states} == {expected}")
    checks.require(relative(max(r["h"] for r in rows), h_max) <= 1e-12, f"the path reaches h = {h_max} m")
    check_model_rows(checks, rows, contact, "partial")

    # Retracing: the reload along an unloading branch returns the forces of the unload.
    segments = {}
    for r in rows:
        segments.setdefault(r["segment"], []).append(r)
    for s in sorted(segments):
        down, up = segments.get(s, []), segments.get(s + 1, [])
        if not down or not up or down[-1]["h"] >= down[0]["h"] or up[-1]["h"] <= up[0]["h"]:
            continue
        pts = sorted((r["h"], r["N"]) for r in down if r["state"] == "unloading")
        back = [r for r in up if r["state"] == "unloading" and pts and pts[0][0] <= r["h"] <= pts[-1][0]]
        if not back or len(pts) < 2:
            continue
        worst = 0.0
        for r in back:
            j = next(i for i in range(1, len(pts)) if pts[i][0] >= r["h"])
            (ha, na), (hb, nb) = pts[j - 1], pts[j]
            n_interp = na + (nb - na) * (r["h"] - ha) / (hb - ha) if hb > ha else na
            worst = max(worst, abs(r["N"] - n_interp))
        n0 = contact.plastic(h0)
        # Linear interpolation of a smooth curve on steps of 2.5e-4 h0: error ~1e-6 N0.
        checks.require(worst / n0 <= 1e-5, f"segment {s + 1} retraces segment {s}: max |dN|/N0 = {worst / n0:.1e} (<= 1e-5)")
    check_final_branch(checks, rows, contact, h_max, "last branch")
    if "reformed" in states:
        reformed = [r for r in rows if r["state"] == "reformed"]
        checks.require(all(r["N"] > 0 for r in reformed), "the re-formed contact is compressive (no adhesion)")
    check_png(checks, os.path.join(args.dir, "contact_curve.png"))
    return checks.finish()


def run(exe, cwd, *argv):
    return subprocess.run([exe, *argv], cwd=cwd, capture_output=True, text=True, timeout=120)


def case_bad_arguments(args):
    checks = Checks("contact_curve bad arguments")
    shutil.rmtree(args.dir, ignore_errors=True)
    os.makedirs(args.dir)
    # Every message names the option as typed with the text typed ("--radius-1 = '1e308'") and
    # the documented range (examples/contact_curve/options.hpp) in readable form.
    cases = [
        (["--youngs-modulus-1", "-5"], ["--youngs-modulus-1 = '-5'", "[1000, 1e+15]"]),
        (["--youngs-modulus-2", "0"], ["--youngs-modulus-2 = '0'"]),
        (["--poisson-ratio-2", "0.75"], ["--poisson-ratio-2 = '0.75'", "(-1, 0.5)"]),
        (["--yield-stress-1", "0"], ["--yield-stress-1 = '0'", "[1, +inf]"]),
        (["--yield-stress-2", "nan"], ["--yield-stress-2 = 'nan'"]),
        (["--radius-1", "-1e-6"], ["--radius-1 = '-1e-6'", "[1e-09, 1]"]),
        (["--radius-2", "0"], ["--radius-2 = '0'"]),
        (["--work-of-adhesion", "-0.1"], ["--work-of-adhesion = '-0.1'", "[0, 10000]"]),
        (["--similarity-constant", "0"], ["--similarity-constant = '0'", "[0.1, 10]"]),
        (["--max-indentation", "0"], ["--max-indentation = '0'"]),
        (["--max-indentation", "1.5"], ["--max-indentation = '1.5'", "[1e-06, 1)"]),
        (["--law", "jkr"], ["--law", "jkr"]),
        (["--path", "0,abc"], ["--path", "abc"]),
        (["--path", "1"], ["--path", "at least 2"]),
        (["--path", "sep,1"], ["--path", "first waypoint"]),
        (["--points", "1"], ["--points"]),
        (["--fig2-c", "0.01,-1"], ["--fig2-c = '-1'", "[0, 2]"]),
        (["--fig2-c", "0.01,x"], ["--fig2-c"]),
        (["--radius-1", "abc"], ["--radius-1"]),
        (["--plot", "--no-plot"], ["--plot", "--no-plot"]),
        (["--frobnicate"], ["--frobnicate"]),
        # An output folder that cannot be made is bad input, found before the compute (it was exit 1 after it).
        (["--out-dir", "/dev/null/out"], ["--out-dir '/dev/null/out'"]),
        # Finite but absurd values, which ran with inf/NaN rows (--radius-1 1e308: 200 of them,
        # --max-indentation 1e-300: 401) or silently (the others), exit 0:
        (["--radius-1", "1e308"], ["--radius-1 = '1e308'", "[1e-09, 1]"]),
        (["--radius-2", "1e308"], ["--radius-2 = '1e308'", "[1e-09, 1]"]),
        (["--max-indentation", "1e-300"], ["--max-indentation = '1e-300'", "[1e-06, 1)"]),
        (["--youngs-modulus-1", "1e308"], ["--youngs-modulus-1 = '1e308'", "[1000, 1e+15]"]),
        (["--yield-stress-1", "1e308"], ["--yield-stress-1", "[1, 1e+15] or inf"]),
        (["--similarity-constant", "1e308"], ["--similarity-constant = '1e308'", "[0.1, 10]"]),
        (["--work-of-adhesion", "1e308"], ["--work-of-adhesion = '1e308'", "[0, 10000]"]),
        # Infinity only where it means something (a yield stress: elastic).
        (["--youngs-modulus-2", "inf"], ["--youngs-modulus-2 = 'inf'"]),
        (["--work-of-adhesion", "inf"], ["--work-of-adhesion = 'inf'"]),
        (["--yield-stress-2", "-inf"], ["--yield-stress-2 = '-inf'"]),
        (["--path", "0,inf"], ["--path waypoint 2 = 'inf'", "[-1000, 1000]"]),
        # A 309-digit number in a message is not readable: the value is printed as typed.
        (["--path", "0,1e308,sep"], ["--path waypoint 2 = '1e308'", "[-1000, 1000]"]),
        # Integers are decimal and must fit: no exponent, no fraction, no sign wrap, no overflow.
        (["--points", "1e3"], ["--points = '1e3'", "integers in [2, 10000000]"]),
        (["--points", "2.5"], ["--points = '2.5'"]),
        (["--points", "-1"], ["--points = '-1'"]),
        (["--points", "99999999999"], ["--points = '99999999999'"]),
    ]
    # NaN, refused for every number (CLI11's Range lets it through).
    for option in ["--radius-1", "--radius-2", "--youngs-modulus-1", "--youngs-modulus-2", "--poisson-ratio-1",
                   "--poisson-ratio-2", "--yield-stress-1", "--work-of-adhesion", "--similarity-constant",
                   "--max-indentation"]:
        cases.append(([option, "nan"], [f"{option} = 'nan' is not a number"]))
    cases.append((["--path", "0,nan"], ["--path waypoint 2 = 'nan' is not a number"]))
    cases.append((["--fig2-c", "0.01,nan"], ["--fig2-c = 'nan' is not a number"]))
    cases.append((["--points", "nan"], ["--points = 'nan'"]))
    for argv, needles in cases:
        shutil.rmtree(args.dir)  # each case starts from an empty folder: what it writes is its own
        os.makedirs(args.dir)
        p = run(args.exe, args.dir, *argv)
        text = p.stdout + p.stderr
        missing = [n for n in needles if n not in text]
        checks.require(p.returncode == 2 and not missing,
                       f"{' '.join(argv)}: exit {p.returncode} (want 2), message names {needles}"
                       + (f" -- missing {missing}; got: {text.strip()!r}" if missing else ""))
        long_numbers = re.findall(r"\d{20,}", text)
        checks.require(not long_numbers, f"{' '.join(argv)}: no unreadable number in the message {long_numbers[:1]}")
        checks.require(not os.listdir(args.dir), f"{' '.join(argv)}: wrote nothing ({os.listdir(args.dir)})")
    # "040" is forty (CLI11 read it as octal: 32 points per segment).
    csvs = []
    for points in ["040", "40"]:
        d = os.path.join(args.dir, "points-" + points)
        os.makedirs(d, exist_ok=True)
        p = run(args.exe, d, "--no-plot", "--points", points)
        csvs.append(open(os.path.join(d, "contact_curve.csv")).read() if p.returncode == 0 else f"exit {p.returncode}")
    checks.require(csvs[0] == csvs[1], "--points 040 is --points 40: the same contact_curve.csv")
    # A CSV that cannot be written (here a 4 KiB file-size limit, as on a full disk): exit 1 naming
    # the file, and the previous contact_curve.csv is untouched, with no temporary beside it.
    d = os.path.join(args.dir, "points-40")
    before = open(os.path.join(d, "contact_curve.csv"), "rb").read()

    def limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # the write fails with EFBIG instead
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))
    p = subprocess.run([args.exe, "--no-plot", "--points", "60"], cwd=d, capture_output=True, text=True, timeout=120,
                       preexec_fn=limit)
    checks.require(p.returncode == 1 and "contact_curve.csv" in p.stderr,
                   f"an unwritable CSV: exit {p.returncode} (want 1), the message names contact_curve.csv: {p.stderr.strip()!r}")
    checks.require(open(os.path.join(d, "contact_curve.csv"), "rb").read() == before,
                   "the previous contact_curve.csv is untouched")
    left = sorted(f for f in os.listdir(d) if f not in ("contact_curve.csv", "contact_curve_fig2.csv"))
    checks.require(not left, f"no temporary is left beside it {left}")
    p = run(args.exe, args.dir, "--help")
    checks.require(p.returncode == 0 and "--yield-stress-1" in p.stdout and "--path" in p.stdout,
                   "--help exits 0 and lists the options")
    return checks.finish()


# Both ends of every documented range (examples/contact_curve/options.hpp), and corners that
# combine them: each runs and gives a curve of finite numbers. (Every corner of the grid radii x
# moduli x yield stresses x w x c2 x h0/R1, 1152 runs, was finite when the ranges were chosen.)
RANGE_ENDS = {"--radius-1": ["1e-9", "1"], "--radius-2": ["1e-9", "1"], "--youngs-modulus-1": ["1e3", "1e15"],
              "--youngs-modulus-2": ["1e3", "1e15"], "--poisson-ratio-1": ["-0.999999", "0.499999"],
              "--poisson-ratio-2": ["-0.999999", "0.499999"], "--yield-stress-1": ["1", "1e15", "inf"],
              "--yield-stress-2": ["1", "1e15", "inf"], "--work-of-adhesion": ["0", "1e4"],
              "--similarity-constant": ["0.1", "10"], "--max-indentation": ["1e-6", "0.999999"],
              "--path": ["0,-1000", "-1000,1"], "--points": ["2", "2000"], "--fig2-c": ["0,2"]}
SMALLEST = ["--radius-1", "1e-9", "--radius-2", "1e-9", "--youngs-modulus-1", "1e3", "--youngs-modulus-2", "1e3",
            "--yield-stress-1", "1", "--yield-stress-2", "1", "--similarity-constant", "0.1", "--max-indentation", "1e-6"]
CORNERS = [SMALLEST, SMALLEST + ["--work-of-adhesion", "1e4"],
           ["--radius-1", "1", "--radius-2", "1e-9", "--youngs-modulus-1", "1e15", "--youngs-modulus-2", "1e3",
            "--yield-stress-1", "1e15", "--yield-stress-2", "inf", "--similarity-constant", "10", "--max-indentation", "0.999999"],
           ["--youngs-modulus-1", "1e15", "--youngs-modulus-2", "1e15", "--yield-stress-1", "1", "--yield-stress-2", "1",
            "--work-of-adhesion", "1e4", "--radius-1", "1e-9", "--radius-2", "1e-9", "--law", "consistent"]]


def case_range_ends(args):
    checks = Checks("contact_curve range ends")
    runs = [[option, value] for option, values in RANGE_ENDS.items() for value in values] + CORNERS
    for argv in runs:
        shutil.rmtree(args.dir, ignore_errors=True)
        os.makedirs(args.dir)
        p = run(args.exe, args.dir, "--no-plot", *argv)
        bad = []
        if p.returncode == 0:
            for name in ("contact_curve.csv", "contact_curve_fig2.csv"):
                with open(os.path.join(args.dir, name), newline="") as f:
                    for row in csv.DictReader(f):
                        bad += [f"{name} {k} = {v}" for k, v in row.items() if k != "state" and not math.isfinite(float(v))]
        checks.require(p.returncode == 0 and not bad,
                       f"{' '.join(argv)}: exit {p.returncode} (want 0), every number finite"
                       + (f" -- {bad[:3]}" if bad else "") + (f" -- {p.stderr.strip()[-300:]!r}" if p.returncode else ""))
    return checks.finish()


def case_variants(args):
    checks = Checks("contact_curve law and material variants")

    def run_in(name, *argv):
        d = os.path.join(args.dir, name)
        os.makedirs(d, exist_ok=True)
        for f in os.listdir(d):
            os.remove(os.path.join(d, f))
        p = run(args.exe, d, "--no-plot", *argv)
        checks.require(p.returncode == 0, f"{name}: {' '.join(argv)} exits 0 (got {p.returncode}: {p.stderr.strip()!r})")
        return p, d

    contact = Contact()
    h0 = contact.h_ref
    b = contact.branch(h0)

    # No adhesion: unloads along the first term of Eq. 11 to zero at the residual overlap.
    p, d = run_in("none", "--law", "none")
    rows = read_rows(checks, os.path.join(d, "contact_curve.csv"))
    if rows:
        checks.require(collapse(r["state"] for r in rows)[1:] == ["elastic", "plastic", "unloading", "detached"],
                       "none: elastic -> plastic -> unloading -> detached")
        checks.require(min(r["N"] for r in rows) >= 0, "none: never tensile")
        worst = max(abs(r["N"] - b.load_without_adhesion(b.x_of(r["h"]))) / b.n0 for r in rows if r["state"] == "unloading")
        checks.require(worst <= 1e-9, f"none: unloading is the first term of Eq. 11 (max |dN|/N0 = {worst:.1e})")
        first_detached = next(r for r in rows if r["state"] == "detached")
        checks.require(first_detached["h"] <= b.h0 - b.hu0, "none: detached only below the residual overlap h0 - h_u(0)")

    # Displacement-consistent variant: same load function, fails where dh/da = 0.
    p, d = run_in("consistent", "--law", "consistent")
    rows = read_rows(checks, os.path.join(d, "contact_curve.csv"))
    if rows:
        checks.require(collapse(r["state"] for r in rows)[1:] == ["elastic", "plastic", "unloading", "detached"],
                       "consistent: elastic -> plastic -> unloading -> detached")
        check_final_branch(checks, rows, contact, h0, "consistent", x_detach=b.x_fail, overlap_of=b.consistent_overlap)
        checks.require("consistent variant fails" in p.stdout, "consistent: the summary reports the failure point")

    # Two elastic spheres: Hertz, reversible, no adhesion.
    p, d = run_in("hard", "--yield-stress-1", "inf", "--yield-stress-2", "inf")
    rows = read_rows(checks, os.path.join(d, "contact_curve.csv"))
    if rows:
        checks.require(set(r["state"] for r in rows) <= {"separated", "elastic"}, "hard-hard: Hertz only")
        worst = max(abs(r["N"] - contact.hertz(r["h"])) / max(contact.hertz(h0), 1e-300) for r in rows)
        checks.require(worst <= 1e-12, f"hard-hard: N is Hertz (max |dN|/N_H(h0) = {worst:.1e})")
        checks.require("never went plastic" in p.stdout, "hard-hard: the summary says the contact stayed elastic")

    # A soft sphere on a hard one (10x E, no yield).
    p, d = run_in("soft_hard", "--youngs-modulus-2", "1.2e12", "--yield-stress-2", "inf")
    rows = read_rows(checks, os.path.join(d, "contact_curve.csv"))
    if rows:
        soft_hard = Contact(e2=1.2e12)
        checks.require(collapse(r["state"] for r in rows)[1:] == ["elastic", "plastic", "unloading", "detached"],
                       "soft-hard: elastic -> plastic -> unloading -> detached")
        check_model_rows(checks, rows, soft_hard, "soft-hard")

    # Outside the model (c > 0.1): reported loudly, still run.
    p, d = run_in("large_c", "--work-of-adhesion", "50", "--radius-1", "15e-6", "--radius-2", "15e-6")
    c = Contact(r1=15e-6, r2=15e-6, w=50).branch(H0_OVER_R * 15e-6).c
    checks.require(c > 0.1 and "WARNING" in p.stderr and "OUTSIDE" in p.stderr,
                   f"large c = {c:.3g}: a loud warning on stderr")
    return checks.finish()


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("case", choices=["default", "partial", "bad-arguments", "range-ends", "variants"])
    parser.add_argument("--dir", required=True, help="output folder of the run (or scratch folder)")
    parser.add_argument("--exe", help="the contact_curve executable (bad-arguments, variants)")
    parser.add_argument("--path", default="0,1,sep", help="the --path of the run (partial)")
    parser.add_argument("--expect-states", default="elastic,plastic,unloading,detached",
                        help="comma-separated state sequence expected (partial)")
    args = parser.parse_args()
    if args.case in ("bad-arguments", "variants") and not args.exe:
        parser.error("--exe is required for " + args.case)
    return {"default": case_default, "partial": case_partial, "bad-arguments": case_bad_arguments,
            "range-ends": case_range_ends,
            "variants": case_variants}[args.case](args)


if __name__ == "__main__":
    sys.exit(main())
