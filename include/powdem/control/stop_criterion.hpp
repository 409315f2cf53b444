#pragma once
/// \file
/// The StopCriterion concept (docs/concepts/stop_criterion.md).

#include <concepts>

namespace powdem {

/// A stop criterion is asked after every step whether the stage is over: `s(sim)` converts to
/// bool. It may track extrema (PassPressureMinimum, TensileFailure, SettleHold); a stateful one
/// exposes its state as plain data (`state()`, `restore(state)`) so checkpoints store it.
template <class S, class Sim>
concept StopCriterion = requires(S& s, const Sim& sim) {
    { s(sim) } -> std::convertible_to<bool>;
};

}  // namespace powdem
