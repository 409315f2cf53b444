#pragma once
/// @file
/// The lane kernel of ElasticPlasticAdhesive (lane_kernel.hpp) for the paper's adhesion model and
/// for none: the two branches a compact spends nearly all its contact-steps on run in lanes, the
/// rest contact by contact through the law's own evaluate().
///
/// - plastic loading past h0 (states plastic and unloading): N = 6 pi c2 Sigma r h, a = sqrt(2 c2 r h);
/// - elastic unloading above the snap (state unloading, x = a / a0 >= 1/2 and above the history's
///   detachment ratio): Eq. 9-11 at the recovered indentation h0 - h, with std::acos of
///   s = h_u / h_u(0) lane by lane (the one scalar call) and every square root and division in SIMD.
///
/// Everything else (first contact and Hertz, the first yield, the onset of unloading with its c
/// and snap bound, the snap itself, x < 1/2 where the crown's series is summed, detached and
/// re-formed contacts, a NaN overlap) is left to evaluate(). The lanes use the formulas of
/// elastic_plastic_adhesive.hpp, mesarovic_johnson.hpp and plastic_similarity.hpp term by term, in
/// their order, so the same bits as evaluate() (tests/contact/test_contact_lanes.cpp checks
/// forces, radii and histories to the bit over random loading and unloading).

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "powdem/contact/contact_history.hpp"
#include "powdem/contact/detail/circular_segment.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/lanes/contact_lanes.hpp"
#include "powdem/contact/lanes/lane_kernel.hpp"
#include "powdem/contact/lanes/lane_math.hpp"
#include "powdem/contact/mesarovic_johnson.hpp"

namespace powdem {

/// ElasticPlasticAdhesive in lanes (AdhesionModel::paper and none; the displacement-consistent
/// variant, with its root search per contact, has no kernel).
template <LaneScalar T, AdhesionModel Adhesion>
    requires(Adhesion != AdhesionModel::displacement_consistent)
struct lane_kernel<ElasticPlasticAdhesive<T, Adhesion>> {
    using Law = ElasticPlasticAdhesive<T, Adhesion>;

