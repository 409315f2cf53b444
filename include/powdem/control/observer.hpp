#pragma once
/// \file
/// The Observer concept (docs/concepts/observer.md) and the observer that does nothing.

namespace powdem {

/// An observer is called with the state at the observation cadence of a run (and at its end):
/// `o(sim)`. Its result is ignored; it must not change the simulation.
template <class O, class Sim>
concept Observer = requires(O& o, const Sim& sim) { o(sim); };

/// The observer that observes nothing (run()'s default).
struct NoObserver {
    template <class Sim>
    void operator()(const Sim&) const noexcept {}
};

}  // namespace powdem
