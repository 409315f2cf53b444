#!/usr/bin/python3
"""Runs powdem_scene_bench over the issue 5 matrix and writes a CSV and a markdown table.

    benchmarks/scene/run_matrix.py [--bench build/bin/powdem_scene_bench] [--out scene-results]
        [--particles 500 4000 32000] [--density 0.70 0.90] [--law hertz adhesive]
        [--threads 1 2] [--particle-steps 2e7] [--repeat 1] [--cache-dir DIR]

Each configuration runs --repeat times (interleaved, so that a burst of load on the shared machine
hits every configuration alike) and the median wall time is reported with min and max, beside
the CPU time of all threads per particle-step (the steadier figure on a loaded machine). The timed
steps per run are --particle-steps / N (at least 200), the warm-up min(1000, steps / 2).
Compacted packings are cached by the benchmark itself (--cache-dir), so the first pass is slower.
"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
import tempfile

FIELDS = ["law", "particles", "density_target", "threads", "steps", "us_per_particle_step",
          "us_min", "us_max", "cpu_us_per_particle_step", "ns_per_contact_step", "coordination", "mean_pressure_mpa",
          "neighbour_rebuilds", "peak_rss_bytes_per_particle", "repeats"]


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(os.path.dirname(here))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench", default=os.path.join(root, "build", "bin", "powdem_scene_bench"))
    ap.add_argument("--out", default="scene-results", help="output prefix: <out>.csv, <out>.md, <out>.json")
    ap.add_argument("--particles", type=int, nargs="+", default=[500, 4000, 32000])
    ap.add_argument("--density", type=float, nargs="+", default=[0.70, 0.90])
    ap.add_argument("--law", nargs="+", default=["hertz", "adhesive"], choices=["hertz", "adhesive"])
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--particle-steps", type=float, default=2e7)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--cache-dir", default=os.path.join(tempfile.gettempdir(), "powdem-scene-cache"))
    a = ap.parse_args()
    if a.repeat < 1:
        sys.exit("run_matrix.py: --repeat = %d is outside the allowed range [1, inf)" % a.repeat)
    if not os.access(a.bench, os.X_OK):
        sys.exit("run_matrix.py: no benchmark at %s (build the target powdem_scene_bench)" % a.bench)

    configs = [(law, n, d, t) for n in a.particles for d in a.density for law in a.law for t in a.threads]
    runs = {c: [] for c in configs}
    for rep in range(a.repeat):
        for c in configs:
            law, n, d, t = c
            steps = max(200, int(a.particle_steps / n))
            warmup = min(1000, steps // 2)
            with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as f:
                path = f.name
            cmd = [a.bench, "--particles", str(n), "--density", str(d), "--law", law, "--threads", str(t),
                   "--steps", str(steps), "--warmup", str(warmup), "--json", path, "--cache-dir", a.cache_dir]
            print("[%d/%d] %s" % (rep + 1, a.repeat, " ".join(cmd)), file=sys.stderr, flush=True)
            r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            if r.returncode != 0:
                print("  failed (exit %d): %s" % (r.returncode, r.stderr.strip()), file=sys.stderr)
                os.unlink(path)
                continue
            with open(path) as f:
                runs[c].append(json.load(f))
            os.unlink(path)
            print("  " + r.stdout.strip().splitlines()[-1], file=sys.stderr)

    rows, machine = [], None
    for c in configs:
        js = runs[c]
        if not js:
            continue
        machine = js[0]["machine"]
        us = [j["us_per_particle_step"] for j in js]
        med = sorted(js, key=lambda j: j["us_per_particle_step"])[len(js) // 2]
        rows.append({
            "law": c[0], "particles": c[1], "density_target": c[2], "threads": c[3], "steps": med["steps"],
            "us_per_particle_step": statistics.median(us), "us_min": min(us), "us_max": max(us),
            "cpu_us_per_particle_step": med.get("cpu_us_per_particle_step", float("nan")),
            "ns_per_contact_step": med["ns_per_contact_step"], "coordination": med["coordination"],
            "mean_pressure_mpa": med["mean_pressure_pa"] / 1e6, "neighbour_rebuilds": med["neighbour_rebuilds"],
            "peak_rss_bytes_per_particle": med["peak_rss_bytes_per_particle"], "repeats": len(js)})

    with open(a.out + ".csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        w.writerows(rows)
    with open(a.out + ".json", "w") as f:
        json.dump({"machine": machine, "runs": {"|".join(map(str, c)): runs[c] for c in configs}}, f, indent=1)
    with open(a.out + ".md", "w") as f:
        if machine:
            f.write("Machine: %s, %d logical CPUs, %s\n\n" % (machine["cpu"], machine["logical_cpus"], machine["compiler"]))
        f.write("| law | N | D | threads | us/particle-step (min-max) | CPU us/particle-step | ns/contact-step | Z | P [MPa] | rebuilds | RSS B/particle |\n")
        f.write("|---|---|---|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            f.write("| %s | %d | %.2f | %d | %.4f (%.4f-%.4f) | %.4f | %.1f | %.2f | %.0f | %d | %.0f |\n" % (
                r["law"], r["particles"], r["density_target"], r["threads"], r["us_per_particle_step"], r["us_min"],
                r["us_max"], r["cpu_us_per_particle_step"], r["ns_per_contact_step"], r["coordination"], r["mean_pressure_mpa"],
                r["neighbour_rebuilds"], r["peak_rss_bytes_per_particle"]))
    print("wrote %s.csv, %s.md, %s.json" % (a.out, a.out, a.out), file=sys.stderr)


if __name__ == "__main__":
    main()
