#pragma once
/// \file
/// Particle snapshots in LAMMPS's text dump format (`dump custom`, as OVITO documents it; ASE's
/// reader is the one tests/readers checks): one file per snapshot, dir/dump_<step>.lammpstrj
/// (OVITO loads the numbered series as one trajectory with the pattern dump_*.lammpstrj).
//
//   ITEM: TIMESTEP / ITEM: NUMBER OF ATOMS / ITEM: BOX BOUNDS [xy xz yz] pp pp pp / ITEM: ATOMS ...
//
// The box. LAMMPS's cell has its first edge along x and its second in the xy plane (an upper
// triangular matrix of edge columns); powdem's may be any right-handed H. The snapshot is written
// in the frame of H = Q R (Q a rotation, R upper triangular with a positive diagonal): every
// position, velocity and force is rotated by Q^T. A cell that is already upper triangular (every
// cell the paper's isostatic and closed-die paths produce) has Q = I and is written as it is.
// Without tilts the header is the orthogonal `BOX BOUNDS pp pp pp`.
//
// The columns:
//   id            original index + 1 (stable when the engine re-orders particles)
//   type          species + 1
//   radius mass   m, kg (the scaled mass)
//   x y z         the position, wrapped into the cell
//   ix iy iz      image counters: the unwrapped position is x + ix a + iy b + iz c (LAMMPS's
//                 convention; OVITO's "unwrap trajectories" and xu = x + ix lx + iy xy + iz xz)
//   vx vy vz      the full velocity in the laboratory, fluctuation + L x (the affine field of the
//                 deforming cell at the wrapped position, docs/theory.md section 6)
//   fluct_vx ...  the fluctuation about the affine field alone (what the damping and the kinetic
//                 energy of the engine see)
//   fx fy fz      the contact force of the last force evaluation
// Numbers are written with max_digits10 significant digits: a reader gets the engine's values.

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <ostream>
#include <stdexcept>
#include <string>
#include <type_traits>

#include <Eigen/Geometry>

#include "powdem/core/types.hpp"
#include "powdem/io/atomic_file.hpp"

namespace powdem {

/// The rotation Q and upper triangular R (positive diagonal) of H = Q R: R is the cell as LAMMPS
/// describes it (edges a = R e1 along x, b = R e2 in the xy plane), Q^T takes vectors into that
/// frame. H must be invertible.
template <Real T>
struct LammpsFrame {
    Matrix3<T> rotation;  ///< Q
    Matrix3<T> box;       ///< R = Q^T H
};

/// The LAMMPS frame of a cell matrix (columns: the edges a, b, c; right-handed): Q's columns are
/// a/|a|, the part of b normal to a, and their cross product (Gram-Schmidt, as LAMMPS's
/// Howto_triclinic converts general edges). An upper triangular H with a positive diagonal gives
/// Q = I and R = H exactly.
template <Real T>
[[nodiscard]] LammpsFrame<T> lammps_frame(const Matrix3<T>& h) {
    const bool upper = h(1, 0) == T(0) && h(2, 0) == T(0) && h(2, 1) == T(0);
    if (upper && h(0, 0) > T(0) && h(1, 1) > T(0) && h(2, 2) > T(0)) return {Matrix3<T>::Identity(), h};
    Matrix3<T> q;
    q.col(0) = h.col(0).normalized();
    q.col(1) = (h.col(1) - q.col(0).dot(h.col(1)) * q.col(0)).normalized();
    q.col(2) = q.col(0).cross(q.col(1));
    Matrix3<T> r = q.transpose() * h;
    r(1, 0) = r(2, 0) = r(2, 1) = T(0);  // zero but for rounding
    return {q, r};
}

/// Writes one snapshot of sim (a Simulation: particles(), cell(), velocity_gradient(),
/// step_count(), original_index()) to `out` in LAMMPS's dump format (columns in the file comment).
template <class Sim>
void write_lammps_dump(std::ostream& out, const Sim& sim) {
    using T = std::remove_cvref_t<decltype(sim.time())>;
    const auto& p = sim.particles();
    const std::size_t n = p.size();
    const LammpsFrame<T> frame = lammps_frame<T>(sim.cell().matrix());
    const Matrix3<T>& r = frame.box;
    const Matrix3<T> qt = frame.rotation.transpose();
    const auto& original = sim.original_index();
    const Matrix3<T>& l = sim.velocity_gradient();

    out.precision(std::numeric_limits<T>::max_digits10);
    out << "ITEM: TIMESTEP\n" << sim.step_count() << "\nITEM: NUMBER OF ATOMS\n" << n << '\n';
    const T xy = r(0, 1), xz = r(0, 2), yz = r(1, 2);
    if (xy == T(0) && xz == T(0) && yz == T(0)) {
        out << "ITEM: BOX BOUNDS pp pp pp\n"
            << T(0) << ' ' << r(0, 0) << '\n' << T(0) << ' ' << r(1, 1) << '\n' << T(0) << ' ' << r(2, 2) << '\n';
    } else {
        // LAMMPS writes the bounding box of the tilted cell, from which a reader recovers
        // xlo = xlo_bound - min(0, xy, xz, xy + xz), and so on (LAMMPS's Howto_triclinic).
        const T xmin = std::min({T(0), xy, xz, xy + xz}), xmax = std::max({T(0), xy, xz, xy + xz});
        out << "ITEM: BOX BOUNDS xy xz yz pp pp pp\n"
            << xmin << ' ' << r(0, 0) + xmax << ' ' << xy << '\n'
            << std::min(T(0), yz) << ' ' << r(1, 1) + std::max(T(0), yz) << ' ' << xz << '\n'
            << T(0) << ' ' << r(2, 2) << ' ' << yz << '\n';
    }
    out << "ITEM: ATOMS id type radius mass x y z ix iy iz vx vy vz fluct_vx fluct_vy fluct_vz fx fy fz\n";
    for (std::size_t i = 0; i < n; ++i) {
        const Vector3<T> x = qt * p.position[i];
        const Vector3<T> fluct = qt * p.velocity[i];
        const Vector3<T> full = qt * p.full_velocity(i, l);
        const Vector3<T> f = qt * p.force[i];
        const Eigen::Vector3i image = p.image.empty() ? Eigen::Vector3i::Zero() : p.image[i];
        out << original[i] + 1 << ' ' << p.species[i] + 1 << ' ' << p.radius[i] << ' ' << p.mass[i] << ' '
            << x[0] << ' ' << x[1] << ' ' << x[2] << ' ' << image[0] << ' ' << image[1] << ' ' << image[2] << ' '
            << full[0] << ' ' << full[1] << ' ' << full[2] << ' ' << fluct[0] << ' ' << fluct[1] << ' ' << fluct[2]
            << ' ' << f[0] << ' ' << f[1] << ' ' << f[2] << '\n';
    }
}

/// Writes dir/dump_<step>.lammpstrj (step: 12 digits) of sim, replaced atomically
/// (write_file_atomically_with); creates dir. Throws std::runtime_error if dir cannot be created,
/// std::filesystem::filesystem_error naming the file and the reason if it cannot be written.
template <class Sim>
void write_lammps_dump_snapshot(const std::filesystem::path& dir, const Sim& sim) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw std::runtime_error("cannot create '" + dir.string() + "': " + ec.message());
    char name[64];
    std::snprintf(name, sizeof name, "dump_%012llu.lammpstrj", static_cast<unsigned long long>(sim.step_count()));
    write_file_atomically_with(dir / name, [&](std::ostream& out) { write_lammps_dump(out, sim); });
}

}  // namespace powdem
