#pragma once
// The history-carrying normal law of one soft contact (docs/theory.md sections 2-3): Hertz loading,
// plastic similarity loading with h0 tracking the maximum, Mesarovic-Johnson elastic unloading with
// adhesion, partial reloading along the same elastic curve, snap, separation, re-contact and
// plastic reloading past h0. Hard-hard pairs (Sigma_pq = +inf) stay on Hertz.
//
// Force jumps, all documented and all at fixed h (none creates work over a cycle):
//   - onset of unloading (paper model): N drops by the adhesion term 2 sqrt(2 pi w E) a0^(3/2),
//     since loading neglects adhesion (docs/theory.md section 3); a partial reload that passes h0 again
//     steps back up by the same amount onto the plastic line;
//   - snap (Eq. 13): from the pull-off load to 0;
//   - re-touch (paper model): from 0 to N_u(x_snap) without adhesion (see after_detachment).
// The displacement-consistent variant is continuous at the onset and at re-touch; it fails at a
// fold where dh/da = 0, so just before failure |dN/dh| exceeds the published stiffness 2 E a0
// (within ~N'(x_fail)^2 / (2 |h_u''| (2 E a0)^2) of the fold: 2e-11 m for the Fig. 3 contact).
// The critical time step is not at risk there: the contact detaches at the fold.
// unloading_branch() reports every landmark of a contact's unloading branch (UnloadingBranch) at
// the value evaluate() uses, for users who validate the law or plot it.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <boost/math/tools/toms748_solve.hpp>

#include "powdem/contact/adhesion_regime.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/mesarovic_johnson.hpp"
#include "powdem/contact/normal_response.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/contact/plastic_similarity.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// The stored energy along an unloading branch (contact/unloading_energy.hpp, which defines it):
/// ElasticPlasticAdhesive::potential needs that header, every other member does not.
template <Real T>
struct UnloadingEnergy;

// How adhesion enters elastic unloading.
enum class AdhesionModel : std::uint8_t {
    none,                     // first term of Eq. 11 only: no c, no snap root, no adhesion term evaluated
    paper,                    // Eq. 9-13 as published: h_u from Eq. 10, snap at the load maximum (Eq. 13)
    displacement_consistent,  // section 3 (i): h_u + sqrt(2 pi w a / E_pq), fails where dh/da = 0
};

/// The enumerator's name: "none", "paper" or "displacement_consistent".
[[nodiscard]] constexpr std::string_view to_string(AdhesionModel model) noexcept {
    switch (model) {
        case AdhesionModel::none: return "none";
        case AdhesionModel::paper: return "paper";
        case AdhesionModel::displacement_consistent: return "displacement_consistent";
    }
    return "unknown";
}

// Per-contact memory of ElasticPlasticAdhesive. Default-constructed = a pair never touched.
template <Real T>
struct ElasticPlasticHistory {
    T max_indentation{};      // h0: the largest overlap reached plastically; 0 while never plastic
    T adhesion_parameter{};   // c (Eq. 6) of the current unloading branch
    T detach_radius_ratio{};  // x at which the current branch detaches (Eq. 13 or its variant)
    T touch_indentation{};    // overlap above which a detached pair is in contact again
    NormalState state = NormalState::separated;
    // Paper model: false while detach_radius_ratio holds only the upper bound (9(pi-2)c/4)^(1/3)
    // of the Eq. 13 root (x^3 = k(1 - x^2) <= k) and touch_indentation is not yet set. The exact
    // root (toms748) is solved when a contact first gets that far, so that the many contacts that
    // start unloading and never approach a snap (or flip back to plastic loading) pay a cube
    // root, not a root search. ElasticPlasticAdhesive::detachment() gives the exact values anytime.
    bool detachment_exact = false;

    // Scalars only: the same for either particle order (ContactStore re-indexing).
    static constexpr bool swap_symmetric = true;
    // A contact store must never drop this history while the surfaces touch. A detached pair that
    // moves out of the neighbour list's reach forgets its plastic past and would re-touch as a
    // fresh contact; its flattening is then lost (documented limitation).
    [[nodiscard]] bool active() const noexcept { return in_contact(state); }
};

