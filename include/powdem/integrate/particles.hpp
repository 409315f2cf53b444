#pragma once
/// @file
/// The particle store: structure of arrays, one entry per sphere.

#include <cstddef>
#include <cstdint>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// The spheres of a run. Velocities are fluctuations about the affine field of the deforming cell:
/// the velocity of particle i in the laboratory is velocity[i] + L position[i]. Masses include
/// the mass scaling.
template <Real T>
struct Particles {
    std::vector<Vector3<T>> position;  ///< m
    std::vector<Vector3<T>> velocity;  ///< m/s, fluctuating
    std::vector<Vector3<T>> force;     ///< N, of the last force evaluation
    std::vector<T> radius;             ///< m
    std::vector<T> mass;               ///< kg, scaled
    std::vector<std::uint32_t> species;  ///< index into the species table
    /// Image counters: the lattice translations wrapping has removed, so that the unwrapped
    /// position is position[i] + H image[i] with H the current cell matrix (LAMMPS's image flags
    /// ix, iy, iz). They never enter the dynamics.
    std::vector<Eigen::Vector3i> image;
    /// Rotational state, sized only when a simulation integrates rotations (empty otherwise, so a
    /// scene without rotation stores nothing for it): rad/s.
    std::vector<Vector3<T>> angular_velocity;
    std::vector<Vector3<T>> torque;    ///< N m, with rotations only

    /// Number of spheres.
    [[nodiscard]] std::size_t size() const noexcept { return position.size(); }

    /// Reserves room for n spheres (translational arrays).
    void reserve(std::size_t n) {
        position.reserve(n);
        velocity.reserve(n);
        force.reserve(n);
        radius.reserve(n);
        mass.reserve(n);
        species.reserve(n);
        image.reserve(n);
    }

    /// Adds a sphere at rest. Radius and mass are validated here, once, not in force loops.
    void add(const Vector3<T>& x, T r, T m, std::uint32_t s) {
        if (!x.allFinite()) throw invalid_parameter("powdem: position of particle " + std::to_string(size()) + " is not finite");
        position.push_back(x);
        velocity.push_back(Vector3<T>::Zero());
        force.push_back(Vector3<T>::Zero());
        radius.push_back(require_positive("radius", r));
        mass.push_back(require_positive("mass", m));
        species.push_back(s);
        image.push_back(Eigen::Vector3i::Zero());
    }

    /// Sum of the sphere volumes (m^3).
    [[nodiscard]] T solid_volume() const noexcept {
        T v = T(0);
        for (const T r : radius) v += r * r * r;
        return T(4) / T(3) * std::numbers::pi_v<T> * v;
    }

    /// Sizes the rotational state (at rest).
    void enable_rotations() {
        angular_velocity.assign(size(), Vector3<T>::Zero());
        torque.assign(size(), Vector3<T>::Zero());
    }
    /// True when the rotational state is sized.
    [[nodiscard]] bool has_rotations() const noexcept { return !angular_velocity.empty(); }

    /// Solid sphere: I = (2/5) m r^2 (with the scaled mass).
    [[nodiscard]] T moment_of_inertia(std::size_t i) const noexcept { return T(0.4) * mass[i] * radius[i] * radius[i]; }

    /// (1/2) sum m |v|^2 of the fluctuating velocities (+ (1/2) I |w|^2 with rotations), scaled masses.
    /// The full velocity of particle i in the laboratory: its fluctuation plus the affine field
    /// L x at its (wrapped) position, for the imposed velocity gradient l.
    [[nodiscard]] Vector3<T> full_velocity(std::size_t i, const Matrix3<T>& l) const noexcept {
        return velocity[i] + l * position[i];
    }

    /// (1/2) sum m |full_velocity|^2 (+ rotations): kinetic_energy() with the affine field added.
    [[nodiscard]] T full_kinetic_energy(const Matrix3<T>& l) const noexcept {
        T e = T(0);
        for (std::size_t i = 0; i < size(); ++i) e += mass[i] * full_velocity(i, l).squaredNorm();
        for (std::size_t i = 0; i < angular_velocity.size(); ++i) {
            e += moment_of_inertia(i) * angular_velocity[i].squaredNorm();
        }
        return e / T(2);
    }

    [[nodiscard]] T kinetic_energy() const noexcept {
        T e = T(0);
        for (std::size_t i = 0; i < size(); ++i) e += mass[i] * velocity[i].squaredNorm();
        for (std::size_t i = 0; i < angular_velocity.size(); ++i) {
            e += moment_of_inertia(i) * angular_velocity[i].squaredNorm();
        }
        return e / T(2);
    }
};

}  // namespace powdem
