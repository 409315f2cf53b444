#pragma once
/// @file
/// The lane kernel of CoulombFriction (lane_kernel.hpp): Eq. 14 for every lane at once, the stages
/// of detail/coulomb_step.hpp run over all lanes with one SIMD square root pass between them. The
/// same arithmetic as CoulombFriction::evaluate, so the same forces and springs to the bit.

#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/detail/coulomb_step.hpp"
#include "powdem/contact/lanes/contact_lanes.hpp"
#include "powdem/contact/lanes/lane_kernel.hpp"
#include "powdem/contact/lanes/lane_math.hpp"

namespace powdem {

/// CoulombFriction in lanes. Its per-lane input beyond the standard columns is the spring,
/// history(k).elongation, gathered into three columns and written back; pair(k) is not needed
/// (E_pq and the pair's own mu and stiffness ratio are standard columns).
template <LaneScalar T>
struct lane_kernel<CoulombFriction<T>> {
    /// Fills tangential_x/y/z of every lane from the normal columns, advancing the springs of
    /// lanes k < c.size (lanes beyond are neither read nor written).
    template <class HistoryOf, class PairOf>
    static void evaluate(const CoulombFriction<T>& law, ContactLanes<T>& c, HistoryOf&& history, PairOf&&) noexcept {
        namespace step = detail::coulomb;
        using Column = typename ContactLanes<T>::Column;
        constexpr int w = ContactLanes<T>::width;
        const bool absolute = law.tensile_sliding() == TensileSliding::absolute_load;
        // Each lane's mu and stiffness ratio: the pair's where it sets them (not NaN), else the law's.
        Column mu, ratio;
        for (int k = 0; k < w; ++k) {
            const T m = c.friction_coefficient[k], r = c.tangential_stiffness_ratio[k];
            mu[k] = lane_select(m != m, law.friction_coefficient(), m);
            ratio[k] = lane_select(r != r, law.stiffness_ratio(), r);
        }
        Column sx{}, sy{}, sz{};
        for (int k = 0; k < c.size; ++k) {
            const auto& e = history(k).elongation;
            sx[k] = e[0];
            sy[k] = e[1];
            sz[k] = e[2];
        }
        // Rotate into the current plane: the length-restoring factor where needed, 1 elsewhere.
        Column factor;
        for (int k = 0; k < w; ++k) {
            const auto p = step::project_into_plane(sx[k], sy[k], sz[k], c.normal_x[k], c.normal_y[k], c.normal_z[k]);
            factor[k] = lane_select(step::needs_length_restore(p), step::restore_factor2(p), T(1));
        }
        sqrt_lanes<T>(factor);  // sqrt(1) = 1 exactly: as evaluate, which skips it there
        Column magnitude2, k_t, fx, fy, fz, limit;
        int sliding_lanes = 0;  // any held contact over its bound (none in 90 % of a settled packing's blocks)
        for (int k = 0; k < w; ++k) {
            k_t[k] = step::sticking_stiffness(ratio[k], c.effective_modulus[k], c.contact_radius[k]);
            limit[k] = step::sliding_limit(mu[k], absolute, c.normal_force[k], step::BitSelect{});
            magnitude2[k] = step::load_spring(sx[k], sy[k], sz[k], factor[k], c.normal_x[k], c.normal_y[k], c.normal_z[k],
                                              c.increment_x[k], c.increment_y[k], c.increment_z[k], k_t[k], fx[k], fy[k],
                                              fz[k]);
            const bool held = step::is_held(c.touching[k] > T(0), c.contact_radius[k]);
            sliding_lanes |= static_cast<int>((k < c.size) & held & step::is_sliding(magnitude2[k], limit[k]));
        }
        if (sliding_lanes == 0) {
            // No lane slides: the springs and forces of the sticking branch, the values the loop
            // below would pick, without its square root and four divisions per lane.
            for (int k = 0; k < w; ++k) {
                const bool held = step::is_held(c.touching[k] > T(0), c.contact_radius[k]);
                sx[k] = lane_select(held, sx[k], T(0));
                sy[k] = lane_select(held, sy[k], T(0));
                sz[k] = lane_select(held, sz[k], T(0));
                c.tangential_x[k] = lane_select(held, fx[k], T(0));
                c.tangential_y[k] = lane_select(held, fy[k], T(0));
                c.tangential_z[k] = lane_select(held, fz[k], T(0));
            }
            store_springs(c, history, sx, sy, sz);
            return;
        }
        Column root = magnitude2;
        sqrt_lanes<T>(root);
        for (int k = 0; k < w; ++k) {
            // Both sides of each decision, then the one evaluate takes.
            T gx = fx[k], gy = fy[k], gz = fz[k], tx, ty, tz;
            step::slide_to_limit(gx, gy, gz, tx, ty, tz, root[k], limit[k], k_t[k]);
            const bool sliding = step::is_sliding(magnitude2[k], limit[k]);
            const bool held = step::is_held(c.touching[k] > T(0), c.contact_radius[k]);
            sx[k] = lane_select(held, lane_select(sliding, tx, sx[k]), T(0));
            sy[k] = lane_select(held, lane_select(sliding, ty, sy[k]), T(0));
            sz[k] = lane_select(held, lane_select(sliding, tz, sz[k]), T(0));
            c.tangential_x[k] = lane_select(held, lane_select(sliding, gx, fx[k]), T(0));
            c.tangential_y[k] = lane_select(held, lane_select(sliding, gy, fy[k]), T(0));
            c.tangential_z[k] = lane_select(held, lane_select(sliding, gz, fz[k]), T(0));
        }
        store_springs(c, history, sx, sy, sz);
    }

private:
    template <class HistoryOf, class Column>
    static void store_springs(const ContactLanes<T>& c, HistoryOf& history, const Column& sx, const Column& sy,
                              const Column& sz) noexcept {
        for (int k = 0; k < c.size; ++k) {
            auto& e = history(k).elongation;
            e[0] = sx[k];
            e[1] = sy[k];
            e[2] = sz[k];
        }
    }
};

}  // namespace powdem
