#pragma once
// Verlet half list with a skin over a deforming periodic cell.
//
// Contents. Right after a build the list holds every pair i < j whose minimum image
// r_ij = minimum_image(x_j - x_i) satisfies
//     |r_ij| <= r_i + r_j + interaction_range + skin,
// where interaction_range is the largest surface gap at which any contact law still acts (0 for
// the laws of docs/theory.md sections 2-4, positive for cohesive laws and for laws whose history must
// outlive geometric contact, see contact_store.hpp). Overlap is not special: a pair at h/R = 0.25
// (docs/theory.md section 7, D = 0.95) is simply a short distance.
//
// Layout (CSR): pair entries are numbered p = 0 .. num_pairs()-1. Row i holds the entries
// offsets()[i] .. offsets()[i+1]-1, and neighbours()[p] is the second particle j of entry p.
// Every pair appears once, in the row of its smaller index (i < j), and rows are sorted by j, so
// entries are sorted by (i, j). Particle i is "first": the contact normal points from i to j.
// No per-particle heap vectors; rebuilding reuses the buffers. The arrays of the build before the
// last one stay available (previous_offsets/previous_neighbours) so that a contact store can carry
// its histories over in one merge pass.
//
// Rebuild criterion (update()). Let the last build see cell H0 and positions X0, with fractional
// coordinates S0 = H0^-1 X0, and let the cell now be H, F = H H0^-1 (deformation since the build),
// G = F^-1. Split each displacement into the affine part and the rest,
//     u_i = H (s_i - S0_i - m_i),  s_i = H^-1 x_i,  m_i = round(s_i - S0_i),
// (m_i absorbs re-wrapping of the particle into the primary cell). For a pair and any image n,
// the current branch d = H (s_j - s_i + n) and the build-time branch of the same image
// d0 = H0 (S0_j + m_j - S0_i - m_i + n) obey exactly
//     d = F d0 + u_j - u_i,   so   |d0| <= ||G|| (|d| + |u_i| + |u_j|).
// A pair interacting now (|d| <= c_ij = r_i + r_j + range) was listed if |d0| <= c_ij + skin, which
// holds for all pairs when, with g = max(||G||_2, 1) (or any upper bound of it), c_max = 2 r_max +
// range and u1 >= u2 the two largest |u_i|,
//     (g - 1) c_max + g (u1 + u2) <= skin
// (|d0| <= g (c_ij + u1 + u2) <= c_ij + skin; the left side grows with c_ij since g >= 1, so the
// pair of the two largest spheres is the worst case).
// update() rebuilds as soon as this bound (displacement_bound()) exceeds the skin, less a rounding
// allowance of a few ulps of the cell size. Without deformation it is the classic "two largest
// displacements exceed the skin" test (rebuilds no sooner than 2 max > skin, and is still safe:
// a pair's distance changes by at most the sum of its two displacements); under pure
// affine compression it is exact (a pair at c + skin reaches c when ||G|| = (c + skin) / c); the
// non-affine part of the motion is what counts, so a steadily compacted packing is not rebuilt
// merely because the cell shrinks. The bins are used only while building and are recomputed from
// the current H each time, so their distortion between builds never matters. A correct minimum
// image needs c_max + skin < w_min / 2 (periodic_cell.hpp), checked at every update.
//
// Call update() every step, before the list is used: the reduction of s_i - S0_i modulo 1
// assumes a particle moved (non-affinely) less than half a cell since the last build, which
// checking every step guarantees, as the skin forces a rebuild long before. Radii are read
// at build time only; call build() after changing radii. If particles are re-ordered, call build()
// (update() could not tell) and hand the old-to-new map to ContactStore::sync.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "powdem/cell/detail/matrix_exponential.hpp"  // max_abs_row_sum
#include "powdem/cell/detail/round_nearest.hpp"
#include "powdem/cell/periodic_cell.hpp"
#include "powdem/core/detail/branchless.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/parallel.hpp"
#include "powdem/core/types.hpp"
#include "powdem/neighbour/linked_cells.hpp"

