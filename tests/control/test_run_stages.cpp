// run_stages(): the order of a stage's events, the observation cadence on the step count, the
// hook stopping the run and asking for checkpoints, a resume from a checkpointed position giving
// the uninterrupted run, step limits and unresolvable strain increments.

#include <catch2/catch.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "fake_simulation.hpp"
#include "powdem/control/controlled_simulation.hpp"
#include "powdem/control/run.hpp"
#include "powdem/control/stop_criteria.hpp"
#include "powdem/control/strain_rate_control.hpp"
#include "powdem/core/error.hpp"

using namespace powdem;
using namespace powdem_control_test;

static_assert(ControlledSimulation<FakeSimulation>);
static_assert(LoadingStage<Stage<FakeSimulation>, FakeSimulation>);

namespace {

// Two stages on the fake's elastic response: load (L = -1e-3 I) until P >= 1 MPa, then unload
// (L = +1e-3 I) to P <= 0. modulus 1e8 Pa: each step changes each sigma_ii by 1e5 Pa, so the
// load takes 10 steps and the unloading 10.
std::vector<Stage<FakeSimulation>> two_stages(std::vector<std::string>* log) {
    std::vector<Stage<FakeSimulation>> s(2);
    s[0].name = "load";
    s[0].controller = isostatic(-1e-3);
    s[0].stop = [](const FakeSimulation& sim) { return sim.mean_pressure() >= 1e6 - 1; };
    s[0].observe_every = 4;
    s[0].on_begin = [log](FakeSimulation&) { log->push_back("begin load"); };
    s[0].on_end = [log](FakeSimulation&) { log->push_back("end load"); };
    s[1].name = "unload";
    s[1].controller = isostatic(1e-3);
    s[1].stop = ReachZeroStress<double>{};
    s[1].observe_every = 4;
    s[1].on_begin = [log](FakeSimulation&) { log->push_back("begin unload"); };
    return s;
}

struct Recorder {
    std::vector<std::string>* log;
    std::uint64_t checkpoint_at = 0, stop_at = 0;
    std::vector<StagePosition> saved;
    std::vector<FakeSimulation> states;
    HookReply operator()(const FakeSimulation& sim, const StageEvent& ev) {
        if (ev.kind == StageEventKind::begun) log->push_back("hook begun " + std::string(ev.name));
        if (ev.kind == StageEventKind::ended) log->push_back("hook ended " + std::string(ev.name) + " after " + std::to_string(ev.stage_steps));
        if (ev.kind != StageEventKind::stepped) return HookReply::proceed;
        if (sim.step_count() == stop_at) return checkpoint_at == stop_at ? HookReply::checkpoint_and_stop : HookReply::stop;
        return sim.step_count() == checkpoint_at ? HookReply::checkpoint : HookReply::proceed;
    }
    void checkpoint(FakeSimulation& sim, const StagePosition& at) {
        saved.push_back(at);
        states.push_back(sim);
    }
};

}  // namespace

TEST_CASE("run_stages runs each stage with its events in order and observes on the step count", "[control]") {
    std::vector<std::string> log;
    auto stages = two_stages(&log);
    FakeSimulation sim;
    sim.modulus = 1e8;
    std::vector<std::uint64_t> seen;
    std::vector<std::size_t> seen_stage;
    auto observer = [&](const FakeSimulation& s, std::size_t k) {
        seen.push_back(s.step_count());
        seen_stage.push_back(k);
    };
    const StagesResult r = run_stages(sim, std::span(stages), observer, Recorder{&log, 0, 0, {}, {}});
    INFO("steps " << r.steps);
    REQUIRE(r.outcome == RunOutcome::stopped);
    REQUIRE(r.steps == 20);
    REQUIRE(r.position.stage == 2);
    REQUIRE(log == std::vector<std::string>{"begin load", "hook begun load", "end load", "hook ended load after 10", "begin unload",
                                            "hook begun unload", "hook ended unload after 10"});
    // Every 4th step of the run (not of the stage) and each stage's last step.
    REQUIRE(seen == std::vector<std::uint64_t>{4, 8, 10, 12, 16, 20});
    REQUIRE(seen_stage == std::vector<std::size_t>{0, 0, 0, 1, 1, 1});
}

