#pragma once
// The N^2 reference every neighbour list is tested against: all pairs i < j with
//     |minimum_image(x_j - x_i)| <= r_i + r_j + extra_range,
// the same convention and the same arithmetic as VerletList (whose build uses extra_range =
// interaction_range + skin), but no bins, no skin logic and no rebuild decisions. For tests and
// small systems only.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "powdem/cell/periodic_cell.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"
#include "powdem/neighbour/index_pair.hpp"

namespace powdem {

// Sorted by (first, second). Throws invalid_parameter if the sizes differ, a radius is negative or
// not finite, or the cell cannot host 2 r_max + extra_range (the minimum image would not be
// unique, see periodic_cell.hpp).
template <Real T>
std::vector<IndexPair> brute_force_pairs(const PeriodicCell<T>& cell,
                                         std::type_identity_t<std::span<const Vector3<T>>> positions,
                                         std::type_identity_t<std::span<const T>> radii,
                                         std::type_identity_t<T> extra_range) {
    if (positions.size() != radii.size()) {
        throw invalid_parameter("powdem: brute_force_pairs: radii.size() = " + std::to_string(radii.size()) +
                                " differs from positions.size() = " + std::to_string(positions.size()));
    }
    require_non_negative("extra_range", extra_range);
    T r_max = T(0);
    for (std::size_t i = 0; i < radii.size(); ++i) {
        r_max = std::max(r_max, require_non_negative("radii[" + std::to_string(i) + "]", radii[i]));
    }
    cell.require_cutoff(T(2) * r_max + extra_range, "2 max_radius + extra_range");

    std::vector<IndexPair> pairs;
    for (std::size_t i = 0; i < positions.size(); ++i) {
        for (std::size_t j = i + 1; j < positions.size(); ++j) {
            const T cutoff = (radii[i] + radii[j]) + extra_range;
            // Deciding "minimum image within the cutoff" needs only the rounded image: the cutoff is
            // below w_min / 2, where rounding is exact (periodic_cell.hpp; the cell tests check it
            // against an explicit image search). The exact minimum_image would search 27 images for
            // the half of all pairs that are farther than w_min / 2, for the same answer.
            if (cell.rounded_image(positions[j] - positions[i]).squaredNorm() <= cutoff * cutoff) {
                pairs.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
            }
        }
    }
    return pairs;
}

}  // namespace powdem