namespace powdem {

enum class NeighbourStatus {
    ok,
    size_mismatch,        // positions and radii differ in length
    too_many_particles,   // more than 2^32 - 2 particles (indices are 32-bit)
    invalid_radius,       // a radius is negative or not finite
    non_finite_position,  // a position is NaN or infinite
    cell_too_small,       // 2 r_max + range + skin >= half the smallest perpendicular width
};

constexpr std::string_view to_string(NeighbourStatus status) noexcept {
    switch (status) {
        case NeighbourStatus::ok: return "ok";
        case NeighbourStatus::size_mismatch: return "positions and radii differ in length";
        case NeighbourStatus::too_many_particles: return "more particles than 32-bit indices allow";
        case NeighbourStatus::invalid_radius: return "a radius is negative or not finite";
        case NeighbourStatus::non_finite_position: return "a position is not finite";
        case NeighbourStatus::cell_too_small:
            return "the periodic cell is narrower than twice the neighbour cutoff "
                   "(2 max radius + interaction range + skin)";
    }
    return "unknown neighbour status";
}

// What update()/build() did. particle names the offending particle for invalid_radius and
// non_finite_position (otherwise no_particle).
struct NeighbourUpdate {
    static constexpr std::size_t no_particle = std::numeric_limits<std::size_t>::max();
    NeighbourStatus status = NeighbourStatus::ok;
    bool rebuilt = false;
    std::size_t particle = no_particle;
};

template <Real T>
class VerletList {
public:
    using scalar_type = T;
    using index_type = std::uint32_t;

    // Throws invalid_parameter for a negative or non-finite skin or interaction range. A zero
    // skin is allowed and rebuilds at every update.
    explicit VerletList(T skin, T interaction_range = T(0))
        : skin_(require_non_negative("skin", skin)),
          range_(require_non_negative("interaction_range", interaction_range)) {}

    T skin() const noexcept { return skin_; }
    T interaction_range() const noexcept { return range_; }

    // Distance below which a pair is listed at build time.
    T pair_cutoff(T radius_i, T radius_j) const noexcept { return (radius_i + radius_j) + (range_ + skin_); }

    // 2 r_max + range + skin of the last build (0 before the first).
    T list_cutoff() const noexcept { return max_interaction_ + skin_; }
    // 2 r_max + range of the last build: the largest distance at which a pair interacts.
    T max_interaction_distance() const noexcept { return max_interaction_; }

    // Rebuilds if never built, if the particle count changed, or if displacement_bound() exceeds
    // the skin. Never throws; a failed update leaves the list as it was.
    NeighbourUpdate update(const PeriodicCell<T>& cell,
                           std::type_identity_t<std::span<const Vector3<T>>> positions,
                           std::type_identity_t<std::span<const T>> radii) {
        if (positions.size() != radii.size()) return {NeighbourStatus::size_mismatch};
        if (build_count_ == 0 || positions.size() != reference_.size()) return build(cell, positions, radii);
        if (!cell.fits(list_cutoff())) return {NeighbourStatus::cell_too_small};
        const T bound = displacement_bound(cell, positions);
        if (!std::isfinite(bound)) {
            return {NeighbourStatus::non_finite_position, false, first_non_finite(positions)};
        }
        if (bound > skin_ - rounding_allowance(cell)) return build(cell, positions, radii);
        return {};
    }

    // Unconditional rebuild (also after re-ordering particles or changing radii).
    NeighbourUpdate build(const PeriodicCell<T>& cell,
                          std::type_identity_t<std::span<const Vector3<T>>> positions,
                          std::type_identity_t<std::span<const T>> radii) {
        const std::size_t n = positions.size();
        if (n != radii.size()) return {NeighbourStatus::size_mismatch};
        if (n >= static_cast<std::size_t>(std::numeric_limits<index_type>::max())) {
            return {NeighbourStatus::too_many_particles};
        }
        T r_max = T(0);
        for (std::size_t i = 0; i < n; ++i) {
            if (!(std::isfinite(radii[i]) && radii[i] >= T(0))) {
                return {NeighbourStatus::invalid_radius, false, i};
            }
            r_max = std::max(r_max, radii[i]);
        }
        const std::size_t bad = first_non_finite(positions);
        if (bad != NeighbourUpdate::no_particle) return {NeighbourStatus::non_finite_position, false, bad};
        const T max_interaction = T(2) * r_max + range_;
        if (!cell.fits(max_interaction + skin_)) return {NeighbourStatus::cell_too_small};

        // Validated: from here on the list changes. The current arrays become the previous ones.
        max_interaction_ = max_interaction;
        std::swap(offsets_, previous_offsets_);
        std::swap(neighbours_, previous_neighbours_);
        reference_cell_ = cell.matrix();
        reference_.resize(n);
        for (std::size_t i = 0; i < n; ++i) reference_[i] = cell.to_fractional(positions[i]);

        bins_.build(cell, positions, list_cutoff());
        offsets_.resize(n + 1);
        neighbours_.clear();
        offsets_[0] = 0;
        for (std::size_t i = 0; i < n; ++i) {
            const Vector3<T>& xi = positions[i];
            const T ri = radii[i];
            bins_.for_each_adjacent_bin(bins_.bin_of(i), [&](std::size_t bin) {
                const auto members = bins_.particles_in(bin);
                // Half list: only j > i; members are ascending, so skip straight past i.
                const auto first =
                    std::upper_bound(members.begin(), members.end(), static_cast<index_type>(i));
                for (auto it = first; it != members.end(); ++it) {
                    const index_type j = *it;
                    const T cutoff = pair_cutoff(ri, radii[j]);
                    // Exact minimum image: cutoff < w_min / 2 was checked above.
                    if (cell.rounded_image(positions[j] - xi).squaredNorm() <= cutoff * cutoff) {
                        neighbours_.push_back(j);
                    }
                }
            });
            // Bins are visited in grid order, not index order; sort the row for (i, j) order.
            std::sort(neighbours_.begin() + static_cast<std::ptrdiff_t>(offsets_[i]), neighbours_.end());
            offsets_[i + 1] = neighbours_.size();
        }
        ++build_count_;
        return {NeighbourStatus::ok, true};
    }

