#pragma once
/// \file
/// The drivers of a loading path (Boost.Odeint's integrate_* style): run() steps a simulation
/// under one controller until a stop criterion holds; run_stages() runs a sequence of Stage's
/// with a hook that sees every event and can stop the run or ask for a checkpoint. Both use one
/// loop (detail::stage_steps).

#include <cstdint>
#include <cstdio>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include "powdem/control/controlled_simulation.hpp"
#include "powdem/control/observer.hpp"
#include "powdem/control/stage.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// How a run (or a stage) ended.
enum class RunOutcome {
    stopped,      ///< the stop criterion held (run_stages: every stage did)
    step_limit,   ///< max_steps were taken first
    interrupted,  ///< the hook asked run_stages to stop
};

/// What run() returns.
struct RunResult {
    std::uint64_t steps = 0;
    RunOutcome outcome = RunOutcome::stopped;
};

/// The events run_stages() reports to its hook.
enum class StageEventKind {
    begun,    ///< the stage's on_begin has run; no step yet
    stepped,  ///< one step, its stop criterion and (if due) its observation are done
    ended,    ///< the stage's last step and its on_end are done
};

/// One event: which stage, what happened, the steps of the stage so far.
struct StageEvent {
    std::size_t stage = 0;
    std::string_view name;
    StageEventKind kind = StageEventKind::begun;
    std::uint64_t stage_steps = 0;
    bool criterion_met = false;                 ///< stepped: this step ends the stage
    RunOutcome outcome = RunOutcome::stopped;   ///< ended: why
};

/// The hook's answer to an event.
enum class HookReply {
    proceed,
    checkpoint,           ///< call hook.checkpoint(sim, position), then go on
    stop,                 ///< return now (run_stages' outcome interrupted)
    checkpoint_and_stop,  ///< both
};

/// The hook that lets everything proceed.
struct NoHook {
    template <class Sim>
    HookReply operator()(const Sim&, const StageEvent&) const noexcept {
        return HookReply::proceed;
    }
};

/// What run_stages() returns: the outcome, the steps taken by this call and where it ended
/// (pass it back as `from` to continue an interrupted run).
struct StagesResult {
    RunOutcome outcome = RunOutcome::stopped;
    std::uint64_t steps = 0;
    StagePosition position;
};

/// Thrown when a stage's strain increment per step |L| dt is below 10 epsilon of the scalar
/// type: the cell moves by H += (L dt) H, an increment below half an ulp of H is rounded away,
/// and the rounding has a systematic part (the same fraction of an ulp step after step), which
/// below 10 eps per step exceeds 5 % of the imposed rate. A float run at 3 /s x dt 1e-8 would
/// never reach its target.
class UnresolvableStrainIncrement : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

namespace detail {

template <class Sim>
void require_resolvable_increment(const Sim& sim, const Matrix3<typename Sim::scalar_type>& l, std::string_view stage) {
    using T = typename Sim::scalar_type;
    const double increment = double(l.cwiseAbs().maxCoeff()) * double(sim.time_step());
    const double floor = 10 * double(std::numeric_limits<T>::epsilon());
    if (increment > 0 && increment < floor) {
        const std::string name(stage);  // an unnamed stage (run()) has an empty, possibly null, view
        char message[320];
        std::snprintf(message, sizeof message,
                      "powdem: stage '%s': the strain increment per step |L| dt = %.3g is below 10 x the epsilon of "
                      "the simulation's %s (%.3g): the cell would deform at the wrong rate or not at all",
                      name.c_str(), increment, sizeof(T) == sizeof(float) ? "float" : "scalar type", floor);
        throw UnresolvableStrainIncrement(message);
    }
}

template <class Hook, class Sim>
void checkpoint_via(Hook& hook, Sim& sim, const StagePosition& at) {
    if constexpr (requires { hook.checkpoint(sim, at); }) {
        hook.checkpoint(sim, at);
    } else {
        throw invalid_parameter("powdem: run_stages: the hook replied checkpoint but has no checkpoint(sim, position)");
    }
}

template <class O, class Sim>
void observe_via(O& observer, const Sim& sim, std::size_t stage) {
    if constexpr (requires { observer(sim, stage); }) {
        observer(sim, stage);
    } else {
        observer(sim);
    }
}

// The one stepping loop. Before each step the controller sets L from the current state; after
// it the criterion is asked (so a stage takes at least one step), the observer runs when
// step_count() is a multiple of observe_every or the criterion holds, then the hook. The last
// state is observed once more if it was not. ev.stage_steps holds the steps already taken (a
// resume). Returns false when the hook stopped the run (ev.outcome then says why the stage ended
// if it did end on that step).
template <class Sim, class Controller, class Stop, class Obs, class Hook>
bool stage_steps(Sim& sim, Controller& controller, Stop& stop, Obs& observer, Hook& hook, StageEvent& ev,
                 std::uint64_t max_steps, std::uint64_t observe_every, bool& ended) {
    if (observe_every == 0) throw invalid_parameter("powdem: observe_every = 0 is outside the allowed range [1, +inf)");
    bool observed_last = false;
    ended = false;
    while (true) {
        if (ev.stage_steps >= max_steps) {
            ev.outcome = RunOutcome::step_limit;
            break;
        }
        const Matrix3<typename Sim::scalar_type> l = controller(std::as_const(sim));
        require_resolvable_increment(sim, l, ev.name);
        sim.set_velocity_gradient(l);
        sim.step();
        ++ev.stage_steps;
        ev.kind = StageEventKind::stepped;
        ev.criterion_met = stop(std::as_const(sim));
        observed_last = ev.criterion_met || sim.step_count() % observe_every == 0;
        if (observed_last) observe_via(observer, std::as_const(sim), ev.stage);
        const HookReply reply = hook(std::as_const(sim), std::as_const(ev));
        if (ev.criterion_met) {
            // A checkpoint on a stage's last step could not resume (the stage is over but the next
            // has not begun): that request is not honoured; a stop is, once the stage has ended.
            ev.outcome = RunOutcome::stopped;
            ended = true;
            return !(reply == HookReply::stop || reply == HookReply::checkpoint_and_stop);
        }
        if (reply == HookReply::checkpoint || reply == HookReply::checkpoint_and_stop) {
            checkpoint_via(hook, sim, StagePosition{ev.stage, ev.stage_steps, true});
        }
        if (reply == HookReply::stop || reply == HookReply::checkpoint_and_stop) return false;
    }
    if (!observed_last) observe_via(observer, std::as_const(sim), ev.stage);  // the last state, once
    ended = true;
    return true;
}

}  // namespace detail

