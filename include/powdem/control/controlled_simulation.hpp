#pragma once
/// \file
/// The ControlledSimulation concept: a SimulationView the driver can also drive.

#include <concepts>

#include "powdem/analysis/simulation_view.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// A SimulationView that takes a velocity gradient and steps (docs/concepts/simulation_view.md):
/// what run() and run_stages() need. time_step() lets the driver refuse increments |L| dt the
/// scalar type cannot resolve.
template <class S>
concept ControlledSimulation = SimulationView<S> && requires(S& sim, const S& view, const Matrix3<typename S::scalar_type>& l) {
    sim.set_velocity_gradient(l);
    sim.step();
    { view.time_step() } -> std::convertible_to<typename S::scalar_type>;
};

}  // namespace powdem
