#pragma once
/// @file
/// Damping policies applied to the net force of a particle before the velocity update, and the
/// Damping concept that states what an integrator asks of one (docs/concepts/damping.md).

#include <cmath>
#include <concepts>

#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// What the integrators (half_kick, kick_drift_deform, Simulation) ask of a damping policy D over
/// scalar T: a copyable value d with `d(force, velocity, mass)` returning the damped force as a
/// Vector3<T>, noexcept (it runs inside the particle loops, which may be parallel and must not
/// throw) and callable on a const policy (one policy is shared by every particle and thread).
/// `velocity` is the fluctuating velocity (about the affine field of the cell) and `mass` the
/// scaled mass, or the moment of inertia when the policy damps a rotation (torque, angular velocity).
template <class D, class T>
concept Damping = Real<T> && std::copy_constructible<D> &&
                  requires(const D& damping, const Vector3<T>& force, const Vector3<T>& velocity, T mass) {
                      { damping(force, velocity, mass) } noexcept -> std::convertible_to<Vector3<T>>;
                  };

/// No damping: the undamped dynamics (energy-conserving tests).
template <Real T>
struct NoDamping {
    /// The force unchanged.
    [[nodiscard]] Vector3<T> operator()(const Vector3<T>& force, const Vector3<T>&, T) const noexcept { return force; }
};

/// Cundall's local non-viscous damping: each force component is reduced by alpha |F_i| against
/// the velocity component, F_i - alpha |F_i| sign(v_i). It removes a fixed fraction of the
/// oscillation energy per cycle, independent of frequency (so of mass scaling), and vanishes in
/// static equilibrium (F = 0), which leaves the quasi-static answer unbiased.
template <Real T>
class LocalDamping {
public:
    /// alpha in [0, 1); throws invalid_parameter naming `local_damping` otherwise.
    explicit LocalDamping(T coefficient)
        : alpha_(require_in_range("local_damping", coefficient, T(0), Bound::closed, T(1), Bound::open)) {}
    /// The coefficient alpha.
    [[nodiscard]] T coefficient() const noexcept { return alpha_; }
    /// visit("coefficient", alpha) (core/parameter_fingerprint.hpp).
    template <class Visitor>
    void visit_parameters(Visitor&& visit) const {
        visit("coefficient", alpha_);
    }
    /// F_i - alpha |F_i| sign(v_i), component by component.
    [[nodiscard]] Vector3<T> operator()(const Vector3<T>& force, const Vector3<T>& velocity, T) const noexcept {
        Vector3<T> out;
        for (int k = 0; k < 3; ++k) {
            // sgn(v) without a branch: the sign of a fluctuating velocity is a coin toss per step,
            // and a mispredicted branch costs more than the rest of the kick.
            const T sign = T(static_cast<int>(velocity[k] > T(0)) - static_cast<int>(velocity[k] < T(0)));
            out[k] = force[k] - alpha_ * std::abs(force[k]) * sign;
        }
        return out;
    }

private:
    T alpha_;
};

/// Viscous damping proportional to the velocity relative to the affine background flow (the
/// caller passes that fluctuating velocity): F - 2 zeta omega m v with omega a reference
/// frequency, expressed as F - m v / tau with the relaxation time tau.
template <Real T>
class ViscousDamping {
public:
    /// tau > 0; throws invalid_parameter naming `relaxation_time` otherwise.
    explicit ViscousDamping(T relaxation_time) : tau_(require_positive("relaxation_time", relaxation_time)) {}
    /// The relaxation time tau (s).
    [[nodiscard]] T relaxation_time() const noexcept { return tau_; }
    /// visit("relaxation_time", tau) (core/parameter_fingerprint.hpp).
    template <class Visitor>
    void visit_parameters(Visitor&& visit) const {
        visit("relaxation_time", tau_);
    }
    /// F - m v / tau.
    [[nodiscard]] Vector3<T> operator()(const Vector3<T>& force, const Vector3<T>& velocity, T mass) const noexcept {
        return force - mass / tau_ * velocity;
    }

private:
    T tau_;
};

static_assert(Damping<NoDamping<double>, double> && Damping<LocalDamping<double>, double> &&
              Damping<ViscousDamping<float>, float>);

}  // namespace powdem
