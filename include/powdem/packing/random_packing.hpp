#pragma once
// Random loose packings in a periodic cube (docs/theory.md section 6): random sequential addition of
// non-overlapping spheres at a prescribed relative density, monosize or polydisperse, with
// species assigned by solid-volume fraction, reproducible from a seed. Denser states are reached
// by compacting such a packing (the simulation's job), as the paper does.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "powdem/cell/periodic_cell.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

// Radii uniform in [min_radius, max_radius]; min == max is monosize.
template <Real T>
struct RadiusDistribution {
    T min_radius{};
    T max_radius{};
    static RadiusDistribution monosize(T radius) { return {radius, radius}; }
};

template <Real T>
struct PackingRequest {
    std::size_t particles = 400;
    T relative_density = T(0.3);               // solid volume / cell volume
    RadiusDistribution<T> radii{};
    std::vector<T> species_volume_fractions{T(1)};  // per species, summing to 1
    std::uint64_t seed = 1;
    // Random sequential addition gives up after these. Near 0.35 the last particles need many:
    // 1e5 failed for 2 of 20 seeds at 400 particles, 1e6 placed all 20 (at most 0.34 s).
    std::size_t attempts_per_particle = 1000000;
};

template <Real T>
struct Packing {
    PeriodicCell<T> cell;
    std::vector<Vector3<T>> positions;
    std::vector<T> radii;
    std::vector<std::uint32_t> species;

    [[nodiscard]] T solid_volume() const {
        T v = T(0);
        for (const T r : radii) v += T(4) / T(3) * std::numbers::pi_v<T> * r * r * r;
        return v;
    }
    [[nodiscard]] T relative_density() const { return solid_volume() / cell.volume(); }
};

// Random sequential addition reaches about 0.38 for monosize spheres; ask for a loose packing
// below it and compact from there.
template <Real T>
inline constexpr T random_sequential_addition_limit = T(0.38);

