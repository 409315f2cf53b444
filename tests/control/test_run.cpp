// The run() driver: controller before each step, stop criterion after it, observer every N steps
// and at the end, max_steps honoured, failures propagated.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "fake_simulation.hpp"
#include "powdem/control/run.hpp"
#include "powdem/core/error.hpp"

using namespace powdem;
using namespace powdem_control_test;

namespace {

// A controller whose output depends on the state it sees: L = step_count x 1e-6 on x1.
struct CountingController {
    int calls = 0;
    Matrix3<double> operator()(const FakeSimulation& sim) {
        ++calls;
        return diagonal(1e-6 * double(sim.step_count()), 0, 0);
    }
};

struct StopAtStep {
    std::uint64_t target;
    bool operator()(const FakeSimulation& sim) const { return sim.step_count() >= target; }
};

struct RecordingObserver {
    std::vector<std::uint64_t>* seen;
    void operator()(const FakeSimulation& sim) const { seen->push_back(sim.step_count()); }
};

}  // namespace

TEST_CASE("run honours max_steps and observes every N steps and at the end", "[control]") {
    // Proves: with a criterion that never holds, run stops after exactly max_steps steps with
    // outcome step_limit; the observer saw every multiple of observe_every and, last, the final
    // state; the controller was asked once per step, before it, with the state the step starts
    // from (its L is the one the step used).
    FakeSimulation sim;
    CountingController controller;
    std::vector<std::uint64_t> seen;
    const RunResult r = run(sim, controller, [](const FakeSimulation&) { return false; }, 10, RecordingObserver{&seen}, 3);
    REQUIRE(r.steps == 10);
    REQUIRE(r.outcome == RunOutcome::step_limit);
    REQUIRE(sim.steps == 10);
    REQUIRE(controller.calls == 10);
    REQUIRE(seen == std::vector<std::uint64_t>{3, 6, 9, 10});
    for (std::size_t k = 0; k < sim.gradients_used.size(); ++k) {
        INFO("step " << k + 1);
        REQUIRE(sim.gradients_used[k](0, 0) == 1e-6 * double(k));
    }
}

TEST_CASE("run stops on its criterion, asked after each step", "[control]") {
    // Proves: the criterion is checked after every step (the run ends on the step that satisfies
    // it, outcome stopped), and the observer's last call shows that final state. A final step
    // that is itself a multiple of observe_every is observed once, not twice.
    FakeSimulation sim;
    CountingController controller;
    std::vector<std::uint64_t> seen;
    const RunResult r = run(sim, controller, StopAtStep{6}, 100, RecordingObserver{&seen}, 3);
    INFO("observer called " << seen.size() << " times, last at step " << seen.back());
    REQUIRE(r.steps == 6);
    REQUIRE(r.outcome == RunOutcome::stopped);
    REQUIRE(seen == std::vector<std::uint64_t>{3, 6});

    // A criterion already true still lets one step run (it is asked after the step).
    FakeSimulation fresh;
    const RunResult once = run(fresh, controller, [](const FakeSimulation&) { return true; }, 100);
    REQUIRE(once.steps == 1);
    REQUIRE(once.outcome == RunOutcome::stopped);
}

TEST_CASE("run with max_steps = 0 takes no step; observe_every = 0 is refused; failures propagate", "[control]") {
    FakeSimulation sim;
    std::vector<std::uint64_t> seen;
    const RunResult none = run(sim, CountingController{}, StopAtStep{5}, 0, RecordingObserver{&seen}, 1);
    REQUIRE(none.steps == 0);
    REQUIRE(none.outcome == RunOutcome::step_limit);
    REQUIRE(seen == std::vector<std::uint64_t>{0});  // the final observation still happens

    REQUIRE_THROWS_AS(run(sim, CountingController{}, StopAtStep{5}, 10, NoObserver{}, 0), invalid_parameter);

    // A failing step (SimulationFailure in the real engine) is not swallowed.
    FakeSimulation failing;
    failing.throw_at_step = 4;
    REQUIRE_THROWS_AS(run(failing, CountingController{}, StopAtStep{100}, 100), std::runtime_error);
    REQUIRE(failing.steps == 3);
}
