#pragma once
/// @file
/// acos in plain arithmetic, for the crown's arc of the adhesive unloading law: a loop over lanes
/// of it vectorises (std::acos is a call per contact), and a scalar call runs the same operations,
/// so evaluate() and the lane kernel keep the same bits (docs/theory.md section 3, "The crown's
/// arc cosine").
///
/// The reduction is the classical one: acos(a) = pi/2 - asin(a) for |a| <= 1/2, and
/// acos(a) = 2 asin(sqrt((1 - a)/2)) above, so asin is needed only on [0, 1/2]. There
/// asin(t) = t + t z P(z), z = t^2 <= 1/4, with P a polynomial interpolated at Chebyshev nodes
/// (scripts/dev/fit_arc_cosine.py regenerates the coefficients and their error). Within 1.1 ulp of
/// the exact arc cosine on [-1, 1] for float and double (tests/contact/test_arc_cosine.cpp); NaN
/// for a NaN or |s| > 1. Other types (long double) use std::acos.
///
/// The square root between the two steps is the caller's: std::sqrt in scalar code, sqrt_lanes in
/// lanes (both correctly rounded, so both give the same root).

#include <array>
#include <cmath>
#include <numbers>
#include <type_traits>

#include "powdem/core/detail/branchless.hpp"
#include "powdem/core/types.hpp"

namespace powdem::detail {

/// Whether arc_cosine is the polynomial (float, double) rather than std::acos.
template <class T>
inline constexpr bool arc_cosine_is_polynomial = std::is_same_v<T, float> || std::is_same_v<T, double>;

/// P(z) = (asin(sqrt z) - sqrt z) / z^(3/2) on [0, 1/4], constant term first.
template <class T>
inline constexpr auto arc_sine_polynomial = [] {
    if constexpr (std::is_same_v<T, double>) {
        return std::array<double, 14>{0.16666666666666666,  0.075000000000001177, 0.044642857142551895,
                                      0.03038194447553234,  0.022372157443507221, 0.017352816540325496,
                                      0.01396378001220357,  0.011566459612121669, 0.0096218429701002816,
                                      0.0093195607947674456, 0.0030448799094556773, 0.019554513336123378,
                                      -0.019241671746743041, 0.029612011264955121};
    } else {
        return std::array<float, 7>{0.166666672f, 0.074999921f, 0.0446476638f, 0.0302691385f,
                                    0.0236118175f, 0.0105744153f, 0.0309745409f};
    }
}();

/// pi/2 and pi as a rounded value and the rounding's remainder (hi + lo to twice the precision).
template <class T>
struct arc_cosine_constants {
    static constexpr T half_pi_hi = std::numbers::pi_v<T> / T(2);
    static constexpr T pi_hi = std::numbers::pi_v<T>;
    static constexpr T half_pi_lo = std::is_same_v<T, double> ? T(6.123233995736766e-17) : T(-4.371138828673793e-08);
    static constexpr T pi_lo = std::is_same_v<T, double> ? T(1.2246467991473532e-16) : T(-8.742277657347586e-08);
};

/// The first step: the argument z whose square root the second step takes, (1 - |s|)/2 for
/// |s| > 1/2, else s^2.
template <Real T>
[[nodiscard]] inline T arc_cosine_reduced(T s) noexcept {
    const T a = std::fabs(s);
    return select_bits(a > T(0.5), (T(1) - a) * T(0.5), a * a);
}

/// The second step: acos(s) given root = sqrt(arc_cosine_reduced(s)), correctly rounded.
template <Real T>
[[nodiscard]] inline T arc_cosine_from_root(T s, T root) noexcept {
    static_assert(arc_cosine_is_polynomial<T>, "arc_cosine_from_root: float or double (arc_cosine takes any type)");
    constexpr auto& p = arc_sine_polynomial<T>;
    constexpr T half_pi_hi = arc_cosine_constants<T>::half_pi_hi, half_pi_lo = arc_cosine_constants<T>::half_pi_lo;
    constexpr T pi_hi = arc_cosine_constants<T>::pi_hi, pi_lo = arc_cosine_constants<T>::pi_lo;
    const T a = std::fabs(s);
    const bool near_one = a > T(0.5);
    const T z = select_bits(near_one, (T(1) - a) * T(0.5), a * a);
    const T t = select_bits(near_one, root, a);  // asin(t) is wanted, t in [0, 1/2]
    T poly = p[p.size() - 1];
    for (int k = static_cast<int>(p.size()) - 2; k >= 0; --k) poly = poly * z + p[k];
    const T arc_sine = t + t * z * poly;
    // pi/2 and pi in two parts: the sums keep the last bits of the arcs near 1/2 and -1.
    const T arc_of_a = select_bits(near_one, T(2) * arc_sine, half_pi_hi - (arc_sine - half_pi_lo));
    return select_bits(s < T(0), pi_hi - (arc_of_a - pi_lo), arc_of_a);
}

/// acos(s): the polynomial for float and double, std::acos for other types.
template <Real T>
[[nodiscard]] inline T arc_cosine(T s) noexcept {
    if constexpr (arc_cosine_is_polynomial<T>) {
        return arc_cosine_from_root(s, std::sqrt(arc_cosine_reduced(s)));
    } else {
        return std::acos(s);
    }
}

}  // namespace powdem::detail
