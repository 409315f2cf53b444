#!/usr/bin/python3
"""The cost of pair_style powdem in LAMMPS, measured in one run (README.md in this folder).

    run_cost.py --prefix PREFIX --plugin powdemplugin.so [--sizes 4000,32000] [--ranks 1,2]
                [--steps S] [--warmup W] [--repetitions R] [--out DIR] [--states-only]

For each N: the peers' compressed state (benchmarks/peers: random sequential addition at 0.30,
lmp_compress.in to 0.70, made once with the LAMMPS of PREFIX and cached in OUT/states), then
pair_cost.in with each pair (LAMMPS's granular Hertz-Mindlin with Tsuji damping, powdem's Hertz
with the same dashpot and friction, powdem's adhesive law) on each rank count, the repetitions
interleaved. Prints microseconds per particle-step (wall time of the timed run x ranks / (N x
steps)) and the ratios the issue asks for, each from the same run; writes OUT/cost.json.
"""
import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[2] / "benchmarks" / "peers"))
import run_peers  # noqa: E402  the peers' states and log parsing, shared with benchmarks/peers

PAIRS = ("granular", "hertz", "adhesive", "granular-debian")
COST_RE = run_peers.re.compile(r"^COST pair=(\S+) N=(\d+) phi_end=(\S+) P_end=(\S+) KE_end=(\S+)", run_peers.re.M)


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--prefix", type=Path, required=True, help="LAMMPS build (build-lammps --print-prefix)")
    p.add_argument("--plugin", type=Path, required=True, help="powdemplugin.so")
    p.add_argument("--sizes", type=run_peers.int_list, default=[4000, 32000])
    p.add_argument("--ranks", type=run_peers.int_list, default=[1, 2])
    p.add_argument("--pairs", default=",".join(PAIRS), help="comma-separated subset of " + ", ".join(PAIRS) +
                   " (granular-debian: LAMMPS's granular in Debian's own lmp, generic x86-64)")
    p.add_argument("--debian-lmp", type=Path, default=Path("/usr/bin/lmp"),
                   help="Debian's lmp for granular-debian (package lammps; default /usr/bin/lmp)")
    p.add_argument("--steps", type=int, default=0, help="timed steps (default: 20000, 10000 for N >= 32000)")
    p.add_argument("--warmup", type=int, default=1000)
    p.add_argument("--repetitions", type=int, default=3)
    p.add_argument("--out", type=Path, default=Path("lammps-cost"))
    p.add_argument("--timeout", type=float, default=7200, help="seconds for each compression")
    p.add_argument("--states-only", action="store_true", help="make the compressed states, time nothing")
    a = p.parse_args(argv)
    a.pairs = [x for x in a.pairs.split(",") if x]
    for x in a.pairs:
        if x not in PAIRS:
            p.error("--pairs: %s is not one of %s" % (x, ", ".join(PAIRS)))
    for name in ("warmup", "repetitions"):
        if getattr(a, name) < 1:
            p.error("--%s = %d is outside the allowed range [1, +inf)" % (name, getattr(a, name)))
    if a.steps < 0:
        p.error("--steps = %d is outside the allowed range [0, +inf) (0: the default)" % a.steps)
    return a


