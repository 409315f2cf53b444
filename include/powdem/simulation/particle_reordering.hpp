#pragma once
/// @file
/// Re-numbering the particles in linked-cell order at a neighbour rebuild, so that neighbours sit
/// close in memory (SimulationSettings::reorder_particles), and wrapping positions into the
/// primary cell, which every rebuild does first.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "powdem/cell/periodic_cell.hpp"
#include "powdem/contact/contact_history.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"
#include "powdem/integrate/particles.hpp"
#include "powdem/neighbour/linked_cells.hpp"

namespace powdem {

/// Moves back by a lattice vector every position whose fractional coordinates left [0, 1) (the
/// others are not touched): pair images then stay within {-1, 0, 1}^3 (pair_layout.hpp). The
/// image counters, if given (one per position), count the translations. Non-finite positions are
/// left for the neighbour build to report.
template <Real T>
void wrap_into_cell(const PeriodicCell<T>& cell, std::span<Vector3<T>> positions,
                    std::span<Eigen::Vector3i> images = {}) noexcept {
    for (std::size_t i = 0; i < positions.size(); ++i) {
        Vector3<T>& x = positions[i];
        const Vector3<T> s = cell.to_fractional(x);
        if (!s.allFinite()) continue;
        const Vector3<T> n(std::floor(s[0]), std::floor(s[1]), std::floor(s[2]));
        if (n.isZero()) continue;
        x -= cell.matrix() * n;
        // A particle crosses a face between two rebuilds, so n is -1, 0 or 1 here.
        if (!images.empty()) images[i] += n.template cast<int>();
    }
}

/// Throws invalid_parameter if particles are to be re-ordered (SimulationSettings::
/// reorder_particles) but History cannot follow an exchange of its pair's roles.
template <class History>
void require_reorderable_history(bool reorder_particles) {
    if (reorder_particles && !history_is_reorderable<History>) {
        throw invalid_parameter("powdem: reorder_particles = true needs a contact history with swap_roles() or "
                                "`static constexpr bool swap_symmetric = true`; this model's history has neither");
    }
}

/// The cell-order permutation and its scratch (kept between rebuilds to avoid allocations).
template <Real T>
class ParticleReordering {
public:
    /// Re-numbers the particles: those of one linked-cell bin (of size >= cutoff) together, bins
    /// in grid order. Every per-particle array of `particles` and `original_index` is permuted;
    /// old_to_new() then maps each old index to its new one (for the contact store's sync).
    void reorder(const PeriodicCell<T>& cell, T cutoff, Particles<T>& particles, std::vector<std::uint32_t>& original_index) {
        const std::size_t n = particles.size();
        bins_.build(cell, particles.position, cutoff);
        new_to_old_.clear();
        for (std::size_t b = 0; b < bins_.num_bins(); ++b) {
            for (const auto i : bins_.particles_in(b)) new_to_old_.push_back(i);
        }
        old_to_new_.resize(n);
        for (std::size_t k = 0; k < n; ++k) old_to_new_[new_to_old_[k]] = static_cast<std::uint32_t>(k);
        auto permute = [&](auto& v) {
            if (v.empty()) return;
            auto copy = v;
            for (std::size_t k = 0; k < n; ++k) v[k] = copy[new_to_old_[k]];
        };
        permute(particles.position);
        permute(particles.velocity);
        permute(particles.force);
        permute(particles.radius);
        permute(particles.mass);
        permute(particles.species);
        permute(particles.image);
        permute(particles.angular_velocity);
        permute(particles.torque);
        permute(original_index);
    }

    /// old_to_new()[old] = new index, from the last reorder().
    [[nodiscard]] std::span<const std::uint32_t> old_to_new() const noexcept { return old_to_new_; }

private:
    LinkedCells<T> bins_;
    std::vector<std::uint32_t> new_to_old_, old_to_new_;
};

}  // namespace powdem
