#pragma once
/// \file
/// The SimulationView concept: what analysis/ and control/ read of a simulation
/// (docs/concepts/simulation_view.md). powdem::Simulation models it; so does any stand-in with
/// these members (the control tests use a scripted one).

#include <concepts>
#include <cstdint>

#include "powdem/core/types.hpp"

namespace powdem {

/// A read-only view of a simulation's state: the stress (Pa, compression positive), the mean
/// pressure, the relative density, the coordination number Z and the step count. Controllers,
/// stop criteria and the stage driver need nothing else to decide; observers that want more
/// (the cell, the contacts) ask for it in their own requirements.
template <class S>
concept SimulationView = requires(const S& sim) {
    typename S::scalar_type;
    requires Real<typename S::scalar_type>;
    { sim.stress() } -> std::convertible_to<Matrix3<typename S::scalar_type>>;
    { sim.mean_pressure() } -> std::convertible_to<typename S::scalar_type>;
    { sim.relative_density() } -> std::convertible_to<typename S::scalar_type>;
    { sim.coordination() } -> std::convertible_to<typename S::scalar_type>;
    { sim.step_count() } -> std::convertible_to<std::uint64_t>;
};

}  // namespace powdem
