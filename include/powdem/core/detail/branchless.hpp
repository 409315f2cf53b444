#pragma once
/// @file
/// A select through the bits, shared by the scalar laws and their lane kernels so that both run
/// the same operations (contact/lanes/lane_math.hpp exposes it as lane_select), and by the
/// neighbour list's vectorised skin check.

#include <bit>
#include <cstdint>
#include <type_traits>

#include "powdem/core/types.hpp"

namespace powdem::detail {

/// m ? a : b through the bits: a select the compiler vectorises without masked instructions or
/// -fno-trapping-math (g++ keeps `m ? a : b` on doubles a branch unless both are given). Both values
/// are computed, so neither may have side effects; a NaN in the value not picked is harmless.
template <Real T>
[[nodiscard]] inline T select_bits(bool m, T a, T b) noexcept {
    if constexpr (sizeof(T) != 4 && sizeof(T) != 8) {
        return m ? a : b;  // long double: no integer of its width; no SIMD lanes either
    } else {
        using Bits = std::conditional_t<sizeof(T) == 8, std::uint64_t, std::uint32_t>;
        const Bits mask = Bits(0) - static_cast<Bits>(m);
        return std::bit_cast<T>(static_cast<Bits>((std::bit_cast<Bits>(a) & mask) | (std::bit_cast<Bits>(b) & ~mask)));
    }
}

}  // namespace powdem::detail
