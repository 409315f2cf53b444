#pragma once
// A user's own normal law, written from docs/concepts/normal_law.md and contact_history.md alone
// (nothing of powdem's laws): a linear spring with a plastic set (Walton and Braun's linear
// loading-unloading model). It loads with stiffness k1 along N = k1 h, remembering the deepest
// overlap h_max; below h_max it unloads along the stiffer line N = k2 (h - h_set), h_set = h_max (1
// - k1 / k2), which meets the loading line at h_max. The contact is open (no force) for h <= h_set:
// the plastic set is kept. A hard-hard pair (PairProperties::is_elastic) does not yield: it
// unloads along k1 (h_set = 0). The contact radius is the geometric sqrt(r_pq h) while touching.
//
// Used by tests/contact/test_user_law.cpp (the concepts), tests/contact/test_contact_lanes.cpp (a
// lane kernel specialised outside the library) and tests/simulation/test_user_law_in_engine.cpp.

#include <cmath>

#include "powdem/contact/normal_response.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/core/types.hpp"

namespace user_law {

template <powdem::Real T>
struct PlasticSetSpring {
    using scalar_type = T;

    // The memory of one contact: the deepest overlap reached. Plain, trivially copyable data; 0 for
    // a pair that never touched; nothing oriented (a scalar), so re-numbering changes nothing.
    struct history_type {
        T max_overlap{};
        static constexpr bool swap_symmetric = true;
        [[nodiscard]] bool active() const noexcept { return max_overlap > T(0); }
    };

    T loading_stiffness;    // k1, N/m
    T unloading_stiffness;  // k2 >= k1, N/m

    // The unloading stiffness of this pair: k2, or k1 for a pair that cannot yield.
    [[nodiscard]] T unloading_for(bool elastic_pair) const noexcept { return elastic_pair ? loading_stiffness : unloading_stiffness; }

    // One contact's force from its overlap, deepest overlap so far (updated) and unloading
    // stiffness; the lane kernel in test_contact_lanes.cpp calls it for each lane, so that the
    // two agree to the bit. Returns N (<= 0: open).
    [[nodiscard]] T force(T h, T& max_overlap, T k_unload) const noexcept {
        const T deepest = h > max_overlap ? h : max_overlap;
        const T set = deepest * (T(1) - loading_stiffness / k_unload);
        max_overlap = deepest;
        return h >= deepest ? loading_stiffness * h : k_unload * (h - set);
    }

    [[nodiscard]] powdem::NormalResponse<T> evaluate(T h, const powdem::PairProperties<T>& pair,
                                                     history_type& history) const noexcept {
        const T n = force(h, history.max_overlap, unloading_for(pair.is_elastic()));
        if (!(n > T(0))) return {T(0), T(0), powdem::NormalState::separated};
        return {n, std::sqrt(pair.effective_radius * h), powdem::NormalState::elastic};
    }

    // |dN/dh| <= k2 on either branch.
    [[nodiscard]] T stiffness(T, const powdem::PairProperties<T>&, const history_type&) const noexcept {
        return unloading_stiffness > loading_stiffness ? unloading_stiffness : loading_stiffness;
    }

    // Acts only while the surfaces overlap.
    [[nodiscard]] T interaction_range(const powdem::PairProperties<T>&) const noexcept { return T(0); }
};

}  // namespace user_law