/// The elastic unloading branch a contact plastically loaded to h0 follows under
/// ElasticPlasticAdhesive (docs/theory.md section 3), with every landmark at the value the law's
/// evaluate() uses: c (Eq. 6), zero load (Eq. 20), the loss of contact (the snap, Eq. 13, or its
/// displacement-consistent variant) and the re-touch. Made by ElasticPlasticAdhesive::unloading_branch.
template <Real T>
struct UnloadingBranch {
    AdhesionModel adhesion = AdhesionModel::paper;  ///< the law's adhesion model
    T max_indentation{};                            ///< h0, where the branch starts
    ElasticUnloading<T> unloading;                  ///< p0, a0, E_pq and w of Eq. 9-12 (w = 0 for AdhesionModel::none)
    T adhesion_parameter{};                         ///< c (Eq. 6) of the branch; 0 for AdhesionModel::none
    AdhesionRegime regime = AdhesionRegime::none;   ///< where c stands against the model's limits
    T detach_radius_ratio{};  ///< x = a/a0 where contact is lost: Eq. 13 (paper), dh/da = 0 (consistent), 0 (none)
    T detach_overlap{};       ///< the overlap where contact is lost: below it the pair is detached
    T pull_off_load{};        ///< Eq. 11 at detach_radius_ratio: the last load before the loss (0 without adhesion)
    std::optional<T> zero_load_radius_ratio;  ///< Eq. 20: x0 where the load is zero (none for c > 0.540)
    std::optional<T> zero_load_overlap;       ///< the overlap at x0
    T touch_overlap{};        ///< a detached pair is in contact again above this overlap

    /// h0 - h_u(0) (Eq. 10 at x = 0): the overlap at which the fully recovered surfaces just touch.
    [[nodiscard]] T residual_overlap() const noexcept { return max_indentation - unloading.full_recovery(); }

    /// The overlap at which the branch has the contact radius ratio x: h0 - h_u(x) (Eq. 9-10), less
    /// the adhesive punch's own displacement in the displacement-consistent variant (docs/theory.md
    /// section 3 (i)).
    [[nodiscard]] T overlap_at(T x) const noexcept {
        if (adhesion == AdhesionModel::displacement_consistent) {
            return max_indentation - unloading.consistent_recovered_indentation(x);
        }
        return max_indentation - unloading.recovered_indentation(x);
    }

    /// True when the branch has a tensile part: the law uses adhesion and c > 0.
    [[nodiscard]] bool adhesive() const noexcept { return adhesion != AdhesionModel::none && adhesion_parameter > T(0); }

    /// Overlaps that resolve the branch, for a plot or a check (unordered; h0 included):
    /// points + 1 uniform in x from a = a0 down to the loss of contact and, on an adhesive branch,
    /// points + 1 uniform in x over the tensile part, from 5 % above x0 (Eq. 20) down to just above
    /// the loss (so that the last attached point sits at the pull-off load), and one just past it.
    /// The tensile part can be a few 1e-4 of h0 wide (the paper's Fig. 3 contact): uniform steps
    /// in h would miss it. Throws invalid_parameter for points < 1.
    [[nodiscard]] std::vector<T> sample_overlaps(int points) const {
        if (points < 1) throw invalid_parameter("powdem: points = " + std::to_string(points) + " is outside the allowed range [1, +inf)");
        std::vector<T> h;
        for (int i = 0; i <= points; ++i) h.push_back(overlap_at(std::lerp(detach_radius_ratio, T(1), T(i) / T(points))));
        if (!adhesive()) return h;
        // Relative offsets above the eps/x^2 round-off of the inverse of Eq. 10 (for x >= 0.01):
        // the point above the loss is still attached, the one below is detached.
        const T offset = std::max(T(1e-9), T(1e4) * std::numeric_limits<T>::epsilon());
        const T x_top = zero_load_radius_ratio ? std::min(T(1), *zero_load_radius_ratio * T(1.05)) : T(1);
        const T x_bottom = detach_radius_ratio * (T(1) + offset);
        for (int i = 0; i <= points; ++i) h.push_back(overlap_at(std::lerp(x_bottom, x_top, T(i) / T(points))));
        h.push_back(detach_overlap - offset * unloading.full_recovery());
        return h;
    }
};

template <Real T, AdhesionModel Adhesion = AdhesionModel::paper>
class ElasticPlasticAdhesive {
public:
    using scalar_type = T;
    using history_type = ElasticPlasticHistory<T>;
    static constexpr AdhesionModel adhesion_model = Adhesion;

