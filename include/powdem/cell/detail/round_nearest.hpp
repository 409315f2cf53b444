#pragma once
// Nearest integer as a floating-point value, inline. std::nearbyint is a libm call on baseline
// x86-64 (no SSE4.1 round instruction) and dominated the cost of a minimum image.

#include <cmath>
#include <cstdint>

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

}  // namespace powdem::detail
