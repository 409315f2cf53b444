#pragma once
// The driver of a loading path (Boost.Odeint's integrate_* style): a free function that steps a
// simulation under a controller until a stop criterion holds, calling an observer every N steps.

#include <cstdint>
#include <string>

#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

enum class RunOutcome { stopped, step_limit };

struct RunResult {
    std::uint64_t steps = 0;
    RunOutcome outcome = RunOutcome::stopped;
};

struct NoObserver {
    template <class Sim>
    void operator()(const Sim&) const noexcept {}
};

// Before each step the controller sets the velocity gradient from the current state; after it the
// stop criterion is asked (so at least one step runs). observer(sim) runs every observe_every
// steps and once more on the last step if that is not one of them.
// Failures (SimulationFailure) propagate: a run never ends silently on a broken state.
template <class Sim, class Controller, class Stop, class Observer = NoObserver>
RunResult run(Sim& sim, Controller&& controller, Stop&& stop, std::uint64_t max_steps, Observer&& observer = {},
              std::uint64_t observe_every = 1000) {
    if (observe_every == 0) throw invalid_parameter("powdem: observe_every = 0 is outside the allowed range [1, +inf)");
    RunResult result;
    bool observed_last = false;
    while (true) {
        if (result.steps >= max_steps) {
            result.outcome = RunOutcome::step_limit;
            break;
        }
        sim.set_velocity_gradient(controller(sim));
        sim.step();
        ++result.steps;
        observed_last = result.steps % observe_every == 0;
        if (observed_last) observer(sim);
        if (stop(sim)) break;
    }
    if (!observed_last) observer(sim);  // the last step, once
    return result;
}

}  // namespace powdem
