#!/usr/bin/python3
"""Plots collision.csv (powdem examples/collision): the restitution against the impact speed,
with Thornton's analysis (elastic-plastic law) or the set restitution (dashpot), and the contact
time against Hertz's closed form.

Usage: plot_collision.py collision.csv collision.png
Exit codes: 0 written, 3 matplotlib is not available (collision reports it and goes on), 1 anything else.
"""

import csv
import math
import os
import secrets
import sys
from pathlib import Path

MATPLOTLIB_MISSING = 3


def save_atomically(fig, path):
    """savefig to a temporary beside path, then rename: a kill never leaves a truncated PNG."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.partial-{os.getpid()}-{secrets.token_hex(8)}")
    try:
        fig.savefig(tmp, format="png", dpi=120)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 1
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return MATPLOTLIB_MISSING
    with open(sys.argv[1], newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        print(f"plot_collision.py: {sys.argv[1]} has no rows", file=sys.stderr)
        return 1
    col = lambda k: [float(r[k]) for r in rows]
    v, e = col("velocity"), col("restitution")
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
    ax.plot(v, e, "o-", label="powdem")
    thornton = col("thornton_restitution")
    if all(math.isfinite(t) for t in thornton):
        ax.plot(v, thornton, "k--", label="Thornton (1997), own $v_y$")
    set_e = float(rows[0]["set_restitution"])
    if set_e < 1:
        ax.axhline(set_e, color="grey", lw=0.8, ls=":", label=f"set e = {set_e:g}")
    ax.set_xscale("log")
    ax.set_xlabel("impact speed (m/s)")
    ax.set_ylabel("coefficient of restitution e")
    ax.set_ylim(0, 1.05)
    ax.legend()
    ax.set_title("restitution")
    bx.loglog(v, col("contact_time"), "o-", label="powdem")
    bx.loglog(v, col("hertz_contact_time"), "k--", label="Hertz, closed form")
    bx.set_xlabel("impact speed (m/s)")
    bx.set_ylabel("contact time (s)")
    bx.legend()
    bx.set_title("contact time")
    fig.tight_layout()
    save_atomically(fig, sys.argv[2])
    return 0


if __name__ == "__main__":
    sys.exit(main())