    // The left side of the rebuild criterion (header comment): +inf if there is no build to compare
    // with or the particle count changed, NaN if a position is not finite. Does not change the list.
    // threads > 1 shares the particles among OpenMP threads (core/parallel.hpp); the bound is the
    // same for every count (a maximum does not depend on the order it is taken in).
    T displacement_bound(const PeriodicCell<T>& cell, std::type_identity_t<std::span<const Vector3<T>>> positions,
                         int threads = 1) const {
        if (build_count_ == 0 || positions.size() != reference_.size())
            return std::numeric_limits<T>::infinity();
        const Matrix3<T>& h = cell.matrix();
        const Matrix3<T>& h_inv = cell.inverse_matrix();
        // The two largest squared displacements, then two square roots: the same u1, u2 as
        // comparing |u| (sqrt is monotone and correctly rounded), without a root per particle.
        // Blocks of 1024: at N = 4000 two threads share the pass (4096 ran it serially there, 3.5 %
        // of a 2-thread step); the result does not depend on the blocks.
        constexpr std::size_t block = 1024;
        top_two_.assign(block_count(positions.size(), block), TopTwo{});
        // Per particle the same formula in plain scalar loops that the compiler vectorises, eight
        // running top twos (which two values are largest does not depend on the order), then
        // their merge: a quarter of the cost of one particle at a time through Eigen's 3-vectors
        // and a branch per particle.
        const Vector3<T>* x = positions.data();
        const Vector3<T>* x0 = reference_.data();
        parallel_blocks(positions.size(), block, threads, [&](std::size_t b, std::size_t begin, std::size_t end) {
            constexpr int ways = 8;
            // poison: the sum of u - u, 0 while every u is finite and NaN from the first that is not.
            // The selects go through the bits: g++ vectorises neither std::max nor ?: on doubles here.
            T u1[ways] = {}, u2[ways] = {}, poison[ways] = {};
            std::size_t i = begin;
            for (; i + ways <= end; i += ways) {
                for (int w = 0; w < ways; ++w) {
                    const T u = squared_displacement(h, h_inv, x[i + w], x0[i + w]);
                    poison[w] += u - u;
                    const T lower = detail::select_bits(u < u1[w], u, u1[w]);  // the one of u, u1 not kept as u1
                    u2[w] = detail::select_bits(lower > u2[w], lower, u2[w]);
                    u1[w] = detail::select_bits(u > u1[w], u, u1[w]);
                }
            }
            TopTwo t;
            for (int w = 0; w < ways; ++w) {
                t.finite = t.finite && poison[w] == T(0);
                t.add(u1[w]);
                t.add(u2[w]);
            }
            for (; i < end; ++i) {
                const T u = squared_displacement(h, h_inv, x[i], x0[i]);
                t.finite = t.finite && std::isfinite(u);
                t.add(u);
            }
            top_two_[b] = t;
        });
        TopTwo all;
        for (const TopTwo& t : top_two_) {
            if (!t.finite) return std::numeric_limits<T>::quiet_NaN();
            all.add(t.u1);
            all.add(t.u2);
        }
        const T u1 = std::sqrt(all.u1);
        const T u2 = std::sqrt(all.u2);
        const Matrix3<T> g = reference_cell_ * h_inv;  // G = H0 H^-1 = F^-1
        const T g_norm = std::max(T(1), spectral_norm_bound(g));
        return (g_norm - T(1)) * max_interaction_ + g_norm * (u1 + u2);
    }

    bool needs_rebuild(const PeriodicCell<T>& cell, std::type_identity_t<std::span<const Vector3<T>>> positions,
                       int threads = 1) const {
        return !(displacement_bound(cell, positions, threads) <= skin_ - rounding_allowance(cell));
    }