    explicit ElasticPlasticAdhesive(PlasticSimilarity<T> loading = PlasticSimilarity<T>{}) : loading_(loading) {}

    [[nodiscard]] const PlasticSimilarity<T>& loading() const noexcept { return loading_; }
    /// visit(name, value) for the adhesion model and the loading law's c^2 (core/parameter_fingerprint.hpp).
    template <class Visitor>
    void visit_parameters(Visitor&& visit) const {
        visit("adhesion_model", Adhesion);
        visit("loading.similarity_constant", loading_.similarity_constant());
    }

    [[nodiscard]] NormalResponse<T> evaluate(T h, const PairProperties<T>& pair, history_type& history) const noexcept {
        switch (history.state) {
            case NormalState::separated:
            case NormalState::elastic: return never_plastic(h, pair, history);
            case NormalState::plastic:
            case NormalState::unloading: return adhesive_branch(h, pair, history);
            case NormalState::detached:
            case NormalState::reformed: return after_detachment(h, pair, history);
        }
        return {};
    }

    /// The elastic energy the contact stores at overlap h (J; docs/theory.md section 10): the work
    /// it gives back if unloaded elastically from here to zero load. Hertz's (2/5) N h while never
    /// plastic; on a plastic or unloading branch W(x) - W(x_ref) (unloading_energy.hpp), x_ref the
    /// branch's zero load (Eq. 20); on a re-formed contact the same branch without adhesion, from
    /// a = 0; 0 when separated or detached. `history` is the state evaluate() left at h. The force
    /// jumps of the law (see the top of this file) happen at fixed h and change this energy: the
    /// energy a snap releases, the energy a re-touch creates. Needs contact/unloading_energy.hpp.
    [[nodiscard]] T potential(T h, const PairProperties<T>& pair, const history_type& history) const {
        switch (history.state) {
            case NormalState::separated:
            case NormalState::detached: return T(0);
            case NormalState::elastic: return Hertz<T>{}.potential(h, pair, NoHistory{});
            case NormalState::plastic:
            case NormalState::unloading: return branch_potential(h, pair, history);
            case NormalState::reformed: {
                const ElasticUnloading<T> u = unloading_of(pair, history, false);
                return UnloadingEnergy<T>::work(u, u.radius_ratio(std::max(history.max_indentation - h, T(0))));
            }
        }
        return T(0);
    }

    // Upper bound of dN/dh: Hertz 2 E a while never plastic; otherwise the elastic unloading
    // stiffness 2 E_pq a0, the stiffest branch of a plastic contact (it exceeds 6 pi c2 Sigma r).
    [[nodiscard]] T stiffness(T h, const PairProperties<T>& pair, const history_type& history) const noexcept {
        if (history.max_indentation == T(0)) return Hertz<T>{}.stiffness(h, pair, NoHistory{});
        const T a0 = loading_.plastic_contact_radius(history.max_indentation, pair);
        return std::max(T(2) * pair.effective_modulus * a0, loading_.plastic_stiffness(pair));
    }

    [[nodiscard]] T interaction_range(const PairProperties<T>&) const noexcept { return T(0); }

    // a0 of the contact's plastic history (0 if never plastic).
    [[nodiscard]] T plastic_contact_radius(const PairProperties<T>& pair, const history_type& history) const noexcept {
        return history.max_indentation > T(0) ? loading_.plastic_contact_radius(history.max_indentation, pair) : T(0);
    }

    // Where the current unloading branch detaches and re-touches, exact (solving Eq. 13 now if the
    // branch has not needed it yet; the history is not changed).
    struct Detachment {
        T radius_ratio;
        T touch_indentation;
    };
    [[nodiscard]] Detachment detachment(const PairProperties<T>& pair, const history_type& history) const {
        history_type copy = history;
        if (copy.max_indentation > T(0) && !copy.detachment_exact) {
            settle_detachment(unloading_of(pair, copy, adhesive), copy);
        }
        return {copy.detach_radius_ratio, copy.touch_indentation};
    }

