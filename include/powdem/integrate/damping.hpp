#pragma once
// Damping policies applied to the net force of a particle before the velocity update.
// Each is a value type with operator()(force, velocity, mass) -> damped force.

#include <cmath>

#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

// No damping: the undamped dynamics (energy-conserving tests).
template <Real T>
struct NoDamping {
    [[nodiscard]] Vector3<T> operator()(const Vector3<T>& force, const Vector3<T>&, T) const noexcept { return force; }
};

// Cundall's local non-viscous damping: each force component is reduced by alpha |F_i| against
// the velocity component, F_i - alpha |F_i| sign(v_i). It removes a fixed fraction of the
// oscillation energy per cycle, independent of frequency (so of mass scaling), and vanishes in
// static equilibrium (F = 0), which leaves the quasi-static answer unbiased.
template <Real T>
class LocalDamping {
public:
    explicit LocalDamping(T coefficient)
        : alpha_(require_in_range("local_damping", coefficient, T(0), Bound::closed, T(1), Bound::open)) {}
    [[nodiscard]] T coefficient() const noexcept { return alpha_; }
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

// Viscous damping proportional to the velocity relative to the affine background flow (the
// caller passes that fluctuating velocity): F - 2 zeta omega m v with omega a reference
// frequency, expressed as F - m v / tau with the relaxation time tau.
template <Real T>
class ViscousDamping {
public:
    explicit ViscousDamping(T relaxation_time) : tau_(require_positive("relaxation_time", relaxation_time)) {}
    [[nodiscard]] T relaxation_time() const noexcept { return tau_; }
    [[nodiscard]] Vector3<T> operator()(const Vector3<T>& force, const Vector3<T>& velocity, T mass) const noexcept {
        return force - mass / tau_ * velocity;
    }

private:
    T tau_;
};

}  // namespace powdem
