#!/usr/bin/python3
"""Compares the final states ranks.in printed on 1, 2 and 4 ranks (README.md in this folder).

    check_ranks.py state1.txt state2.txt state4.txt

Each file holds one line "RANKS D=... P=... KE=... Z=...". The runs differ only in the order in
which LAMMPS sums each atom's forces (the decomposition decides the neighbour order), so they
agree to the effects of rounding. The tolerances are set from measurements on this scene
(README.md): a history lost or mis-transferred at a rank boundary changes P by orders more.
"""
import re
import sys

# quantity: (relative tolerance, why)
TOLERANCE = {
    "D": (1e-12, "the box follows fix deform alone: the same arithmetic on every rank count"),
    "P": (1e-9, "measured 2e-11 at 4 ranks; a 1-ulp change of the initial velocities gives 4e-14"),
    "KE": (1e-5, "measured 3e-7 at 4 ranks: KE is 1e-9 J, the residue of a nearly static packing"),
    "Z": (0.0, "contacts are counted, and no contact is near its threshold in this scene"),
}


def read(path):
    with open(path) as f:
        text = f.read()
    m = re.search(r"RANKS D=(\S+) P=(\S+) KE=(\S+) Z=(\S+)", text)
    if not m:
        sys.exit("check_ranks.py: %s has no RANKS line (did the run finish?)" % path)
    return dict(zip(("D", "P", "KE", "Z"), map(float, m.groups())))


def main(paths):
    if len(paths) < 2:
        sys.exit("usage: check_ranks.py state1.txt stateN.txt ...")
    ref = read(paths[0])
    failures = 0
    for path in paths[1:]:
        other = read(path)
        for key, (tol, why) in TOLERANCE.items():
            diff = abs(other[key] - ref[key]) / max(abs(ref[key]), 1e-300)
            ok = diff <= tol
            failures += not ok
            print("%-4s %s: %.17g against %.17g, relative %.3g (allowed %.0e: %s)%s" % (
                key, path, other[key], ref[key], diff, tol, why, "" if ok else "  FAIL"))
    print("PASS" if failures == 0 else "FAILED (%d)" % failures)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
