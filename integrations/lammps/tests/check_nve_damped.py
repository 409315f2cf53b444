#!/usr/bin/python3
"""Checks fix powdem/nve step by step against powdem's damped velocity Verlet (README.md here).

For every step n -> n+1 of the dump of nve_damped.in, with h = dt/2 and D the local damping
F_k - alpha |F_k| sgn(v_k) (integrate/damping.hpp):
    v' = v_n + (h / m) D(F_n, v_n),  x_{n+1} = x_n + dt v',  v_{n+1} = v' + (h / m) D(F_{n+1}, v')
and, with rotations, the same for the spins with I = 2/5 m r^2 and the torques. The arithmetic is
the fix's (and powdem's damped_half_kick) in the same order, in IEEE doubles, so the dumped state
must be reproduced exactly. The path must include steps with a contact force (and, with
rotations, a torque), so that a dump without a collision cannot pass.

  check_nve_damped.py --dump FILE --dt DT --alpha A --rotations yes|no
"""
import argparse
import sys


def frames(path):
    with open(path) as f:
        lines = f.read().split("\n")
    out, i = [], 0
    while i < len(lines):
        if lines[i] == "ITEM: TIMESTEP":
            step = int(lines[i + 1])
            n = int(lines[i + 3])
            header = lines[i + 8].split()[2:]
            atoms = {}
            for row in lines[i + 9:i + 9 + n]:
                values = dict(zip(header, row.split()))
                atoms[int(values["id"])] = {k: float(v) for k, v in values.items()}
            out.append((step, atoms))
            i += 9 + n
        else:
            i += 1
    return out


def damp(force, velocity, alpha):
    sign = (velocity > 0) - (velocity < 0)
    return force - alpha * abs(force) * sign


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dump", required=True)
    ap.add_argument("--dt", type=float, required=True)
    ap.add_argument("--alpha", type=float, required=True)
    ap.add_argument("--rotations", choices=["yes", "no"], required=True)
    a = ap.parse_args()
    fr = frames(a.dump)
    if len(fr) < 2:
        sys.exit(f"check_nve_damped.py: {a.dump}: fewer than two frames")
    dt, h = a.dt, a.dt / 2
    worst, forced, torqued, spins_moved = 0.0, 0, 0, False
    for (s0, now), (s1, nxt) in zip(fr, fr[1:]):
        for i, p in now.items():
            q = nxt[i]
            m = p["mass"]
            for d in "xyz":
                v_half = p["v" + d] + h / m * damp(p["f" + d], p["v" + d], a.alpha)
                x = p[d] + dt * v_half
                v = v_half + h / m * damp(q["f" + d], v_half, a.alpha)
                worst = max(worst, abs(x - q[d]), abs(v - q["v" + d]))
                if a.rotations == "yes":
                    inertia = 0.4 * m * p["radius"] * p["radius"]
                    w_half = p["omega" + d] + h / inertia * damp(p["tq" + d], p["omega" + d], a.alpha)
                    w = w_half + h / inertia * damp(q["tq" + d], w_half, a.alpha)
                    worst = max(worst, abs(w - q["omega" + d]))
                elif q["omega" + d] != p["omega" + d]:
                    spins_moved = True
            forced += any(p["f" + d] != 0 for d in "xyz")
            torqued += any(p["tq" + d] != 0 for d in "xyz")
    print(f"{len(fr)} frames; {forced} atom-steps with a force, {torqued} with a torque; largest difference {worst:.3g}")
    failures = []
    if worst != 0:
        failures.append(f"the dumped state differs from the damped velocity Verlet by {worst:.3g}")
    if forced == 0:
        failures.append("no step had a contact force")
    if a.rotations == "yes" and torqued == 0:
        failures.append("no step had a torque")
    if spins_moved:
        failures.append("rotations no, yet a spin changed")
    for f in failures:
        print("FAIL:", f)
    print("PASS" if not failures else f"FAILED ({len(failures)})")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
