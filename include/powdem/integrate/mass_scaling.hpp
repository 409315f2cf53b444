#pragma once
/// @file
/// Mass upscaling (docs/theory.md section 6): inertia is multiplied by one uniform factor so that a
/// quasi-static run takes a usable time step. Gravity-free, rate-independent laws see the same
/// static answer; what changes is the inertial number at a given strain rate, which the run must check.

#include <algorithm>
#include <cmath>
#include <limits>

#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// A uniform factor on every mass (SimulationSettings::mass_scaling applies one).
template <Real T>
class MassScaling {
public:
    /// A uniform factor >= 1 (1: physical masses); throws invalid_parameter naming `mass_scaling` otherwise.
    explicit MassScaling(T factor = T(1)) : factor_(require_in_range("mass_scaling", factor, T(1), Bound::closed,
                                                                       std::numeric_limits<T>::infinity(), Bound::open)) {}

    /// The factor that brings a physical critical step up to target: (target / physical)^2, at least 1.
    [[nodiscard]] static MassScaling to_reach(T target_time_step, T physical_critical_time_step) {
        require_positive("target_time_step", target_time_step);
        require_positive("physical_critical_time_step", physical_critical_time_step);
        const T ratio = target_time_step / physical_critical_time_step;
        return MassScaling(std::max(T(1), ratio * ratio));
    }

    /// The factor.
    [[nodiscard]] T factor() const noexcept { return factor_; }
    /// The scaled mass.
    [[nodiscard]] T scaled(T physical_mass) const noexcept { return physical_mass * factor_; }
    /// The scaled critical step: dt_crit grows with sqrt(mass).
    [[nodiscard]] T scaled_time_step(T physical_time_step) const noexcept { return physical_time_step * std::sqrt(factor_); }

private:
    T factor_;
};

}  // namespace powdem
