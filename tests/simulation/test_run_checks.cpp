// The parts the engine is assembled from, on their own: the checks return what they found (or
// nothing) instead of throwing, the energy budget adds the stress power, and the step choice
// follows the critical step. Each check is probed on both sides of its threshold.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "powdem/simulation/energy_budget.hpp"
#include "powdem/simulation/run_checks.hpp"
#include "powdem/simulation/time_step_control.hpp"

using namespace powdem;

TEST_CASE("check_overlap reports the worst contact above the threshold only", "[simulation]") {
    REQUIRE_FALSE(check_overlap(0.5, 3, 4, 0.5).has_value());  // at the threshold: still allowed
    const auto report = check_overlap(0.51, 3, 4, 0.5);
    REQUIRE(report.has_value());
    INFO(report->detail);
    REQUIRE(report->cause == FailureCause::runaway_overlap);
    REQUIRE(report->particle == 3);
    REQUIRE(report->other == 4);
    REQUIRE_THAT(report->detail, Catch::Contains("0.51") && Catch::Contains("max_overlap_ratio = 0.5"));
    // The engine turns the report into the exception, at its step.
    const SimulationFailure failure(*report, 17);
    REQUIRE(failure.step() == 17);
    REQUIRE_THAT(std::string(failure.what()), Catch::Contains("step 17") && Catch::Contains("particles 3 and 4"));
}

TEST_CASE("check_finite_state searches the particles only when the kinetic energy is not finite", "[simulation]") {
    Particles<double> p;
    for (int i = 0; i < 4; ++i) p.add(Vector3<double>(i, 0, 0), 1.0, 1.0, 0);
    REQUIRE_FALSE(check_finite_state(p, 1.0).has_value());
    p.force[2] = Vector3<double>(std::numeric_limits<double>::quiet_NaN(), 0, 0);
    // A finite kinetic energy proves the kicked velocities finite: no search (and no report).
    REQUIRE_FALSE(check_finite_state(p, 1.0).has_value());
    const auto report = check_finite_state(p, std::numeric_limits<double>::infinity());
    REQUIRE(report.has_value());
    REQUIRE(report->cause == FailureCause::non_finite_state);
    REQUIRE(report->particle == 2);
}

TEST_CASE("The energy budget adds the stress power and bounds the kinetic energy", "[simulation]") {
    EnergyBudget<double> budget;
    budget.start(2.0, 0.5);
    // Compression (L = -I) against a compressive virial diag(3): work in = 3 * 3 * dt.
    const Matrix3<double> virial = 3.0 * Matrix3<double>::Identity();
    budget.add_stress_power(virial, -Matrix3<double>::Identity(), 0.25);
    REQUIRE(budget.external_work() == 2.25);  // exact: sums and products of quarters
    REQUIRE(budget.allowance(2.0) == 2.0 * (2.25 + 2.0) + 0.5);
    REQUIRE_FALSE(check_energy_budget(9.0, budget, 2.0).has_value());  // at the allowance
    const auto report = check_energy_budget(9.01, budget, 2.0);
    REQUIRE(report.has_value());
    REQUIRE(report->cause == FailureCause::energy_blow_up);
    REQUIRE_FALSE(check_energy_budget(1e300, budget, std::numeric_limits<double>::infinity()).has_value());  // off
    // Work done by the packing (expansion) does not raise the budget below the initial energy.
    EnergyBudget<double> expanding;
    expanding.start(2.0, 0.0);
    expanding.add_stress_power(virial, Matrix3<double>::Identity(), 1.0);
    REQUIRE(expanding.external_work() == -9.0);
    REQUIRE(expanding.allowance(2.0) == 4.0);
}

TEST_CASE("choose_time_step follows the critical step, or reports a fixed step above it", "[simulation]") {
    double dt = 0.0;
    REQUIRE_FALSE(choose_time_step(0.0, 0.2, 1e-6, dt).has_value());
    REQUIRE(dt == 0.2 * 1e-6);  // adaptive: the safety fraction of the critical step
    dt = 5e-7;
    REQUIRE_FALSE(choose_time_step(5e-7, 0.2, 1e-6, dt).has_value());
    REQUIRE(dt == 5e-7);  // fixed and below: kept
    const auto report = choose_time_step(5e-7, 0.2, 4e-7, dt);
    REQUIRE(report.has_value());
    REQUIRE(report->cause == FailureCause::time_step_above_critical);
    REQUIRE(dt == 5e-7);  // a fixed step is never changed behind the user's back
}