TEST_CASE("run_stages: the hook stops the run; a checkpointed position resumes it exactly", "[control]") {
    // Proves: a checkpoint asked at step 14 (inside 'unload') receives the position {1, 4, entered};
    // stopping there returns outcome interrupted with that position; a copy of the state resumed
    // from it takes the remaining 6 steps with the same L, without running on_begin again, and
    // ends in the uninterrupted run's state.
    std::vector<std::string> log;
    auto stages = two_stages(&log);
    FakeSimulation whole;
    whole.modulus = 1e8;
    run_stages(whole, std::span(stages));

    FakeSimulation cut;
    cut.modulus = 1e8;
    Recorder hook{&log, 14, 14, {}, {}};
    const StagesResult r = run_stages(cut, std::span(stages), NoObserver{}, hook);
    REQUIRE(r.outcome == RunOutcome::interrupted);
    REQUIRE(hook.saved.size() == 1);
    const StagePosition at = hook.saved[0];
    REQUIRE(at.stage == 1);
    REQUIRE(at.stage_steps == 4);
    REQUIRE(at.entered);
    REQUIRE(r.position.stage == at.stage);
    REQUIRE(r.position.stage_steps == at.stage_steps);

    FakeSimulation resumed = hook.states[0];
    log.clear();
    const StagesResult rest = run_stages(resumed, std::span(stages), NoObserver{}, NoHook{}, at);
    REQUIRE(rest.outcome == RunOutcome::stopped);
    REQUIRE(rest.steps == 6);
    REQUIRE(log.empty());  // on_begin of 'unload' ran before the checkpoint, not again
    REQUIRE(resumed.steps == whole.steps);
    REQUIRE(resumed.sigma == whole.sigma);
    REQUIRE(resumed.gradients_used == whole.gradients_used);
}

TEST_CASE("run_stages: no checkpoint on a stage's last step; step limits; unresolvable increments", "[control]") {
    std::vector<std::string> log;
    auto stages = two_stages(&log);
    FakeSimulation sim;
    sim.modulus = 1e8;
    Recorder hook{&log, 10, 0, {}, {}};  // step 10 ends 'load': the request is not honoured
    run_stages(sim, std::span(stages), NoObserver{}, hook);
    REQUIRE(hook.saved.empty());

    // A hook that cannot checkpoint but asks for one is an error, not a silent skip.
    FakeSimulation other;
    other.modulus = 1e8;
    auto asks = [](const FakeSimulation&, const StageEvent&) { return HookReply::checkpoint; };
    REQUIRE_THROWS_AS(run_stages(other, std::span(stages), NoObserver{}, asks), invalid_parameter);

    // A stage at its step limit ends with outcome step_limit, or throws if that is an error.
    stages[0].max_steps = 3;
    std::vector<RunOutcome> outcomes;
    FakeSimulation limited;
    limited.modulus = 1e8;
    run_stages(limited, std::span(stages), NoObserver{}, [&](const FakeSimulation&, const StageEvent& ev) {
        if (ev.kind == StageEventKind::ended) outcomes.push_back(ev.outcome);
        return HookReply::proceed;
    });
    REQUIRE(outcomes == std::vector<RunOutcome>{RunOutcome::step_limit, RunOutcome::stopped});
    stages[0].step_limit_is_error = true;
    FakeSimulation failing;
    failing.modulus = 1e8;
    REQUIRE_THROWS_WITH(run_stages(failing, std::span(stages)), Catch::Contains("'load'") && Catch::Contains("max_steps = 3"));

    // |L| dt below 10 epsilon of the scalar type: refused before the step.
    FakeSimulation tiny;
    tiny.dt = 1e-15;  // 1e-3 x 1e-15 = 1e-18 < 10 x 2.2e-16
    auto fresh = two_stages(&log);
    REQUIRE_THROWS_AS(run_stages(tiny, std::span(fresh)), UnresolvableStrainIncrement);
    REQUIRE(tiny.steps == 0);
}

TEST_CASE("run_stages refuses a start position that no run could have saved", "[control]") {
    // A checkpoint's StagePosition is plain bytes: an 'entered' byte other than 0 or 1, or a
    // stage past the last, is refused before any step (fuzz_checkpoint's regression inputs).
    std::vector<std::string> log;
    auto stages = two_stages(&log);
    FakeSimulation sim;
    REQUIRE_THROWS_AS(run_stages(sim, std::span(stages), [](const FakeSimulation&, std::size_t) {}, Recorder{&log, 0, 0, {}, {}},
                                 StagePosition{0, 3, 2}),
                      invalid_parameter);
    REQUIRE_THROWS_AS(run_stages(sim, std::span(stages), [](const FakeSimulation&, std::size_t) {}, Recorder{&log, 0, 0, {}, {}},
                                 StagePosition{3, 0, 0}),
                      invalid_parameter);
    REQUIRE(sim.step_count() == 0);
}

TEST_CASE("require_stage_position names the field of a position no run could have saved", "[control]") {
    // What run_stages checks first, and powdem-compact checks when it restores a checkpoint.
    REQUIRE_NOTHROW(require_stage_position(StagePosition{2, 0, 0}, 2));  // the end: nothing left to run
    REQUIRE_NOTHROW(require_stage_position(StagePosition{1, 7, 1}, 2));
    REQUIRE_THROWS_WITH(require_stage_position(StagePosition{3, 0, 0}, 2),
                        Catch::Contains("StagePosition::stage = 3") && Catch::Contains("[0, 2]"));
    REQUIRE_THROWS_WITH(require_stage_position(StagePosition{0, 3, 2}, 2), Catch::Contains("StagePosition::entered = 2"));
}