    /// The unloading branch the contact of `history` follows from its h0 with this pair's
    /// properties, as evaluate() finds it (the history is not changed): for a history on that
    /// branch (unloading, detached, reformed) these are its own constants, as long as the pair is
    /// the one the branch began with (pair_properties_changed restarts it otherwise); for a
    /// plastic history, the branch its unloading will start. Throws invalid_parameter if the
    /// contact was never plastic (history.max_indentation = 0): it has no unloading branch.
    [[nodiscard]] UnloadingBranch<T> unloading_branch(const PairProperties<T>& pair, const history_type& history) const {
        require_positive("max_indentation", history.max_indentation);
        history_type branch = history;
        const ElasticUnloading<T> u = unloading_of(pair, branch, adhesive);
        begin_unloading(u, branch);  // c, the detachment and the re-touch as at the onset
        if (!branch.detachment_exact) settle_detachment(u, branch);
        const T c = branch.adhesion_parameter;
        const T x_detach = branch.detach_radius_ratio;
        const std::optional<T> x_zero = zero_load_radius_ratio(c);
        UnloadingBranch<T> b{.adhesion = Adhesion,
                             .max_indentation = branch.max_indentation,
                             .unloading = u,
                             .adhesion_parameter = c,
                             .regime = classify_adhesion(c),
                             .detach_radius_ratio = x_detach,
                             .detach_overlap = T(0),
                             .pull_off_load = u.load(x_detach),
                             .zero_load_radius_ratio = x_zero,
                             .zero_load_overlap = std::nullopt,
                             .touch_overlap = branch.touch_indentation};
        b.detach_overlap = b.overlap_at(x_detach);
        if (x_zero) b.zero_load_overlap = b.overlap_at(*x_zero);
        return b;
    }

    // Restarts the current unloading branch (state `unloading`) with the pair's w: c (Eq. 6), the
    // snap (Eq. 13) and the re-touch overlap, as if the branch had begun with this w. For a state
    // built under one w and continued under another, e.g. a compaction shared by several w (the
    // force already reads w from the pair at every call; only these branch constants are fixed at
    // the onset). Other states are left alone: their next unloading branch reads w anyway.
    void restart_unloading_branch(const PairProperties<T>& pair, history_type& history) const noexcept {
        if (history.state != NormalState::unloading || history.max_indentation == T(0)) return;
        begin_unloading(unloading_of(pair, history, adhesive), history);
    }

    /// Starts the unloading branch of a plastic contact (state `plastic`) as evaluate() does at its
    /// first overlap below h0: state `unloading`, c (Eq. 6), where the branch detaches (the Eq. 13
    /// bound in the paper's model) and where it touches again. The lane kernel
    /// (lanes/elastic_plastic_adhesive_lanes.hpp) starts its branches with it, then unloads them in
    /// lanes; evaluate() on the history it leaves gives the bits of evaluate() from `plastic`.
    void begin_unloading_branch(const PairProperties<T>& pair, history_type& history) const noexcept {
        begin_unloading(unloading_of(pair, history, adhesive), history);
    }

    /// The law's hook for a change of the pair's properties mid-run (Simulation::replace_species):
    /// an unloading branch is restarted with the new properties (restart_unloading_branch); every
    /// other state reads the pair at its next call anyway.
    void pair_properties_changed(const PairProperties<T>& pair, history_type& history) const noexcept {
        restart_unloading_branch(pair, history);
    }

    // The regime of the current unloading branch's c, for reporting contacts outside the model.
    [[nodiscard]] static AdhesionRegime adhesion_regime(const history_type& history) noexcept {
        return classify_adhesion(history.adhesion_parameter);
    }

private:
    static constexpr bool adhesive = Adhesion != AdhesionModel::none;
    static constexpr T snap_constant = T(9) / T(4) * (std::numbers::pi_v<T> - T(2));  // Eq. 13: x^3/(1-x^2) = k

    NormalResponse<T> never_plastic(T h, const PairProperties<T>& pair, history_type& history) const noexcept {
        if (h <= T(0)) {  // a NaN overlap falls through and poisons the force: the engine's check sees it
            history.state = NormalState::separated;
            return {T(0), T(0), NormalState::separated};
        }
        if (h <= loading_.yield_indentation(pair)) {
            history.state = NormalState::elastic;
            return {Hertz<T>::force(h, pair), Hertz<T>::contact_radius(h, pair), NormalState::elastic};
        }
        return plastic(h, pair, history);
    }

