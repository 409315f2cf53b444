#pragma once
// Velocity Verlet (kick-drift-kick) for translations: second order, symplectic for undamped
// conservative forces, one force evaluation per step. Free functions over flat arrays so any
// particle store can use them.

#include <cstddef>
#include <span>

#include "powdem/core/types.hpp"

namespace powdem {

// v += (dt/2) F / m, with the damping policy applied to F.
template <Real T, class Damping>
void half_kick(std::span<Vector3<T>> velocity, std::span<const Vector3<T>> force, std::span<const T> mass, T dt,
               const Damping& damping) noexcept {
    const T half = dt / T(2);
    for (std::size_t i = 0; i < velocity.size(); ++i) {
        velocity[i] += half / mass[i] * damping(force[i], velocity[i], mass[i]);
    }
}

// x += dt v
template <Real T>
void drift(std::span<Vector3<T>> position, std::span<const Vector3<T>> velocity, T dt) noexcept {
    for (std::size_t i = 0; i < position.size(); ++i) position[i] += dt * velocity[i];
}

// One full step: kick(dt/2), drift(dt), forces at the new positions, kick(dt/2). compute_forces
// writes the force array from the positions. The force array must hold the forces of the
// current positions on entry (evaluate once before the first step).
template <Real T, class Damping, class ForceFunction>
void velocity_verlet_step(std::span<Vector3<T>> position, std::span<Vector3<T>> velocity, std::span<Vector3<T>> force,
                          std::span<const T> mass, T dt, const Damping& damping, ForceFunction&& compute_forces) {
    half_kick<T>(velocity, force, mass, dt, damping);
    drift<T>(position, velocity, dt);
    compute_forces();
    half_kick<T>(velocity, force, mass, dt, damping);
}

}  // namespace powdem
