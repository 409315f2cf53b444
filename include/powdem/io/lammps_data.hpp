#pragma once
/// \file
/// A packing as a LAMMPS data file (`read_data`, `atom_style sphere`, `units si`): the way to
/// start a LAMMPS run with `pair_style powdem` (integrations/lammps) from the very packing a
/// powdem run starts from.
//
//   LAMMPS data file ... / N atoms / K atom types / 0 a xlo xhi ... [xy xz yz] /
//   Atoms # sphere: id type diameter density x y z ix iy iz /
//   Velocities: id vx vy vz wx wy wz
//
// The cell is written in LAMMPS's frame (lammps_frame, io/lammps_dump.hpp: positions and
// velocities rotated by Q^T; Q = I for an upper triangular cell). The density column is the
// particle's (scaled) mass over its volume, so LAMMPS's rmass = 4/3 pi r^3 density is powdem's
// mass to rounding. The velocities are the fluctuations about the cell's affine field: LAMMPS's
// `fix deform ... remap x` moves atoms with the box and keeps them out of v. Numbers carry
// max_digits10 significant digits.

#include <cmath>
#include <limits>
#include <numbers>
#include <ostream>
#include <string_view>
#include <type_traits>

#include "powdem/core/types.hpp"
#include "powdem/io/lammps_dump.hpp"

namespace powdem {

/// Writes the particles and cell of sim (a Simulation: particles(), cell(), species()) to `out`
/// as a LAMMPS data file for atom_style sphere; type = species + 1, one type per species of the
/// table. `title` is the first line (LAMMPS ignores it).
template <class Sim>
void write_lammps_data(std::ostream& out, const Sim& sim, std::string_view title) {
    using T = std::remove_cvref_t<decltype(sim.time())>;
    const auto& p = sim.particles();
    const std::size_t n = p.size();
    const LammpsFrame<T> frame = lammps_frame<T>(sim.cell().matrix());
    const Matrix3<T>& r = frame.box;
    const Matrix3<T> qt = frame.rotation.transpose();

    out.precision(std::numeric_limits<T>::max_digits10);
    out << title << "\n\n" << n << " atoms\n" << sim.species().size() << " atom types\n\n";
    out << T(0) << ' ' << r(0, 0) << " xlo xhi\n" << T(0) << ' ' << r(1, 1) << " ylo yhi\n" << T(0) << ' ' << r(2, 2) << " zlo zhi\n";
    if (r(0, 1) != T(0) || r(0, 2) != T(0) || r(1, 2) != T(0)) out << r(0, 1) << ' ' << r(0, 2) << ' ' << r(1, 2) << " xy xz yz\n";
    out << "\nAtoms # sphere\n\n";
    for (std::size_t i = 0; i < n; ++i) {
        const Vector3<T> x = qt * p.position[i];
        const T volume = T(4) / T(3) * std::numbers::pi_v<T> * p.radius[i] * p.radius[i] * p.radius[i];
        const Eigen::Vector3i image = p.image.empty() ? Eigen::Vector3i::Zero() : p.image[i];
        out << i + 1 << ' ' << p.species[i] + 1 << ' ' << T(2) * p.radius[i] << ' ' << p.mass[i] / volume << ' ' << x[0] << ' '
            << x[1] << ' ' << x[2] << ' ' << image[0] << ' ' << image[1] << ' ' << image[2] << '\n';
    }
    out << "\nVelocities\n\n";
    for (std::size_t i = 0; i < n; ++i) {
        const Vector3<T> v = qt * p.velocity[i];
        const Vector3<T> w = p.has_rotations() ? Vector3<T>(qt * p.angular_velocity[i]) : Vector3<T>::Zero();
        out << i + 1 << ' ' << v[0] << ' ' << v[1] << ' ' << v[2] << ' ' << w[0] << ' ' << w[1] << ' ' << w[2] << '\n';
    }
}

}  // namespace powdem
