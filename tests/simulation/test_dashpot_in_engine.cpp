// A law that sees the motion (NormalDashpot) inside Simulation: the engine measures dh/dt and m_pq
// per contact (in lanes for NormalDashpot<Hertz> and for the elastic-plastic law, whose kernel hands
// its elastic branch to evaluate()), so a head-on collision of two free spheres in the periodic cell rebounds
// with the set restitution, as the stand-alone collision driver does; the affine field of the
// cell counts in dh/dt; for_each_contact reports the full force, dashpot included.

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <vector>

#include "powdem/analysis/head_on_collision.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/lanes/normal_dashpot_lanes.hpp"
#include "powdem/contact/normal_dashpot.hpp"
#include "simulation_scenes.hpp"

using namespace powdem_sim_test;

namespace {

constexpr double radius = 1e-3;
constexpr double speed = 0.5;  // relative approach speed, m/s

template <class Law>
using Damped = ContactModel<NormalDashpot<Law>>;

double sphere_mass() { return soft_elastic().mass_density * 4.0 / 3.0 * std::numbers::pi * std::pow(radius, 3); }

// Two spheres on the x axis of a cube of side 20 R, a gap of 1e-3 R apart, approaching at `speed`;
// the step 1/2000 of Hertz's contact time. Returns the relative rebound speed over the impact speed.
template <class Model>
double engine_restitution(const Model& model) {
    const PairProperties<double> pair = make_pair_properties(soft_elastic(), radius, radius);
    const double m = sphere_mass() / 2.0;
    SimulationSettings<double> settings;
    settings.time_step = hertz_impact_duration(pair, m, speed) / 2000.0;
    Lattice l{PeriodicCell<double>::cube(20 * radius), {}, {}, {}};
    l.positions = {{8 * radius, 10 * radius, 10 * radius}, {10.001 * radius, 10 * radius, 10 * radius}};
    l.radii = {radius, radius};
    l.species = {0, 0};
    auto sim = make_simulation(model, soft_elastic(), l, NoDamping<double>{}, settings);
    const std::vector<Vector3<double>> v = {{speed / 2, 0, 0}, {-speed / 2, 0, 0}};
    sim.set_velocities(v);
    bool touched = false;
    for (int step = 0; step < 100000; ++step) {
        sim.step();
        if (sim.contacts_in_touch() > 0) touched = true;
        if (touched && sim.contacts_in_touch() == 0) break;
    }
    REQUIRE(touched);
    REQUIRE(sim.contacts_in_touch() == 0);
    const auto& u = sim.particles().velocity;
    return (u[1][0] - u[0][0]) / speed;
}

}  // namespace

TEST_CASE("Simulation with Tsuji's dashpot: a head-on collision rebounds with the set restitution") {
    for (const double e : {0.3, 0.8}) {
        INFO("e = " << e);
        // 2000 steps per contact: the half-step velocity's first-order error, ~4e-5 (the collision driver's).
        CHECK(engine_restitution(Damped<Hertz<double>>(NormalDashpot<Hertz<double>>(Hertz<double>{}, e))) ==
              Approx(e).margin(2e-4));
        // The elastic-plastic law's kernel leaves its never-plastic branch to evaluate(), and the
        // dashpot's kernel adds the motion; the soft elastic spheres never yield, so it is Hertz here.
        using EPA = ElasticPlasticAdhesive<double>;
        CHECK(engine_restitution(Damped<EPA>(NormalDashpot<EPA>(EPA{}, e))) == Approx(e).margin(2e-4));
    }
    // Without the dashpot the engine's Hertz collision is elastic.
    CHECK(engine_restitution(HertzModel{}) == Approx(1.0).margin(1e-5));
}

TEST_CASE("Simulation with Tsuji's dashpot: dh/dt carries the affine field; for_each_contact gives the full force") {
    const double alpha = tsuji_damping_factor(0.5);
    const Damped<Hertz<double>> model(NormalDashpot<Hertz<double>>(Hertz<double>{}, 0.5));
    Lattice l{PeriodicCell<double>::cube(20 * radius), {}, {}, {}};
    const double gap = 1.99 * radius;  // overlap 0.01 R, at rest
    l.positions = {{9 * radius, 10 * radius, 10 * radius}, {9 * radius + gap, 10 * radius, 10 * radius}};
    l.radii = {radius, radius};
    l.species = {0, 0};
    auto sim = make_simulation(model, soft_elastic(), l, NoDamping<double>{});
    const double rate = 50.0;  // isotropic compression: dh/dt = rate |branch| with the particles at rest
    sim.set_velocity_gradient(-rate * Matrix3<double>::Identity());
    const PairProperties<double> pair = make_pair_properties(soft_elastic(), radius, radius);
    const double h = 2 * radius - gap;
    const double a = std::sqrt(pair.effective_radius * h);
    const double eta = alpha * std::sqrt(4.0 / 3.0 * (sphere_mass() / 2) * pair.effective_modulus * a);
    int seen = 0;
    sim.for_each_contact([&](const auto& c) {
        ++seen;
        CHECK(c.overlap == Approx(h).epsilon(1e-12));
        CHECK(c.force.normal.force == Approx(Hertz<double>::force(h, pair) + eta * rate * gap).epsilon(1e-10));
    });
    CHECK(seen == 1);
}
