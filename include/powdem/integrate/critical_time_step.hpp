#pragma once
/// @file
/// The critical time step of an explicit scheme on a network of contact springs
/// (docs/theory.md section 6).
///
//// Central differences / velocity Verlet are stable while dt < 2 / omega_max. For contacts of
/// stiffness k_c between masses m_i, Gershgorin's theorem on M^-1/2 K M^-1/2 bounds
///   omega_max^2 <= max_i sum_{c at i} k_c (1/m_i + 1/sqrt(m_i m_j)),
/// so dt_crit = 2 / sqrt(that bound) is never above the true limit. The stiffest branch of a
/// plastic contact is its elastic unloading, 2 E_pq a0 (the laws publish it as stiffness()).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// Accumulates the Gershgorin row sums; add every contact once, then ask for the step.
template <Real T>
class CriticalTimeStep {
public:
    /// Row sums for the particles of these masses (kg; the span must outlive the object).
    explicit CriticalTimeStep(std::span<const T> masses) : masses_(masses), rows_(masses.size(), T(0)) {}

    /// Adds a contact of stiffness k (N/m) between particles i and j.
    void add_contact(std::size_t i, std::size_t j, T stiffness) noexcept {
        const T cross = stiffness / std::sqrt(masses_[i] * masses_[j]);
        rows_[i] += stiffness / masses_[i] + cross;
        rows_[j] += stiffness / masses_[j] + cross;
    }

    /// The bound of the critical step (s); +inf when no contact carries stiffness (a free gas has no stability limit from contacts).
    [[nodiscard]] T value() const noexcept {
        const T worst = rows_.empty() ? T(0) : *std::max_element(rows_.begin(), rows_.end());
        return worst > T(0) ? T(2) / std::sqrt(worst) : std::numeric_limits<T>::infinity();
    }

private:
    std::span<const T> masses_;
    std::vector<T> rows_;
};

/// The two-body limit for one contact of stiffness k between masses m1 and m2: 2 sqrt(mu / k)
/// with the reduced mass mu = m1 m2 / (m1 + m2). The exact stability limit of that oscillator.
/// Throws invalid_parameter for a non-positive argument.
template <Real T>
[[nodiscard]] T two_body_critical_time_step(T m1, T m2, T stiffness) {
    require_positive("m1", m1);
    require_positive("m2", m2);
    require_positive("stiffness", stiffness);
    return T(2) * std::sqrt(m1 * m2 / (m1 + m2) / stiffness);
}

}  // namespace powdem
