#pragma once
// The crown profile u(r, a) of a receded contact (Eq. 7-8): the combined surface displacement of
// both bodies under uniform p0 over radius a0 minus the flat punches between a and a0.

#include <cmath>
#include <numbers>

#include <boost/math/special_functions/ellint_1.hpp>
#include <boost/math/special_functions/ellint_2.hpp>

#include "powdem/contact/mesarovic_johnson.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// u(r, a) for r >= 0 and 0 <= a <= a0; valid for r > a0 too (docs/theory.md section 3).
///   r <= a:  (4 p0 a0 / (pi E)) [ E(r/a0) - (pi/2) sqrt(1 - x^2) ]                    (Eq. 7)
///   r >  a:  (4 p0 a0 / (pi E)) [ E(asin(a/r), r/a0) - asin(a/r) sqrt(1 - x^2) ]      (Eq. 8)
/// Every difference of nearby numbers is formed from exact differences of radii: sqrt(1 - x^2)
/// as sqrt((a0-a)(a0+a))/a0, asin(a/r) as atan2(a, sqrt((r-a)(r+a))), so the profile keeps its
/// precision near r = a and a = a0. For r > a0 the modulus r/a0 exceeds 1 while k sin(phi) = x <= 1;
/// the reciprocal-modulus transformation E(phi,k) = k E(beta,1/k) - (k - 1/k) F(beta,1/k) with
/// sin(beta) = k sin(phi) = x brings it back into Boost.Math's domain.
/// For small a/a0 the profile inside the contact is a difference of terms of order 1 giving a
/// result of order x^2: its relative accuracy falls like 1/x^2 while the absolute accuracy stays
/// at a few ulps of p0 a0 / E (an intrinsic conditioning of Eq. 7-8, not of the evaluation).
template <Real T>
[[nodiscard]] T crown_profile(const ElasticUnloading<T>& contact, T r, T a) {
    using boost::math::ellint_1;
    using boost::math::ellint_2;
    constexpr T pi = std::numbers::pi_v<T>;
    const T a0 = contact.plastic_contact_radius();
    const T scale = T(4) * contact.contact_pressure() * a0 / (pi * contact.effective_modulus());
    const T root_one_minus_x2 = std::sqrt((a0 - a) * (a0 + a)) / a0;
    if (r <= a) return scale * (ellint_2(r / a0) - pi / T(2) * root_one_minus_x2);  // Eq. 7
    const T phi = std::atan2(a, std::sqrt((r - a) * (r + a)));
    T incomplete;  ///< E(phi, r/a0)
    if (r <= a0) {
        incomplete = ellint_2(r / a0, phi);
    } else {
        const T k = r / a0;
        const T beta = std::atan2(a, std::sqrt((a0 - a) * (a0 + a)));
        const T k_minus_inverse = (r - a0) * (r + a0) / (r * a0);
        incomplete = k * ellint_2(a0 / r, beta) - k_minus_inverse * ellint_1(a0 / r, beta);
    }
    return scale * (incomplete - phi * root_one_minus_x2);  // Eq. 8
}

}  // namespace powdem
