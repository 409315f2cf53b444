#pragma once
/// @file
/// Eq. 14 (Coulomb friction with a sticking spring) for one contact, in the three branch-free
/// stages between its two square roots. CoulombFriction::evaluate runs them for one contact with
/// std::sqrt between the stages; its lane kernel (lanes/coulomb_friction_lanes.hpp) runs each stage
/// over all lanes, with one SIMD square root pass between them. One arithmetic, so both give the
/// same bits. The spring s and the vectors are passed as components: the lane kernel hands in
/// elements of its columns, and the compiler vectorises the stage loops.

#include <limits>

#include "powdem/contact/detail/branchless.hpp"
#include "powdem/core/types.hpp"

namespace powdem::detail::coulomb {

/// Stage 1: rotate the spring s into the plane of the unit normal n (remove its normal part) and
/// return the square of the factor that restores its length, sqrt(|s|^2 / |s_projected|^2) (1
/// where no restoring is needed). For d^2 <= eps/2 |s|^2, d = n.s, the factor 1 / sqrt(1 - d^2 /
/// |s|^2) rounds to 1: it is 1 there, as it is for a spring that vanishes in the projection. A
/// slowly turning contact (any quasi-static run) is always there.
template <Real T>
[[nodiscard]] inline T rotate_into_plane(T& sx, T& sy, T& sz, T nx, T ny, T nz) noexcept {
    constexpr T round_off = T(0.5) * std::numeric_limits<T>::epsilon();
    const T length2 = sx * sx + sy * sy + sz * sz;
    const T out_of_plane = nx * sx + ny * sy + nz * sz;
    sx -= out_of_plane * nx;
    sy -= out_of_plane * ny;
    sz -= out_of_plane * nz;
    const T projected2 = sx * sx + sy * sy + sz * sz;
    const bool restore = (out_of_plane * out_of_plane > round_off * length2) & (projected2 > T(0));
    const T restored2 = length2 / projected2;  // NaN for 0/0: not selected
    return select_bits(restore, restored2, T(1));
}

/// The sticking stiffness k_t = ratio 2 E_pq a.
template <Real T>
[[nodiscard]] inline T sticking_stiffness(T stiffness_ratio, T effective_modulus, T contact_radius) noexcept {
    return stiffness_ratio * T(2) * effective_modulus * contact_radius;
}

/// The Coulomb bound mu |N| (absolute_load) or mu max(N, 0) (free sliding in tension).
template <Real T>
[[nodiscard]] inline T sliding_limit(T friction_coefficient, bool absolute_load, T normal_force) noexcept {
    const T magnitude = select_bits(normal_force < T(0), -normal_force, normal_force);
    const T compressive = select_bits(normal_force > T(0), normal_force, T(0));
    return friction_coefficient * select_bits(absolute_load, magnitude, compressive);
}

/// Stage 2: restore the spring's length (factor = sqrt of stage 1's value), add the tangential part
/// of the displacement increment dxi, and set the trial force f = -k_t s. Returns |f|^2.
template <Real T>
[[nodiscard]] inline T load_spring(T& sx, T& sy, T& sz, T factor, T nx, T ny, T nz, T dx, T dy, T dz, T k_t, T& fx,
                                   T& fy, T& fz) noexcept {
    sx *= factor;
    sy *= factor;
    sz *= factor;
    const T along = nx * dx + ny * dy + nz * dz;
    sx += dx - along * nx;
    sy += dy - along * ny;
    sz += dz - along * nz;
    fx = -k_t * sx;
    fy = -k_t * sy;
    fz = -k_t * sz;
    return fx * fx + fy * fy + fz * fz;
}

/// Stage 3 (Eq. 14): where |f|^2 > limit^2 the contact slides: f is scaled to the bound (root =
/// sqrt(|f|^2)) and the spring shortened to match, s = -f / k_t. A contact that is not held (out of
/// touch, or a = 0) gets no force and its spring is reset.
template <Real T>
inline void slide(T& sx, T& sy, T& sz, T& fx, T& fy, T& fz, T magnitude2, T root, T limit, T k_t, bool held) noexcept {
    const bool sliding = magnitude2 > limit * limit;
    const T shrink = limit / root;
    const T scale = select_bits(sliding, shrink, T(1));
    fx *= scale;
    fy *= scale;
    fz *= scale;
    const T slid_x = -fx / k_t, slid_y = -fy / k_t, slid_z = -fz / k_t;
    sx = select_bits(held, select_bits(sliding, slid_x, sx), T(0));
    sy = select_bits(held, select_bits(sliding, slid_y, sy), T(0));
    sz = select_bits(held, select_bits(sliding, slid_z, sz), T(0));
    fx = select_bits(held, fx, T(0));
    fy = select_bits(held, fy, T(0));
    fz = select_bits(held, fz, T(0));
}

}  // namespace powdem::detail::coulomb
