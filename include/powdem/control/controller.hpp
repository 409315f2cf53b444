#pragma once
/// \file
/// The Controller concept (docs/concepts/controller.md).

#include <concepts>

#include "powdem/core/types.hpp"

namespace powdem {

/// A controller gives the cell's velocity gradient L for the next step from the state it sees:
/// `c(sim)` converts to Matrix3<scalar_type>. It may keep state (Eq. 23 has two phases); a
/// stateful controller exposes it as plain data (`state()`, `restore(state)`) so checkpoints
/// store it (NonProportionalUnloading, TaperedRate).
template <class C, class Sim>
concept Controller = requires(C& c, const Sim& sim) {
    { c(sim) } -> std::convertible_to<Matrix3<typename Sim::scalar_type>>;
};

}  // namespace powdem