def main(argv):
    a = parse_args(argv)
    lmp = a.prefix / "bin" / "lmp"
    for f in (lmp, a.plugin) + ((a.debian_lmp,) if "granular-debian" in a.pairs else ()):
        if not f.exists():
            sys.exit("run_cost.py: %s does not exist (Debian's lmp: apt-get install lammps, or leave "
                     "granular-debian out of --pairs)" % f)
    a.out.mkdir(parents=True, exist_ok=True)
    # The peers' states, made with this LAMMPS (run_peers.prepare_states reads these fields).
    state_args = argparse.Namespace(sizes=a.sizes, densities=[0.70], compression=1.0, states=a.out / "states",
                                    fresh=False, timeout=a.timeout)
    states, _ = run_peers.prepare_states(state_args, {"lammps": str(lmp)}, plan_only=False)
    if a.states_only:
        return
    launcher, _ = run_peers.mpi_launcher()
    runs = []
    for rep in range(a.repetitions):
        for n in a.sizes:
            steps = a.steps or (10000 if n >= 32000 else 20000)
            for ranks in a.ranks:
                order = a.pairs[rep % len(a.pairs):] + a.pairs[:rep % len(a.pairs)]  # none always first
                for pair in order:
                    log = a.out / ("%s_N%d_r%d_rep%d.log" % (pair, n, ranks, rep + 1))
                    binary = a.debian_lmp if pair == "granular-debian" else lmp
                    cmd = [str(binary), "-in", str(HERE / "pair_cost.in"), "-log", str(log), "-screen", "none",
                           "-var", "restart", str(states[("lammps", n, 0.70)]), "-var", "plugin", str(a.plugin),
                           "-var", "pair", pair.replace("-debian", ""), "-var", "nsteps", str(steps),
                           "-var", "warmup", str(a.warmup)]
                    if ranks > 1:
                        cmd = launcher(ranks) + cmd
                    busy = run_peers.others_busy_cores()
                    t0 = time.monotonic()
                    subprocess.run(cmd, check=True, env=run_peers.mpi_env(), cwd=a.out)
                    text = log.read_text(errors="replace")
                    loops = run_peers.LOOP_RE.findall(text)
                    if len(loops) < 2 or int(loops[1][2]) != steps or int(loops[1][3]) != n:
                        raise SystemExit("run_cost.py: %s has no timed loop of %d steps with %d atoms" % (log, steps, n))
                    mark = COST_RE.findall(text)[-1]
                    wall = float(loops[1][0])
                    r = {"pair": pair, "N": n, "ranks": ranks, "rep": rep + 1, "steps": steps, "loop_s": wall,
                         "us_per_particle_step": wall * ranks / (n * steps) * 1e6,
                         "us_wall_per_particle_step": wall / (n * steps) * 1e6,
                         "phi_end": float(mark[2]), "P_end": float(mark[3]), "KE_end": float(mark[4]),
                         "others_busy_cores": busy, "elapsed_s": time.monotonic() - t0}
                    runs.append(r)
                    print("  %-9s N=%-6d ranks=%d rep %d: %.4f us/particle-step (wall %.4f), P %.4g Pa, "
                          "others busy %.1f" % (pair, n, ranks, rep + 1, r["us_per_particle_step"],
                                                r["us_wall_per_particle_step"], r["P_end"], busy), flush=True)

    def median(pair, n, ranks, key="us_wall_per_particle_step"):
        v = [r[key] for r in runs if r["pair"] == pair and r["N"] == n and r["ranks"] == ranks]
        return statistics.median(v) if v else float("nan")

    print("\nmedian wall microseconds per particle-step, and ratios from the same run")
    nan = float("nan")
    print("| N | ranks | " + " | ".join(a.pairs) + " | hertz / granular | adhesive / hertz | granular-debian / granular |")
    print("|---|---|" + "---|" * (len(a.pairs) + 3))
    for n in a.sizes:
        for ranks in a.ranks:
            m = {p: median(p, n, ranks) for p in a.pairs}
            print("| %d | %d | %s | %.2f | %.2f | %.2f |" % (
                n, ranks, " | ".join("%.4f" % m[p] for p in a.pairs),
                m.get("hertz", nan) / m.get("granular", nan), m.get("adhesive", nan) / m.get("hertz", nan),
                m.get("granular-debian", nan) / m.get("granular", nan)))
    if 1 in a.ranks:
        print("\nspeed-up of R ranks over 1 (wall time)")
        for n in a.sizes:
            for ranks in a.ranks:
                if ranks > 1:
                    print("  N=%d ranks=%d: " % (n, ranks) + ", ".join(
                        "%s %.2fx" % (p, median(p, n, 1) / median(p, n, ranks)) for p in a.pairs))
    (a.out / "cost.json").write_text(json.dumps({"runs": runs, "machine": run_peers.machine_info()}, indent=1) + "\n")
    print("\nwrote %s" % (a.out / "cost.json"))


if __name__ == "__main__":
    main(sys.argv[1:])