    /// Fills normal_force, contact_radius and touching; advances history(k) as evaluate() does.
    template <class HistoryOf, class PairOf>
    static void evaluate(const Law& law, ContactLanes<T>& c, HistoryOf&& history, PairOf&& pair) noexcept {
        constexpr int w = ContactLanes<T>::width;
        constexpr T pi = std::numbers::pi_v<T>;
        using Column = LaneColumn<T>;
        // The lanes of each branch as lists, so that only the first pass branches per contact
        // (the states of neighbouring contacts do not predict each other).
        std::array<int, w> loading, unloading, by_contact;
        int n_loading = 0, n_unloading = 0, n_by_contact = 0;
        // Lanes off the fast branches keep these harmless values (their results are not used).
        Column h0, detach, radius, modulus, yield, adhesion_work;  // the pair's own r_pq, E_pq (as evaluate() reads them)
        h0.fill(T(0));
        detach.fill(T(0));
        radius.fill(T(1));
        modulus.fill(T(1));
        yield.fill(T(0));
        adhesion_work.fill(T(0));

        // 1. Per contact: the branch from the history; the pair's yield stress and w. (The pair is
        // not kept: evaluate() takes few lanes, and calls pair(k) again for them.) Without
        // branches: loading and unloading alternate from step to step in a compact, and the
        // mispredicted branches of this pass were a third of the kernel's time. Each lane is
        // appended to every list, and the list it belongs to keeps it.
        for (int k = 0; k < c.size; ++k) {
            auto& hist = history(k);
            const PairProperties<T> p = pair(k);
            const T h = c.overlap[k];
            const bool evaluated = pair_needs_evaluation(h, law.interaction_range(p), hist);
            const bool on_branch = (hist.state == NormalState::plastic) | (hist.state == NormalState::unloading);
            const bool nan = h != h;  // evaluate() lets it poison the force
            const bool is_loading = evaluated & !nan & on_branch & (h >= hist.max_indentation);
            const bool is_unloading = evaluated & !nan & !is_loading & (hist.state == NormalState::unloading);
            loading[n_loading] = k;
            n_loading += is_loading;
            unloading[n_unloading] = k;
            n_unloading += is_unloading;
            by_contact[n_by_contact] = k;
            n_by_contact += evaluated & !is_loading & !is_unloading;
            h0[k] = evaluated ? hist.max_indentation : T(0);
            detach[k] = evaluated ? hist.detach_radius_ratio : T(0);
            radius[k] = evaluated ? p.effective_radius : T(1);
            modulus[k] = evaluated ? p.effective_modulus : T(1);
            yield[k] = evaluated ? p.yield_stress : T(0);
            adhesion_work[k] = evaluated ? p.work_of_adhesion : T(0);
        }

        // 2. All lanes: the loading radius, a0 of the branch, x and s of Eq. 9-10.
        const T c2 = law.loading().similarity_constant();
        Column loading_radius, a0, x, s, ratio;  // ratio: h_u / h_u(0), unclamped
        for (int k = 0; k < w; ++k) {
            loading_radius[k] = T(2) * c2 * radius[k] * c.overlap[k];  // plastic_contact_radius(h)^2
            a0[k] = T(2) * c2 * radius[k] * h0[k];                       // plastic_contact_radius(h0)^2
        }
        sqrt_lanes<T>(loading_radius);
        sqrt_lanes<T>(a0);
        for (int k = 0; k < w; ++k) {
            const T full_recovery = T(2) * (T(3) * yield[k]) * a0[k] / modulus[k];
            ratio[k] = (h0[k] - c.overlap[k]) / full_recovery;
            x[k] = (T(1) - ratio[k]) * (T(1) + ratio[k]);
            s[k] = std::clamp(ratio[k], T(0), T(1));
        }
        sqrt_lanes<T>(x);
        for (int k = 0; k < w; ++k) x[k] = lane_select(ratio[k] <= T(0), T(1), lane_select(ratio[k] >= T(1), T(0), x[k]));

        // 3. The unloading lanes near the snap, or below x = 1/2 where the crown's series is summed,
        // go to evaluate(); the rest get asin(x) = acos(s), the one scalar function.
        Column arc, fast_unloading, fast_loading;
        arc.fill(T(0));
        fast_unloading.fill(T(0));
        fast_loading.fill(T(0));
        int kept = 0;
        for (int i = 0; i < n_unloading; ++i) {
            const int k = unloading[i];
            if (x[k] <= detach[k] || x[k] < detail::circular_segment_series_limit<T>) {
                by_contact[n_by_contact++] = k;
            } else {
                unloading[kept++] = k;
            }
        }
        n_unloading = kept;
        for (int i = 0; i < n_unloading; ++i) {
            const int k = unloading[i];
            arc[k] = std::acos(s[k]);
            fast_unloading[k] = T(1);
        }
        for (int i = 0; i < n_loading; ++i) fast_loading[loading[i]] = T(1);

        // 4. All lanes: the plastic load, and Eq. 11 (its adhesive term only with adhesion).
        Column unloading_force, adhesion_root, a, root_a;
        for (int k = 0; k < w; ++k) {
            adhesion_root[k] = T(2) * detail::pi_v<T> * adhesion_work[k] * modulus[k];
            a[k] = x[k] * a0[k];
            unloading_force[k] = T(2) * (T(3) * yield[k]) * a0[k] * a0[k] * (arc[k] - x[k] * s[k]);
        }
        if constexpr (Adhesion != AdhesionModel::none) {
            root_a = a;
            sqrt_lanes<T>(adhesion_root);
            sqrt_lanes<T>(root_a);
            for (int k = 0; k < w; ++k) unloading_force[k] = unloading_force[k] + -T(2) * adhesion_root[k] * a[k] * root_a[k];
        }

        // 5. All lanes: the fast branches' results; the loading lanes' history; evaluate() for the rest.
        for (int k = 0; k < w; ++k) {
            const T plastic_force = T(6) * pi * c2 * yield[k] * radius[k] * c.overlap[k];
            const bool on_loading = fast_loading[k] > T(0), on_unloading = fast_unloading[k] > T(0);
            c.normal_force[k] = lane_select(on_loading, plastic_force, lane_select(on_unloading, unloading_force[k], T(0)));
            c.contact_radius[k] = lane_select(on_loading, loading_radius[k], lane_select(on_unloading, a[k], T(0)));
            c.touching[k] = lane_select(on_loading || on_unloading, T(1), T(0));
        }
        for (int i = 0; i < n_loading; ++i) {
            const int k = loading[i];
            auto& hist = history(k);
            hist.max_indentation = c.overlap[k];
            hist.state = NormalState::plastic;
        }
        for (int i = 0; i < n_by_contact; ++i) {
            const int k = by_contact[i];
            const NormalResponse<T> r = law.evaluate(c.overlap[k], pair(k), history(k));
            c.normal_force[k] = r.force;
            c.contact_radius[k] = r.contact_radius;
            c.touching[k] = in_contact(r.state) ? T(1) : T(0);
        }
    }
};

}  // namespace powdem
