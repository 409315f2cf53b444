#pragma once
// Stable evaluation of f(x) = asin(x) - x sqrt(1 - x^2), the shape of the Mesarovic-Johnson
// unloading load (Eq. 11-12) and of the zero-load condition (Eq. 20).
//
// For small x the two terms agree to leading order and their difference (2/3 x^3) is lost to
// cancellation. There f is summed from its power series, obtained by integrating
// f'(x) = 2 x^2 / sqrt(1 - x^2) term by term:
//   f(x) = x^3 sum_{n>=0} 2 binom(2n, n) 4^-n x^(2n) / (2n + 3).

#include <cmath>
#include <limits>

#include "powdem/contact/detail/arc_cosine.hpp"
#include "powdem/core/types.hpp"

namespace powdem::detail {

/// Below this x the series is summed; above it the direct form loses at most about one digit
/// (at x = 1/2 the difference is 0.09 of asin(x)).
template <Real T>
inline constexpr T circular_segment_series_limit = T(0.5);

/// f(x) / x^3, finite and smooth at x = 0 (limit 2/3).
template <Real T>
T circular_segment_over_cube(T x) {
    if (x < circular_segment_series_limit<T>) {
        const T x2 = x * x;
        T central = T(1);  ///< binom(2n, n) / 4^n
        T power = T(1);    ///< x^(2n)
        T sum = T(0);
        for (int n = 0; n < 200; ++n) {
            const T term = T(2) * central * power / T(2 * n + 3);
            sum += term;
            if (term <= std::numeric_limits<T>::epsilon() * sum) break;
            central *= T(2 * n + 1) / T(2 * n + 2);
            power *= x2;
        }
        return sum;
    }
    return (std::asin(x) - x * std::sqrt((T(1) - x) * (T(1) + x))) / (x * x * x);
}

/// f(x) = asin(x) - x sqrt(1 - x^2) for 0 <= x <= 1.
template <Real T>
T circular_segment(T x) {
    if (x < circular_segment_series_limit<T>) return x * x * x * circular_segment_over_cube(x);
    return std::asin(x) - x * std::sqrt((T(1) - x) * (T(1) + x));
}

/// The same f(x) when s = sqrt(1 - x^2) is known more precisely than x (near x = 1, where
/// x = sqrt(1 - s^2) rounds away the small s): asin(x) = acos(s) and x sqrt(1 - x^2) = x s. The
/// arc is arc_cosine (arc_cosine.hpp), which the lane kernel of the unloading law also runs.
template <Real T>
T circular_segment(T x, T s) {
    if (x < circular_segment_series_limit<T>) return x * x * x * circular_segment_over_cube(x);
    return arc_cosine(s) - x * s;
}

}  // namespace powdem::detail
