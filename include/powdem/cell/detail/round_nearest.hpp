#pragma once
// Nearest integer as a floating-point value, inline. std::nearbyint is a libm call on baseline
// x86-64 (no SSE4.1 round instruction) and dominated the cost of a minimum image.

#include <cmath>
#include <cstdint>
#include <limits>

#include "powdem/core/types.hpp"

namespace powdem::detail {

// Halves round away from zero, and s + 1/2 may round up for the last ulp below 1/2: either way
// the result is the other of two images at the very edge of the rounded box, never one a pair
// within a valid cutoff could have (those lie strictly inside, see periodic_cell.hpp).
template <Real T>
T round_nearest(T s) noexcept {
    constexpr T limit = T(1 << 30);  // inside, the int32 truncation is exact and defined
    if (std::abs(s) < limit) {
        // copysign, not a branch on the sign: separations have random signs, and the mispredicted
        // branch tripled the cost of a neighbour build.
        return static_cast<T>(static_cast<std::int32_t>(s + std::copysign(T(0.5), s)));
    }
    return std::nearbyint(s);  // huge or NaN: already integral, or NaN propagates
}

/// The nearest integer, ties to even, in plain arithmetic that a loop over values vectorises on
/// any x86-64 (no round instruction, no conversion to an integer): adding and subtracting
/// 1.5 2^(p-1) leaves s rounded in the default rounding mode, for |s| < 2^(p-2). Larger values,
/// infinities and NaN are returned as they are (a reduced coordinate is never that large). Needs
/// the arithmetic kept as written (no -ffast-math).
template <Real T>
T round_to_integer(T s) noexcept {
    constexpr T magic = T(1.5) * T(std::uint64_t(1) << (std::numeric_limits<T>::digits - 1));
    constexpr T integral = T(std::uint64_t(1) << (std::numeric_limits<T>::digits - 2));
    const T rounded = (s + magic) - magic;
    return std::abs(s) < integral ? rounded : s;
}

}  // namespace powdem::detail
