// tests/readers: writes a LAMMPS dump and a VTK snapshot of a small run, and reference.json with
// what they must hold, for check_readers.py to read back with real readers (ASE, meshio).
//   powdem_snapshot_writer <dir>
// The run: 24 Hertz spheres in a rotated, sheared cell (so that the dump must rotate into
// LAMMPS's frame and write a triclinic box) under a shearing velocity gradient, with velocities
// large enough that spheres cross the cell's faces several times, wrapped at every rebuild. The
// reference image counters come from an independent record of the trajectory: each step's change
// of the fractional coordinates, reduced to the nearest image and summed (a step moves a sphere by
// far less than half a cell), not from the engine's wrapping.
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/io/lammps_dump.hpp"
#include "powdem/io/vtk_snapshot.hpp"
#include "powdem/packing/random_packing.hpp"
#include "powdem/simulation/simulation.hpp"

namespace {

using namespace powdem;
using Model = ContactModel<Hertz<double>>;
using Sim = Simulation<Model, NoDamping<double>>;

nlohmann::json vec(const Vector3<double>& v) { return {v[0], v[1], v[2]}; }

nlohmann::json mat(const Matrix3<double>& m) {  // row by row
    nlohmann::json rows = nlohmann::json::array();
    for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
    return rows;
}

int run(const std::filesystem::path& dir) {
    PackingRequest<double> request;
    request.particles = 24;
    request.relative_density = 0.25;
    request.radii = RadiusDistribution<double>::monosize(150e-6);
    request.seed = 3;
    const Packing<double> packing = random_loose_packing(request);
    // A rotation about (1, 2, 3) by 0.4 rad times a mild shear: H is not upper triangular.
    const Matrix3<double> rotation = Eigen::AngleAxisd(0.4, Vector3<double>(1, 2, 3).normalized()).toRotationMatrix();
    Matrix3<double> shear = Matrix3<double>::Identity();
    shear(0, 1) = 0.05;
    const Matrix3<double> map = rotation * shear;
    std::vector<Vector3<double>> positions;
    for (const auto& x : packing.positions) positions.push_back(map * x);
    SimulationSettings<double> settings;
    settings.reorder_particles = true;  // the ids must follow the spheres through the re-ordering
    Sim sim(Model{Hertz<double>{}}, SpeciesTable<double>({fig3_material<double>()}),
            PeriodicCell<double>(map * packing.cell.matrix()), positions, packing.radii, packing.species,
            NoDamping<double>{}, settings);
    std::mt19937_64 rng(7);
    std::normal_distribution<double> speed(0.0, 5.0);  // m/s: a cell length in ~2e-4 s
    std::vector<Vector3<double>> v(sim.particles().size());
    for (auto& vi : v) vi = Vector3<double>(speed(rng), speed(rng), speed(rng));
    sim.set_velocities(v);
    Matrix3<double> l = Matrix3<double>::Zero();
    l(0, 1) = 20.0;  // 1/s: shears the cell while the spheres fly
    l(2, 2) = -5.0;
    sim.set_velocity_gradient(l);

    // Fractional coordinates, unwrapped by summing each step's nearest-image change; indexed by
    // original index, since the engine re-orders.
    const std::size_t n = sim.particles().size();
    auto fractional = [&](std::size_t original) {
        for (std::size_t i = 0; i < n; ++i) {
            if (sim.original_index()[i] == original) return Vector3<double>(sim.cell().to_fractional(sim.particles().position[i]));
        }
        throw std::logic_error("original index not found");
    };
    std::vector<Vector3<double>> last(n), unwrapped(n);
    for (std::size_t k = 0; k < n; ++k) last[k] = unwrapped[k] = fractional(k);
    // The engine's counters start from the packing's own wrapping; the reference counts from there.
    std::vector<Eigen::Vector3i> start(n);
    for (std::size_t i = 0; i < n; ++i) start[sim.original_index()[i]] = sim.particles().image[i];
    const int steps = 4000;
    for (int s = 0; s < steps; ++s) {
        sim.step();
        for (std::size_t k = 0; k < n; ++k) {
            const Vector3<double> now = fractional(k);
            Vector3<double> d = now - last[k];
            for (int c = 0; c < 3; ++c) d[c] -= std::round(d[c]);
            unwrapped[k] += d;
            last[k] = now;
        }
    }
    write_lammps_dump_snapshot(dir, sim);
    write_vtk_snapshot(dir, sim, "readers test");

    nlohmann::json ref;
    ref["step"] = sim.step_count();
    ref["cell"] = mat(sim.cell().matrix());
    ref["velocity_gradient"] = mat(sim.velocity_gradient());
    nlohmann::json particles = nlohmann::json::array();
    int crossings = 0;
    const auto& p = sim.particles();
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t k = sim.original_index()[i];
        Eigen::Vector3i image;
        for (int c = 0; c < 3; ++c) image[c] = start[k][c] + static_cast<int>(std::lround(unwrapped[k][c] - last[k][c]));
        crossings += (image - start[k]).cwiseAbs().sum();
        particles.push_back({{"id", k + 1},
                             {"species", p.species[i]},
                             {"radius", p.radius[i]},
                             {"mass", p.mass[i]},
                             {"position", vec(p.position[i])},
                             {"fluctuating_velocity", vec(p.velocity[i])},
                             {"force", vec(p.force[i])},
                             {"image", {image[0], image[1], image[2]}}});
    }
    ref["particles"] = particles;
    ref["face_crossings"] = crossings;
    nlohmann::json contacts = nlohmann::json::array();
    sim.for_each_contact([&](const auto& c) { contacts.push_back(c.force.normal.force); });
    ref["contact_normal_forces"] = contacts;
    std::ofstream(dir / "reference.json") << ref.dump(1) << '\n';
    std::printf("wrote %s: step %llu, %d face crossings, %zu contacts\n", dir.c_str(),
                static_cast<unsigned long long>(sim.step_count()), crossings, contacts.size());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s <dir>\n", argv[0]);
        return 2;
    }
    try {
        return run(argv[1]);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "powdem_snapshot_writer: %s\n", e.what());
        return 1;
    }
}
