// Failure detection: a broken run stops with a SimulationFailure naming the step, the particle
// or contact and the cause, never silently (issue 3, part 10).

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "powdem/contact/concepts.hpp"
#include "powdem/contact/normal_response.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/simulation/simulation_failure.hpp"
#include "simulation_scenes.hpp"

using namespace powdem_sim_test;

namespace {

constexpr double radius = 1e-3;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A user's normal law with a bug: Hertz, except that it returns NaN once the overlap exceeds
// 1 % of the radius (think of a sqrt of a negative number in a hand-written regime switch).
struct NanAboveOnePercent {
    using scalar_type = double;
    using history_type = NoHistory;
    [[nodiscard]] NormalResponse<double> evaluate(double h, const PairProperties<double>& pair, history_type&) const noexcept {
        if (!(h > 0)) return {0.0, 0.0, NormalState::separated};
        if (h > 0.01 * radius) return {std::numeric_limits<double>::quiet_NaN(), 0.0, NormalState::elastic};
        return {Hertz<double>::force(h, pair), Hertz<double>::contact_radius(h, pair), NormalState::elastic};
    }
    [[nodiscard]] double stiffness(double h, const PairProperties<double>& pair, const history_type&) const noexcept {
        return Hertz<double>{}.stiffness(h, pair, NoHistory{});
    }
    [[nodiscard]] double interaction_range(const PairProperties<double>&) const noexcept { return 0.0; }
};
static_assert(NormalLaw<NanAboveOnePercent>);

// Two spheres approaching head-on along x at 2 m/s in a large cell, with a spectator far away.
Lattice head_on_pair() {
    const double side = 20 * radius;
    return Lattice{PeriodicCell<double>::cube(side),
                   {Vector3<double>(5 * radius, 10 * radius, 10 * radius), Vector3<double>(7.1 * radius, 10 * radius, 10 * radius),
                    Vector3<double>(15 * radius, 3 * radius, 3 * radius)},
                   {radius, radius, radius},
                   {0, 0, 0}};
}

template <class Sim>
void launch_head_on(Sim& sim) {
    sim.set_velocity(0, Vector3<double>(1.0, 0, 0));
    sim.set_velocity(1, Vector3<double>(-1.0, 0, 0));
}

}  // namespace

TEST_CASE("Runaway overlap stops the run and names the contact", "[simulation][failure]") {
    // Proves: when some overlap exceeds max_overlap_ratio x the smaller radius, step() throws
    // SimulationFailure(runaway_overlap) naming the two particles of the worst contact (checked:
    // the named pair is the largest overlap of the state left behind, above the limit). A loose
    // Hertz packing compacted far too fast (affine speeds ~1 m/s against a 1 % overlap limit).
    SimulationSettings<double> settings;
    settings.max_overlap_ratio = 0.01;
    auto sim = make_simulation(HertzModel{}, soft_elastic(), monosize_packing(125, 0.35, radius, 9), LocalDamping<double>(0.3), settings);
    sim.set_velocity_gradient(-100.0 * Matrix3<double>::Identity());
    try {
        sim.advance(100000);
        FAIL("no runaway overlap detected");
    } catch (const SimulationFailure& e) {
        const std::string message = e.what();
        INFO(message);
        REQUIRE(e.cause() == FailureCause::runaway_overlap);
        REQUIRE(e.particle() < sim.particles().size());
        REQUIRE(e.other_particle() < sim.particles().size());
        REQUIRE(e.step() == sim.step_count());
        REQUIRE(contains(message, "at the contact of particles " + std::to_string(e.particle()) + " and " +
                                      std::to_string(e.other_particle())));
        REQUIRE(contains(message, "max_overlap_ratio = 0.01"));
        double worst = 0.0, named = -1.0;
        sim.for_each_contact([&](const auto& c) {
            worst = std::max(worst, c.overlap);
            if (c.first == e.particle() && c.second == e.other_particle()) named = c.overlap;
        });
        INFO("named overlap h/R = " << named / radius << ", largest h/R = " << worst / radius);
        REQUIRE(named == worst);
        REQUIRE(named > 0.01 * radius);
    }
}

