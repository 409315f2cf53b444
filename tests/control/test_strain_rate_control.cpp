// Strain-rate controllers: constant paths, Eq. 22 (proportional unloading), Eq. 23
// (non-proportional unloading with its phase switch) and the stress servo, on a fake simulation
// whose stress is set by hand.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "fake_simulation.hpp"
#include "powdem/control/strain_rate_control.hpp"
#include "powdem/core/error.hpp"

using namespace powdem;
using namespace powdem_control_test;

TEST_CASE("isostatic and closed_die give the documented constant gradients", "[control]") {
    // Proves: isostatic(rate) is rate I, closed_die(rate) is rate along x3 only, whatever the
    // state, and a non-finite rate is refused.
    FakeSimulation sim;
    sim.sigma = diagonal(1e6, 2e6, 3e6);
    REQUIRE(isostatic(-1e-3)(sim) == Matrix3<double>(-1e-3 * Matrix3<double>::Identity()));
    REQUIRE(closed_die(-2e-3)(sim) == diagonal(0, 0, -2e-3));
    REQUIRE_THROWS_AS(isostatic(std::numeric_limits<double>::quiet_NaN()), invalid_parameter);
    REQUIRE_THROWS_AS(closed_die(std::numeric_limits<double>::infinity()), invalid_parameter);
}

TEST_CASE("ProportionalUnloading (Eq. 22): rates e0 |s_ii / max_j |s_jj||", "[control]") {
    // Proves: the most loaded direction unloads at e0 and the others in proportion to the
    // magnitude of their normal stress; shear stresses play no part; a stress-free state gives
    // L = 0 (no division by zero). Exact: one division and one product per entry (1 ulp).
    const double e0 = 1e-4;
    const ProportionalUnloading<double> control(e0);
    FakeSimulation sim;
    sim.sigma = diagonal(30e6, 20e6, -10e6);
    sim.sigma(0, 1) = sim.sigma(1, 0) = 50e6;  // larger than any normal stress: must be ignored
    const Matrix3<double> l = control(sim);
    INFO("L = \n" << l);
    CHECK(l(0, 0) == Approx(e0).epsilon(1e-15));
    CHECK(l(1, 1) == Approx(e0 * 2.0 / 3.0).epsilon(1e-15));
    CHECK(l(2, 2) == Approx(e0 / 3.0).epsilon(1e-15));  // |-10| / 30: magnitudes, a tensile s_33 too
    REQUIRE(l.isDiagonal(0.0));

    sim.sigma.setZero();
    REQUIRE(control(sim).isZero(0.0));
    REQUIRE_THROWS_AS(ProportionalUnloading<double>(0.0), invalid_parameter);
}

TEST_CASE("NonProportionalUnloading (Eq. 23) switches exactly when |s33| < 0.7 min(|s11|, |s22|)", "[control]") {
    // Proves: while |s33| >= 0.7 min(|s11|, |s22|) only x3 unloads (L = e0 e3 e3); the first state
    // strictly below the threshold switches to x1, x2 at e0 and x3 at slow_fraction e0, and the
    // switch is permanent (a later rise of s33 does not bring the axial phase back). The boundary
    // is tested to the ulp: at equality no switch, one ulp below it switches.
    const double e0 = 2e-4;
    NonProportionalUnloading<double> control(e0, 0.05);
    FakeSimulation sim;
    const double s11 = -40e6, s22 = 30e6;  // signs do not matter: magnitudes are compared
    const double threshold = control.switch_ratio * std::min(std::abs(s11), std::abs(s22));
    sim.sigma = diagonal(s11, s22, 100e6);
    REQUIRE(control(sim) == diagonal(0, 0, e0));
    REQUIRE(control.axial_phase);

    sim.sigma(2, 2) = threshold;  // equality: still axial
    REQUIRE(control(sim) == diagonal(0, 0, e0));
    REQUIRE(control.axial_phase);

    sim.sigma(2, 2) = std::nextafter(threshold, 0.0);  // one ulp below: switch
    const Matrix3<double> after = control(sim);
    INFO("L after the switch = \n" << after);
    REQUIRE_FALSE(control.axial_phase);
    REQUIRE(after(0, 0) == e0);
    REQUIRE(after(1, 1) == e0);
    REQUIRE(after(2, 2) == Approx(0.05 * e0).epsilon(1e-15));

    sim.sigma(2, 2) = 100e6;  // the switch is permanent
    REQUIRE(control(sim) == after);
    REQUIRE_FALSE(control.axial_phase);
}

