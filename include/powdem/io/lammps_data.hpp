#pragma once
/// \file
/// A packing as a LAMMPS data file (`read_data`, `atom_style sphere`, `units si`), both ways:
/// write_lammps_data starts a LAMMPS run with `pair_style powdem` (integrations/lammps) from the
/// very packing a powdem run starts from; read_lammps_data reads such a file (LAMMPS's
/// `write_data` of an atom_style sphere system, or write_lammps_data's) back.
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

#include <algorithm>
#include <cmath>
#include <istream>
#include <limits>
#include <map>
#include <numbers>
#include <ostream>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "powdem/core/error.hpp"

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

/// The contents of a LAMMPS data file of atom_style sphere, atoms in the order of their ids.
struct LammpsData {
    /// The cell: columns a = (lx, 0, 0), b = (xy, ly, 0), c = (xz, yz, lz) (LAMMPS's frame).
    Matrix3<double> cell = Matrix3<double>::Zero();
    Vector3<double> origin = Vector3<double>::Zero();  ///< (xlo, ylo, zlo): positions are relative to it
    std::size_t atom_types = 0;
    std::vector<long long> id;
    std::vector<int> type;                   ///< 1-based, as in the file
    std::vector<double> radius;              ///< m: half the diameter column
    std::vector<double> density;             ///< kg/m^3
    std::vector<Vector3<double>> position;   ///< m, x - origin
    std::vector<Eigen::Vector3i> image;      ///< ix iy iz (0 when the file has none)
    std::vector<Vector3<double>> velocity;   ///< m/s (0 without a Velocities section)
    std::vector<Vector3<double>> angular_velocity;  ///< rad/s (the same)
};

namespace detail {
// The line's text without its comment (from '#') and surrounding blanks.
inline std::string data_line_content(const std::string& line) {
    std::string t = line.substr(0, line.find('#'));
    const auto a = t.find_first_not_of(" \t\r");
    if (a == std::string::npos) return {};
    return t.substr(a, t.find_last_not_of(" \t\r") - a + 1);
}
}  // namespace detail

