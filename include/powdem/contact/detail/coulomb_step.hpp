#pragma once
/// @file
/// Eq. 14 (Coulomb friction with a sticking spring) for one contact, each formula and each
/// decision once. CoulombFriction::evaluate composes them for one contact, taking the decisions as
/// branches (a sticking contact computes no square root or division); its lane kernel
/// (lanes/coulomb_friction_lanes.hpp) composes the same functions over all lanes, computing both
/// sides of each decision and selecting, with a SIMD square root pass where evaluate calls
/// std::sqrt. The same operations on the values either path keeps, so the same bits. The spring s
/// and the vectors are passed as components: the lane kernel hands in elements of its columns, and
/// the compiler vectorises its loops.

#include <limits>

#include "powdem/core/detail/branchless.hpp"
#include "powdem/core/types.hpp"

namespace powdem::detail::coulomb {

/// What rotating a spring into the contact plane leaves to decide: its squared length before,
/// its out-of-plane part d = n.s, and its squared length after.
template <Real T>
struct PlaneProjection {
    T length2;
    T out_of_plane;
    T projected2;
};

/// Removes the normal part of the spring s (unit normal n): the first half of rotating it into
/// the current contact plane.
template <Real T>
[[nodiscard]] inline PlaneProjection<T> project_into_plane(T& sx, T& sy, T& sz, T nx, T ny, T nz) noexcept {
    const T length2 = sx * sx + sy * sy + sz * sz;
    const T out_of_plane = nx * sx + ny * sy + nz * sz;
    sx -= out_of_plane * nx;
    sy -= out_of_plane * ny;
    sz -= out_of_plane * nz;
    return {length2, out_of_plane, sx * sx + sy * sy + sz * sz};
}

/// Whether the projected spring's length must be restored, by sqrt(restore_factor2). For d^2 <=
/// eps/2 |s|^2 the factor 1 / sqrt(1 - d^2 / |s|^2) rounds to 1 (a slowly turning contact, any
/// quasi-static run, is always there); a spring that vanishes in the projection has none.
template <Real T>
[[nodiscard]] inline bool needs_length_restore(const PlaneProjection<T>& p) noexcept {
    constexpr T round_off = T(0.5) * std::numeric_limits<T>::epsilon();
    return (p.out_of_plane * p.out_of_plane > round_off * p.length2) & (p.projected2 > T(0));
}

/// The square of the length-restoring factor, |s|^2 / |s_projected|^2 (NaN for 0/0, where
/// needs_length_restore is false).
template <Real T>
[[nodiscard]] inline T restore_factor2(const PlaneProjection<T>& p) noexcept {
    return p.length2 / p.projected2;
}

/// The sticking stiffness k_t = ratio 2 E_pq a.
template <Real T>
[[nodiscard]] inline T sticking_stiffness(T stiffness_ratio, T effective_modulus, T contact_radius) noexcept {
    return stiffness_ratio * T(2) * effective_modulus * contact_radius;
}

/// Takes a two-way choice as `m ? a : b`: for one contact (a branch or a blend). It picks the same
/// value as select_bits, which the lane kernel uses (vectorised); select_bits on one contact would
/// send the values through integer registers, on the force's critical path.
struct ConditionalSelect {
    template <Real T>
    [[nodiscard]] T operator()(bool m, T a, T b) const noexcept {
        return m ? a : b;
    }
};
/// Takes a two-way choice through the bits (select_bits), for the lane loops.
struct BitSelect {
    template <Real T>
    [[nodiscard]] T operator()(bool m, T a, T b) const noexcept {
        return select_bits(m, a, b);
    }
};

/// The Coulomb bound mu |N| (absolute_load) or mu max(N, 0) (free sliding in tension), |N| and
/// max(N, 0) taken as choices (select: ConditionalSelect or BitSelect, the same values): a zero
/// N = -0 gives mu (-0) in both paths.
template <Real T, class Select>
[[nodiscard]] inline T sliding_limit(T friction_coefficient, bool absolute_load, T normal_force, Select select) noexcept {
    const T magnitude = select(normal_force < T(0), -normal_force, normal_force);
    const T compressive = select(normal_force > T(0), normal_force, T(0));
    return friction_coefficient * select(absolute_load, magnitude, compressive);
}

/// Restores the spring's length (factor: sqrt(restore_factor2), or exactly 1), adds the tangential
/// part of the displacement increment dxi, and sets the trial force f = -k_t s. Returns |f|^2.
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

/// Whether the trial force exceeds the Coulomb bound: the contact slides (Eq. 14).
template <Real T>
[[nodiscard]] inline bool is_sliding(T magnitude2, T limit) noexcept {
    return magnitude2 > limit * limit;
}

/// Sliding (Eq. 14): the force f scaled to the bound (root = sqrt(|f|^2)), and the spring s
/// shortened to match, s = -f / k_t.
template <Real T>
inline void slide_to_limit(T& fx, T& fy, T& fz, T& sx, T& sy, T& sz, T root, T limit, T k_t) noexcept {
    const T shrink = limit / root;
    fx *= shrink;
    fy *= shrink;
    fz *= shrink;
    sx = -fx / k_t;
    sy = -fy / k_t;
    sz = -fz / k_t;
}

/// Whether the contact resists sliding at all: in touch with a contact radius a > 0. One that is
/// not gets no force and its spring is reset (zero).
template <Real T>
[[nodiscard]] inline bool is_held(bool touching, T contact_radius) noexcept {
    return touching & (contact_radius > T(0));
}

}  // namespace powdem::detail::coulomb
