// Stability of the explicit step: the critical step estimate (Gershgorin bound over the contact
// stiffnesses), bounded runs below it, and refusal of a fixed time step above it.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "powdem/contact/pair_properties.hpp"
#include "powdem/control/run.hpp"
#include "powdem/control/stop_criteria.hpp"
#include "powdem/control/strain_rate_control.hpp"
#include "powdem/simulation/simulation_failure.hpp"
#include "simulation_scenes.hpp"

using namespace powdem_sim_test;

namespace {

constexpr double radius = 1e-3;

double sphere_mass(const Material<double>& m) { return m.mass_density * 4.0 / 3.0 * std::numbers::pi * std::pow(radius, 3); }

// A frictionless Hertz packing of 125 spheres compacted with local damping past jamming to
// D = 0.70 (h ~ 0.03 R) and left to settle: a dense elastic solid with ~470 contacts.
Packing<double> dense_elastic_packing() {
    const Packing<double> loose = monosize_packing(125, 0.35, radius, 21);
    auto sim = make_simulation(HertzModel{}, soft_elastic(), loose, LocalDamping<double>(0.3));
    run(sim, isostatic(-20.0), ReachRelativeDensity<double>(0.70), 1000000);
    sim.set_velocity_gradient(Matrix3<double>::Zero());
    sim.advance(2000);
    return {sim.cell(), sim.particles().position, sim.particles().radius, sim.particles().species};
}

}  // namespace

TEST_CASE("Critical step of a compressed simple cubic lattice is the Gershgorin bound sqrt(m / (3 k))",
          "[simulation][stability]") {
    // Proves: the estimate is the Gershgorin bound of critical_time_step.hpp evaluated on the live
    // contacts: six contacts of Hertz stiffness k = 2 E_pq sqrt(r_pq h) per sphere of mass m give
    // omega_max^2 <= 6 k (1/m + 1/m), dt = 2 / sqrt(12 k / m) = sqrt(m / (3 k)). The true limit of
    // the lattice (zone-boundary longitudinal mode, omega^2 = 4 k / m) is sqrt(m / k): the estimate
    // is safe by sqrt(3). With mass scaling f the step grows by sqrt(f). h = 0.04 R, so that the
    // contacts, not the first-contact cap (stiffness at 0.05 R, applies below h ~ 0.022 R), set it.
    // Tolerance 1e-12: rounding of h.
    const Material<double> material = soft_elastic();
    const double h = 0.04 * radius;
    const PairProperties<double> pair = make_pair_properties(material, radius, radius);
    const double k = 2 * pair.effective_modulus * std::sqrt(pair.effective_radius * h);
    for (const double scaling : {1.0, 100.0}) {
        SimulationSettings<double> settings;
        settings.mass_scaling = scaling;
        auto sim = make_simulation(HertzModel{}, material, simple_cubic(4, 2 * radius - h, radius), NoDamping<double>{}, settings);
        const double expected = std::sqrt(scaling * sphere_mass(material) / (3 * k));
        INFO("mass scaling " << scaling << ": critical = " << sim.critical_time_step() << " s, expected " << expected << " s");
        REQUIRE(sim.critical_time_step() == Approx(expected).epsilon(1e-12));
        // Adaptive step: time_step_safety (0.2) x the estimate.
        REQUIRE(sim.time_step() == Approx(0.2 * expected).epsilon(1e-12));
    }
}

TEST_CASE("Undamped dense packing stays bounded at 0.2, 0.5 and 1.0 of the critical step", "[simulation][stability]") {
    // Proves: below the estimate the scheme is stable on a disordered dense packing (125 spheres
    // at D = 0.70, coordination ~7.5, agitated with random velocities: kinetic energy ~13 % of the
    // total): over 5000 steps the total energy stays within a bound that shrinks with
    // the step (second order), and even at the estimate itself (safety 1.0) nothing grows,
    // because the Gershgorin bound is below the true limit.
    const Packing<double> packing = dense_elastic_packing();
    double previous_error = 0.0;
    for (const double safety : {1.0, 0.5, 0.2}) {
        SimulationSettings<double> settings;
        settings.time_step_safety = safety;
        auto sim = make_simulation(HertzModel{}, soft_elastic(), packing, NoDamping<double>{}, settings);
        give_random_velocities(sim, 0.4, 5);
        const double e0 = total_energy(sim);
        const double kinetic0 = sim.kinetic_energy();
        double worst = 0.0;
        for (int k = 0; k < 5000; ++k) {
            sim.step();
            if (k % 10 == 0) worst = std::max(worst, std::abs(total_energy(sim) - e0) / e0);
        }
        INFO("safety " << safety << ": dt = " << sim.time_step() << " s (critical " << sim.critical_time_step()
                       << " s), contacts " << sim.contacts_in_touch() << ", initial kinetic/total = " << kinetic0 / e0
                       << ", max |dE|/E0 = " << worst);
        REQUIRE(sim.contacts_in_touch() > 250);
        // Bounded: an instability grows the energy without limit. Measured 1.3e-2 at the
        // estimate itself, 2.7e-3 at 0.5 and 5.1e-4 at 0.2 of it; 5 % is the line between "bounded
        // second-order error" and "growing".
        REQUIRE(worst < 0.05);
        if (previous_error > 0.0) REQUIRE(worst < previous_error);  // smaller steps, smaller errors
        previous_error = worst;
    }
}

