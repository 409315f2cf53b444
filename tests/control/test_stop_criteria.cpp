// Stop criteria: target density, zero stress, the pressure minimum of a tensile test and loss of
// contacts, on a fake simulation driven through prescribed states.

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "fake_simulation.hpp"
#include "powdem/control/stop_criteria.hpp"
#include "powdem/core/error.hpp"

using namespace powdem;
using namespace powdem_control_test;

TEST_CASE("ReachRelativeDensity stops at D >= target and validates the target", "[control]") {
    // Proves: the comparison is inclusive (a run that lands exactly on the target stops there) and
    // a target outside (0, 1) is refused.
    const ReachRelativeDensity<double> stop(0.7);
    FakeSimulation sim;
    sim.density = std::nextafter(0.7, 0.0);
    REQUIRE_FALSE(stop(sim));
    sim.density = 0.7;
    REQUIRE(stop(sim));
    REQUIRE_THROWS_AS(ReachRelativeDensity<double>(1.0), invalid_parameter);
    REQUIRE_THROWS_AS(ReachRelativeDensity<double>(0.0), invalid_parameter);
}

TEST_CASE("ReachZeroStress stops at zero mean pressure, or at zero of a chosen component", "[control]") {
    // Proves: the default looks at P = tr(sigma)/3, component k at sigma_kk alone; both stop at
    // <= 0 (zero counts as reached).
    FakeSimulation sim;
    sim.sigma = diagonal(3e6, -1e6, -1e6);  // P = +1/3 MPa, sigma_22 already tensile
    REQUIRE_FALSE(ReachZeroStress<double>{}(sim));
    REQUIRE(ReachZeroStress<double>{2}(sim));
    REQUIRE_FALSE(ReachZeroStress<double>{0}(sim));
    sim.sigma = diagonal(2e6, -1e6, -1e6);  // P = 0 exactly
    REQUIRE(ReachZeroStress<double>{}(sim));
}

TEST_CASE("PassPressureMinimum records the tensile failure pressure at the extremum", "[control]") {
    // Proves: through a tension test's pressure history (compressive, down through zero to a
    // minimum of -3 MPa at step 6, then recovering) the criterion keeps the most negative value
    // and its step, reports pf = 3 MPa, does not stop before the minimum nor while compressive,
    // and stops at the first state after it above recovered_fraction x minimum (-1.5 MPa).
    const std::vector<double> pressures = {2e6, 1e6, 0.0, -1e6, -2e6, -2.9e6, -3e6, -2.5e6, -1.6e6, -1.4e6, -0.5e6};
    PassPressureMinimum<double> stop;
    FakeSimulation sim;
    std::size_t stopped_at = 0;
    for (std::size_t k = 0; k < pressures.size(); ++k) {
        sim.steps = k;
        sim.sigma = diagonal(pressures[k], pressures[k], pressures[k]);
        if (stop(sim)) {
            stopped_at = k;
            break;
        }
    }
    INFO("stopped at " << stopped_at << ", minimum " << stop.minimum << " at step " << stop.minimum_step);
    REQUIRE(stopped_at == 9);  // -1.4 MPa > -1.5 MPa; -1.6 MPa (step 8) is not yet
    REQUIRE(stop.minimum_step == 6);
    REQUIRE(stop.failure_pressure() == 3e6);
}

TEST_CASE("LoseContacts stops when Z falls to the given fraction of its reference", "[control]") {
    const LoseContacts<double> stop(6.0, 0.5);
    FakeSimulation sim;
    sim.z = std::nextafter(3.0, 4.0);
    REQUIRE_FALSE(stop(sim));  // just above half of 6
    sim.z = 3.0;
    REQUIRE(stop(sim));        // at it: inclusive, so that a reference of 0 can still fire at Z = 0
    const LoseContacts<double> from_none(0.0, 0.5);
    sim.z = 0.0;
    REQUIRE(from_none(sim));
    REQUIRE_THROWS_AS(LoseContacts<double>(6.0, 1.0), invalid_parameter);
    REQUIRE_THROWS_AS(LoseContacts<double>(-1.0, 0.5), invalid_parameter);
}
