// InertialNumberRate (the quasi-static compaction's rate) and the capped second phase of Eq. 23,
// on fake simulations whose stress and particles are set by hand.

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <vector>

#include "fake_simulation.hpp"
#include "powdem/control/inertial_number_rate.hpp"
#include "powdem/control/strain_rate_control.hpp"
#include "powdem/core/error.hpp"

using namespace powdem;
using namespace powdem_control_test;

namespace {

// The particle view InertialNumberRate reads: masses, radii and the solid volume.
struct FakeParticles {
    std::vector<double> mass, radius;
    [[nodiscard]] std::size_t size() const { return mass.size(); }
    [[nodiscard]] double solid_volume() const {
        double v = 0;
        for (const double r : radius) v += 4.0 / 3.0 * std::numbers::pi * r * r * r;
        return v;
    }
};

struct FakeGranularSimulation : FakeSimulation {
    FakeParticles p;
    [[nodiscard]] const FakeParticles& particles() const { return p; }
};

// Two spheres of radius 1e-4 and 2e-4 m with the solid density 8000 kg/m^3.
FakeGranularSimulation two_spheres() {
    FakeGranularSimulation sim;
    for (const double r : {1e-4, 2e-4}) {
        sim.p.radius.push_back(r);
        sim.p.mass.push_back(8000 * 4.0 / 3.0 * std::numbers::pi * r * r * r);
    }
    return sim;
}

}  // namespace

TEST_CASE("InertialNumberRate keeps I = rate d sqrt(rho / P) at I* between its bounds", "[control]") {
    // Proves: the rate is I* sqrt(P / rho) / d with rho the mass over the solid volume and d the
    // mean diameter (3e-4 m here), so the inertial number computed back from it is I*; it is
    // clamped to [min_rate, max_rate] (a gas at P = 0 and a tensile P run at min_rate); it
    // compacts (negative L) isostatically or along x3 with the base's shape. Tolerances: a few
    // roundings in a square root and two divisions (1e-14 relative).
    auto sim = two_spheres();
    InertialNumberRate iso(IsostaticRate<double>{}, 1e-3, 1.0, 300.0);
    sim.sigma = diagonal(1e6, 1e6, 1e6);
    const double expected = 1e-3 * std::sqrt(1e6 / 8000.0) / 3e-4;  // 37.3 1/s
    const Matrix3<double> l = iso(sim);
    INFO("L = \n" << l);
    CHECK(l(0, 0) == Approx(-expected).epsilon(1e-14));
    REQUIRE(l.isApprox(l(0, 0) * Matrix3<double>::Identity(), 0.0));
    CHECK(-l(0, 0) * 3e-4 * std::sqrt(8000.0 / 1e6) == Approx(1e-3).epsilon(1e-14));  // I back from the rate

    sim.sigma.setZero();  // a gas: no static pressure
    CHECK(iso(sim)(0, 0) == -1.0);
    sim.sigma = diagonal(-1e6, -1e6, -1e6);  // tension: the same floor
    CHECK(iso(sim)(0, 0) == -1.0);
    sim.sigma = diagonal(1e12, 1e12, 1e12);  // far above jamming: the cap
    CHECK(iso(sim)(0, 0) == -300.0);

    InertialNumberRate die(ClosedDieRate<double>{}, 1e-3, 1.0, 300.0);
    sim.sigma = diagonal(1e6, 1e6, 1e6);
    REQUIRE(die(sim) == diagonal(0, 0, iso(sim)(0, 0)));

    REQUIRE_THROWS_AS(InertialNumberRate(IsostaticRate<double>{}, 0.0, 1.0, 300.0), invalid_parameter);
    REQUIRE_THROWS_AS(InertialNumberRate(IsostaticRate<double>{}, 1e-3, 0.0, 300.0), invalid_parameter);
    REQUIRE_THROWS_AS(InertialNumberRate(IsostaticRate<double>{}, 1e-3, 10.0, 5.0), invalid_parameter);  // max below min
}

TEST_CASE("NonProportionalUnloading, capped second phase: x3 unloads whenever |s33| is back above the switch ratio", "[control]") {
    // Proves: before the switch, capped and slow are the same (x3 alone); after it, x3 runs at e0
    // while |s33| >= 0.7 min(|s11|, |s22|) and at slow_fraction e0 below, and x1, x2 always at e0;
    // the phase never returns to x3 alone.
    const double e0 = 1e-3;
    NonProportionalUnloading<double> capped(e0, 0.05, AxialSecondPhase::capped);
    FakeSimulation sim;
    sim.sigma = diagonal(40e6, 50e6, 100e6);
    REQUIRE(capped(sim) == diagonal(0, 0, e0));
    sim.sigma(2, 2) = 20e6;  // below 0.7 x 40e6: the switch
    REQUIRE(capped(sim) == diagonal(e0, e0, 0.05 * e0));
    REQUIRE_FALSE(capped.axial_phase);
    sim.sigma(2, 2) = 28e6;  // back at the threshold: x3 unloads at e0 with x1, x2
    REQUIRE(capped(sim) == diagonal(e0, e0, e0));
    sim.sigma(2, 2) = 27e6;
    REQUIRE(capped(sim) == diagonal(e0, e0, 0.05 * e0));
    REQUIRE_FALSE(capped.axial_phase);

    NonProportionalUnloading<double> slow(e0, 0.05);  // the default: slow throughout the second phase
    sim.sigma = diagonal(40e6, 50e6, 20e6);
    REQUIRE(slow(sim) == diagonal(e0, e0, 0.05 * e0));
    sim.sigma(2, 2) = 100e6;
    REQUIRE(slow(sim) == diagonal(e0, e0, 0.05 * e0));
}
