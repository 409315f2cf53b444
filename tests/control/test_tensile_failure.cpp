// TensileFailure and SettleHold: the stop criteria of the paper's tension, on scripted pressures.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

#include "fake_simulation.hpp"
#include "powdem/control/settle_hold.hpp"
#include "powdem/control/stop_criterion.hpp"
#include "powdem/control/tensile_failure.hpp"
#include "powdem/core/error.hpp"

using namespace powdem;
using namespace powdem_control_test;

static_assert(StopCriterion<TensileFailure, FakeSimulation>);
static_assert(StopCriterion<SettleHold, FakeSimulation>);

namespace {

// Feeds pressures (one per step, steps 1, 2, ...) to criterion until it stops; returns that step (0: never).
template <class C>
std::uint64_t feed(C& criterion, FakeSimulation& sim, const std::vector<double>& pressures) {
    for (double p : pressures) {
        ++sim.steps;
        sim.sigma = diagonal(p, p, p);
        if (criterion(sim)) return sim.steps;
    }
    return 0;
}

}  // namespace

TEST_CASE("TensileFailure: pf is the raw minimum once the smoothed pressure passed its own", "[control]") {
    // Proves, with smoothing over 1 step (smoothed = raw, every value exact): small fluctuations
    // within the threshold (-50 Pa > -100 Pa) neither count as pf nor stop the run; the raw
    // minimum -3000 Pa at step 6 is pf, with D and Z read there; the run stops at the first
    // pressure above half of the minimum (-1400 Pa at step 9, -1600 at step 8 is not yet).
    TensileFailure t(TensileFailureParameters{1, 0.1, 0.03});
    t.begin(100, 6.0, 2.0);  // the fake cell: V = 1 / D = 2
    FakeSimulation sim;
    sim.z = 5.0;
    const std::vector<double> p = {20, -50, 10, -1000, -2900, -3000, -2500, -1600, -1400, -500};
    const std::uint64_t stopped = feed(t, sim, p);
    INFO("stopped at step " << stopped << ", pf " << t.failure_pressure() << " at step " << t.failure_step());
    REQUIRE(stopped == 9);
    REQUIRE(t.reason() == TensileStop::passed_minimum);
    REQUIRE(t.failure_pressure() == 3000.0);
    REQUIRE(t.failure_step() == 6);
    REQUIRE(t.coordination_at_failure() == 5.0);
    REQUIRE(t.density_at_failure() == 0.5);
    REQUIRE(to_string(t.reason()) == "the pressure passed its minimum");
}

TEST_CASE("TensileFailure: a minimum within the threshold does not count; the caps stop the run", "[control]") {
    // Proves: a dip to -90 Pa against a threshold of 100 Pa never counts (pf stays 0) and the
    // criterion goes on; contact loss to 0.1 x Z_ref stops it; so does a volume strain past the cap.
    TensileFailure t;  // smoothing 100
    t.begin(100, 6.0, 2.0);
    FakeSimulation sim;
    sim.density = 0.5;  // V = 2 = reference: no volume strain
    REQUIRE(feed(t, sim, std::vector<double>(300, -90.0)) == 0);
    REQUIRE(t.failure_pressure() == 0.0);
    sim.z = 0.6;        // = 0.1 x 6
    REQUIRE(feed(t, sim, {-90.0}) == 301);
    REQUIRE(t.reason() == TensileStop::contacts_lost);

    TensileFailure cap;
    cap.begin(100, 6.0, 2.0);
    sim.z = 5.0;
    sim.density = 0.5 * std::exp(-0.031);  // ln(V / V_ref) = 0.031 > 0.03
    REQUIRE(feed(cap, sim, {0.0}) > 0);
    REQUIRE(cap.reason() == TensileStop::volume_strain_cap);
    REQUIRE_THROWS_AS(cap.begin(-1, 6.0, 2.0), invalid_parameter);
    REQUIRE_THROWS_AS(TensileFailure(TensileFailureParameters{0.5, 0.1, 0.03}), invalid_parameter);
}

TEST_CASE("SettleHold stops after its steps and records the pressure range over the second half", "[control]") {
    SettleHold hold;
    hold.steps = 10;
    FakeSimulation sim;
    // Steps 1-5 (first half) swing by 1 kPa and are ignored; steps 6-10 span -3 .. 4 Pa.
    const std::uint64_t stopped = feed(hold, sim, {1000, -1000, 500, -500, 0, 1, -3, 4, 2, 0});
    INFO("stopped at " << stopped << ", range " << hold.pressure_range());
    REQUIRE(stopped == 10);
    REQUIRE(hold.pressure_range() == 7.0);
}

TEST_CASE("Stateful criteria continue from their plain-data state with the same decisions", "[control]") {
    // Proves the checkpoint contract: run a scripted tension for 150 steps, save state(), rebuild a
    // fresh criterion from it and feed both the same remaining steps: same stop step, same pf,
    // same state. Likewise for SettleHold and PassPressureMinimum.
    std::vector<double> p;
    for (int k = 0; k < 600; ++k) p.push_back(-2000.0 * std::sin(k / 120.0) + 30.0 * std::sin(k * 1.7));
    const std::vector<double> head(p.begin(), p.begin() + 150), tail(p.begin() + 150, p.end());

    TensileFailure a;
    a.begin(100, 6.0, 2.0);
    FakeSimulation sa;
    REQUIRE(feed(a, sa, head) == 0);
    TensileFailure b;
    b.restore(a.state());
    FakeSimulation sb = sa;
    const std::uint64_t stop_a = feed(a, sa, tail), stop_b = feed(b, sb, tail);
    INFO("stopped at " << stop_a << " and " << stop_b);
    REQUIRE(stop_a > 150);
    REQUIRE(stop_a == stop_b);
    REQUIRE(a.failure_pressure() == b.failure_pressure());
    REQUIRE(a.failure_step() == b.failure_step());
    REQUIRE(a.failure_pressure() > 1900.0);  // the minimum of the script is near -2000 - 30 Pa

    SettleHold h1;
    h1.steps = 400;
    FakeSimulation s1;
    REQUIRE(feed(h1, s1, std::vector<double>(p.begin(), p.begin() + 250)) == 0);
    SettleHold h2;
    h2.steps = 400;
    h2.restore(h1.state());
    FakeSimulation s2 = s1;
    REQUIRE(feed(h1, s1, tail) == feed(h2, s2, tail));
    REQUIRE(h1.pressure_range() == h2.pressure_range());

    PassPressureMinimum<double> m1;
    m1.smoothing_steps = 10;
    FakeSimulation t1;
    feed(m1, t1, head);
    PassPressureMinimum<double> m2;
    m2.smoothing_steps = 10;
    m2.restore(m1.state());
    FakeSimulation t2 = t1;
    REQUIRE(feed(m1, t1, tail) == feed(m2, t2, tail));
    REQUIRE(m1.minimum == m2.minimum);
}
