#pragma once
/// @file
/// The lane kernel of Hertz (lane_kernel.hpp): Hertz::evaluate for every lane at once, its formula
/// (Hertz::force_at_radius) lane by lane, so the same bits.

#include "powdem/contact/hertz.hpp"
#include "powdem/contact/lanes/contact_lanes.hpp"
#include "powdem/contact/lanes/lane_kernel.hpp"
#include "powdem/contact/lanes/lane_math.hpp"

namespace powdem {

/// Hertz in lanes: a = sqrt(r_pq h) in one SIMD pass, N = (4/3) E_pq a h (docs/theory.md section 2).
template <LaneScalar T>
struct lane_kernel<Hertz<T>> {
    /// Fills normal_force, contact_radius and touching of every lane; Hertz keeps no history and
    /// reads nothing beyond the standard columns.
    template <class HistoryOf, class PairOf>
    static void evaluate(const Hertz<T>&, ContactLanes<T>& c, HistoryOf&&, PairOf&&) noexcept {
        constexpr int w = ContactLanes<T>::width;
        for (int k = 0; k < w; ++k) c.contact_radius[k] = c.effective_radius[k] * c.overlap[k];
        sqrt_lanes<T>(c.contact_radius);  // NaN where apart, replaced below
        for (int k = 0; k < w; ++k) {
            const bool apart = c.overlap[k] <= T(0);  // a NaN overlap is not apart: its force stays NaN
            const T a = c.contact_radius[k];
            const T n = Hertz<T>::force_at_radius(c.overlap[k], a, c.effective_modulus[k]);
            c.contact_radius[k] = lane_select(apart, T(0), a);
            c.normal_force[k] = lane_select(apart, T(0), n);
            c.touching[k] = lane_select(apart, T(0), T(1));
        }
    }
};

}  // namespace powdem
