// Energy of an undamped elastic gas: the Simulation's velocity Verlet is second order and
// symplectic for conservative contact forces (issue 3, "Tests": energy conserved, error ~ dt^2).

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "simulation_scenes.hpp"

using namespace powdem_sim_test;

namespace {

// 216 spheres of a rubber-like elastic material at D = 0.3 in a periodic cube, Gaussian
// velocities of 0.5 m/s per component: about 35 contacts at any time, peak overlaps ~0.1 R,
// Hertz collisions lasting ~1.4e-4 s against a free flight of ~8e-4 s.
constexpr double radius = 1e-3;
constexpr double velocity_scale = 0.5;

Packing<double> gas_packing() { return monosize_packing(216, 0.3, radius, 7); }

struct EnergyRecord {
    double time_step = 0.0;
    double max_relative_error = 0.0;  // max over the samples of |E(t) - E(0)| / E(0)
    double max_overlap_ratio = 0.0;   // largest h / R seen at the samples
    std::size_t contacts_at_end = 0;
};

// Runs the gas for `duration` at a fixed time step and samples the energy every `sample_every`
// steps (the same instants for every dt of a refinement, so the maxima are comparable).
EnergyRecord run_gas(double time_step, double duration, std::uint64_t sample_every) {
    SimulationSettings<double> settings;
    settings.time_step = time_step;
    auto sim = make_simulation(HertzModel{}, soft_elastic(), gas_packing(), NoDamping<double>{}, settings);
    give_random_velocities(sim, velocity_scale, 11);
    const double e0 = total_energy(sim);
    EnergyRecord record{time_step, 0.0, 0.0, 0};
    const auto steps = static_cast<std::uint64_t>(std::llround(duration / time_step));
    for (std::uint64_t k = 1; k <= steps; ++k) {
        sim.step();
        if (k % sample_every != 0) continue;
        record.max_relative_error = std::max(record.max_relative_error, std::abs(total_energy(sim) - e0) / e0);
        sim.for_each_contact([&](const auto& c) { record.max_overlap_ratio = std::max(record.max_overlap_ratio, c.overlap / radius); });
    }
    record.contacts_at_end = sim.contacts_in_touch();
    return record;
}

// The critical step the Simulation reports for the gas (no contact yet: the cap from the stiffness
// of a first contact at 5 % of the radius).
double gas_critical_time_step() {
    auto sim = make_simulation(HertzModel{}, soft_elastic(), gas_packing(), NoDamping<double>{});
    return sim.critical_time_step();
}

// Least-squares slope of log(error) against log(dt).
double fitted_order(const std::vector<EnergyRecord>& records) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double n = double(records.size());
    for (const auto& r : records) {
        const double x = std::log(r.time_step), y = std::log(r.max_relative_error);
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
    }
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace

TEST_CASE("Undamped Hertz gas conserves energy with an error shrinking as dt^2", "[simulation][energy]") {
    // Proves: kinetic + Hertz potential ((2/5) N h per contact) of a frictionless elastic gas is
    // conserved by the Simulation's stepping (neighbour rebuilds, periodic images and contact
    // creation/removal included), and the worst energy error over a fixed physical time falls as
    // dt^2 (velocity Verlet is second order).
    //
    // The duration, 2.4e-3 s (~3 free flights, ~17 collision times), is short enough that the
    // trajectories of the four runs still follow the same sequence of collisions (the gas is
    // chaotic: over longer times the runs decorrelate and the maxima become samples of different
    // collisions, which scatters the measured order). Samples every 8 steps of the coarsest run.
    const double critical = gas_critical_time_step();
    INFO("critical step of the gas (first-contact cap) = " << critical << " s");
    REQUIRE(std::isfinite(critical));

    const double duration = 2.4e-3;
    const double coarsest = critical / 5.0;  // ~ collision time / 20
    std::vector<EnergyRecord> records;
    for (int refinement = 0; refinement < 4; ++refinement) {
        const auto factor = std::uint64_t(1) << refinement;
        records.push_back(run_gas(coarsest / double(factor), duration, 8 * factor));
    }
    for (std::size_t k = 0; k < records.size(); ++k) {
        const auto& r = records[k];
        INFO("dt = " << r.time_step << " s: max |dE|/E0 = " << r.max_relative_error << ", max h/R = "
                     << r.max_overlap_ratio << ", contacts at end = " << r.contacts_at_end);
        // The gas really collides, with the overlaps of a powder compact (not a trivial free flight).
        CHECK(r.max_overlap_ratio > 0.05);
        CHECK(r.contacts_at_end > 10);
        if (k > 0) {
            const double local = std::log2(records[k - 1].max_relative_error / r.max_relative_error);
            INFO("local order from dt = " << records[k - 1].time_step << " to " << r.time_step << ": " << local);
            // Each halving must reduce the error by a factor 3.2..5.3 (local order 1.7..2.4):
            // a pairwise ratio is noisier than the fit below (the Hertz force is not smooth at
            // touch, h^(3/2), which perturbs single ratios by ~10 %).
            CHECK(local > 1.7);
            CHECK(local < 2.4);
        }
    }
    const double order = fitted_order(records);
    INFO("fitted order of the energy error = " << order);
    // Second order: 2, with 10 % for the non-smooth onset of each Hertz contact.
    REQUIRE(order > 1.8);
    REQUIRE(order < 2.2);
    // Measured: 2.9e-4 at dt = critical / 5 (~ t_collision / 20), 4.8e-6 at critical / 40; the
    // bounds leave 2-3x for platform differences (libm, FMA) in the chaotic trajectories.
    REQUIRE(records.front().max_relative_error < 1e-3);
    REQUIRE(records.back().max_relative_error < 1e-5);
}

TEST_CASE("Undamped Hertz gas: the energy error stays bounded over long runs (no drift)", "[simulation][energy]") {
    // Proves: the error of a symplectic scheme oscillates about zero instead of accumulating. Over
    // a window four times longer the worst error must not grow like the window (a drift would give
    // ~4x); the worst value of a stationary fluctuation grows only slowly with the window length.
    const double dt = gas_critical_time_step() / 10.0;
    const EnergyRecord short_run = run_gas(dt, 2.5e-3, 1);
    const EnergyRecord long_run = run_gas(dt, 1.0e-2, 1);
    INFO("dt = " << dt << " s: max |dE|/E0 over 2.5e-3 s = " << short_run.max_relative_error << ", over 1e-2 s = "
                 << long_run.max_relative_error);
    REQUIRE(long_run.max_relative_error < 2.0 * short_run.max_relative_error);
}
