#pragma once
/// @file
/// The failure checks of a step. Each returns what it found (a FailureReport) or nothing; the
/// engine turns a report into a SimulationFailure at the step where it stops.

#include <cmath>
#include <cstddef>
#include <optional>
#include <string>

#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"
#include "powdem/integrate/particles.hpp"
#include "powdem/neighbour/contact_store.hpp"
#include "powdem/neighbour/verlet_list.hpp"
#include "powdem/simulation/energy_budget.hpp"
#include "powdem/simulation/simulation_failure.hpp"

namespace powdem {

/// The first particle whose position, velocity, force (or angular velocity, with rotations) is
/// NaN or inf, if the kinetic energy of the step is not finite. A finite kinetic energy means
/// every velocity is finite, hence every force (a NaN or infinite force makes the kicked velocity
/// NaN or infinite) and every position (moved by finite velocities): only a non-finite sum needs
/// the particle-by-particle search.
template <Real T>
[[nodiscard]] std::optional<FailureReport> check_finite_state(const Particles<T>& p, T kinetic_energy) {
    if (std::isfinite(kinetic_energy)) return std::nullopt;
    for (std::size_t i = 0; i < p.size(); ++i) {
        bool finite = p.position[i].allFinite() && p.velocity[i].allFinite() && p.force[i].allFinite();
        if (p.has_rotations()) finite = finite && p.angular_velocity[i].allFinite();
        if (!finite) {
            return FailureReport{FailureCause::non_finite_state, i, FailureReport::nowhere,
                                 "position, velocity or force is NaN or inf"};
        }
    }
    return std::nullopt;
}

/// A runaway overlap: the largest h / min(r) of the step (`worst_ratio`, at the contact of
/// particles i and j) above `max_overlap_ratio`.
template <Real T>
[[nodiscard]] std::optional<FailureReport> check_overlap(T worst_ratio, std::size_t i, std::size_t j,
                                                         T max_overlap_ratio) {
    if (!(worst_ratio > max_overlap_ratio)) return std::nullopt;
    return FailureReport{FailureCause::runaway_overlap, i, j,
                         "h / min(r) = " + detail::format_value(worst_ratio) + " above max_overlap_ratio = " +
                             detail::format_value(max_overlap_ratio)};
}

/// An energy blow-up: a kinetic energy above blow_up_factor x the budget (EnergyBudget::allowance).
/// A passive packing cannot hold more kinetic energy than the boundary put in. Laws that release
/// stored attraction (a cohesive user law with interaction_range > 0) break that premise: a
/// blow_up_factor of +inf turns the check off for them.
template <Real T>
[[nodiscard]] std::optional<FailureReport> check_energy_budget(T kinetic_energy, const EnergyBudget<T>& budget,
                                                               T blow_up_factor) {
    if (std::isinf(blow_up_factor)) return std::nullopt;
    if (!(kinetic_energy > budget.allowance(blow_up_factor))) return std::nullopt;
    return FailureReport{FailureCause::energy_blow_up, FailureReport::nowhere, FailureReport::nowhere,
                         "kinetic energy " + detail::format_value(kinetic_energy) + " J above " +
                             detail::format_value(blow_up_factor) + " x the work done on the packing " +
                             detail::format_value(budget.external_work()) + " J"};
}

/// A failed neighbour build. A NaN position is found first by the neighbour update: it is
/// reported as what it is, a non-finite state.
[[nodiscard]] inline std::optional<FailureReport> check_neighbour_update(const NeighbourUpdate& u) {
    if (u.status == NeighbourStatus::ok) return std::nullopt;
    const FailureCause cause =
        u.status == NeighbourStatus::non_finite_position ? FailureCause::non_finite_state : FailureCause::neighbour_failure;
    return FailureReport{cause, u.particle, FailureReport::nowhere, std::string(to_string(u.status))};
}

/// Histories lost at a rebuild: the store missed a rebuild, or touching contacts left the list
/// (the law's interaction range is too short).
[[nodiscard]] inline std::optional<FailureReport> check_contact_sync(const ContactSyncReport& report) {
    if (report.status != ContactSyncStatus::ok) {
        return FailureReport{FailureCause::contact_history_lost, FailureReport::nowhere, FailureReport::nowhere,
                             std::string(to_string(report.status))};
    }
    if (report.dropped_active > 0) {
        return FailureReport{FailureCause::contact_history_lost, FailureReport::nowhere, FailureReport::nowhere,
                             std::to_string(report.dropped_active) +
                                 " touching contacts left the neighbour list: the law's interaction range is too short"};
    }
    return std::nullopt;
}

}  // namespace powdem