TEST_CASE("A fixed time step above the critical estimate is refused at construction", "[simulation][stability][failure]") {
    // Proves: a user's time_step above the estimate of the current contacts is not run: the
    // constructor throws SimulationFailure(time_step_above_critical) at step 0, a numerical_failure
    // whose message names dt and the critical step. Just below the estimate it is accepted.
    const Packing<double> packing = dense_elastic_packing();
    auto reference = make_simulation(HertzModel{}, soft_elastic(), packing, NoDamping<double>{});
    const double critical = reference.critical_time_step();
    REQUIRE(std::isfinite(critical));

    SimulationSettings<double> below;
    below.time_step = 0.99 * critical;
    REQUIRE_NOTHROW(make_simulation(HertzModel{}, soft_elastic(), packing, NoDamping<double>{}, below));

    SimulationSettings<double> above;
    above.time_step = 1.01 * critical;
    try {
        (void)make_simulation(HertzModel{}, soft_elastic(), packing, NoDamping<double>{}, above);
        FAIL("a time step of 1.01 x the critical step was accepted");
    } catch (const SimulationFailure& e) {
        const std::string message = e.what();
        INFO(message);
        REQUIRE(e.cause() == FailureCause::time_step_above_critical);
        REQUIRE(e.step() == 0);
        REQUIRE(message.find("dt = " + detail::format_value(above.time_step)) != std::string::npos);
        REQUIRE(message.find(detail::format_value(critical)) != std::string::npos);
        REQUIRE(dynamic_cast<const numerical_failure*>(&e) != nullptr);
    }
}

TEST_CASE("A fixed time step that becomes supercritical as the packing stiffens stops the run", "[simulation][stability][failure]") {
    // Proves: the estimate is re-evaluated during the run (every time_step_update_every = 50
    // steps), so a fixed step that was fine for a loose state (only the first-contact cap) is
    // refused once compaction stiffens the contacts, before the scheme actually goes unstable: a
    // simple cubic lattice starting 1 % apart is compacted isostatically with dt = 0.9 x the cap.
    const Lattice lattice = simple_cubic(4, 2.02 * radius, radius);
    auto probe = make_simulation(HertzModel{}, soft_elastic(), lattice, NoDamping<double>{});
    const double cap = probe.critical_time_step();
    SimulationSettings<double> settings;
    settings.time_step = 0.9 * cap;
    auto sim = make_simulation(HertzModel{}, soft_elastic(), lattice, LocalDamping<double>(0.3), settings);
    sim.set_velocity_gradient(-20.0 * Matrix3<double>::Identity());
    try {
        sim.advance(100000);
        FAIL("the run never noticed its time step had become supercritical");
    } catch (const SimulationFailure& e) {
        const double overlap_ratio = 1.0 - std::cbrt(sim.cell().volume()) / 4 / (2 * radius);
        INFO(e.what() << "\ncap = " << cap << " s, dt = " << settings.time_step << " s, critical now "
                      << sim.critical_time_step() << " s, h/R ~ " << 2 * overlap_ratio << ", kinetic energy "
                      << sim.kinetic_energy() << " J");
        REQUIRE(e.cause() == FailureCause::time_step_above_critical);
        REQUIRE(e.step() % settings.time_step_update_every == 0);
        REQUIRE(sim.critical_time_step() < settings.time_step);
        // Caught before the true limit of the lattice, sqrt(3) x the estimate: nothing has blown up.
        REQUIRE(settings.time_step < std::sqrt(3.0) * sim.critical_time_step());
        REQUIRE(std::isfinite(sim.kinetic_energy()));
    }
}
