#pragma once
// Scenes shared by the simulation tests: materials, a simple cubic lattice in a periodic cube,
// random gases and packings, and the energy of a Hertz packing.

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <span>
#include <vector>

#include "powdem/cell/periodic_cell.hpp"
#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/contact/species_table.hpp"
#include "powdem/core/types.hpp"
#include "powdem/integrate/damping.hpp"
#include "powdem/packing/random_packing.hpp"
#include "powdem/simulation/simulation.hpp"

namespace powdem_sim_test {

using namespace powdem;

using HertzModel = ContactModel<Hertz<double>>;

// A soft elastic ("hard" in the paper's sense: no yield) material: rubber-like modulus so that a
// gas at ~1 m/s reaches overlaps of a few % of the radius, the regime of the paper's contacts.
inline Material<double> soft_elastic() {
    return {1e7, 0.3, std::numeric_limits<double>::infinity(), 1000.0, 0.0};
}

// A simple cubic lattice of n^3 spheres of radius r and spacing d in a periodic cube of side n d;
// spacing < 2 r overlaps neighbours by h = 2 r - d. Sites at (i + 1/2) d, away from the faces.
struct Lattice {
    PeriodicCell<double> cell;
    std::vector<Vector3<double>> positions;
    std::vector<double> radii;
    std::vector<std::uint32_t> species;
};

inline Lattice simple_cubic(int n, double spacing, double radius) {
    Lattice l{PeriodicCell<double>::cube(n * spacing), {}, {}, {}};
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) l.positions.emplace_back((i + 0.5) * spacing, (j + 0.5) * spacing, (k + 0.5) * spacing);
    l.radii.assign(l.positions.size(), radius);
    l.species.assign(l.positions.size(), 0);
    return l;
}

template <class Model, class Damping>
Simulation<Model, Damping> make_simulation(const Model& model, const Material<double>& material, const Lattice& l,
                                           const Damping& damping, const SimulationSettings<double>& settings = {}) {
    return Simulation<Model, Damping>(model, SpeciesTable<double>({material}), l.cell, l.positions, l.radii, l.species,
                                      damping, settings);
}

template <bool Rotations = false, class Model, class Damping>
Simulation<Model, Damping, Rotations> make_simulation(const Model& model, const Material<double>& material,
                                                      const Packing<double>& p, const Damping& damping,
                                                      const SimulationSettings<double>& settings = {}) {
    return Simulation<Model, Damping, Rotations>(model, SpeciesTable<double>({material}), p.cell, p.positions, p.radii,
                                                 p.species, damping, settings);
}

// A random loose packing of n spheres, one species, radii uniform in the distribution's range.
inline Packing<double> loose_packing(std::size_t n, double density, RadiusDistribution<double> radii, std::uint64_t seed) {
    PackingRequest<double> request;
    request.particles = n;
    request.relative_density = density;
    request.radii = radii;
    request.seed = seed;
    return random_loose_packing(request);
}

inline Packing<double> monosize_packing(std::size_t n, double density, double radius, std::uint64_t seed) {
    return loose_packing(n, density, RadiusDistribution<double>::monosize(radius), seed);
}

// Gaussian velocity components of standard deviation s, with the mean removed (no drift of the
// whole gas, which would only add a constant to the kinetic energy).
template <class Sim>
void give_random_velocities(Sim& sim, double s, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal(0.0, s);
    const std::size_t n = sim.particles().size();
    std::vector<Vector3<double>> v(n);
    Vector3<double> mean = Vector3<double>::Zero();
    for (auto& vi : v) {
        vi = Vector3<double>(normal(rng), normal(rng), normal(rng));
        mean += vi / double(n);
    }
    for (std::size_t i = 0; i < n; ++i) sim.set_velocity(i, v[i] - mean);
}

// Elastic energy of Hertz contacts: the integral of N = c h^(3/2) is (2/5) c h^(5/2) = (2/5) N h.
template <class Sim>
double hertz_potential_energy(const Sim& sim) {
    double e = 0.0;
    sim.for_each_contact([&](const auto& c) { e += 0.4 * c.force.normal.force * c.overlap; });
    return e;
}

template <class Sim>
double total_energy(const Sim& sim) {
    return sim.kinetic_energy() + hertz_potential_energy(sim);
}

}  // namespace powdem_sim_test
