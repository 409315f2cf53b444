#pragma once
/// @file
/// The lane kernel of ElasticPlasticAdhesive (lane_kernel.hpp) for the paper's adhesion model and
/// for none: the two branches a compact spends nearly all its contact-steps on run in lanes, the
/// rest contact by contact through the law's own evaluate().
///
/// - plastic loading past h0 (states plastic and unloading): N = 6 pi c2 Sigma r h, a = sqrt(2 c2 r h);
/// - elastic unloading above the snap (state unloading, x = a / a0 >= 1/2 and above the history's
///   detachment ratio): Eq. 9-11 at the recovered indentation h0 - h, with the arc cosine of
///   s = h_u / h_u(0) (detail::arc_cosine) and every square root and division in SIMD. A plastic
///   contact whose overlap falls below h0 first starts its branch, one by one through the law's
///   begin_unloading_branch (c and the snap bound), then unloads in lanes.
///
/// Everything else (first contact and Hertz, the first yield, the snap itself, x < 1/2 where the
/// crown's series is summed, detached and re-formed contacts, a NaN overlap) is left to
/// evaluate(). The lanes use the formulas of elastic_plastic_adhesive.hpp, mesarovic_johnson.hpp
/// and plastic_similarity.hpp term by term, in their order, so the same bits as evaluate()
/// (tests/contact/test_contact_lanes.cpp checks forces, radii and histories to the bit over random
/// loading and unloading).

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "powdem/contact/contact_history.hpp"
#include "powdem/contact/detail/arc_cosine.hpp"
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
        // The lanes of each branch as flags and lists, so that no pass branches on a contact's
        // state (the states of neighbouring contacts do not predict each other).
        std::array<int, w + 8> loading, onset, by_contact;  // lane_compress's room
        // Lanes off the fast branches keep harmless values (their results are not used).
        Column h0, detach, radius, modulus, yield, adhesion_work;
        Column evaluated, loading_flag, onset_flag, unloading_flag, by_contact_flag;  // 1 or 0 per lane
        std::array<NormalState, w> state;

        // 1. The branch of each lane, from its history and overlap: a plain gather of the history,
        // then the flags of all lanes at once, then the loading list without branches (lane_compress:
        // loading and unloading alternate from step to step in a compact, and branches on them
        // mispredict). The pair's properties are the engine's columns (evaluate() takes few lanes,
        // and calls pair(k)).
        for (int k = 0; k < c.size; ++k) {
            const auto& hist = history(k);
            h0[k] = hist.max_indentation;
            detach[k] = hist.detach_radius_ratio;
            state[k] = hist.state;
        }
        for (int k = c.size; k < w; ++k) {
            h0[k] = detach[k] = T(0);
            state[k] = NormalState::separated;
        }
        const T range = law.interaction_range(PairProperties<T>{});  // the same for every pair (0)
        const T c2 = law.loading().similarity_constant();
        for (int k = 0; k < w; ++k) {
            const T h = c.overlap[k];
            // pair_needs_evaluation: in range, or a history that is active (in_contact(state)).
            const bool active = (state[k] != NormalState::separated) & (state[k] != NormalState::detached);
            const bool needed = (k < c.size) & (!(h < -range) | active);  // never a lane past size
            const bool on_branch = (state[k] == NormalState::plastic) | (state[k] == NormalState::unloading);
            const bool nan = h != h;  // evaluate() lets it poison the force
            const bool is_loading = needed & !nan & on_branch & (h >= h0[k]);
            const bool is_unloading = needed & !nan & !is_loading & (state[k] == NormalState::unloading);
            const bool is_onset = needed & !nan & !is_loading & (state[k] == NormalState::plastic);  // h < h0
            evaluated[k] = lane_select(needed, T(1), T(0));
            loading_flag[k] = lane_select(is_loading, T(1), T(0));
            unloading_flag[k] = lane_select(is_unloading | is_onset, T(1), T(0));
            onset_flag[k] = lane_select(is_onset, T(1), T(0));
            h0[k] = lane_select(needed, h0[k], T(0));
            detach[k] = lane_select(needed, detach[k], T(0));
            radius[k] = lane_select(needed, c.effective_radius[k], T(1));
            modulus[k] = lane_select(needed, c.effective_modulus[k], T(1));
            yield[k] = lane_select(needed, c.yield_stress[k], T(0));
            adhesion_work[k] = lane_select(needed, c.work_of_adhesion[k], T(0));
        }
        const int n_loading = lane_compress<T>(loading_flag, loading);
        const int n_onset = lane_compress<T>(onset_flag, onset);

        // The onsets of unloading (2.4 % of a compact's pairs per step) start their branch one by
        // one, through the law's own code; from here on they are unloading lanes.
        for (int i = 0; i < n_onset; ++i) {
            const int k = onset[i];
            auto& hist = history(k);
            law.begin_unloading_branch(pair(k), hist);
            detach[k] = hist.detach_radius_ratio;
        }

        // 2. All lanes: the plastic contact radius, of h on the loading lanes and of h0 (a0 of the
        // branch) on the others (one square root for both: a lane needs only one), then x and s
        // of Eq. 9-10.
        Column a0, x, s, ratio;  // ratio: h_u / h_u(0), unclamped
        for (int k = 0; k < w; ++k) {
            // plastic_contact_radius(h)^2 or plastic_contact_radius(h0)^2, in its order of operations
            a0[k] = T(2) * c2 * radius[k] * lane_select(loading_flag[k] > T(0), c.overlap[k], h0[k]);
        }
        sqrt_lanes<T>(a0);
        const Column& loading_radius = a0;  // on the loading lanes
        for (int k = 0; k < w; ++k) {
            // ElasticUnloading::recovery_fraction(h0 - h): h_u E / (2 p0 a0)
            ratio[k] = (h0[k] - c.overlap[k]) * modulus[k] / (T(2) * (T(3) * yield[k]) * a0[k]);
            x[k] = (T(1) - ratio[k]) * (T(1) + ratio[k]);
            s[k] = std::clamp(ratio[k], T(0), T(1));
        }
        sqrt_lanes<T>(x);
        for (int k = 0; k < w; ++k) x[k] = lane_select(ratio[k] <= T(0), T(1), lane_select(ratio[k] >= T(1), T(0), x[k]));

        // 3. The unloading lanes near the snap, or below x = 1/2 where the crown's series is summed,
        // go to evaluate() with the lanes on no fast branch; all lanes get asin(x) = acos(s)
        // (detail::arc_cosine, in two passes around the square root), used only on the rest.
        Column arc, fast_unloading;  // fast_unloading: 1 or 0 per lane
        for (int k = 0; k < w; ++k) {
            const bool near_snap = (x[k] <= detach[k]) | (x[k] < detail::circular_segment_series_limit<T>);
            fast_unloading[k] = lane_select(!near_snap, unloading_flag[k], T(0));
            by_contact_flag[k] = evaluated[k] - loading_flag[k] - fast_unloading[k];
        }
        const int n_by_contact = lane_compress<T>(by_contact_flag, by_contact);
        for (int k = 0; k < w; ++k) arc[k] = detail::arc_cosine_reduced(s[k]);
        sqrt_lanes<T>(arc);
        for (int k = 0; k < w; ++k) arc[k] = detail::arc_cosine_from_root(s[k], arc[k]);

        // 4. All lanes: the plastic load, and Eq. 11 (its adhesive term only with adhesion).
        Column unloading_force, a, adhesion_root;  // adhesion_root: sqrt(2 pi w E a)
        for (int k = 0; k < w; ++k) {
            a[k] = x[k] * a0[k];
            unloading_force[k] = T(2) * (T(3) * yield[k]) * a0[k] * a0[k] * (arc[k] - x[k] * s[k]);
        }
        if constexpr (Adhesion != AdhesionModel::none) {
            for (int k = 0; k < w; ++k) adhesion_root[k] = T(2) * detail::pi_v<T> * adhesion_work[k] * modulus[k] * a[k];
            sqrt_lanes<T>(adhesion_root);
            for (int k = 0; k < w; ++k) unloading_force[k] = unloading_force[k] + -T(2) * adhesion_root[k] * a[k];
        }

        // 5. All lanes: the fast branches' results; the loading lanes' history; evaluate() for the rest.
        for (int k = 0; k < w; ++k) {
            const T plastic_force = T(6) * pi * c2 * yield[k] * radius[k] * c.overlap[k];
            const bool on_loading = loading_flag[k] > T(0), on_unloading = fast_unloading[k] > T(0);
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
