#pragma once
// The closed-form springback of a monosize compact (docs/theory.md section 7, Eq. 16-21).

#include <cmath>
#include <optional>

#include "powdem/contact/mesarovic_johnson.hpp"
#include "powdem/contact/plastic_similarity.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

// D_i = 0.637: random close packing, where the first plastic contacts form (section 6).
template <Real T>
inline constexpr T initial_relative_density = T(0.637);

// Eq. 16: mean indentation at relative density D0, h0 = 2R (1 - (Di/D0)^(1/3)).
template <Real T>
[[nodiscard]] T mean_indentation(T radius, T relative_density, T initial_density = initial_relative_density<T>) {
    require_positive("radius", radius);
    require_in_range("initial_density", initial_density, T(0), Bound::open, T(1), Bound::closed);
    require_in_range("relative_density", relative_density, initial_density, Bound::closed, T(1), Bound::closed);
    return T(2) * radius * (T(1) - std::cbrt(initial_density / relative_density));
}

// Eq. 17 solved for D: the relative density at which the mean overlap is h0 - h_u.
template <Real T>
[[nodiscard]] T relative_density_at_overlap(T radius, T overlap, T initial_density = initial_relative_density<T>) {
    require_positive("radius", radius);
    require_in_range("overlap", overlap, T(0), Bound::closed, T(2) * radius, Bound::open);
    require_in_range("initial_density", initial_density, T(0), Bound::open, T(1), Bound::closed);
    const T s = T(1) - overlap / (T(2) * radius);
    return initial_density / (s * s * s);
}

// The plastic contact radius at D0 (Eq. 5 with Eq. 16, r_pq = R/2): a0^2 = 2 c2 (R/2) h0.
template <Real T>
[[nodiscard]] T mean_plastic_contact_radius(T radius, T relative_density, T similarity_constant = PlasticSimilarity<T>::default_similarity_constant,
                                            T initial_density = initial_relative_density<T>) {
    require_positive("similarity_constant", similarity_constant);
    return std::sqrt(similarity_constant * radius * mean_indentation(radius, relative_density, initial_density));
}

// Eq. 18: cohesionless bulk springback e0u = 3 ln(1 + (p0 a0 / (E_pq R)) (D0/Di)^(1/3)).
template <Real T>
[[nodiscard]] T cohesionless_springback(T contact_pressure, T effective_modulus, T radius, T relative_density,
                                        T similarity_constant = PlasticSimilarity<T>::default_similarity_constant,
                                        T initial_density = initial_relative_density<T>) {
    require_positive("contact_pressure", contact_pressure);
    require_positive("effective_modulus", effective_modulus);
    const T a0 = mean_plastic_contact_radius(radius, relative_density, similarity_constant, initial_density);
    return T(3) * std::log1p(contact_pressure * a0 / (effective_modulus * radius) *
                             std::cbrt(relative_density / initial_density));
}

// Eq. 19: the small-strain form, e0u ~ (3 p0 / E) (D0/Di)^(1/3) sqrt(2 c2 (1 - (Di/D0)^(1/3))).
template <Real T>
[[nodiscard]] T cohesionless_springback_small_strain(T contact_pressure, T effective_modulus, T relative_density,
                                                     T similarity_constant = PlasticSimilarity<T>::default_similarity_constant,
                                                     T initial_density = initial_relative_density<T>) {
    require_positive("contact_pressure", contact_pressure);
    require_positive("effective_modulus", effective_modulus);
    require_in_range("relative_density", relative_density, initial_density, Bound::closed, T(1), Bound::closed);
    const T ratio = std::cbrt(relative_density / initial_density);
    return T(3) * contact_pressure / effective_modulus * ratio *
           std::sqrt(T(2) * similarity_constant * (T(1) - T(1) / ratio));
}

// Eq. 21: eu = e0u sqrt(1 - x0^2), x0 from Eq. 20 (zero_load_radius_ratio). nullopt where Eq. 20
// has no root (c > 0.540): the average contact is already tensile at the onset of unloading.
template <Real T>
[[nodiscard]] std::optional<T> adhesive_springback(T cohesionless, T adhesion_parameter) {
    require_non_negative("cohesionless_springback", cohesionless);
    const auto x0 = zero_load_radius_ratio(adhesion_parameter);
    if (!x0) return std::nullopt;
    return cohesionless * std::sqrt((T(1) - *x0) * (T(1) + *x0));
}

// c-bar for the monosize compact at D0 (Eq. 6 with the mean a0): the analytical counterpart of
// the mean of c over soft-soft contacts.
template <Real T>
[[nodiscard]] T mean_adhesion_parameter(T work_of_adhesion, T effective_modulus, T contact_pressure, T radius,
                                        T relative_density,
                                        T similarity_constant = PlasticSimilarity<T>::default_similarity_constant) {
    require_non_negative("work_of_adhesion", work_of_adhesion);
    return adhesion_parameter(work_of_adhesion, effective_modulus, contact_pressure,
                              mean_plastic_contact_radius(radius, relative_density, similarity_constant));
}

}  // namespace powdem
