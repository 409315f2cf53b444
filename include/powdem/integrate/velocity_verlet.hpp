#pragma once
/// @file
/// Velocity Verlet (kick-drift-kick) for translations: second order, symplectic for undamped
/// conservative forces, one force evaluation per step. Free functions over flat arrays so any
/// particle store can use them; the engine (simulation/) calls the same operations, the first
/// half of its step fused into one pass (kick_drift_deform).

#include <cstddef>
#include <span>

#include "powdem/core/types.hpp"
#include "powdem/integrate/damping.hpp"

namespace powdem {

/// One particle's half kick: v += (h / m) D(F, v, m) with h = dt / 2 given. The operation every
/// kick below is made of; with a moment of inertia for m and a torque for F it kicks a rotation.
template <Real T, Damping<T> D>
inline void damped_half_kick(Vector3<T>& velocity, const Vector3<T>& force, T mass, T half_dt,
                             const D& damping) noexcept {
    velocity += half_dt / mass * damping(force, velocity, mass);
}

/// v += (dt/2) F / m for every particle, with the damping policy applied to F.
template <Real T, Damping<T> D>
void half_kick(std::span<Vector3<T>> velocity, std::span<const Vector3<T>> force, std::span<const T> mass, T dt,
               const D& damping) noexcept {
    const T half = dt / T(2);
    for (std::size_t i = 0; i < velocity.size(); ++i) damped_half_kick(velocity[i], force[i], mass[i], half, damping);
}

/// x += dt v for every particle.
template <Real T>
void drift(std::span<Vector3<T>> position, std::span<const Vector3<T>> velocity, T dt) noexcept {
    for (std::size_t i = 0; i < position.size(); ++i) position[i] += dt * velocity[i];
}

/// The first half of a step in a deforming cell, in one pass over the particles: the half kick
/// (dt/2, damped), the drift (dt) and the affine motion x += E x by the cell's displacement
/// gradient increment E (cell/affine_deformation.hpp). Each particle gets exactly the operations
/// of half_kick, drift and apply_affine_motion in turn, so the result is theirs to the bit; one
/// pass reads and writes each particle once instead of three times.
template <Real T, Damping<T> D>
void kick_drift_deform(std::span<Vector3<T>> position, std::span<Vector3<T>> velocity,
                       std::span<const Vector3<T>> force, std::span<const T> mass, T dt, const Matrix3<T>& increment,
                       const D& damping) noexcept {
    const T half = dt / T(2);
    for (std::size_t i = 0; i < position.size(); ++i) {
        damped_half_kick(velocity[i], force[i], mass[i], half, damping);
        position[i] += dt * velocity[i];
        position[i] += increment * position[i];
    }
}

/// One full step: kick(dt/2), drift(dt), forces at the new positions, kick(dt/2). compute_forces
/// writes the force array from the positions. The force array must hold the forces of the
/// current positions on entry (evaluate once before the first step).
template <Real T, Damping<T> D, class ForceFunction>
void velocity_verlet_step(std::span<Vector3<T>> position, std::span<Vector3<T>> velocity, std::span<Vector3<T>> force,
                          std::span<const T> mass, T dt, const D& damping, ForceFunction&& compute_forces) {
    half_kick<T>(velocity, force, mass, dt, damping);
    drift<T>(position, velocity, dt);
    compute_forces();
    half_kick<T>(velocity, force, mass, dt, damping);
}

}  // namespace powdem
