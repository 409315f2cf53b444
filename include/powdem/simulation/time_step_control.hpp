#pragma once
/// @file
/// The time-step control of a Simulation: the critical step from the Gershgorin bound over the
/// pairs in contact (integrate/critical_time_step.hpp), the cap before the first contact, and the
/// choice of the step (adaptive: a fraction of the critical step; fixed: checked against it).

#include <algorithm>
#include <cstddef>
#include <limits>
#include <optional>
#include <span>

#include "powdem/contact/contact_history.hpp"
#include "powdem/contact/species_table.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"
#include "powdem/integrate/critical_time_step.hpp"
#include "powdem/integrate/particles.hpp"
#include "powdem/simulation/simulation_contact_model.hpp"
#include "powdem/simulation/simulation_failure.hpp"

namespace powdem {

/// The Gershgorin bound of the critical step over the listed pairs (s; +inf without stiffness).
/// `for_each_listed_pair(visit)` calls visit(i, j, overlap, history, pair_of) for every listed
/// pair, pair_of() giving its PairProperties; `interaction_range` is the neighbour list's. Pairs
/// act from a gap of interaction_range on (0 for the paper's laws): they count from there
/// (pair_needs_evaluation), and a law that acts only in contact never sees a negative overlap.
template <SimulationContactModel Model, class ForEachListedPair>
[[nodiscard]] typename Model::scalar_type contact_critical_time_step(const Model& model,
                                                                     std::span<const typename Model::scalar_type> mass,
                                                                     typename Model::scalar_type interaction_range,
                                                                     ForEachListedPair&& for_each_listed_pair) {
    using T = typename Model::scalar_type;
    CriticalTimeStep<T> bound(mass);
    for_each_listed_pair([&](std::size_t i, std::size_t j, T overlap, const typename Model::history_type& history,
                             auto&& pair_of) {
        if (!pair_needs_evaluation(overlap, interaction_range, history)) return;
        const T h = interaction_range > T(0) ? overlap : std::max(overlap, T(0));
        const T k = model.stiffness(h, pair_of(), history);
        if (k > T(0)) bound.add_contact(i, j, k);
    });
    return bound.value();
}

/// The cap before any contact (s): half the two-body step of the stiffest species pair at an
/// overlap of 5 % of the largest radius, between two of the lightest particles. +inf if no
/// species pair has stiffness there.
template <SimulationContactModel Model>
[[nodiscard]] typename Model::scalar_type first_contact_time_step(const Model& model,
                                                                  const SpeciesTable<typename Model::scalar_type>& species,
                                                                  const Particles<typename Model::scalar_type>& particles) {
    using T = typename Model::scalar_type;
    T best = std::numeric_limits<T>::infinity();
    const auto rmax = std::max_element(particles.radius.begin(), particles.radius.end());
    const T m = *std::min_element(particles.mass.begin(), particles.mass.end());
    for (std::size_t p = 0; p < species.size(); ++p) {
        for (std::size_t q = 0; q < species.size(); ++q) {
            const PairProperties<T> pair = species.pair(p, q, *rmax, *rmax);
            typename Model::history_type fresh{};
            const T k = model.stiffness(T(0.05) * *rmax, pair, fresh);
            if (k > T(0)) best = std::min(best, two_body_critical_time_step(m, m, k) / T(2));
        }
    }
    return best;
}

/// Chooses the step from the critical step: adaptive (`fixed_time_step` = 0) sets time_step to
/// safety x critical; a fixed step is kept and reported if it is above the critical step.
template <Real T>
[[nodiscard]] std::optional<FailureReport> choose_time_step(T fixed_time_step, T safety, T critical_time_step,
                                                            T& time_step) {
    if (fixed_time_step == T(0)) {
        time_step = safety * critical_time_step;
    } else if (time_step > critical_time_step) {
        return FailureReport{FailureCause::time_step_above_critical, FailureReport::nowhere, FailureReport::nowhere,
                             "dt = " + detail::format_value(time_step) + " s above the critical step " +
                                 detail::format_value(critical_time_step) + " s of the current contacts"};
    }
    return std::nullopt;
}

}  // namespace powdem