    NormalResponse<T> plastic(T h, const PairProperties<T>& pair, history_type& history) const noexcept {
        history.max_indentation = h;
        history.state = NormalState::plastic;
        return {loading_.plastic_force(h, pair), loading_.plastic_contact_radius(h, pair), NormalState::plastic};
    }

    ElasticUnloading<T> unloading_of(const PairProperties<T>& pair, const history_type& history, bool with_adhesion) const noexcept {
        // Fields are trusted here: pair properties were validated where they were built.
        ElasticUnloading<T> u = unchecked_unloading(pair.contact_pressure(),
                                                    loading_.plastic_contact_radius(history.max_indentation, pair),
                                                    pair.effective_modulus, with_adhesion ? pair.work_of_adhesion : T(0));
        return u;
    }

    // The unloading branch starts: fix c and where the branch detaches (Eq. 6, 13).
    void begin_unloading(const ElasticUnloading<T>& u, history_type& history) const noexcept {
        history.state = NormalState::unloading;
        const T h0 = history.max_indentation;
        const T residual = h0 - u.full_recovery();  // overlap where the unloaded surfaces just touch
        if constexpr (!adhesive) {
            history.adhesion_parameter = T(0);
            history.detach_radius_ratio = T(0);
            history.touch_indentation = residual;
        } else {
            const T c = u.adhesion_parameter();
            history.adhesion_parameter = c;
            if constexpr (Adhesion == AdhesionModel::paper) {
                // The exact Eq. 13 root is settled only if the contact gets near it (see the history).
                history.detach_radius_ratio = std::cbrt(snap_constant * c);
                history.touch_indentation = residual;
                history.detachment_exact = false;
                return;
            } else {
                history.detach_radius_ratio = detail::cube_ratio_root((std::numbers::pi_v<T> - T(2)) / T(4) * c);
                // The adhesive punch displacement opens a real gap at failure: the surfaces meet
                // again at the residual overlap, with zero force.
                history.touch_indentation =
                    std::max(residual, h0 - u.consistent_recovered_indentation(history.detach_radius_ratio));
            }
        }
        history.detachment_exact = true;
    }

    // Paper model: the exact snap (Eq. 13, toms748) of the current branch and its re-touch overlap.
    void settle_detachment(const ElasticUnloading<T>& u, history_type& history) const noexcept {
        if constexpr (Adhesion == AdhesionModel::paper) {
            // c comes from validated pair properties: the unchecked root (NaN would propagate).
            history.detach_radius_ratio = detail::cube_ratio_root(snap_constant * history.adhesion_parameter);
            // Eq. 9-10 leave no gap at the snap: the detached surfaces are taken to touch again at
            // the overlap where they snapped (above the residual overlap).
            history.touch_indentation = std::max(history.max_indentation - u.full_recovery(),
                                                 history.max_indentation - u.recovered_indentation(history.detach_radius_ratio));
        }
        history.detachment_exact = true;
    }

    NormalResponse<T> adhesive_branch(T h, const PairProperties<T>& pair, history_type& history) const noexcept {
        if (h >= history.max_indentation) return plastic(h, pair, history);
        const ElasticUnloading<T> u = unloading_of(pair, history, adhesive);
        if (history.state == NormalState::plastic) begin_unloading(u, history);
        const T recovered = history.max_indentation - h;  // Eq. 9: h_u = h0 - h
        const T a0 = u.plastic_contact_radius();
        if constexpr (Adhesion == AdhesionModel::displacement_consistent) {
            // The contact radius stays a0 while the punch alone gives way (stiffness 2 E a0), which
            // makes the force continuous at the onset of unloading.
            const T band = u.punch_displacement(T(1));
            if (recovered <= band) {
                return {u.initial_load() - T(2) * u.effective_modulus() * a0 * recovered, a0, NormalState::unloading};
            }
            const T x_fail = history.detach_radius_ratio;
            if (recovered >= u.consistent_recovered_indentation(x_fail)) return detach(history);
            const T x = consistent_radius_ratio(u, recovered, x_fail);
            // sqrt(1 - x^2) from the elastic part of the recovery, exact at the band's edge.
            const T s = std::clamp(u.recovery_fraction(recovered - u.punch_displacement(x)), T(0), T(1));
            return {u.load_without_adhesion(x, s) + u.adhesion_load(x), x * a0, NormalState::unloading};
        } else {
            const auto point = u.load_at_recovery(recovered);  // inverse of Eq. 10, then Eq. 11
            if (point.radius_ratio <= history.detach_radius_ratio) {
                if (!history.detachment_exact) settle_detachment(u, history);  // below the bound: solve Eq. 13
                if (point.radius_ratio <= history.detach_radius_ratio) return detach(history);
            }
            T force = point.load_without_adhesion;
            if constexpr (adhesive) force += u.adhesion_load(point.radius_ratio);
            return {force, point.radius_ratio * a0, NormalState::unloading};
        }
    }

