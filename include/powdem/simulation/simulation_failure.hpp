#pragma once
/// @file
/// Why a run stopped: a numerical failure never silently produces numbers (docs/style.md).
/// The checks (run_checks.hpp) return a FailureReport; Simulation throws it as SimulationFailure.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

#include "powdem/core/error.hpp"

namespace powdem {

/// The reasons a run stops.
enum class FailureCause : std::uint8_t {
    non_finite_state,         ///< NaN or inf in a position, velocity or force
    runaway_overlap,          ///< an overlap beyond max_overlap_ratio of the smaller radius
    time_step_above_critical, ///< dt above the critical step of the current contacts
    energy_blow_up,           ///< kinetic energy above what the boundary has put in
    cell_failure,             ///< the cell would invert or became non-finite
    neighbour_failure,        ///< the neighbour list could not be built (cell too small, ...)
    contact_history_lost,     ///< an interacting contact left the neighbour list
};

/// A short name of the cause, for messages.
[[nodiscard]] constexpr std::string_view to_string(FailureCause c) noexcept {
    switch (c) {
        case FailureCause::non_finite_state: return "non-finite state";
        case FailureCause::runaway_overlap: return "runaway overlap";
        case FailureCause::time_step_above_critical: return "time step above the critical time step";
        case FailureCause::energy_blow_up: return "energy blow-up";
        case FailureCause::cell_failure: return "cell deformation failure";
        case FailureCause::neighbour_failure: return "neighbour search failure";
        case FailureCause::contact_history_lost: return "contact history lost";
    }
    return "unknown";
}

/// What a check found: the cause, where (a particle, a contact of two, or nowhere) and a detail.
struct FailureReport {
    static constexpr std::size_t nowhere = std::numeric_limits<std::size_t>::max();  ///< no particle
    FailureCause cause;                ///< why
    std::size_t particle = nowhere;    ///< the particle, or the first of the contact
    std::size_t other = nowhere;       ///< the second particle of the contact
    std::string detail;                ///< values and thresholds, for the message
};

/// Thrown by the simulation's step(); says at which step, where (particle or contact) and why.
class SimulationFailure : public numerical_failure {
public:
    static constexpr std::size_t nowhere = FailureReport::nowhere;  ///< no particle

    /// The failure of `report` at step `step`.
    SimulationFailure(const FailureReport& report, std::uint64_t step)
        : SimulationFailure(report.cause, step, report.particle, report.other, report.detail) {}

    /// The failure of `cause` at step `step`, at particle `particle` (and `other`), with a detail.
    SimulationFailure(FailureCause cause, std::uint64_t step, std::size_t particle, std::size_t other,
                      const std::string& detail)
        : numerical_failure(message(cause, step, particle, other, detail)),
          cause_(cause), step_(step), particle_(particle), other_(other) {}

    /// Why the run stopped.
    [[nodiscard]] FailureCause cause() const noexcept { return cause_; }
    /// The step at which it stopped.
    [[nodiscard]] std::uint64_t step() const noexcept { return step_; }
    /// The particle, or the first of the contact (nowhere if none).
    [[nodiscard]] std::size_t particle() const noexcept { return particle_; }
    /// The second particle of the contact (nowhere if none).
    [[nodiscard]] std::size_t other_particle() const noexcept { return other_; }

private:
    static std::string message(FailureCause cause, std::uint64_t step, std::size_t particle, std::size_t other,
                               const std::string& detail) {
        std::string where;
        if (particle != nowhere && other != nowhere) {
            where = " at the contact of particles " + std::to_string(particle) + " and " + std::to_string(other);
        } else if (particle != nowhere) {
            where = " at particle " + std::to_string(particle);
        }
        return "powdem: simulation stopped at step " + std::to_string(step) + where + ": " +
               std::string(to_string(cause)) + (detail.empty() ? "" : " (" + detail + ")");
    }

    FailureCause cause_;
    std::uint64_t step_;
    std::size_t particle_, other_;
};

}  // namespace powdem
