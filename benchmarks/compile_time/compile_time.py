#!/usr/bin/python3
"""What a translation unit using powdem costs to compile, as a ratio to one that includes
<Eigen/Dense> alone, measured in the same run (benchmarks/compile_time/RESULTS.md).

    compile_time.py [--compiler g++] [--flags "-O3 -DNDEBUG -march=native -ffp-contract=off -fopenmp"]
                    [--repeat 5] [--json out.json]

Compiles each unit of units/ --repeat times, interleaved (unit 1, 2, ..., 1, 2, ...) so that a
change in the machine's load falls on all of them alike, with `-std=c++20 <flags> -c -o /dev/null`
and powdem's include/ and Eigen as include paths. Per unit: the median CPU time (user + system of
the compiler and its children, from wait4) and the peak resident memory; the ratio of each median
to the baseline's median.
"""
import argparse
import json
import os
import shlex
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
BASELINE = "eigen_dense"
UNITS = [BASELINE, "umbrella_include", "one_simulation", "one_simulation_umbrella"]


def compile_once(compiler, flags, unit, eigen):
    cmd = [compiler, "-std=c++20", *flags, f"-I{ROOT / 'include'}", "-isystem", eigen,
           "-c", str(HERE / "units" / f"{unit}.cpp"), "-o", os.devnull]
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - start
    err = proc.stderr.read().decode(errors="replace")
    proc.stderr.close()
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"compile_time: {shlex.join(cmd)} failed:\n{err}")
    return {"cpu_s": usage.ru_utime + usage.ru_stime, "wall_s": wall, "peak_mb": usage.ru_maxrss / 1024.0}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--compiler", default="g++")
    parser.add_argument("--flags", default="-O3 -DNDEBUG -march=native -ffp-contract=off -fopenmp",
                        help="compiler flags besides -std=c++20 (default: powdem's own Release build)")
    parser.add_argument("--eigen", default="/usr/include/eigen3", help="Eigen's include folder")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--json", help="also write the measurements to this file")
    args = parser.parse_args()
    if args.repeat < 1:
        sys.exit(f"compile_time: --repeat {args.repeat}: must be at least 1")
    flags = shlex.split(args.flags)

    runs = {unit: [] for unit in UNITS}
    for _ in range(args.repeat):
        for unit in UNITS:
            runs[unit].append(compile_once(args.compiler, flags, unit, args.eigen))
    version = subprocess.run([args.compiler, "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    base = statistics.median(r["cpu_s"] for r in runs[BASELINE])
    rows = []
    print(f"{version}; flags: -std=c++20 {args.flags}; {args.repeat} runs each, interleaved; medians")
    print(f"{'unit':26s} {'CPU s':>7s} {'min-max':>13s} {'peak MB':>8s} {'x Eigen/Dense':>14s}")
    for unit in UNITS:
        cpu = [r["cpu_s"] for r in runs[unit]]
        peak = max(r["peak_mb"] for r in runs[unit])
        median = statistics.median(cpu)
        rows.append({"unit": unit, "cpu_s_median": median, "cpu_s_min": min(cpu), "cpu_s_max": max(cpu),
                     "peak_mb": peak, "ratio_to_eigen_dense": median / base, "runs": runs[unit]})
        print(f"{unit:26s} {median:7.2f} {min(cpu):6.2f}-{max(cpu):<6.2f} {peak:8.0f} {median / base:14.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps({"compiler": version, "flags": args.flags, "repeat": args.repeat,
                                               "units": rows}, indent=1) + "\n")


if __name__ == "__main__":
    main()
