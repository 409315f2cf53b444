// Quasi-static indicators (docs/theory.md section 6) and the contact statistics they use, on states
// whose values are known by hand.

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "powdem/analysis/packing_statistics.hpp"
#include "powdem/analysis/quasi_static_indicators.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "simulation_scenes.hpp"

using namespace powdem_sim_test;

namespace {
constexpr double radius = 1e-3;
}

TEST_CASE("Static compressed lattice: zero unbalanced force, zero kinetic energy, I by hand", "[simulation][quasi-static]") {
    // Proves: in a compressed simple cubic lattice at rest every sphere is pulled equally by its
    // six neighbours, so the unbalanced force ratio is zero to rounding (the opposite overlaps
    // differ by ulps of the cell size, 9e-19 m against h = 2e-5 m: ~5e-14 of N per contact;
    // measured 2.7e-13, bound 1e-11) and kinetic/elastic is exactly 0. With
    // L = rate I imposed, I = rate d sqrt(rho / P) with the *scaled* density (mass scaling f),
    // the mean diameter d = 2R and P = N_H(h) / s^2 (s the spacing), exact to rounding (1e-12).
    // The elastic energy estimate sum N^2 / (2 k_n) is 5/6 of Hertz's (2/5) N h (header comment).
    const double h = 0.02 * radius;
    const double spacing = 2 * radius - h;
    const double scaling = 100.0;
    const Material<double> material = soft_elastic();
    SimulationSettings<double> settings;
    settings.mass_scaling = scaling;
    auto sim = make_simulation(HertzModel{}, material, simple_cubic(4, spacing, radius), LocalDamping<double>(0.3), settings);

    const PackingStatistics<double> stats = packing_statistics(sim);
    const double force = Hertz<double>::force(h, make_pair_properties(material, radius, radius));
    INFO("contacts " << stats.contacts << ", mean contact force " << stats.mean_contact_force << " N (Hertz " << force << " N)");
    REQUIRE(stats.contacts == 192);
    REQUIRE(stats.coordination == 6.0);
    REQUIRE(stats.mean_contact_force == Approx(force).epsilon(1e-12));
    REQUIRE(stats.elastic_energy == Approx(5.0 / 6.0 * hertz_potential_energy(sim)).epsilon(1e-12));

    QuasiStaticIndicators<double> q = quasi_static_indicators(sim, stats);
    INFO("unbalanced force ratio " << q.unbalanced_force_ratio);
    REQUIRE(q.unbalanced_force_ratio < 1e-11);
    REQUIRE(q.kinetic_elastic_ratio == 0.0);
    REQUIRE(q.inertial_number == 0.0);  // no deformation imposed

    const double rate = -3.0;
    sim.set_velocity_gradient(rate * Matrix3<double>::Identity());
    q = quasi_static_indicators(sim, stats);
    const double pressure = force / (spacing * spacing);
    const double expected = std::abs(rate) * 2 * radius * std::sqrt(scaling * material.mass_density / pressure);
    INFO("I = " << q.inertial_number << ", by hand " << expected);
    REQUIRE(sim.mean_pressure() == Approx(pressure).epsilon(1e-12));
    REQUIRE(q.inertial_number == Approx(expected).epsilon(1e-12));
}

TEST_CASE("Two compressed spheres: unbalanced force ratio 1 and kinetic/elastic by hand", "[simulation][quasi-static]") {
    // Proves the normalisations: a lone contact leaves both spheres with |F| = N, the mean contact
    // force is N, so the ratio is exactly 1 (the opposite of equilibrium); a sphere given speed v
    // makes kinetic/elastic = (m v^2 / 2) / (N^2 / (2 k)) with the scaled mass. 1e-12: rounding.
    const double side = 10 * radius;
    const double h = 0.02 * radius;
    const Vector3<double> x0(0.5 * side, 0.5 * side, 0.5 * side);
    Lattice pair{PeriodicCell<double>::cube(side), {x0, Vector3<double>(x0 + Vector3<double>(0, 0, 2 * radius - h))},
                 {radius, radius}, {0, 0}};
    const Material<double> material = soft_elastic();
    SimulationSettings<double> settings;
    settings.mass_scaling = 10.0;
    auto sim = make_simulation(HertzModel{}, material, pair, NoDamping<double>{}, settings);
    const double speed = 0.3;
    sim.set_velocity(1, Vector3<double>(speed, 0, 0));

    const PairProperties<double> props = make_pair_properties(material, radius, radius);
    const double n = Hertz<double>::force(h, props);
    const double k = Hertz<double>{}.stiffness(h, props, NoHistory{});
    const double mass = 10.0 * material.mass_density * 4.0 / 3.0 * std::numbers::pi * std::pow(radius, 3);
    const QuasiStaticIndicators<double> q = quasi_static_indicators(sim, packing_statistics(sim));
    const double expected = (mass * speed * speed / 2) / (n * n / (2 * k));
    INFO("unbalanced " << q.unbalanced_force_ratio << ", kinetic/elastic " << q.kinetic_elastic_ratio << " (by hand " << expected << ")");
    REQUIRE(q.unbalanced_force_ratio == Approx(1.0).epsilon(1e-12));
    REQUIRE(q.kinetic_elastic_ratio == Approx(expected).epsilon(1e-12));
}