TEST_CASE("A NaN force from a contact law stops the run with non_finite_state naming the particle", "[simulation][failure]") {
    // Proves: a non-finite force is caught in the step that produced it (before it reaches the
    // positions), reported as non_finite_state at the first affected particle (the pair is 0-1:
    // particle 0), and the spectator (particle 2) is not blamed.
    using Model = ContactModel<NanAboveOnePercent>;
    auto sim = make_simulation(Model{}, soft_elastic(), head_on_pair(), NoDamping<double>{});
    launch_head_on(sim);
    try {
        sim.advance(100000);
        FAIL("the NaN force was not detected");
    } catch (const SimulationFailure& e) {
        const std::string message = e.what();
        INFO(message);
        REQUIRE(e.cause() == FailureCause::non_finite_state);
        REQUIRE(e.particle() == 0);
        REQUIRE(contains(message, "at particle 0"));
        REQUIRE(contains(message, "at step " + std::to_string(e.step())));
        // Positions are still finite: the failure stopped the run before the NaN moved anything.
        for (const auto& x : sim.particles().position) REQUIRE(x.allFinite());
    }
}

TEST_CASE("Non-finite input is rejected: set_velocity, and a NaN velocity smuggled in through restore_state",
          "[simulation][failure]") {
    // Proves: the public setters refuse non-finite values with invalid_parameter, and so does
    // restore_state for a corrupt State (a NaN velocity), naming the particle, before any step
    // could carry it on. (A NaN produced during a run is the NaN-law test above.)
    auto sim = make_simulation(HertzModel{}, soft_elastic(), head_on_pair(), NoDamping<double>{});
    const double nan = std::numeric_limits<double>::quiet_NaN();
    REQUIRE_THROWS_AS(sim.set_velocity(2, Vector3<double>(nan, 0, 0)), invalid_parameter);
    REQUIRE_THROWS_AS(sim.set_velocity_gradient(Matrix3<double>::Constant(nan)), invalid_parameter);

    auto state = sim.capture_state();
    state.particles.velocity[2] = Vector3<double>(0, nan, 0);
    REQUIRE_THROWS_WITH(sim.restore_state(state), Catch::Contains("particle 2") && Catch::Contains("non-finite"));
}

TEST_CASE("An unstable run (step estimate not refreshed while the packing stiffens) stops with energy_blow_up",
          "[simulation][failure]") {
    // Proves: a genuine numerical instability is caught by the energy check. The step is set once
    // (safety 1.0 x the first-contact cap, stiffness at h = 0.05 R) and, with
    // time_step_update_every effectively infinite, never re-estimated while a simple cubic lattice
    // is compacted; the lattice's harmonic limit sqrt(m / k(h)) falls to dt near h = 0.2 R, a
    // zone-boundary mode grows (by ~2x per step) from small random velocities, and the kinetic
    // energy overtakes twice the work done on the packing. max_overlap_ratio is
    // raised to 2 (off, in effect) because the overlap check, which runs first within a step,
    // stops this run too (at h/R ~ 1, in the same step): here the energy check is under test.
    SimulationSettings<double> settings;
    settings.time_step_safety = 1.0;
    settings.time_step_update_every = std::numeric_limits<std::size_t>::max();
    settings.max_overlap_ratio = 2.0;
    auto sim = make_simulation(HertzModel{}, soft_elastic(), simple_cubic(4, 2.02 * radius, radius), NoDamping<double>{}, settings);
    give_random_velocities(sim, 1e-4, 3);
    sim.set_velocity_gradient(-20.0 * Matrix3<double>::Identity());
    const double dt = sim.time_step();
    try {
        sim.advance(100000);
        FAIL("the instability was not detected");
    } catch (const SimulationFailure& e) {
        const double spacing = std::cbrt(sim.cell().volume()) / 4;
        const double h = 2 * radius - spacing;
        const PairProperties<double> pair = make_pair_properties(soft_elastic(), radius, radius);
        const double k = 2 * pair.effective_modulus * std::sqrt(pair.effective_radius * h);
        const double mass = sim.particles().mass[0];
        const double gershgorin = std::sqrt(mass / (3 * k));  // the estimate a refresh would give
        const double harmonic_limit = std::sqrt(mass / k);     // true limit of the static lattice
        INFO(e.what() << "\ndt = " << dt << " s, h/R = " << h / radius << ", dt / estimate = " << dt / gershgorin
                      << ", dt / harmonic limit = " << dt / harmonic_limit << ", kinetic energy " << sim.kinetic_energy()
                      << " J, work " << sim.external_work() << " J");
        REQUIRE(e.cause() == FailureCause::energy_blow_up);
        REQUIRE(contains(e.what(), "kinetic energy"));
        REQUIRE(sim.time_step() == dt);  // never re-estimated: the scenario is what it claims
        // The step had outgrown the estimate a refresh would have given by > 1.5x (1.7 measured)
        // and reached the harmonic limit of the lattice (0.99 measured; the agitated lattice's
        // larger dynamic overlaps are stiffer still).
        REQUIRE(dt > 1.5 * gershgorin);
        REQUIRE(dt > 0.9 * harmonic_limit);
    }
}