/// Steps sim under controller until stop(sim) holds (asked after each step, so at least one
/// step runs) or max_steps steps were taken. observer(sim) runs whenever step_count() is a
/// multiple of observe_every and once more on the last step if that is not one of them.
/// Failures (SimulationFailure) propagate: a run never ends silently on a broken state.
template <class Sim, class Controller, class Stop, class Obs = NoObserver>
RunResult run(Sim& sim, Controller&& controller, Stop&& stop, std::uint64_t max_steps, Obs&& observer = {},
              std::uint64_t observe_every = 1000) {
    StageEvent ev;
    NoHook hook;
    bool ended = false;
    detail::stage_steps(sim, controller, stop, observer, hook, ev, max_steps, observe_every, ended);
    return {ev.stage_steps, ev.outcome};
}

/// Runs stages[from.stage..] in order, continuing at `from` (a position a checkpoint stored, or
/// the default: the first stage, not begun). For each stage: on_begin (unless `from` says it ran),
/// hook(begun), the steps as in run() (hook(stepped) after each; observer(sim, stage index) or
/// observer(sim) at the stage's cadence), on_end, hook(ended). A stage reaching max_steps ends
/// with outcome step_limit, or throws std::runtime_error if step_limit_is_error.
/// The hook (`HookReply hook(const Sim&, const StageEvent&)`) may reply stop (the result gives the
/// position to continue from) or checkpoint: run_stages then calls hook.checkpoint(sim, position)
/// with the position a resumed run must start from. Checkpoints are taken only after a step that
/// does not end its stage.
template <class Sim, class Obs = NoObserver, class Hook = NoHook>
    requires LoadingStage<Stage<Sim>, Sim>
StagesResult run_stages(Sim& sim, std::span<Stage<Sim>> stages, Obs&& observer = {}, Hook&& hook = {}, StagePosition from = {}) {
    StagesResult result;
    require_stage_position(from, stages.size());
    for (std::size_t k = from.stage; k < stages.size(); ++k) {
        Stage<Sim>& st = stages[k];
        const bool resumed = k == from.stage && from.entered == 1;
        StageEvent ev{k, st.name, StageEventKind::begun, resumed ? from.stage_steps : 0, false, RunOutcome::stopped};
        const std::uint64_t before = ev.stage_steps;
        auto stopped_at = [&](StagePosition at) {
            result.outcome = RunOutcome::interrupted;
            result.position = at;
            return result;
        };
        if (!resumed) {
            if (st.on_begin) st.on_begin(sim);
            const HookReply r = hook(std::as_const(sim), std::as_const(ev));
            if (r == HookReply::stop || r == HookReply::checkpoint_and_stop) return stopped_at({k, 0, true});
        }
        bool ended = false;
        const bool go_on = detail::stage_steps(sim, st.controller, st.stop, observer, hook, ev, st.max_steps, st.observe_every, ended);
        result.steps += ev.stage_steps - before;
        if (!ended) return stopped_at({k, ev.stage_steps, true});
        if (ev.outcome == RunOutcome::step_limit && st.step_limit_is_error) {
            throw std::runtime_error("powdem: stage '" + st.name + "' did not finish within max_steps = " +
                                     std::to_string(st.max_steps) + " steps");
        }
        if (st.on_end) st.on_end(sim);
        ev.kind = StageEventKind::ended;
        const HookReply r = hook(std::as_const(sim), std::as_const(ev));
        if (!go_on || r == HookReply::stop || r == HookReply::checkpoint_and_stop) return stopped_at({k + 1, 0, false});
    }
    result.outcome = RunOutcome::stopped;
    result.position = {stages.size(), 0, false};
    return result;
}

}  // namespace powdem