TEST_CASE("StressServo clamps its rate and drives the stress to its target", "[control]") {
    // Proves: the rate is gain (sigma_ii - target_i), clamped to +-max_rate (compressive excess
    // expands the cell: positive rate); uncontrolled directions keep their fixed rate. Driving a
    // linear elastic fake (d sigma_ii / dt = -K L_ii) it first moves at the clamp (sigma falls
    // linearly at K max_rate), then relaxes exponentially with tau = 1 / (K gain) onto the target.
    const double gain = 1e-9, max_rate = 1e-3;  // 1/(Pa s), 1/s
    StressServo<double> servo(Vector3<double>(10e6, 10e6, 0.0), gain, max_rate);
    servo.controlled = Eigen::Matrix<bool, 3, 1>(true, true, false);
    servo.fixed_rate = Vector3<double>(0, 0, -5e-4);

    FakeSimulation sim;
    sim.sigma = diagonal(10e6 + 2e6, 10e6 + 1e5, 50e6);
    Matrix3<double> l = servo(sim);
    INFO("L = \n" << l);
    REQUIRE(l(0, 0) == max_rate);                                // gain x 2e6 = 2e-3, clamped
    REQUIRE(l(1, 1) == Approx(gain * 1e5).epsilon(1e-12));       // 1e-4, below the clamp
    REQUIRE(l(2, 2) == -5e-4);                                   // uncontrolled
    sim.sigma(0, 0) = 10e6 - 5e6;                                // tensile excess: contract, clamped
    REQUIRE(servo(sim)(0, 0) == -max_rate);

    // Closed loop. K = 1e10 Pa: tau = 1/(K gain) = 0.1 s; dt = 1e-3 s (100 steps per tau).
    FakeSimulation loop;
    loop.modulus = 1e10;
    loop.dt = 1e-3;
    loop.sigma = diagonal(10e6 + 3e6, 10e6 - 0.5e6, 0.0);
    for (int k = 0; k < 1000; ++k) {
        loop.set_velocity_gradient(servo(loop));
        loop.step();
        if (k == 9) {
            // Clamped for the first steps: x1 starts 3 MPa high, gain x 3e6 = 3e-3 > max_rate, and
            // falls by K max_rate dt = 1e4 Pa per step while the error exceeds max_rate / gain = 1 MPa.
            REQUIRE(loop.sigma(0, 0) == Approx(10e6 + 3e6 - 10 * 1e4).epsilon(1e-12));
        }
    }
    INFO("after 1000 steps: sigma = " << loop.sigma.diagonal().transpose());
    // The clamp phase takes 200 steps (2 tau); then each step multiplies the error by
    // 1 - K gain dt = 0.99: x1 ends 1 MPa x 0.99^800 = 3e2 Pa off, x2 0.5 MPa x 0.99^1000 = 22 Pa;
    // 1e-4 of the target (1e3 Pa) bounds both.
    REQUIRE(loop.sigma(0, 0) == Approx(10e6).epsilon(1e-4));
    REQUIRE(loop.sigma(1, 1) == Approx(10e6).epsilon(1e-4));
    // Uncontrolled x3 followed its fixed rate: -5e-4 /s compacts it by K 5e-4 dt = 5e3 Pa per step.
    REQUIRE(loop.sigma(2, 2) == Approx(1000 * 5e3).epsilon(1e-12));
}
