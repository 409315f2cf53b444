#!/usr/bin/python3
"""The onset study of docs/validation.md: where a compaction jams and its contacts yield, as the
approach rate of the quasi-static protocol (--compaction-control inertial) goes to zero, with and
without friction, against the constant-rate protocol.

    onset.py --exe build/bin/powdem-compact --out onset [--jobs 2] [--quick]

Each run compacts the Fig. 3 material (400 particles, seed 2) to D0 = 0.72 and unloads it; the
approach rate r runs with the target inertial number I* = r / 3e4 (1e-3 at 30 1/s), so that both
go to zero together. Writes onset.csv, onset.md and three figures into --out, and exits non-zero
unless the two slowest frictional approaches agree (the study's convergence claim, checked): the
jamming and first-plastic densities within 0.005 (a tenth of the 0.05 between frictional and frictionless
jamming, and above the 0.002 step of one history row near jamming). --quick runs the frictional
pair 10 and 3 1/s only (the suite's case, label validation; 3 min of CPU).
"""
import csv
import json
import sys

import study_jobs

BASE = ["--particles", "400", "--seed", "2", "--relative-density", "0.72", "--quiet", "--no-plot"]
QUASI_STATIC = ["--compaction-control", "inertial", "--gas-rate-factor", "1"]  # the default protocol, spelled out
TOLERANCE = 0.005  # see the docstring


def studies(quick):
    runs = []  # (friction, approach rate or None for the constant rate, label, options)
    frictions = [0.1] if quick else [0.1, 0.0]
    rates = [10, 3] if quick else [30, 10, 3, 1]
    for mu in frictions:
        if not quick:
            runs.append((mu, None, f"mu{mu:g}_constant300", ["--friction", f"{mu:g}", "--compaction-control", "constant"]))
            # The protocol before issue 15: a gas phase at 10 x 300 1/s to D = 0.55, then 300 1/s.
            runs.append((mu, None, f"mu{mu:g}_constant300_gas", ["--friction", f"{mu:g}", "--compaction-control", "constant",
                                                                 "--gas-rate-factor", "10"]))
        for r in rates:
            runs.append((mu, r, f"mu{mu:g}_approach{r:g}",
                         ["--friction", f"{mu:g}", *QUASI_STATIC, "--approach-rate", f"{r:g}", "--inertial-number", f"{r / 3e4:.3g}"]))
    return runs


def read_history(folder):
    with open(folder / "history.csv") as f:
        return [r for r in csv.DictReader(f) if r["stage"] in ("gas", "compaction")]


def plot(out, rows, histories):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    colours = {0.1: "tab:blue", 0.0: "tab:red"}
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for mu in sorted({r["friction"] for r in rows}, reverse=True):
        rs = sorted((r for r in rows if r["friction"] == mu and r["approach_rate"]), key=lambda r: r["approach_rate"])
        x = [r["approach_rate"] for r in rs]
        ax.plot(x, [r["jamming_density"] for r in rs], "o-", color=colours.get(mu), label=f"jamming, mu = {mu:g}")
        ax.plot(x, [r["first_plastic_density"] for r in rs], "s--", color=colours.get(mu), label=f"first plastic, mu = {mu:g}")
        ax.plot(x, [r["half_plastic_density"] for r in rs], "^:", color=colours.get(mu), label=f"half plastic, mu = {mu:g}")
    ax.axhline(0.637, color="k", lw=0.8, ls="--")
    ax.text(0.01, 0.638, "D_i = 0.637 (random close packing)", fontsize=8, va="bottom", transform=ax.get_yaxis_transform())
    ax.set_xscale("log")
    ax.set_xlabel("approach rate, 1/s (I* = rate / 3e4)")
    ax.set_ylabel("relative density")
    ax.set_title("Onset of jamming and yield, quasi-static protocol")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "onset_vs_rate.png", dpi=120)
    plt.close(fig)
    for name, column, ylabel, log in (("never_yielded.png", "elastic_contact_fraction", "never-yielded contact fraction", False),
                                      ("pressure_density.png", "mean_pressure", "mean pressure, Pa", True)):
        fig, ax = plt.subplots(figsize=(6, 4))
        for r in rows:
            h = histories[r["run"]]
            d = [float(x["relative_density"]) for x in h]
            y = [float(x[column]) for x in h]
            if log:
                d, y = zip(*[(a, b) for a, b in zip(d, y) if b > 0]) if any(b > 0 for b in y) else ([], [])
            style = "-" if r["approach_rate"] else ":"
            ax.plot(d, y, style, color=colours.get(r["friction"]), alpha=0.4 + 0.6 * (1 - (r["approach_rate"] or 300) / 300) ** 2,
                    label=r["run"], lw=1)
        ax.set_xlim(0.55, 0.72)
        if log:
            ax.set_yscale("log")
            ax.set_ylim(1e2, None)
        ax.set_xlabel("relative density D")
        ax.set_ylabel(ylabel)
        ax.legend(fontsize=6)
        fig.tight_layout()
        fig.savefig(out / name, dpi=120)
        plt.close(fig)


