#pragma once
/// @file
/// The lane kernel of NormalDashpot<Law> where Law has one (lane_kernel.hpp): the law's kernel,
/// then the dashpot's eta dh/dt on every lane in contact with a > 0, its square root in one SIMD
/// pass and the same formula as NormalDashpot::damping_force, so the same bits as evaluate().

#include "powdem/contact/lanes/contact_lanes.hpp"
#include "powdem/contact/lanes/lane_kernel.hpp"
#include "powdem/contact/lanes/lane_math.hpp"
#include "powdem/contact/normal_dashpot.hpp"

namespace powdem {

/// NormalDashpot in lanes, for a law with a lane kernel; reads overlap_rate and effective_mass.
template <class Law>
    requires LaneKernel<Law>
struct lane_kernel<NormalDashpot<Law>> {
    using T = typename Law::scalar_type;
    /// Fills normal_force, contact_radius and touching: the law's, plus the dashpot's force.
    template <class HistoryOf, class PairOf>
    static void evaluate(const NormalDashpot<Law>& dashpot, ContactLanes<T>& c, HistoryOf&& history, PairOf&& pair) noexcept {
        lane_kernel<Law>::evaluate(dashpot.law(), c, history, pair);
        constexpr int w = ContactLanes<T>::width;
        const T alpha = dashpot.damping_factor();
        typename ContactLanes<T>::Column root;
        for (int k = 0; k < w; ++k) root[k] = T(4) / T(3) * c.effective_mass[k] * c.effective_modulus[k] * c.contact_radius[k];
        sqrt_lanes<T>(root);
        for (int k = 0; k < w; ++k) {
            const bool damped = c.touching[k] > T(0) && c.contact_radius[k] > T(0);
            c.normal_force[k] += lane_select(damped, alpha * root[k] * c.overlap_rate[k], T(0));
        }
    }
};

}  // namespace powdem
