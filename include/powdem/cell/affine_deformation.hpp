#pragma once
// Homogeneous deformation of the periodic cell by an imposed velocity gradient L (docs/theory.md
// section 6: the loading paths strain the cell; diagonal L for isostatic and closed-die paths,
// off-diagonal for simple shear), and the affine motion of particles that goes with it.
//
// Choice of update. Over a step dt with L held constant the exact deformation increment is
// F = exp(L dt), and the cell and the particles follow the same map:
//     H <- F H,   x <- F x        (so fractional coordinates s = H^-1 x are unchanged).
// DeformationScheme::exponential (the default) uses that F: det F = exp(tr(L) dt) > 0 for any L,
// so the volume obeys d ln V / dt = tr L exactly, a cell is never inverted by a large step, and a
// diagonal L gives each edge exactly exp(L_kk dt). For simple shear L^2 = 0 and exp(L dt) equals
// I + L dt, so the two schemes coincide. DeformationScheme::forward_euler uses F = I + L dt, the
// textbook first-order choice, kept for comparison with codes that use it; its volume rate is
// tr L + O(dt). Both are applied as H + E H with E = F - I, so an increment far below machine
// epsilon relative to 1 is not lost (it still is relative to H itself: a float cell cannot resolve
// a strain increment below ~6e-8 per step; drive slow loadings in double).
//
// Velocities. The affine velocity field is v_affine(x) = L x. A particle image shifted by the
// lattice vector H n moves with the extra velocity L H n, so with total (laboratory) velocities
// the relative velocity of a contact across the boundary is v_j - v_i + L H n
// (image_velocity(L, H n)); with velocities measured relative to the affine field it is
// v'_j - v'_i + L (x_j + H n - x_i).

#include <cstddef>
#include <span>
#include <type_traits>

#include "powdem/cell/detail/matrix_exponential.hpp"
#include "powdem/cell/periodic_cell.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

enum class DeformationScheme { exponential, forward_euler };

// E = F - I for a constant velocity gradient over dt (see the header comment for the schemes).
template <Real T>
Matrix3<T> displacement_gradient_increment(
    const Matrix3<T>& velocity_gradient, std::type_identity_t<T> dt,
    DeformationScheme scheme = DeformationScheme::exponential) noexcept {
    const Matrix3<T> l_dt = velocity_gradient * dt;
    if (scheme == DeformationScheme::forward_euler) return l_dt;
    return detail::expm1(l_dt);
}

// F = I + E.
template <Real T>
Matrix3<T> deformation_increment(const Matrix3<T>& velocity_gradient, std::type_identity_t<T> dt,
                                 DeformationScheme scheme = DeformationScheme::exponential) noexcept {
    return Matrix3<T>::Identity() + displacement_gradient_increment(velocity_gradient, dt, scheme);
}

// x <- x + E x for every position: the affine part of the particle motion, consistent with
// PeriodicCell::apply_displacement_gradient(E).
template <Real T>
void apply_affine_motion(const Matrix3<T>& increment,
                         std::type_identity_t<std::span<Vector3<T>>> positions) noexcept {
    for (Vector3<T>& x : positions) x += increment * x;
}

// Deforms the cell and moves the particles affinely by the same increment. On failure neither is
// changed and the status says why.
template <Real T>
CellStatus deform(PeriodicCell<T>& cell, std::type_identity_t<std::span<Vector3<T>>> positions,
                  const std::type_identity_t<Matrix3<T>>& velocity_gradient, std::type_identity_t<T> dt,
                  DeformationScheme scheme = DeformationScheme::exponential) noexcept {
    const Matrix3<T> increment = displacement_gradient_increment(velocity_gradient, dt, scheme);
    const CellStatus status = cell.apply_displacement_gradient(increment);
    if (status == CellStatus::ok) apply_affine_motion(increment, positions);
    return status;
}

// The affine velocity field L x.
template <Real T>
Vector3<T> affine_velocity(const Matrix3<T>& velocity_gradient, const Vector3<T>& x) noexcept {
    return velocity_gradient * x;
}

// Extra velocity of a periodic image shifted by lattice_shift = H n (PeriodicCell::lattice_vector).
template <Real T>
Vector3<T> image_velocity(const Matrix3<T>& velocity_gradient, const Vector3<T>& lattice_shift) noexcept {
    return velocity_gradient * lattice_shift;
}

}  // namespace powdem
