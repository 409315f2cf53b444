#pragma once
/// @file
/// Arithmetic over lanes of contacts: the SIMD square root, the bitwise select, the reductions,
/// and whether the build vectorises them. The only powdem header with intrinsics: lane kernels
/// (lane_kernel.hpp) and the engine's force loop are written with these.
///
/// A law evaluated one contact at a time is bound by its latency chain (square root, division,
/// the Coulomb check's branches); lanes run at the units' throughput instead (docs/performance.md).

#include <array>
#include <cmath>
#include <concepts>
#if defined(__SSE2__) || defined(__AVX__)
#include <immintrin.h>
#endif

#include "powdem/core/detail/branchless.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// Contacts per lane block: 20 columns of 64 stay in the L1 cache.
inline constexpr int lane_width = 64;

/// One per-contact quantity of a lane block, lane k for contact k.
template <Real T>
using LaneColumn = std::array<T, lane_width>;

/// Lanes exist for float and double (the SIMD types; long double laws evaluate contact by contact).
template <class T>
concept LaneScalar = std::same_as<T, float> || std::same_as<T, double>;

/// Square roots of all lanes, in place, correctly rounded as std::sqrt: the SIMD instruction of
/// the widest vectors the build targets. (A loop of std::sqrt is not vectorised by g++ without
/// -fno-math-errno, and Eigen's array sqrt uses an approximation under EIGEN_FAST_MATH for AVX-512.)
template <Real T>
void sqrt_lanes(LaneColumn<T>& column) noexcept {
    T* x = column.data();
    constexpr int w = lane_width;
#if defined(__AVX512F__)
    // 512 bits: the square root unit takes as long for eight doubles as for four (2.1 ns per
    // instruction either way on the AMD EPYC of docs/performance.md), so this halves the time the
    // lanes spend in it. The masked form with the input as its pass-through: _mm512_sqrt_pd's
    // undefined pass-through trips a GCC 12 -Wuninitialized false positive in avx512fintrin.h.
    if constexpr (std::same_as<T, double>) {
        for (int k = 0; k < w; k += 8) {
            const __m512d v = _mm512_loadu_pd(x + k);
            _mm512_storeu_pd(x + k, _mm512_mask_sqrt_pd(v, __mmask8(0xFF), v));
        }
        return;
    } else if constexpr (std::same_as<T, float>) {
        for (int k = 0; k < w; k += 16) {
            const __m512 v = _mm512_loadu_ps(x + k);
            _mm512_storeu_ps(x + k, _mm512_mask_sqrt_ps(v, __mmask16(0xFFFF), v));
        }
        return;
    }
#elif defined(__AVX__)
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

/// m ? a : b through the bits, vectorised in lane loops (detail::select_bits, the select the
/// scalar laws share with their kernels). Both values are computed; a NaN in the one not picked
/// is harmless.
template <Real T>
[[nodiscard]] inline T lane_select(bool m, T a, T b) noexcept {
    return detail::select_bits(m, a, b);
}

/// Sum over the lanes of a[k] b[k], in eight interleaved partial sums combined in a fixed tree:
/// one SIMD register of accumulators, not one chain of dependent additions, and the same order on
/// every build and thread count.
template <Real T>
[[nodiscard]] inline T lane_dot(const LaneColumn<T>& a, const LaneColumn<T>& b) noexcept {
    T s[8] = {};
    for (int k = 0; k < lane_width; k += 8)
        for (int u = 0; u < 8; ++u) s[u] += a[k + u] * b[k + u];
    return ((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7]));
}

/// The largest lane (NaN lanes are passed over), in eight interleaved maxima as lane_dot.
template <Real T>
[[nodiscard]] inline T lane_max(const LaneColumn<T>& a) noexcept {
    T m[8];
    for (int u = 0; u < 8; ++u) m[u] = a[u];
    for (int k = 8; k < lane_width; k += 8)
        for (int u = 0; u < 8; ++u) m[u] = lane_select(a[k + u] > m[u], a[k + u], m[u]);
    for (int u = 1; u < 8; ++u) m[0] = lane_select(m[u] > m[0], m[u], m[0]);
    return m[0];
}

/// The lane indices k whose flag[k] > 0, ascending, written to out[0, count); returns count.
/// Branch-free (a kernel's branch lists: the branches of neighbouring contacts do not predict
/// each other): AVX-512's compress of eight lanes at a time where the build has it, else each lane
/// appended at the end and kept only where flagged. `out` has room for lane_width + 8 indices: the
/// eight-lane form writes past the count.
template <Real T>
[[nodiscard]] inline int lane_compress(const LaneColumn<T>& flag, std::array<int, lane_width + 8>& out) noexcept {
    int n = 0;
#if defined(__AVX512F__) && defined(__AVX512VL__)
    if constexpr (std::same_as<T, double>) {
        const __m512d zero = _mm512_setzero_pd();
        __m256i index = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        const __m256i eight = _mm256_set1_epi32(8);
        for (int k = 0; k < lane_width; k += 8) {
            const __mmask8 m = _mm512_cmp_pd_mask(_mm512_loadu_pd(flag.data() + k), zero, _CMP_GT_OQ);
            _mm256_storeu_si256(reinterpret_cast<__m256i*>(out.data() + n), _mm256_maskz_compress_epi32(m, index));
            n += __builtin_popcount(static_cast<unsigned>(m));
            index = _mm256_add_epi32(index, eight);
        }
        return n;
    }
#endif
    for (int k = 0; k < lane_width; ++k) {
        out[n] = k;
        n += static_cast<int>(flag[k] > T(0));
    }
    return n;
}

/// Whether the target vectorises lane_select (64-bit lane masks need SSE4.2 on x86; AArch64 NEON
/// and others have them). Where it does not, lanes would be scalar loops with more passes over
/// memory than evaluate(): the engine evaluates contact by contact then.
#if defined(__SSE4_2__) || defined(__AVX__) || defined(__ARM_NEON) || defined(__ALTIVEC__) || !(defined(__x86_64__) || defined(__i386__))
inline constexpr bool lanes_vectorise = true;
#else
inline constexpr bool lanes_vectorise = false;
#endif

}  // namespace powdem
