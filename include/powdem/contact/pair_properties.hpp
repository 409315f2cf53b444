#pragma once
// The properties of one contact between particles p and q (Eq. 1-3).

#include <algorithm>
#include <limits>

#include "powdem/contact/material.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// What every contact law reads about a pair. Built (and validated) by make_pair_properties or a
/// SpeciesTable, never in a force loop.
template <Real T>
struct PairProperties {
    T effective_radius{};   ///< r_pq, Eq. 1
    T effective_modulus{};  ///< E_pq, Eq. 2
    T yield_stress = std::numeric_limits<T>::infinity();  ///< Sigma_pq, Eq. 3; +inf: hard-hard
    T work_of_adhesion{};   ///< w of the pair, J/m^2
    /// mu of the pair, overriding the tangential law's own (SpeciesTable::set_friction); NaN (the
    /// default): the law's. A per-pair value, as w is, for mixtures whose pairs slide differently.
    T friction_coefficient = std::numeric_limits<T>::quiet_NaN();
    /// k_t / (2 E_pq a) of the pair, overriding the tangential law's own; NaN (the default): the law's.
    T tangential_stiffness_ratio = std::numeric_limits<T>::quiet_NaN();

    /// p0 = 3 Sigma_pq, the uniform pressure under a perfectly plastic contact.
    [[nodiscard]] T contact_pressure() const noexcept { return T(3) * yield_stress; }
    /// True for a hard-hard pair (Sigma_pq = +inf): it never yields or adheres.
    [[nodiscard]] bool is_elastic() const noexcept { return yield_stress == std::numeric_limits<T>::infinity(); }
};

/// `own` where a per-pair value is not set (NaN, the PairProperties default), else the pair's.
template <Real T>
[[nodiscard]] constexpr T pair_value_or(T pair_value, T own) noexcept {
    return pair_value != pair_value ? own : pair_value;  // NaN: not set
}

/// Eq. 1
template <Real T>
T effective_radius(T radius_p, T radius_q) noexcept {
    return radius_p * radius_q / (radius_p + radius_q);
}

/// Eq. 2
template <Real T>
T effective_modulus(const Material<T>& p, const Material<T>& q) noexcept {
    return T(1) / ((T(1) - p.poisson_ratio * p.poisson_ratio) / p.youngs_modulus +
                   (T(1) - q.poisson_ratio * q.poisson_ratio) / q.youngs_modulus);
}

/// Eq. 1-3 for the pair (p, q) with the given pair work of adhesion. A hard-hard pair never
/// adheres (docs/theory.md section 1), whatever w is passed.
template <Real T>
PairProperties<T> make_pair_properties(const Material<T>& p, T radius_p, const Material<T>& q, T radius_q,
                                       T work_of_adhesion) {
    validate(p);
    validate(q);
    require_positive("radius_p", radius_p);
    require_positive("radius_q", radius_q);
    require_non_negative("work_of_adhesion", work_of_adhesion);
    PairProperties<T> pair;
    pair.effective_radius = effective_radius(radius_p, radius_q);
    pair.effective_modulus = effective_modulus(p, q);
    pair.yield_stress = std::min(p.yield_stress, q.yield_stress);  // Eq. 3
    pair.work_of_adhesion = pair.is_elastic() ? T(0) : work_of_adhesion;
    return pair;
}

/// Same species on both sides: w is the material's own.
template <Real T>
PairProperties<T> make_pair_properties(const Material<T>& m, T radius_p, T radius_q) {
    return make_pair_properties(m, radius_p, m, radius_q, m.work_of_adhesion);
}

}  // namespace powdem
