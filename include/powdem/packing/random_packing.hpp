#pragma once
// Random loose packings in a periodic cube (docs/theory.md section 6): random sequential addition of
// non-overlapping spheres at a prescribed relative density, monosize or polydisperse, with
// species assigned by solid-volume fraction (or each species with its own radius distribution),
// reproducible from a seed. Denser states are reached
// by compacting such a packing (the simulation's job), as the paper does.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <numeric>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "powdem/cell/periodic_cell.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"
#include "powdem/packing/radius_distribution.hpp"

namespace powdem {

template <Real T>
struct PackingRequest {
    std::size_t particles = 400;
    T relative_density = T(0.3);               // solid volume / cell volume
    RadiusDistribution<T> radii{};             // every species' radii (radius_distribution.hpp) ...
    std::vector<RadiusDistribution<T>> species_radii{};  // ... or one per species (then `radii` is unused)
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

// Orders (value, species) pairs by value, largest first, and equal values by species: the order a
// stable sort by value would give a list built species by species. The packing's only sort: each
// std::sort or std::stable_sort instantiation is a few kB of code that every unit building a
// packing compiles (benchmarks/compile_time/RESULTS.md).
template <Real T>
struct LargerFirst {
    bool operator()(const std::pair<T, std::uint32_t>& a, const std::pair<T, std::uint32_t>& b) const noexcept {
        return a.first > b.first || (a.first == b.first && a.second < b.second);
    }
};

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

// Particles per species when each has its own distribution: n_s proportional to f_s / E[r^3]_s,
// so that the expected solid volumes follow the fractions; rounded by largest remainder to sum
// to the requested count.
template <Real T>
std::vector<std::size_t> species_counts(const PackingRequest<T>& request) {
    const std::size_t k = request.species_radii.size();
    std::vector<T> weight(k);
    T total = T(0);
    for (std::size_t s = 0; s < k; ++s) total += weight[s] = request.species_volume_fractions[s] / request.species_radii[s].mean_cube();
    std::vector<std::size_t> counts(k);
    std::vector<std::pair<T, std::uint32_t>> remainder;  // (fractional part, species)
    std::size_t assigned = 0;
    for (std::size_t s = 0; s < k; ++s) {
        const T exact = T(request.particles) * weight[s] / total;
        counts[s] = static_cast<std::size_t>(std::floor(exact));
        assigned += counts[s];
        remainder.emplace_back(exact - std::floor(exact), static_cast<std::uint32_t>(s));
    }
    std::sort(remainder.begin(), remainder.end(), LargerFirst<T>{});
    for (std::size_t j = 0; assigned < request.particles; ++j, ++assigned) ++counts[remainder[j % k].second];
    return counts;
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
    const bool per_species = !request.species_radii.empty();
    if (per_species) {
        if (request.species_radii.size() != request.species_volume_fractions.size()) {
            throw invalid_parameter("powdem: species_radii has " + std::to_string(request.species_radii.size()) +
                                    " distributions for " + std::to_string(request.species_volume_fractions.size()) +
                                    " species_volume_fractions; give one per species");
        }
        for (std::size_t s = 0; s < request.species_radii.size(); ++s) request.species_radii[s].validate("species_radii[" + std::to_string(s) + "]");
    } else {
        request.radii.validate("radii");
    }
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
    // (radius, species), placed largest first: that is where sequential addition fails. Without
    // per-species distributions the species are assigned after placement (species 0 until then).
    std::vector<std::pair<T, std::uint32_t>> drawn;
    T largest_radius = request.radii.max_radius;
    if (!per_species) {
        for (const T r : request.radii.draw(request.particles, rng)) drawn.emplace_back(r, 0u);
    } else {
        const std::vector<std::size_t> counts = detail::species_counts(request);
        largest_radius = T(0);
        for (std::size_t s = 0; s < counts.size(); ++s) {
            for (const T r : request.species_radii[s].draw(counts[s], rng)) drawn.emplace_back(r, static_cast<std::uint32_t>(s));
            largest_radius = std::max(largest_radius, request.species_radii[s].max_radius);
        }
    }
    std::sort(drawn.begin(), drawn.end(), detail::LargerFirst<T>{});
    std::vector<T> radii;
    std::vector<std::uint32_t> species_of;  // per_species: the species of radii[i]
    radii.reserve(drawn.size());
    species_of.reserve(drawn.size());
    for (const auto& [r, s] : drawn) {
        radii.push_back(r);
        species_of.push_back(s);
    }
    T solid = T(0);
    for (const T r : radii) solid += T(4) / T(3) * std::numbers::pi_v<T> * r * r * r;
    const T side = std::cbrt(solid / request.relative_density);
    Packing<T> packing{PeriodicCell<T>::cube(side), {}, radii, {}};
    packing.positions.reserve(radii.size());

    // A uniform bin grid of width >= the largest diameter: overlaps are checked against the
    // 27 neighbouring bins only. Fewer than 3 bins per side: check every bin, each once. One loop
    // over a list of bins, not three nested ones: GCC unrolls the nested form 27 times, with the
    // minimum image inlined in each copy, and the unit that builds a packing compiles it all.
    const T max_diameter = T(2) * largest_radius;
    const int bins = std::max(1, static_cast<int>(std::floor(side / max_diameter)));
    std::vector<std::vector<std::uint32_t>> grid(static_cast<std::size_t>(bins) * bins * bins);
    auto bin_index = [&](const Vector3<T>& s, int dx, int dy, int dz) {
        auto wrap = [&](int k) { return ((k % bins) + bins) % bins; };
        const int bx = wrap(std::min(bins - 1, static_cast<int>(s[0] * bins)) + dx);
        const int by = wrap(std::min(bins - 1, static_cast<int>(s[1] * bins)) + dy);
        const int bz = wrap(std::min(bins - 1, static_cast<int>(s[2] * bins)) + dz);
        return static_cast<std::size_t>((bx * bins + by) * bins + bz);
    };
    std::vector<std::size_t> nearby;  // the bins a candidate is checked against
    for (std::size_t i = 0; i < radii.size(); ++i) {
        bool placed = false;
        for (std::size_t attempt = 0; attempt < request.attempts_per_particle && !placed; ++attempt) {
            const Vector3<T> s(unit(rng), unit(rng), unit(rng));
            const Vector3<T> x = packing.cell.to_cartesian(s);
            nearby.clear();
            if (bins >= 3) {
                for (int d = 0; d < 27; ++d) nearby.push_back(bin_index(s, d / 9 - 1, d / 3 % 3 - 1, d % 3 - 1));
            } else {
                for (std::size_t b = 0; b < grid.size(); ++b) nearby.push_back(b);
            }
            bool clear = true;
            for (std::size_t b = 0; b < nearby.size() && clear; ++b) {
                for (const std::uint32_t j : grid[nearby[b]]) {
                    const T gap = packing.cell.minimum_image(packing.positions[j] - x).norm() - (radii[i] + radii[j]);
                    if (gap < T(0)) {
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
    packing.species = per_species ? species_of : detail::assign_species(packing.radii, request.species_volume_fractions, rng);
    return packing;
}

}  // namespace powdem
