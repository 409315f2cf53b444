#pragma once
// Linked cells (bins) over a periodic cell of any shape.
//
// Bins are boxes in fractional coordinates: n_k bins along edge k, each a slab of fractional
// thickness 1/n_k, i.e. of perpendicular width w_k / n_k. Choosing n_k = floor(w_k / bin_size)
// makes every slab at least bin_size wide, so for a pair whose minimum image r has |r| <=
// bin_size the fractional separation obeys |s_k| <= |r| / w_k <= 1 / n_k along every edge: the two
// particles are in the same or in adjacent bins (cyclically). This holds for sheared and
// triclinic cells because the bound uses the perpendicular widths, not the edge lengths.
//
// With fewer than 3 bins along an edge the offsets -1 and +1 name the same bin (n = 2) or the bin
// itself (n = 1); for_each_adjacent_bin visits each distinct bin exactly once, so nothing is
// counted twice.
//
// All storage is flat: bin_offsets (num_bins + 1) and the particle indices sorted by bin, within
// a bin in ascending index order. Rebuilding reuses the buffers.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "powdem/cell/periodic_cell.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

template <Real T>
class LinkedCells {
public:
    using index_type = std::uint32_t;

    // Bins the positions (any image; they need not be wrapped). bin_size is the largest pair
    // distance that must be found in adjacent bins. The bin count is also capped near
    // 2 * positions.size() (larger bins stay correct, just slower) so that a huge cell with few
    // particles does not allocate a huge grid. Positions must be finite (the Verlet list checks).
    void build(const PeriodicCell<T>& cell, std::type_identity_t<std::span<const Vector3<T>>> positions,
               std::type_identity_t<T> bin_size) {
        choose_bin_counts(cell, positions.size(), bin_size);
        const std::size_t n_bins = num_bins();
        const std::size_t n = positions.size();

        bin_of_.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            bin_of_[i] = static_cast<index_type>(bin_index(cell.wrapped_fractional(positions[i])));
        }
        // Counting sort: stable, so each bin lists its particles in ascending index order.
        bin_offsets_.assign(n_bins + 1, 0);
        for (std::size_t i = 0; i < n; ++i) ++bin_offsets_[bin_of_[i] + 1];
        for (std::size_t b = 0; b < n_bins; ++b) bin_offsets_[b + 1] += bin_offsets_[b];
        sorted_.resize(n);
        cursor_.assign(bin_offsets_.begin(), bin_offsets_.end() - 1);
        for (std::size_t i = 0; i < n; ++i) sorted_[cursor_[bin_of_[i]]++] = static_cast<index_type>(i);
    }

    const Eigen::Vector3i& bin_counts() const noexcept { return counts_; }
    std::size_t num_bins() const noexcept { return n_[0] * n_[1] * n_[2]; }
    std::size_t bin_of(std::size_t particle) const noexcept { return bin_of_[particle]; }

    // Particle indices in a bin, ascending.
    std::span<const index_type> particles_in(std::size_t bin) const noexcept {
        return {sorted_.data() + bin_offsets_[bin], sorted_.data() + bin_offsets_[bin + 1]};
    }

    // Calls visit(b) once for each distinct bin among the 3x3x3 block centred on `bin` (the bin
    // itself included).
    template <class Visit>
    void for_each_adjacent_bin(std::size_t bin, Visit&& visit) const {
        const std::array<std::size_t, 3> home{bin / (n_[1] * n_[2]), (bin / n_[2]) % n_[1], bin % n_[2]};
        std::array<std::array<std::size_t, 3>, 3> along{};  // distinct bin coordinates per direction
        std::array<std::size_t, 3> count{};
        for (std::size_t k = 0; k < 3; ++k) {
            const std::size_t n = n_[k];
            // n = 1: only the bin itself; n = 2: itself and the other one (-1 and +1 coincide).
            count[k] = std::min<std::size_t>(n, 3);
            for (std::size_t o = 0; o < count[k]; ++o) {
                // Offsets -1, 0, +1 for n >= 3 (written as n - 1, 0, 1 modulo n); 0, 1 for n = 2.
                const std::size_t offset = count[k] == 3 ? (o == 0 ? n - 1 : o - 1) : o;
                along[k][o] = (home[k] + offset) % n;
            }
        }
        for (std::size_t a = 0; a < count[0]; ++a) {
            for (std::size_t b = 0; b < count[1]; ++b) {
                for (std::size_t c = 0; c < count[2]; ++c) {
                    visit((along[0][a] * n_[1] + along[1][b]) * n_[2] + along[2][c]);
                }
            }
        }
    }

private:
    void choose_bin_counts(const PeriodicCell<T>& cell, std::size_t n_particles, T bin_size) {
        // Enough bins to keep a few particles per bin, never so many that empty bins dominate.
        const double cap = std::max(27.0, 2.0 * static_cast<double>(n_particles));
        std::array<double, 3> n{};
        for (std::size_t k = 0; k < 3; ++k) {
            const double ratio = static_cast<double>(cell.perpendicular_widths()[static_cast<int>(k)]) /
                                 static_cast<double>(bin_size);
            // floor keeps each slab at least bin_size wide; NaN or a non-positive size: one bin.
            n[k] = ratio >= 1.0 ? std::min(std::floor(ratio), 1024.0) : 1.0;
        }
        while (n[0] * n[1] * n[2] > cap) {
            double& largest = *std::max_element(n.begin(), n.end());
            largest = std::max(1.0, std::floor(largest / 2.0));
        }
        for (std::size_t k = 0; k < 3; ++k) {
            n_[k] = static_cast<std::size_t>(n[k]);
            counts_[static_cast<int>(k)] = static_cast<int>(n[k]);
        }
    }

    std::size_t bin_index(const Vector3<T>& s) const noexcept {
        std::array<std::size_t, 3> b{};
        for (std::size_t k = 0; k < 3; ++k) {
            T t = s[static_cast<int>(k)] * static_cast<T>(n_[k]);
            // s is in [0,1) but t may round up to n; NaN is excluded by the caller, guarded anyway.
            if (!(t >= T(0))) t = T(0);
            b[k] = std::min(static_cast<std::size_t>(t), n_[k] - 1);
        }
        return (b[0] * n_[1] + b[1]) * n_[2] + b[2];
    }

    std::array<std::size_t, 3> n_{1, 1, 1};
    Eigen::Vector3i counts_ = Eigen::Vector3i::Ones();
    std::vector<index_type> bin_of_;
    std::vector<std::size_t> bin_offsets_;
    std::vector<std::size_t> cursor_;
    std::vector<index_type> sorted_;
};

}  // namespace powdem
