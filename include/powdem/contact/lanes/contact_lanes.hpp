#pragma once
// Contacts side by side: the structure-of-arrays form in which the engine hands a block of pairs
// to a law that evaluates them all at once, in plain loops over lanes that the compiler turns into
// SIMD instructions. A law evaluated one contact at a time is bound by its latency chain (square
// root, division, the Coulomb check's branches); lanes run at the units' throughput instead
// (docs/performance.md).
//
// Hertz and CoulombFriction have lane kernels (evaluate_lanes); ContactModel::has_lane_kernel says
// whether a model can be evaluated in lanes: its tangential law has a kernel (or there is none), a
// normal law without one being evaluated lane by lane. The engine falls back to evaluate() per
// contact otherwise, and on builds without SIMD selects (lanes_vectorise). Lanes give evaluate()'s
// results to rounding: tests/contact/test_contact_lanes.cpp, tests/simulation/test_lanes_engine.cpp.

#include <array>
#include <bit>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <type_traits>
#if defined(__SSE2__) || defined(__AVX__)
#include <immintrin.h>
#endif

#include "powdem/contact/normal_response.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

template <Real T>
struct ContactLanes {
    static constexpr int width = 64;  // contacts per call: 20 columns of 64 stay in the L1 cache
    using Column = std::array<T, width>;

    int size = 0;  // lanes holding contacts; the caller sets the others to a separated pair (overlap < 0)

    // In, per contact, as ContactKinematics and PairProperties hold them.
    Column overlap;                                  // h
    Column normal_x, normal_y, normal_z;             // unit, first to second
    Column increment_x, increment_y, increment_z;    // tangential displacement increment of the first
    Column effective_radius, effective_modulus;      // r_pq, E_pq (Eq. 1-2)

    // Out, per contact, as NormalResponse and the tangential force hold them.
    Column normal_force;                             // N, compressive positive
    Column contact_radius;                           // a
    Column touching;                                 // 1 where in contact, else 0
    Column tangential_x, tangential_y, tangential_z; // on the first particle
};

// Square roots of all lanes, in place, correctly rounded as std::sqrt: the SIMD instruction of
// the vectors the build targets. (A loop of std::sqrt is not vectorised by g++ without
// -fno-math-errno, and Eigen's array sqrt uses an approximation under EIGEN_FAST_MATH for AVX-512.)
template <Real T>
void sqrt_lanes(typename ContactLanes<T>::Column& column) noexcept {
    T* x = column.data();
    constexpr int w = ContactLanes<T>::width;
#if defined(__AVX__)  // also under AVX-512: the 256-bit form avoids a GCC 12 -Wuninitialized false positive in avx512fintrin.h
    if constexpr (std::same_as<T, double>) {
        for (int k = 0; k < w; k += 4) _mm256_storeu_pd(x + k, _mm256_sqrt_pd(_mm256_loadu_pd(x + k)));
        return;
    } else if constexpr (std::same_as<T, float>) {
        for (int k = 0; k < w; k += 8) _mm256_storeu_ps(x + k, _mm256_sqrt_ps(_mm256_loadu_ps(x + k)));
        return;
    }
#elif defined(__SSE2__)
    if constexpr (std::same_as<T, double>) {
        for (int k = 0; k < w; k += 2) _mm_storeu_pd(x + k, _mm_sqrt_pd(_mm_loadu_pd(x + k)));
        return;
    } else if constexpr (std::same_as<T, float>) {
        for (int k = 0; k < w; k += 4) _mm_storeu_ps(x + k, _mm_sqrt_ps(_mm_loadu_ps(x + k)));
        return;
    }
#endif
    for (int k = 0; k < w; ++k) x[k] = std::sqrt(x[k]);
}

// m ? a : b through the bits: a select the compiler vectorises without masked instructions or
// -fno-trapping-math (g++ keeps `m ? a : b` on doubles a branch unless both are given). Both values
// are computed, so neither may have side effects; a NaN in the value not picked is harmless.
template <Real T>
[[nodiscard]] inline T lane_select(bool m, T a, T b) noexcept {
    using Bits = std::conditional_t<sizeof(T) == 8, std::uint64_t, std::uint32_t>;
    const Bits mask = Bits(0) - static_cast<Bits>(m);
    return std::bit_cast<T>(static_cast<Bits>((std::bit_cast<Bits>(a) & mask) | (std::bit_cast<Bits>(b) & ~mask)));
}

// Reductions over the lanes in eight interleaved partial sums (or maxima), combined in a fixed
// tree: one SIMD register of accumulators, not one chain of dependent additions, and the same
// order on every build and thread count.
template <Real T>
[[nodiscard]] inline T lane_dot(const typename ContactLanes<T>::Column& a, const typename ContactLanes<T>::Column& b) noexcept {
    T s[8] = {};
    for (int k = 0; k < ContactLanes<T>::width; k += 8)
        for (int u = 0; u < 8; ++u) s[u] += a[k + u] * b[k + u];
    return ((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7]));
}

// The largest lane (NaN lanes are passed over).
template <Real T>
[[nodiscard]] inline T lane_max(const typename ContactLanes<T>::Column& a) noexcept {
    T m[8];
    for (int u = 0; u < 8; ++u) m[u] = a[u];
    for (int k = 8; k < ContactLanes<T>::width; k += 8)
        for (int u = 0; u < 8; ++u) m[u] = lane_select(a[k + u] > m[u], a[k + u], m[u]);
    for (int u = 1; u < 8; ++u) m[0] = lane_select(m[u] > m[0], m[u], m[0]);
    return m[0];
}

// Whether the target vectorises lane_select (64-bit lane masks need SSE4.2 on x86; AArch64 NEON
// and others have them). Where it does not, lanes would be scalar loops with more passes over
// memory than evaluate(): has_lane_kernel is false then.
#if defined(__SSE4_2__) || defined(__AVX__) || defined(__ARM_NEON) || defined(__ALTIVEC__) || !(defined(__x86_64__) || defined(__i386__))
inline constexpr bool lanes_vectorise = true;
#else
inline constexpr bool lanes_vectorise = false;
#endif

// Lanes exist for float and double (the SIMD types; long double laws evaluate contact by contact).
template <class T>
concept LaneScalar = std::same_as<T, float> || std::same_as<T, double>;

// A normal law without memory that can fill normal_force, contact_radius and touching of all lanes.
template <class L>
concept LaneNormalLaw = LaneScalar<typename L::scalar_type> && std::is_empty_v<typename L::history_type> &&
                        requires(const L& law, ContactLanes<typename L::scalar_type>& lanes) {
                            law.evaluate_lanes(lanes);
                        };

// A tangential law that can fill the tangential columns from the normal ones; history(k) gives
// lane k's history (valid for k < size).
namespace detail {
template <class H>
struct LaneHistoryOf {  // the shape of the history(k) callable, for the concept below
    H& operator()(int) const noexcept;
};
}  // namespace detail

template <class L>
concept LaneTangentialLaw = LaneScalar<typename L::scalar_type> &&
    requires(const L& law, ContactLanes<typename L::scalar_type>& lanes, detail::LaneHistoryOf<typename L::history_type> h) {
        law.evaluate_lanes(lanes, h);
    };

}  // namespace powdem
