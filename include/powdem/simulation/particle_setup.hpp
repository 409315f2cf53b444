#pragma once
/// @file
/// The particles a Simulation starts from: spheres wrapped into the cell, their masses from the
/// species densities times the mass scaling, the inputs checked.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <span>
#include <string>
#include <string_view>

#include "powdem/cell/periodic_cell.hpp"
#include "powdem/contact/species_table.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"
#include "powdem/integrate/particles.hpp"

namespace powdem {

/// The scaled mass of a sphere of radius r of species s: rho 4/3 pi r^3 x mass_scaling.
template <Real T>
[[nodiscard]] T scaled_sphere_mass(const SpeciesTable<T>& species, std::uint32_t s, T r, T mass_scaling) noexcept {
    const T m = species.material(s).mass_density * T(4) / T(3) * std::numbers::pi_v<T> * r * r * r;
    return m * mass_scaling;
}

/// The smallest radius, which sets the neighbour skin (SimulationSettings::skin_ratio); throws
/// invalid_parameter for none (a simulation needs a particle).
template <Real T>
[[nodiscard]] T smallest_radius(std::span<const T> radii) {
    if (radii.empty()) throw invalid_parameter("powdem: a simulation needs at least one particle (got 0)");
    return *std::min_element(radii.begin(), radii.end());
}

/// The integer n with `unwrapped = wrapped + H n` (H the cell matrix): the image counter of a
/// position the cell wrapped. Throws invalid_parameter if it does not fit 32 bits.
template <Real T>
[[nodiscard]] Eigen::Vector3i lattice_translation(const PeriodicCell<T>& cell, const Vector3<T>& unwrapped,
                                                  const Vector3<T>& wrapped) {
    const Vector3<T> n = cell.to_fractional(unwrapped - wrapped);
    Eigen::Vector3i out;
    for (int k = 0; k < 3; ++k) {
        const T rounded = std::round(n[k]);
        if (!(std::abs(rounded) < T(2147483647))) {
            throw invalid_parameter("powdem: a position " + detail::format_value(unwrapped[k]) +
                                    " lies more than 2^31 cell lengths from the cell (image counters are 32-bit)");
        }
        out[k] = static_cast<int>(rounded);
    }
    return out;
}

/// Spheres at rest at the positions (wrapped into the cell, image counters set), with their radii, species and scaled
/// masses. Throws invalid_parameter for inputs of different sizes, a species outside the table,
/// a non-positive radius or a non-finite position.
template <Real T>
[[nodiscard]] Particles<T> make_particles(const SpeciesTable<T>& species, const PeriodicCell<T>& cell,
                                          std::span<const Vector3<T>> positions, std::span<const T> radii,
                                          std::span<const std::uint32_t> species_of, T mass_scaling) {
    if (positions.size() != radii.size() || positions.size() != species_of.size()) {
        throw invalid_parameter("powdem: positions, radii and species must have the same size (got " +
                                std::to_string(positions.size()) + ", " + std::to_string(radii.size()) + ", " +
                                std::to_string(species_of.size()) + ")");
    }
    Particles<T> particles;
    particles.reserve(positions.size());
    for (std::size_t i = 0; i < positions.size(); ++i) {
        if (species_of[i] >= species.size()) {
            throw invalid_parameter("powdem: species of particle " + std::to_string(i) + " = " +
                                    std::to_string(species_of[i]) + " is outside the allowed range [0, " +
                                    std::to_string(species.size() - 1) + "]");
        }
        const T r = require_positive("radius", radii[i]);
        particles.add(cell.wrap(positions[i]), r, scaled_sphere_mass(species, species_of[i], r, mass_scaling), species_of[i]);
        particles.image.back() = lattice_translation(cell, positions[i], particles.position.back());
    }
    return particles;
}

/// Throws invalid_parameter unless every particle's species is in `species` (a replacement table).
template <Real T>
void require_species_cover(const Particles<T>& particles, const SpeciesTable<T>& species) {
    for (std::size_t i = 0; i < particles.size(); ++i) {
        if (particles.species[i] >= species.size()) {
            throw invalid_parameter("powdem: replace_species: particle " + std::to_string(i) + " has species " +
                                    std::to_string(particles.species[i]) + ", outside the new table's [0, " +
                                    std::to_string(species.size() - 1) + "]");
        }
    }
}

/// Recomputes every mass from its species' density (a replacement table), times mass_scaling.
template <Real T>
void recompute_masses(Particles<T>& particles, const SpeciesTable<T>& species, T mass_scaling) {
    for (std::size_t i = 0; i < particles.size(); ++i) {
        particles.mass[i] = scaled_sphere_mass(species, particles.species[i], particles.radius[i], mass_scaling);
    }
}

/// Throws invalid_parameter unless i indexes one of n particles.
inline void require_particle_index(std::size_t i, std::size_t n) {
    if (i >= n) {
        throw invalid_parameter("powdem: particle = " + std::to_string(i) + " is outside the allowed range [0, " +
                                std::to_string(n - 1) + "]");
    }
}

/// Throws invalid_parameter unless `velocities` holds n finite velocities (the first index
/// of `velocities` is particle `first`, for the messages; `name` is the parameter's, e.g.
/// "angular_velocities").
template <Real T>
void require_finite_velocities(std::span<const Vector3<T>> velocities, std::size_t n, std::size_t first = 0,
                               std::string_view name = "velocities") {
    if (velocities.size() != n) {
        throw invalid_parameter("powdem: " + std::string(name) + " has " + std::to_string(velocities.size()) +
                                " entries, allowed exactly " + std::to_string(n));
    }
    for (std::size_t i = 0; i < velocities.size(); ++i) {
        if (!velocities[i].allFinite()) {
            throw invalid_parameter("powdem: " + std::string(name) + ": the entry of particle " + std::to_string(first + i) +
                                    " is not finite");
        }
    }
}

}  // namespace powdem