namespace detail {

// Assigns species so that each one's solid volume tracks its target fraction: particles in a
// seeded random order go, one by one, to the species furthest below its target volume.
template <Real T>
std::vector<std::uint32_t> assign_species(const std::vector<T>& radii, const std::vector<T>& fractions,
                                          std::mt19937_64& rng) {
    std::vector<std::size_t> order(radii.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::shuffle(order.begin(), order.end(), rng);
    T total = T(0);
    for (const T r : radii) total += r * r * r;
    std::vector<T> assigned(fractions.size(), T(0));
    std::vector<std::uint32_t> species(radii.size(), 0);
    for (const std::size_t i : order) {
        std::size_t best = 0;
        T best_deficit = -std::numeric_limits<T>::infinity();
        for (std::size_t s = 0; s < fractions.size(); ++s) {
            const T deficit = fractions[s] * total - assigned[s];
            if (deficit > best_deficit) {
                best_deficit = deficit;
                best = s;
            }
        }
        species[i] = static_cast<std::uint32_t>(best);
        assigned[best] += radii[i] * radii[i] * radii[i];
    }
    return species;
}

}  // namespace detail

template <Real T>
[[nodiscard]] Packing<T> random_loose_packing(const PackingRequest<T>& request) {
    if (request.particles < 2) {
        throw invalid_parameter("powdem: particles = " + std::to_string(request.particles) +
                                " is outside the allowed range [2, +inf)");
    }
    require_in_range("relative_density", request.relative_density, T(0), Bound::open,
                     random_sequential_addition_limit<T>, Bound::open);
    require_positive("min_radius", request.radii.min_radius);
    require_in_range("max_radius", request.radii.max_radius, request.radii.min_radius, Bound::closed,
                     std::numeric_limits<T>::infinity(), Bound::open);
    if (request.species_volume_fractions.empty()) {
        throw invalid_parameter("powdem: species_volume_fractions needs at least one species (got 0)");
    }
    T fraction_sum = T(0);
    for (const T f : request.species_volume_fractions) fraction_sum += require_in_range("species_volume_fraction", f, T(0), Bound::closed, T(1), Bound::closed);
    if (std::abs(fraction_sum - T(1)) > T(1e-6)) {
        throw invalid_parameter("powdem: species_volume_fractions sum = " + detail::format_value(fraction_sum) +
                                " is outside the allowed range [1, 1] (to 1e-6)");
    }

    std::mt19937_64 rng(request.seed);
    std::uniform_real_distribution<T> unit(T(0), T(1));
    std::vector<T> radii(request.particles);
    for (T& r : radii) r = request.radii.min_radius + (request.radii.max_radius - request.radii.min_radius) * unit(rng);
    // Place the largest first: it is where sequential addition fails.
    std::sort(radii.begin(), radii.end(), std::greater<T>());
    T solid = T(0);
    for (const T r : radii) solid += T(4) / T(3) * std::numbers::pi_v<T> * r * r * r;
    const T side = std::cbrt(solid / request.relative_density);
    Packing<T> packing{PeriodicCell<T>::cube(side), {}, radii, {}};
    packing.positions.reserve(radii.size());

    // A uniform bin grid of width >= the largest diameter: overlaps are checked against the
    // 27 neighbouring bins only. Fewer than 3 bins per side: check everything.
    const T max_diameter = T(2) * request.radii.max_radius;
    const int bins = std::max(1, static_cast<int>(std::floor(side / max_diameter)));
    std::vector<std::vector<std::uint32_t>> grid(static_cast<std::size_t>(bins) * bins * bins);
    auto bin_index = [&](const Vector3<T>& s, int dx, int dy, int dz) {
        auto wrap = [&](int k) { return ((k % bins) + bins) % bins; };
        const int bx = wrap(std::min(bins - 1, static_cast<int>(s[0] * bins)) + dx);
        const int by = wrap(std::min(bins - 1, static_cast<int>(s[1] * bins)) + dy);
        const int bz = wrap(std::min(bins - 1, static_cast<int>(s[2] * bins)) + dz);
        return static_cast<std::size_t>((bx * bins + by) * bins + bz);
    };
    const int reach = bins >= 3 ? 1 : 0;
    for (std::size_t i = 0; i < radii.size(); ++i) {
        bool placed = false;
        for (std::size_t attempt = 0; attempt < request.attempts_per_particle && !placed; ++attempt) {
            const Vector3<T> s(unit(rng), unit(rng), unit(rng));
            const Vector3<T> x = packing.cell.to_cartesian(s);
            auto overlaps_any = [&](std::uint32_t j) {
                const T gap = packing.cell.minimum_image(packing.positions[j] - x).norm() - (radii[i] + radii[j]);
                return gap < T(0);
            };
            bool clear = true;
            if (reach == 0) {
                for (std::uint32_t j = 0; j < packing.positions.size() && clear; ++j) clear = !overlaps_any(j);
            } else {
                for (int dx = -1; dx <= 1 && clear; ++dx)
                    for (int dy = -1; dy <= 1 && clear; ++dy)
                        for (int dz = -1; dz <= 1 && clear; ++dz)
                            for (const std::uint32_t j : grid[bin_index(s, dx, dy, dz)]) {
                                if (overlaps_any(j)) {
                                    clear = false;
                                    break;
                                }
                            }
            }
            if (clear) {
                grid[bin_index(s, 0, 0, 0)].push_back(static_cast<std::uint32_t>(i));
                packing.positions.push_back(x);
                placed = true;
            }
        }
        if (!placed) {
            throw numerical_failure("powdem: random_loose_packing could not place particle " + std::to_string(i) +
                                    " of " + std::to_string(radii.size()) + " at relative_density = " +
                                    detail::format_value(request.relative_density) + " after " +
                                    std::to_string(request.attempts_per_particle) +
                                    " attempts: ask for a looser packing and compact it");
        }
    }
    packing.species = detail::assign_species(packing.radii, request.species_volume_fractions, rng);
    return packing;
}

}  // namespace powdem
