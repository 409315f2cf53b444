#!/usr/bin/python3
"""Random sequential addition of N non-overlapping equal spheres in a periodic cube.
Writes a LAMMPS/LIGGGHTS data file (atom_style sphere / granular:
  id type diameter density x y z).  Pure Python, cell list, no numpy.
usage: gen_rsa.py N phi seed out.data [d=300e-6] [rho=2700]

Provenance: copied unchanged (apart from this paragraph) from the peer baseline record,
shared/peers/gen_rsa.py (measured 2026-12-13, see README.md here), so that this folder
reproduces the scene without it.
"""
import sys, math, random

def main():
    N = int(sys.argv[1]); phi = float(sys.argv[2]); seed = int(sys.argv[3]); out = sys.argv[4]
    d = float(sys.argv[5]) if len(sys.argv) > 5 else 300e-6
    rho = float(sys.argv[6]) if len(sys.argv) > 6 else 2700.0
    L = (N * math.pi * d**3 / 6.0 / phi) ** (1.0 / 3.0)
    nc = max(3, int(L / d))          # cell edge >= d
    cs = L / nc
    cells = {}
    rng = random.Random(seed)
    pts = []
    d2 = d * d
    tries = 0
    while len(pts) < N:
        tries += 1
        if tries > 200 * N:
            sys.exit("RSA failed: phi too high")
        x, y, z = rng.random() * L, rng.random() * L, rng.random() * L
        ci, cj, ck = int(x / cs) % nc, int(y / cs) % nc, int(z / cs) % nc
        ok = True
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                for dk in (-1, 0, 1):
                    for (px, py, pz) in cells.get(((ci + di) % nc, (cj + dj) % nc, (ck + dk) % nc), ()):
                        dx = x - px; dx -= L * round(dx / L)
                        dy = y - py; dy -= L * round(dy / L)
                        dz = z - pz; dz -= L * round(dz / L)
                        if dx * dx + dy * dy + dz * dz < d2:
                            ok = False; break
                    if not ok: break
                if not ok: break
            if not ok: break
        if ok:
            pts.append((x, y, z))
            cells.setdefault((ci, cj, ck), []).append((x, y, z))
    with open(out, "w") as f:
        f.write("RSA packing N=%d phi=%.4f seed=%d d=%g\n\n" % (N, phi, seed, d))
        f.write("%d atoms\n1 atom types\n\n" % N)
        f.write("0 %.10g xlo xhi\n0 %.10g ylo yhi\n0 %.10g zlo zhi\n\nAtoms\n\n" % (L, L, L))
        for i, (x, y, z) in enumerate(pts, 1):
            f.write("%d 1 %.10g %.10g %.10g %.10g %.10g\n" % (i, d, rho, x, y, z))
    sys.stderr.write("wrote %s: N=%d L=%.6g (%.3f d) tries=%d\n" % (out, N, L, L / d, tries))

main()