TEST_CASE("A cell too small for the interaction range is rejected at construction, and when compaction shrinks it",
          "[simulation][failure]") {
    // Proves: the cell must host the neighbour cutoff 2 r_max + skin + interaction range (skin
    // 0.2 R by default: 2.2 R) below half its smallest width. At construction: invalid_parameter
    // naming the cutoff ("largest interaction distance") and its value. During a run: a cell
    // compacted below it stops with SimulationFailure(neighbour_failure).
    SECTION("construction") {
        const Lattice tiny = simple_cubic(2, 2.0 * radius, radius);  // side 4 R: half-width 2 R < 2.2 R
        try {
            (void)make_simulation(HertzModel{}, soft_elastic(), tiny, NoDamping<double>{});
            FAIL("a 4 R cell was accepted for a 2.2 R cutoff");
        } catch (const invalid_parameter& e) {
            const std::string message = e.what();
            INFO(message);
            REQUIRE(contains(message, "largest interaction distance = 0.0022"));
            REQUIRE(contains(message, "enlarge the cell"));
        }
    }
    SECTION("during compaction") {
        // Side 4.8 R fits (half-width 2.4 R); it reaches 4.4 R before any sphere touches.
        auto sim = make_simulation(HertzModel{}, soft_elastic(), simple_cubic(2, 2.4 * radius, radius), LocalDamping<double>(0.3));
        sim.set_velocity_gradient(-100.0 * Matrix3<double>::Identity());
        try {
            sim.advance(100000);
            FAIL("the cell shrank below the cutoff unnoticed");
        } catch (const SimulationFailure& e) {
            INFO(e.what() << "\nside = " << std::cbrt(sim.cell().volume()) / radius << " R");
            REQUIRE(e.cause() == FailureCause::neighbour_failure);
            REQUIRE(contains(e.what(), "narrower than twice the neighbour cutoff"));
            REQUIRE(std::cbrt(sim.cell().volume()) < 4.41 * radius);
        }
    }
}

TEST_CASE("Releasing the stored energy of a compressed pair is not an energy blow-up", "[simulation][failure]") {
    // Proves: the blow-up budget counts the elastic energy stored in the initial overlaps (besides
    // the work done and the initial kinetic energy): two spheres created overlapping by 2 % of R
    // and left alone (undamped, no deformation) turn ~1.2e-7 J of Hertz energy into motion, a
    // healthy run that must not stop. (Before the budget counted stored energy, this stopped at
    // step 1; any simulation built from a compacted state was hit.) The total energy after the
    // release is conserved to the second-order error of the default step (0.2 x critical): 5e-3
    // (measured 1.5e-3; the gas test measures up to 2e-3 at this step).
    const double side = 10 * radius;
    const Vector3<double> x0(0.5 * side, 0.5 * side, 0.5 * side);
    Lattice pair{PeriodicCell<double>::cube(side), {x0, Vector3<double>(x0 + Vector3<double>(1.98 * radius, 0, 0))},
                 {radius, radius}, {0, 0}};
    auto sim = make_simulation(HertzModel{}, soft_elastic(), pair, NoDamping<double>{});
    const double e0 = total_energy(sim);
    REQUIRE_NOTHROW(sim.advance(200));
    INFO("total energy " << e0 << " J -> " << total_energy(sim) << " J, kinetic " << sim.kinetic_energy() << " J");
    REQUIRE(sim.contacts_in_touch() == 0);  // released: the spheres have flown apart
    REQUIRE(total_energy(sim) == Approx(e0).epsilon(5e-3));
}
