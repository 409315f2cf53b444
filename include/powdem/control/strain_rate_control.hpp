#pragma once
// Strain-rate controlled loading paths: the cell's velocity gradient L as a function of the
// state (docs/theory.md section 8). A controller is any callable `Matrix3<T> (const Sim&)`; it may keep
// state (Eq. 23 has two phases). Positive rates expand the cell, negative ones compact it.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

// A constant velocity gradient (any L: isostatic, closed die, simple shear...).
template <Real T>
struct ConstantVelocityGradient {
    Matrix3<T> gradient = Matrix3<T>::Zero();
    template <class Sim>
    Matrix3<T> operator()(const Sim&) const noexcept { return gradient; }
};

// L = rate I: isostatic compaction (rate < 0) or unloading and tension (rate > 0).
template <Real T>
ConstantVelocityGradient<T> isostatic(T rate) {
    require_in_range("strain_rate", rate, -std::numeric_limits<T>::infinity(), Bound::open,
                     std::numeric_limits<T>::infinity(), Bound::open);
    return {rate * Matrix3<T>::Identity()};
}

// L = diag(0, 0, rate): closed-die compaction along x3 with x1, x2 held.
template <Real T>
ConstantVelocityGradient<T> closed_die(T rate) {
    require_in_range("strain_rate", rate, -std::numeric_limits<T>::infinity(), Bound::open,
                     std::numeric_limits<T>::infinity(), Bound::open);
    Matrix3<T> l = Matrix3<T>::Zero();
    l(2, 2) = rate;
    return {l};
}

/// L = rate I with the rate a member (TaperedRate sets it each step); the same L as isostatic(rate).
template <Real T>
struct IsostaticRate {
    T rate{};
    template <class Sim>
    Matrix3<T> operator()(const Sim&) const noexcept { return rate * Matrix3<T>::Identity(); }
};

/// L = diag(0, 0, rate) with the rate a member (InertialNumberRate sets it each step); the same L
/// as closed_die(rate).
template <Real T>
struct ClosedDieRate {
    T rate{};
    template <class Sim>
    Matrix3<T> operator()(const Sim&) const noexcept {
        Matrix3<T> l = Matrix3<T>::Zero();
        l(2, 2) = rate;
        return l;
    }
};

// Eq. 22, proportional unloading: each direction expands at e0 |s_ii / max_j |s_jj||, so the
// most loaded direction unloads at e0 and the others in proportion to their stress.
template <Real T>
struct ProportionalUnloading {
    T rate;  // e0 > 0
    explicit ProportionalUnloading(T e0) : rate(require_positive("strain_rate", e0)) {}
    template <class Sim>
    Matrix3<T> operator()(const Sim& sim) const {
        const Matrix3<T> s = sim.stress();
        const T largest = s.diagonal().cwiseAbs().maxCoeff();
        Matrix3<T> l = Matrix3<T>::Zero();
        if (largest > T(0)) {
            for (int i = 0; i < 3; ++i) l(i, i) = rate * std::abs(s(i, i) / largest);
        }
        return l;
    }
};

// Eq. 23, non-proportional unloading: x3 unloads alone at e0 until |s33| < 0.7 min(|s11|, |s22|);
// then x3 is strained only slowly (slow_fraction e0) while x1 and x2 unload at e0.
/// The plain-data state of a NonProportionalUnloading: which phase of Eq. 23 it is in.
struct NonProportionalUnloadingState {
    std::uint8_t axial_phase = 1;  ///< 1 while x3 unloads alone (a byte: see require_flag)
};

/// What x3 does in the second phase of Eq. 23, which the paper states only as "strained very
/// slowly" (docs/theory.md section 8.2).
enum class AxialSecondPhase {
    slow,    ///< always slow_fraction e0 (default)
    capped,  ///< e0 whenever |s33| is back above switch_ratio min(|s11|, |s22|), else slow_fraction e0:
             ///< the axial stress never again exceeds that share of the transverse ones
};

template <Real T>
struct NonProportionalUnloading {
    using state_type = NonProportionalUnloadingState;
    T rate;
    T slow_fraction;
    T switch_ratio = T(0.7);
    AxialSecondPhase second_phase = AxialSecondPhase::slow;
    bool axial_phase = true;

    explicit NonProportionalUnloading(T e0, T slow = T(0.05), AxialSecondPhase second = AxialSecondPhase::slow)
        : rate(require_positive("strain_rate", e0)),
          slow_fraction(require_in_range("slow_fraction", slow, T(0), Bound::closed, T(1), Bound::closed)), second_phase(second) {}

    template <class Sim>
    Matrix3<T> operator()(const Sim& sim) {
        const Matrix3<T> s = sim.stress();
        const bool axial_below = std::abs(s(2, 2)) < switch_ratio * std::min(std::abs(s(0, 0)), std::abs(s(1, 1)));
        if (axial_phase && axial_below) axial_phase = false;
        Matrix3<T> l = Matrix3<T>::Zero();
        if (axial_phase) {
            l(2, 2) = rate;
        } else {
            l(0, 0) = rate;
            l(1, 1) = rate;
            l(2, 2) = second_phase == AxialSecondPhase::capped && !axial_below ? rate : slow_fraction * rate;
        }
        return l;
    }
    /// The phase as plain data; restore() continues from it.
    [[nodiscard]] state_type state() const noexcept { return {axial_phase}; }
    void restore(const state_type& s) { axial_phase = require_flag("NonProportionalUnloadingState::axial_phase", s.axial_phase); }
};

// A servo on the diagonal of the stress: directions with a target move at
// gain (sigma_ii - target_i), clamped to max_rate, so the stress relaxes towards the target
// (a compressive excess expands the cell). Other directions keep the given rate. With
// gain ~ 1 / (tau x the packing's bulk modulus) the stress approaches its target in about tau.
template <Real T>
struct StressServo {
    Vector3<T> target = Vector3<T>::Zero();     // Pa, compression positive
    Eigen::Matrix<bool, 3, 1> controlled = Eigen::Matrix<bool, 3, 1>::Constant(true);
    Vector3<T> fixed_rate = Vector3<T>::Zero(); // for directions not controlled
    T gain{};                                   // 1 / (Pa s)
    T max_rate{};                               // 1 / s

    StressServo(const Vector3<T>& target_stress, T gain_value, T max_rate_value)
        : target(target_stress), gain(require_positive("servo_gain", gain_value)),
          max_rate(require_positive("max_strain_rate", max_rate_value)) {}

    template <class Sim>
    Matrix3<T> operator()(const Sim& sim) const {
        const Matrix3<T> s = sim.stress();
        Matrix3<T> l = Matrix3<T>::Zero();
        for (int i = 0; i < 3; ++i) {
            l(i, i) = controlled[i] ? std::clamp(gain * (s(i, i) - target[i]), -max_rate, max_rate) : fixed_rate[i];
        }
        return l;
    }
};

}  // namespace powdem