def main():
    a = study_jobs.arguments(__doc__, "onset", extra=("--no-plot",))
    out, runs = a.out, studies(a.quick)
    lines = []
    for _, _, label, options in runs:
        folder = out / "runs" / label
        # --force: only runs without a summary are rerun
        lines.append(study_jobs.job_line([a.exe, *BASE, *options, "--force", "--out", folder], f"{folder}.log", folder / "summary.json"))
    failed = study_jobs.run_parallel(lines, out / "jobs.txt", a.jobs)
    rows, histories = [], {}
    for mu, rate, label, _ in runs:
        folder = out / "runs" / label
        if not (folder / "summary.json").is_file():
            print(f"onset.py: {label} has no summary (see its .log)", file=sys.stderr)
            continue
        j = json.loads((folder / "summary.json").read_text())
        ny = j["never_yielded_fraction"]
        rows.append({"run": label, "friction": mu, "approach_rate": rate, "jamming_density": j["jamming_density"],
                     "jamming_coordination": j["jamming_coordination"], "first_plastic_density": j["first_plastic_density"],
                     "half_plastic_density": j["half_plastic_density"], "never_yielded_0.60": ny.get("0.60"),
                     "never_yielded_0.65": ny.get("0.65"), "never_yielded_0.70": ny.get("0.70"),
                     "coordination_d0": j["coordination_before_unloading"], "cbar": j["cbar"], "springback": j["springback"],
                     "springback_eq18": j["springback_eq18"], "springback_eq18_at_jamming_density": j["springback_eq18_at_jamming_density"],
                     "springback_eq21_at_jamming_density": j["springback_eq21_at_jamming_density"],
                     "compaction_steps": sum(s["steps"] for s in j["stages"] if s["name"] in ("gas", "compaction")),
                     "compaction_wall": sum(s["wall"] for s in j["stages"] if s["name"] in ("gas", "compaction"))})
        histories[label] = read_history(folder)
    if not rows:
        sys.exit("onset.py: no run finished")
    fmt = lambda v, f="{:.4f}": "-" if v is None else f.format(v)
    md = ["| mu | compaction | D_J | Z at D_J | first plastic | half plastic | never yielded at 0.60 / 0.65 / 0.70 | Z0 | c-bar | e_u | "
          "e_u / Eq. 18 (D_i 0.637) | e_u / Eq. 18 (D_i = D_J) | e_u / Eq. 21 (D_i = D_J) | compaction steps | wall s |", "|" + "---|" * 15]
    for r in rows:
        md.append(f"| {r['friction']:g} | {'approach %g 1/s' % r['approach_rate'] if r['approach_rate'] else ('gas 3000 1/s, then 300 1/s' if r['run'].endswith('_gas') else 'constant 300 1/s')} | "
                  f"{fmt(r['jamming_density'])} | {fmt(r['jamming_coordination'], '{:.2f}')} | {fmt(r['first_plastic_density'])} | "
                  f"{fmt(r['half_plastic_density'])} | {fmt(r['never_yielded_0.60'], '{:.3f}')} / {fmt(r['never_yielded_0.65'], '{:.3f}')} / "
                  f"{fmt(r['never_yielded_0.70'], '{:.3f}')} | {r['coordination_d0']:.2f} | {r['cbar']:.3g} | {r['springback']:.5f} | "
                  f"{r['springback'] / r['springback_eq18']:.3f} | "
                  f"{fmt(r['springback_eq18_at_jamming_density'] and r['springback'] / r['springback_eq18_at_jamming_density'], '{:.3f}')} | "
                  f"{fmt(r['springback_eq21_at_jamming_density'] and r['springback'] / r['springback_eq21_at_jamming_density'], '{:.3f}')} | "
                  f"{r['compaction_steps']} | {r['compaction_wall']:.1f} |")
    study_jobs.write_tables(out, "onset", rows, md)
    if not a.no_plot:
        plot(out, rows, histories)
    if failed or len(rows) != len(runs):
        sys.exit("onset.py: some runs failed (see jobs.log)")
    failures = []
    # The claim is for the paper's frictional compaction. Frictionless monosize spheres keep densifying
    # as the approach slows (towards 0.637 and beyond: they order), so their onset is reported, not checked.
    for mu in sorted({r["friction"] for r in rows if r["friction"] > 0}):
        slow = sorted((r for r in rows if r["friction"] == mu and r["approach_rate"]), key=lambda r: r["approach_rate"])[:2]
        for key in ("jamming_density", "first_plastic_density"):
            x, y = slow[0][key], slow[1][key]
            if x is None or y is None or abs(x - y) > TOLERANCE:
                failures.append(f"mu = {mu:g}: {key} {x} at {slow[0]['approach_rate']:g} 1/s against {y} at {slow[1]['approach_rate']:g} 1/s")
    if failures:
        sys.exit("onset.py: not converged in the approach rate: " + "; ".join(failures))
    print(f"onset.py: converged: the two slowest approaches agree within {TOLERANCE} in the jamming and first-plastic densities")


if __name__ == "__main__":
    main()
