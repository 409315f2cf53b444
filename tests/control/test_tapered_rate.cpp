// TaperedRate: the unloading and tension taper of the paper's protocol (full rate above 0.1 P0,
// in proportion to the load below, never below final_fraction of the full rate).

#include <catch2/catch.hpp>

#include "fake_simulation.hpp"
#include "powdem/control/controller.hpp"
#include "powdem/control/strain_rate_control.hpp"
#include "powdem/control/tapered_rate.hpp"
#include "powdem/core/error.hpp"

using namespace powdem;
using namespace powdem_control_test;

static_assert(Controller<TaperedRate<IsostaticRate<double>>, FakeSimulation>);

TEST_CASE("TaperedRate: full rate above 0.1 P0, proportional below, floored at final_fraction", "[control]") {
    // Proves the taper's three regimes on exact values: P0 = 10 MPa, so 0.1 P0 = 1 MPa; at 0.5 MPa
    // the rate is half; at 1 kPa the proportional value (1e-3) is below the floor 0.01.
    TaperedRate<IsostaticRate<double>> taper(IsostaticRate<double>{}, 300.0, 10e6, 0.01);
    FakeSimulation sim;
    struct Case { double p, rate; };
    for (const Case c : {Case{10e6, 300.0}, Case{1e6, 300.0}, Case{0.5e6, 150.0}, Case{0.1e6, 30.0}, Case{1e3, 3.0}, Case{-5e5, 3.0}}) {
        sim.sigma = diagonal(c.p, c.p, c.p);
        const Matrix3<double> l = taper(sim);
        INFO("P = " << c.p << " Pa: L_xx = " << l(0, 0));
        REQUIRE(l(0, 0) == Approx(c.rate).epsilon(1e-14));  // a product and a quotient of exact values: rounding only
        REQUIRE(l(1, 1) == l(0, 0));
        REQUIRE(l(0, 1) == 0.0);
    }
}

TEST_CASE("TaperedRate in tension uses the load -P; its base keeps its own state (Eq. 23)", "[control]") {
    TaperedRate<IsostaticRate<double>> pull(IsostaticRate<double>{}, 300.0, 10e6, 0.01, -1);
    FakeSimulation sim;
    sim.sigma = diagonal(-0.5e6, -0.5e6, -0.5e6);  // tensile: load 0.5 MPa, half the rate
    REQUIRE(pull(sim)(2, 2) == Approx(150.0).epsilon(1e-14));
    sim.sigma = diagonal(0.5e6, 0.5e6, 0.5e6);  // compressive in tension: the floor
    REQUIRE(pull(sim)(2, 2) == Approx(3.0).epsilon(1e-14));

    // Eq. 23 under the taper: the axial phase at the full rate, then x1, x2 at the tapered rate.
    TaperedRate<NonProportionalUnloading<double>> eq23(NonProportionalUnloading<double>(1.0), 300.0, 10e6, 0.01);
    sim.sigma = diagonal(4e6, 4e6, 5e6);
    Matrix3<double> l = eq23(sim);
    REQUIRE(l(2, 2) == 300.0);  // P = 13/3 MPa > 0.1 P0: the full rate, x3 alone
    REQUIRE(l(0, 0) == 0.0);
    REQUIRE(eq23.base.state().axial_phase);
    sim.sigma = diagonal(0.5e6, 0.5e6, 0.2e6);  // P = 0.4 MPa: 0.4 of the rate; |s33| < 0.7 min: phase switches
    l = eq23(sim);
    INFO("L = " << l.diagonal().transpose());
    REQUIRE_FALSE(eq23.base.state().axial_phase);
    REQUIRE(l(0, 0) == Approx(120.0).epsilon(1e-14));
    REQUIRE(l(2, 2) == Approx(0.05 * 120.0).epsilon(1e-14));
}

TEST_CASE("TaperedRate refuses a non-positive rate or reference and a final fraction outside (0, 1]", "[control]") {
    REQUIRE_THROWS_AS(TaperedRate<IsostaticRate<double>>(IsostaticRate<double>{}, 0.0, 1e6, 0.01), invalid_parameter);
    REQUIRE_THROWS_AS(TaperedRate<IsostaticRate<double>>(IsostaticRate<double>{}, 1.0, 0.0, 0.01), invalid_parameter);
    REQUIRE_THROWS_AS(TaperedRate<IsostaticRate<double>>(IsostaticRate<double>{}, 1.0, 1e6, 0.0), invalid_parameter);
    REQUIRE_THROWS_AS(TaperedRate<IsostaticRate<double>>(IsostaticRate<double>{}, 1.0, 1e6, 1.5), invalid_parameter);
    REQUIRE_THROWS_AS(TaperedRate<IsostaticRate<double>>(IsostaticRate<double>{}, 1.0, 1e6, 0.5, 2), invalid_parameter);
}