/// Reads a LAMMPS data file of atom_style sphere from `in` (`source` names it in messages):
/// the header's `atoms`, `atom types`, box bounds and tilt factors, the `Atoms` section (id type
/// diameter density x y z [ix iy iz]) and, if present, `Velocities` (id vx vy vz wx wy wz). A
/// section this reader does not know (Masses, Bonds, ...) is an error, as is an Atoms section
/// styled other than sphere. Throws invalid_parameter naming `source`, the line and what is wrong.
[[nodiscard]] inline LammpsData read_lammps_data(std::istream& in, const std::string& source) {
    LammpsData d;
    std::size_t atoms = 0;
    bool have_atoms = false, box[3] = {false, false, false};
    std::size_t number = 0;
    std::string line;
    const auto fail = [&](const std::string& what) -> void {
        throw invalid_parameter(source + ":" + std::to_string(number) + ": " + what);
    };
    const auto fields = [](const std::string& text) {
        std::vector<std::string> f;
        std::istringstream s(text);
        for (std::string w; s >> w;) f.push_back(w);
        return f;
    };
    const auto real = [&](const std::string& w) {
        std::size_t used = 0;
        double v = 0;
        try {
            v = std::stod(w, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used != w.size() || !std::isfinite(v)) fail("'" + w + "' is not a finite number");
        return v;
    };
    const auto integer = [&](const std::string& w) {
        std::size_t used = 0;
        long long v = 0;
        try {
            v = std::stoll(w, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used != w.size()) fail("'" + w + "' is not an integer");
        return v;
    };
    std::getline(in, line);  // the title line, which LAMMPS skips
    ++number;
    std::string section;
    std::map<long long, std::size_t> row_of;  // id -> row of the Atoms section
    std::size_t velocities = 0;
    while (std::getline(in, line)) {
        ++number;
        const std::string text = detail::data_line_content(line);
        if (text.empty()) continue;
        const auto f = fields(text);
        if (section.empty() || (std::isalpha(static_cast<unsigned char>(text[0])) != 0)) {
            // A header keyword line, or the start of a section.
            if (f.size() == 2 && f[1] == "atoms") {
                atoms = static_cast<std::size_t>(integer(f[0]));
                have_atoms = true;
                continue;
            }
            if (f.size() == 3 && f[1] == "atom" && f[2] == "types") {
                d.atom_types = static_cast<std::size_t>(integer(f[0]));
                continue;
            }
            if (f.size() == 4 && (f[2] + f[3] == "xloxhi" || f[2] + f[3] == "yloyhi" || f[2] + f[3] == "zlozhi")) {
                const int k = f[2][0] - 'x';
                const double lo = real(f[0]), hi = real(f[1]);
                if (!(hi > lo)) fail(f[2] + " " + f[3] + " = " + f[0] + " " + f[1] + ": the upper bound must be above the lower");
                d.origin[k] = lo;
                d.cell(k, k) = hi - lo;
                box[k] = true;
                continue;
            }
            if (f.size() == 6 && f[3] == "xy" && f[4] == "xz" && f[5] == "yz") {
                d.cell(0, 1) = real(f[0]);
                d.cell(0, 2) = real(f[1]);
                d.cell(1, 2) = real(f[2]);
                continue;
            }
            if (f[0] == "Atoms") {
                if (!have_atoms) fail("the Atoms section comes before the number of atoms");
                const auto hash = line.find('#');
                const std::string style = hash == std::string::npos ? std::string() : detail::data_line_content(line.substr(hash + 1));
                if (!style.empty() && style != "sphere") fail("Atoms # " + style + ": only atom_style sphere is read");
                section = "Atoms";
                d.id.reserve(atoms);
                // Zero unless a Velocities section says otherwise.
                d.velocity.assign(atoms, Vector3<double>::Zero());
                d.angular_velocity.assign(atoms, Vector3<double>::Zero());
                continue;
            }
            if (f[0] == "Velocities") {
                if (d.id.size() != atoms) fail("Velocities before the " + std::to_string(atoms) + " atoms of the Atoms section");
                section = "Velocities";
                continue;
            }
            fail("'" + text + "' is not a header line or section this reader knows (atom_style sphere: atoms, atom types, "
                 "box bounds, tilt factors, Atoms, Velocities)");
        }
        if (section == "Atoms") {
            if (f.size() != 7 && f.size() != 10) fail(std::to_string(f.size()) + " columns: Atoms # sphere has 7 (id type diameter density x y z) or 10 (with ix iy iz)");
            if (d.id.size() == atoms) fail("more atom lines than the " + std::to_string(atoms) + " atoms of the header");
            const long long id = integer(f[0]);
            if (!row_of.emplace(id, d.id.size()).second) fail("atom id " + f[0] + " appears twice");
            const long long type = integer(f[1]);
            if (type < 1 || static_cast<std::size_t>(type) > d.atom_types) {
                fail("atom type " + f[1] + " is outside the allowed range [1, " + std::to_string(d.atom_types) + "]");
            }
            const double diameter = real(f[2]), density = real(f[3]);
            if (!(diameter > 0)) fail("diameter " + f[2] + " is outside the allowed range (0, inf)");
            if (!(density > 0)) fail("density " + f[3] + " is outside the allowed range (0, inf)");
            d.id.push_back(id);
            d.type.push_back(static_cast<int>(type));
            d.radius.push_back(diameter / 2);
            d.density.push_back(density);
            d.position.push_back(Vector3<double>(real(f[4]), real(f[5]), real(f[6])) - d.origin);
            d.image.push_back(f.size() == 10 ? Eigen::Vector3i(static_cast<int>(integer(f[7])), static_cast<int>(integer(f[8])),
                                                                static_cast<int>(integer(f[9])))
                                             : Eigen::Vector3i::Zero());
        } else if (section == "Velocities") {
            if (f.size() != 7) fail(std::to_string(f.size()) + " columns: Velocities of atom_style sphere has 7 (id vx vy vz wx wy wz)");
            const auto row = row_of.find(integer(f[0]));
            if (row == row_of.end()) fail("velocity of atom id " + f[0] + ", which the Atoms section does not have");
            d.velocity[row->second] = Vector3<double>(real(f[1]), real(f[2]), real(f[3]));
            d.angular_velocity[row->second] = Vector3<double>(real(f[4]), real(f[5]), real(f[6]));
            ++velocities;
        }
    }
    if (!have_atoms) fail("no 'N atoms' line");
    if (!box[0] || !box[1] || !box[2]) fail("the box bounds (xlo xhi, ylo yhi, zlo zhi) are incomplete");
    if (d.id.size() != atoms) fail(std::to_string(d.id.size()) + " atom lines, the header says " + std::to_string(atoms));
    if (velocities != 0 && velocities != atoms) fail(std::to_string(velocities) + " velocities for " + std::to_string(atoms) + " atoms");
    // In the order of the ids (LAMMPS's write_data writes them in any order): row_of is ordered.
    std::vector<std::size_t> order;
    order.reserve(atoms);
    for (const auto& entry : row_of) order.push_back(entry.second);
    const auto permute = [&](auto& column) {
        const auto copy = column;
        for (std::size_t k = 0; k < atoms; ++k) column[k] = copy[order[k]];
    };
    permute(d.id);
    permute(d.type);
    permute(d.radius);
    permute(d.density);
    permute(d.position);
    permute(d.image);
    permute(d.velocity);
    permute(d.angular_velocity);
    return d;
}

}  // namespace powdem
