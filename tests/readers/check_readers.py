#!/usr/bin/python3
"""The LAMMPS dump and VTK snapshot of powdem read back by real readers (test readers/lammps_dump_and_vtk).

    check_readers.py --writer <powdem_snapshot_writer> --dir <scratch folder>

Runs the writer (tests/readers/write_snapshots.cpp), then reads its dump with ASE's
`lammps-dump-text` reader (the box, including the triclinic tilts, ids, types, positions,
velocities, forces) and its VTK files with meshio, and compares them with reference.json, which
holds the engine's own values in powdem's frame. The dump is in LAMMPS's frame, H = Q R: this
script computes Q and R with numpy's QR decomposition on its own. The columns ASE does not keep
(ix iy iz, the fluctuating velocity, radius, mass) are read from the same file by name, after ASE
has accepted it. Tolerances: the dump's values have 17 significant digits, so one read back
differs from the engine's by the rounding of the rotation only (a few ulps of the largest entry):
1e-12 of the cell size, the largest velocity or force covers it with room. The VTK files have 9
digits (a half unit of the 9th is 5e-9 relative): 1e-8 of the largest value.
"""
import argparse
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import ase.io
import meshio
from ase.calculators.lammps import convert

failures = []


def check(ok, what):
    print(("ok    " if ok else "FAIL  ") + what)
    if not ok:
        failures.append(what)


def close(a, b, scale):
    return np.allclose(np.asarray(a, float), np.asarray(b, float), rtol=0, atol=1e-12 * scale)


def lammps_frame(h):
    """Q, R with H = Q R, R upper triangular with a positive diagonal (LAMMPS's cell)."""
    q, r = np.linalg.qr(h)
    signs = np.sign(np.diag(r))
    return q * signs, (r.T * signs).T


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--writer", required=True)
    parser.add_argument("--dir", required=True)
    args = parser.parse_args()
    out = Path(args.dir)
    shutil.rmtree(out, ignore_errors=True)
    subprocess.run([args.writer, str(out)], check=True)
    ref = json.loads((out / "reference.json").read_text())
    h = np.array(ref["cell"])
    l = np.array(ref["velocity_gradient"])
    parts = sorted(ref["particles"], key=lambda p: p["id"])
    n = len(parts)
    x = np.array([p["position"] for p in parts])
    fluct = np.array([p["fluctuating_velocity"] for p in parts])
    force = np.array([p["force"] for p in parts])
    full = fluct + x @ l.T
    image = np.array([p["image"] for p in parts])
    q, r = lammps_frame(h)
    size = np.abs(h).max()
    vscale = np.abs(full).max()
    fscale = max(np.abs(force).max(), 1e-300)
    check(ref["face_crossings"] > 0, f"the run crossed the cell's faces ({ref['face_crossings']} times): the image counters are exercised")
    check(not np.allclose(q, np.eye(3)), "the cell is not upper triangular: the dump must rotate into LAMMPS's frame")

    # --- the LAMMPS dump, through ASE
    dumps = sorted(out.glob("dump_*.lammpstrj"))
    check(len(dumps) == 1 and dumps[0].name == f"dump_{ref['step']:012d}.lammpstrj", "one dump file, named by the step")
    atoms = ase.io.read(dumps[0], format="lammps-dump-text", index=-1)
    check(len(atoms) == n, f"ASE reads {len(atoms)} atoms (expected {n})")
    check(close(atoms.cell.array, r.T, size), "ASE's cell (rows: the edges) is R of H = Q R, tilts included")
    check(close(atoms.get_positions(), x @ q, size), "ASE's positions are Q^T x")
    # ASE converts LAMMPS 'metal' velocities to its own unit; undo that to compare.
    v_ase = atoms.get_velocities() / convert(1.0, "velocity", "metal", "ASE")
    check(close(v_ase, full @ q, vscale), "ASE's velocities are the full velocities Q^T (v + L x)")
    check(close(atoms.get_forces(), force @ q, fscale), "ASE's forces are Q^T f")
    check(list(atoms.get_atomic_numbers()) == [p["species"] + 1 for p in parts], "types are species + 1")

    lines = dumps[0].read_text().splitlines()
    header = lines[lines.index(next(s for s in lines if s.startswith("ITEM: ATOMS")))].split()[2:]
    rows = np.array([s.split() for s in lines[lines.index("ITEM: ATOMS " + " ".join(header)) + 1:]], float)
    col = {name: k for k, name in enumerate(header)}
    rows = rows[np.argsort(rows[:, col["id"]])]
    check(list(rows[:, col["id"]].astype(int)) == [p["id"] for p in parts], "ids are the original indices + 1")
    dump_image = rows[:, [col["ix"], col["iy"], col["iz"]]].astype(int)
    check((dump_image == image).all(), "ix iy iz equal the image counters recorded from the trajectory")
    unwrapped_dump = rows[:, [col["x"], col["y"], col["z"]]] + dump_image @ r.T
    check(close(unwrapped_dump, (x + image @ h.T) @ q, size * (1 + np.abs(image).max())),
          "x + ix a + iy b + iz c (LAMMPS's unwrapping) is Q^T of the unwrapped position")
    check(close(rows[:, [col["fluct_vx"], col["fluct_vy"], col["fluct_vz"]]], fluct @ q, vscale),
          "fluct_vx.. are the fluctuating velocities")
    check(close(rows[:, col["radius"]], [p["radius"] for p in parts], 1e-4), "radius column")

    # --- the VTK snapshot, through meshio
    particles = meshio.read(out / f"particles_{ref['step']:012d}.vtk")
    # The VTK file is in the engine's order; map it to ids through the positions (distinct).
    order = [int(np.argmin(np.linalg.norm(x - point, axis=1))) for point in particles.points]
    check(sorted(order) == list(range(n)), f"meshio reads {len(particles.points)} particle points, one per sphere")
    check(close(particles.points, x[order], size * 1e4), "points are the positions (9 digits)")
    data = particles.point_data
    check(close(data["radius"], [parts[k]["radius"] for k in order], 1e-4 * 1e4), "point data radius")
    check(close(data["velocity"], full[order], vscale * 1e4), "point data velocity is the full velocity (9 digits)")
    check(close(data["fluctuating_velocity"], fluct[order], vscale * 1e4), "point data fluctuating_velocity")
    check(close(data["force"], force[order], fscale * 1e4), "point data force")
    check((np.asarray(data["image"]).astype(int) == image[order]).all(), "point data image: the image counters")
    contacts = meshio.read(out / f"contacts_{ref['step']:012d}.vtk")
    m = len(ref["contact_normal_forces"])
    line_cells = sum(len(block.data) for block in contacts.cells if block.type == "line")
    check(line_cells == m, f"meshio reads {line_cells} contact lines (expected {m})")
    if m:
        forces = np.concatenate(contacts.cell_data["normal_force"]).ravel()
        check(close(sorted(forces), sorted(ref["contact_normal_forces"]), np.abs(forces).max() * 1e4),
              "cell data normal_force")

    if failures:
        sys.exit(f"check_readers: {len(failures)} check(s) failed")
    print("check_readers: OK")


if __name__ == "__main__":
    main()