    // potential() on a plastic or unloading branch.
    T branch_potential(T h, const PairProperties<T>& pair, const history_type& history) const {
        const ElasticUnloading<T> u = unloading_of(pair, history, adhesive);
        const T recovered = std::max(history.max_indentation - h, T(0));
        const T x_ref = adhesive ? UnloadingEnergy<T>::reference_radius_ratio(u.adhesion_parameter()) : T(0);
        if constexpr (Adhesion == AdhesionModel::displacement_consistent) {
            const T reference = UnloadingEnergy<T>::consistent_work(u, x_ref);
            const T band = u.punch_displacement(T(1));
            if (recovered <= band) {
                // The band at a = a0 (N = N0 - 2 E a0 r) down to r = band, then the curve from x = 1.
                const T a0 = u.plastic_contact_radius();
                return UnloadingEnergy<T>::consistent_work(u, T(1)) - reference + u.initial_load() * (band - recovered) -
                       u.effective_modulus() * a0 * (band * band - recovered * recovered);
            }
            return UnloadingEnergy<T>::consistent_work(u, consistent_radius_ratio(u, recovered, history.detach_radius_ratio)) - reference;
        } else {
            return UnloadingEnergy<T>::work(u, u.radius_ratio(recovered)) - UnloadingEnergy<T>::work(u, x_ref);
        }
    }

    NormalResponse<T> after_detachment(T h, const PairProperties<T>& pair, history_type& history) const noexcept {
        if (h >= history.max_indentation) return plastic(h, pair, history);
        if (h <= history.touch_indentation) return detach(history);
        // Re-contact (not specified by the paper; our choice, docs/theory.md section 3): the re-formed
        // contact follows the elastic unloading curve of the same h0 without adhesion, reversibly,
        // until h exceeds h0 and it turns plastic again. In the paper's law the force steps from 0 to
        // N_u(x_snap) without adhesion at re-touch; the law stays conservative (a function of h).
        const ElasticUnloading<T> u = unloading_of(pair, history, false);
        const auto point = u.load_at_recovery(history.max_indentation - h);
        history.state = NormalState::reformed;
        return {point.load_without_adhesion, point.radius_ratio * u.plastic_contact_radius(), NormalState::reformed};
    }

    static NormalResponse<T> detach(history_type& history) noexcept {
        history.state = NormalState::detached;
        return {T(0), T(0), NormalState::detached};
    }

    // Solves h_u(x) + sqrt(2 pi w x a0 / E) = recovered on [x_fail, 1], where it is monotone.
    static T consistent_radius_ratio(const ElasticUnloading<T>& u, T recovered, T x_fail) noexcept {
        auto g = [&](T x) { return u.consistent_recovered_indentation(x) - recovered; };
        const T g_lo = g(x_fail);
        const T g_hi = g(T(1));
        if (!(g_lo > T(0)) || !(g_hi < T(0))) return g_lo > T(0) ? T(1) : x_fail;
        std::uintmax_t iterations = 100;
        const auto tolerance = boost::math::tools::eps_tolerance<T>(std::numeric_limits<T>::digits - 3);
        const auto [lo, hi] = boost::math::tools::toms748_solve(g, x_fail, T(1), g_lo, g_hi, tolerance, iterations);
        return lo + (hi - lo) / T(2);
    }

    static ElasticUnloading<T> unchecked_unloading(T p0, T a0, T e, T w) noexcept {
        return ElasticUnloading<T>(typename ElasticUnloading<T>::unchecked_tag{}, p0, a0, e, w);
    }

    PlasticSimilarity<T> loading_;
};

}  // namespace powdem

// The lane kernel, with the law it vectorises (lane_kernel.hpp: visible wherever the model is named).
#include "powdem/contact/lanes/elastic_plastic_adhesive_lanes.hpp"