    std::size_t num_particles() const noexcept { return offsets_.empty() ? 0 : offsets_.size() - 1; }
    std::size_t num_pairs() const noexcept { return neighbours_.size(); }
    std::span<const std::size_t> offsets() const noexcept { return offsets_; }
    std::span<const index_type> neighbours() const noexcept { return neighbours_; }
    std::span<const index_type> neighbours_of(std::size_t i) const noexcept {
        return {neighbours_.data() + offsets_[i], neighbours_.data() + offsets_[i + 1]};
    }

    // The arrays of the build before the last (empty before the second build).
    std::span<const std::size_t> previous_offsets() const noexcept { return previous_offsets_; }
    std::span<const index_type> previous_neighbours() const noexcept { return previous_neighbours_; }

    // Number of successful builds; a contact store compares it with its own to know whether (and
    // how many) rebuilds happened since it last synchronised.
    std::uint64_t build_count() const noexcept { return build_count_; }

    // Bins per edge used by the last build.
    const Eigen::Vector3i& bin_counts() const noexcept { return bins_.bin_counts(); }

private:
    // An upper bound of ||G||_2: sqrt(||G||_1 ||G||_inf) (Hoelder). It equals ||G||_2 for a
    // diagonal G, which is every path that stretches the cell along its axes (the isostatic and
    // closed-die experiments), and at most doubles ||G||_2 - 1 in simple shear, which only
    // rebuilds a little sooner. A singular value decomposition would give ||G||_2 itself, but
    // instantiating Eigen's JacobiSVD cost a unit that builds one Simulation 0.5 s of its ~9 s
    // (benchmarks/compile_time/RESULTS.md).
    static T spectral_norm_bound(const Matrix3<T>& g) noexcept {
        const Matrix3<T> g_transposed = g.transpose();  // ||G||_1 = ||G^T||_inf
        return std::sqrt(detail::max_abs_row_sum(g_transposed) * detail::max_abs_row_sum(g));
    }

    // |H ((H^-1 x - S0) reduced modulo 1)|^2: particle x's squared non-affine displacement since
    // the build (reference S0, reduced coordinates), written out so that loops over particles
    // vectorise. A non-finite x gives a non-finite result.
    static T squared_displacement(const Matrix3<T>& h, const Matrix3<T>& h_inv, const Vector3<T>& x,
                                  const Vector3<T>& x0) noexcept {
        T ds[3], u = T(0);
        for (int r = 0; r < 3; ++r) {
            ds[r] = ((h_inv(r, 0) * x[0] + h_inv(r, 1) * x[1]) + h_inv(r, 2) * x[2]) - x0[r];
            ds[r] -= detail::round_to_integer(ds[r]);
        }
        for (int r = 0; r < 3; ++r) {
            const T d = (h(r, 0) * ds[0] + h(r, 1) * ds[1]) + h(r, 2) * ds[2];
            u += d * d;
        }
        return u;
    }

    // The two largest squared displacements of a block of particles (displacement_bound).
    struct TopTwo {
        T u1 = T(0), u2 = T(0);
        bool finite = true;
        void add(T u) noexcept {
            if (u > u1) {
                u2 = u1;
                u1 = u;
            } else if (u > u2) {
                u2 = u;
            }
        }
    };

    // Positions carry an absolute rounding error of a few ulps of the cell size, and the list was
    // built from rounded distances: keep that much of the skin in reserve.
    T rounding_allowance(const PeriodicCell<T>& cell) const noexcept {
        T scale = list_cutoff();
        for (int k = 0; k < 9; ++k) scale += std::abs(cell.matrix()(k));
        return T(32) * std::numeric_limits<T>::epsilon() * scale;
    }

    static std::size_t first_non_finite(std::span<const Vector3<T>> positions) noexcept {
        for (std::size_t i = 0; i < positions.size(); ++i) {
            if (!positions[i].allFinite()) return i;
        }
        return NeighbourUpdate::no_particle;
    }

    T skin_;
    T range_;
    T max_interaction_ = T(0);
    std::uint64_t build_count_ = 0;
    Matrix3<T> reference_cell_ = Matrix3<T>::Identity();
    std::vector<Vector3<T>> reference_;  // fractional coordinates at the last build
    mutable std::vector<TopTwo> top_two_;  // scratch of displacement_bound, kept to avoid a per-step allocation
    std::vector<std::size_t> offsets_;
    std::vector<index_type> neighbours_;
    std::vector<std::size_t> previous_offsets_;
    std::vector<index_type> previous_neighbours_;
    LinkedCells<T> bins_;
};

}  // namespace powdem
