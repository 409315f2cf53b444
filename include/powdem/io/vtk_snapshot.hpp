#pragma once
/// \file
/// ParaView snapshots: legacy-format ASCII VTK UNSTRUCTURED_GRID, two files per snapshot.
//   particles_<step>.vtk: one vertex cell per particle; point data radius, species, coordination,
//                         velocity (the full velocity, fluctuation + L x), fluctuating_velocity
//                         (about the affine field of the deforming cell), force.
//   contacts_<step>.vtk:  one line cell per touching contact from the first centre to the minimum image
//                         of the second (so lines across the periodic boundary stay short);
//                         cell data normal_force (N, tensile negative) and state (NormalState).
// The legacy format is sections of plain numbers; no VTK library is needed to write it. An
// unstructured grid, not POLYDATA: ParaView reads both, and so do more other readers (meshio).

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "powdem/contact/normal_response.hpp"
#include "powdem/io/atomic_file.hpp"

namespace powdem {

/// Writes dir/particles_<step>.vtk and dir/contacts_<step>.vtk (step: 12 digits) of sim (a
/// Simulation: particles(), for_each_contact()); creates dir. `title` heads line 2 of each file.
/// Each file is replaced atomically (write_file_atomically). Throws std::runtime_error if dir
/// cannot be created, std::filesystem::filesystem_error (a std::runtime_error) naming the file
/// and the reason if a file cannot be written.
template <class Sim>
void write_vtk_snapshot(const std::filesystem::path& dir, const Sim& sim, const std::string& title = "powdem") {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw std::runtime_error("cannot create '" + dir.string() + "': " + ec.message());
    char name[64];
    std::snprintf(name, sizeof name, "%012llu", static_cast<unsigned long long>(sim.step_count()));
    const auto& p = sim.particles();
    const std::size_t n = p.size();

    struct Line {
        std::size_t i;
        double to[3];
        double normal_force;
        int state;
    };
    std::vector<Line> lines;
    std::vector<int> coordination(n, 0);
    sim.for_each_contact([&](const auto& c) {
        const auto end = p.position[c.first] + c.branch;
        lines.push_back({c.first, {double(end.x()), double(end.y()), double(end.z())}, double(c.force.normal.force),
                         static_cast<int>(c.force.normal.state)});
        ++coordination[c.first];
        ++coordination[c.second];
    });

    // Each file is built in memory and replaced atomically: a kill or a full disk never leaves a
    // truncated snapshot for ParaView to choke on.
    auto write = [&](const std::string& prefix, auto&& body) {
        write_file_atomically_with(dir / (prefix + name + ".vtk"), [&](std::ostream& out) {
            out.precision(9);
            out << "# vtk DataFile Version 3.0\n" << title << " step " << sim.step_count() << "\nASCII\nDATASET UNSTRUCTURED_GRID\n";
            body(out);
        });
    };
    write("particles_", [&](std::ostream& out) {
        out << "POINTS " << n << " double\n";
        for (std::size_t i = 0; i < n; ++i) out << p.position[i].x() << ' ' << p.position[i].y() << ' ' << p.position[i].z() << '\n';
        out << "CELLS " << n << ' ' << 2 * n << '\n';
        for (std::size_t i = 0; i < n; ++i) out << "1 " << i << '\n';
        out << "CELL_TYPES " << n << '\n';  // 1: VTK_VERTEX
        for (std::size_t i = 0; i < n; ++i) out << "1\n";
        out << "POINT_DATA " << n << "\nSCALARS radius double 1\nLOOKUP_TABLE default\n";
        for (std::size_t i = 0; i < n; ++i) out << p.radius[i] << '\n';
        out << "SCALARS species int 1\nLOOKUP_TABLE default\n";
        for (std::size_t i = 0; i < n; ++i) out << p.species[i] << '\n';
        out << "SCALARS coordination int 1\nLOOKUP_TABLE default\n";
        for (std::size_t i = 0; i < n; ++i) out << coordination[i] << '\n';
        // Image counters: the unwrapped position is the point + H image (io/lammps_dump.hpp).
        out << "SCALARS image int 3\nLOOKUP_TABLE default\n";
        for (std::size_t i = 0; i < n; ++i) {
            const Eigen::Vector3i k = p.image.empty() ? Eigen::Vector3i::Zero() : p.image[i];
            out << k[0] << ' ' << k[1] << ' ' << k[2] << '\n';
        }
        out << "VECTORS velocity double\n";
        for (std::size_t i = 0; i < n; ++i) {
            const auto v = p.full_velocity(i, sim.velocity_gradient());
            out << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
        }
        out << "VECTORS fluctuating_velocity double\n";
        for (std::size_t i = 0; i < n; ++i) out << p.velocity[i].x() << ' ' << p.velocity[i].y() << ' ' << p.velocity[i].z() << '\n';
        out << "VECTORS force double\n";
        for (std::size_t i = 0; i < n; ++i) out << p.force[i].x() << ' ' << p.force[i].y() << ' ' << p.force[i].z() << '\n';
    });
    write("contacts_", [&](std::ostream& out) {
        const std::size_t m = lines.size();
        out << "POINTS " << 2 * m << " double\n";
        for (const Line& l : lines) {
            const auto& a = p.position[l.i];
            out << a.x() << ' ' << a.y() << ' ' << a.z() << '\n' << l.to[0] << ' ' << l.to[1] << ' ' << l.to[2] << '\n';
        }
        out << "CELLS " << m << ' ' << 3 * m << '\n';
        for (std::size_t k = 0; k < m; ++k) out << "2 " << 2 * k << ' ' << 2 * k + 1 << '\n';
        out << "CELL_TYPES " << m << '\n';  // 3: VTK_LINE
        for (std::size_t k = 0; k < m; ++k) out << "3\n";
        out << "CELL_DATA " << m << "\nSCALARS normal_force double 1\nLOOKUP_TABLE default\n";
        for (const Line& l : lines) out << l.normal_force << '\n';
        out << "SCALARS state int 1\nLOOKUP_TABLE default\n";
        for (const Line& l : lines) out << l.state << '\n';
    });
}

}  // namespace powdem
