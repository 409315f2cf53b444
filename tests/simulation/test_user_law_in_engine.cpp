// A user's own normal law with a non-trivial history (tests/contact/plastic_set_spring.hpp: a
// linear spring with a plastic set, written from docs/concepts/normal_law.md alone) runs in
// powdem::Simulation unchanged: a simple cubic lattice compressed affinely and released again
// gives, contact for contact, the law's closed form in the Love-Weber stress (Eq. 15), remembers
// its deepest overlap through the contact store, and keeps the plastic set (active histories) once
// the contacts have opened.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstddef>
#include <limits>

#include "../contact/plastic_set_spring.hpp"
#include "powdem/contact/contact_history.hpp"
#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/integrate/damping.hpp"
#include "simulation_scenes.hpp"

using namespace powdem_sim_test;

namespace {

using Law = user_law::PlasticSetSpring<double>;
using Model = ContactModel<Law>;

constexpr int cells = 4;             // 4^3 = 64 spheres, 3 contacts each (periodic)
constexpr double radius = 1e-3;      // m
constexpr double spacing = 2.02e-3;  // lattice spacing at the start: a gap of 2e-5 m between neighbours
const Law law{1e3, 4e3};             // k1, k2 in N/m

// A yielding material (finite yield stress), so that the pairs take the plastic set.
Material<double> yielding() { return {1e7, 0.3, 1e6, 1000.0, 0.0}; }

// The lattice spacing now: the lattice deforms affinely with the cell (all forces balance by symmetry).
double spacing_of(const Simulation<Model, LocalDamping<double>>& sim) { return std::cbrt(sim.cell().volume()) / cells; }

// Love-Weber mean pressure of the lattice with contact force N: one contact per particle and
// axis, branch d, volume d^3 per particle, so sigma_xx = N d / d^3 (Eq. 15).
double lattice_pressure(double force, double d) { return force / (d * d); }

void advance_at_rate(Simulation<Model, LocalDamping<double>>& sim, double rate, int steps) {
    sim.set_velocity_gradient(rate * Matrix3<double>::Identity());
    for (int s = 0; s < steps; ++s) sim.step();
}

}  // namespace

TEST_CASE("A user's plastic-set spring runs in the engine: closed form under load, set kept on release",
          "[simulation][user_law]") {
    STATIC_REQUIRE(NormalLaw<Law>);
    SimulationSettings<double> settings;
    settings.time_step = 2e-6;  // s: under 0.1 of sqrt(m / k2) = 3.2e-5 s
    auto sim = make_simulation(Model(law), yielding(), simple_cubic(cells, spacing, radius), LocalDamping<double>(0.3),
                               settings);
    const std::size_t contacts = 3 * cells * cells * cells;

    // Compress: the gap closes, then the contacts load along N = k1 h.
    advance_at_rate(sim, -20.0, 400);  // 1/s over 8e-4 s: a strain of 1.6 %
    const double d_peak = spacing_of(sim);
    const double h_peak = 2 * radius - d_peak;
    INFO("at the peak: d = " << d_peak << ", h = " << h_peak << ", contacts " << sim.contacts_in_touch());
    REQUIRE(h_peak > 0.005 * radius);
    REQUIRE(sim.contacts_in_touch() == contacts);
    // A perfect lattice stays affine (the forces on each sphere cancel) up to rounding of the
    // positions, 1e-16 of d; on h = 6e-3 d that is ~1e-13 relative, so 1e-9 is ample.
    REQUIRE(sim.mean_pressure() == Approx(lattice_pressure(law.loading_stiffness * h_peak, d_peak)).epsilon(1e-9));
    std::size_t at_peak = 0;
    sim.for_each_contact([&](const auto& c) {
        // The store kept the law's memory: the deepest overlap is the current one while loading.
        at_peak += c.history.normal.max_overlap == Approx(c.overlap).epsilon(1e-9);
    });
    REQUIRE(at_peak == contacts);

    // Release a little: the contacts unload along the stiffer line k2 (h - h_set).
    advance_at_rate(sim, 20.0, 20);  // a strain of 0.08 %: h stays between h_set and h_max
    const double d = spacing_of(sim);
    const double h = 2 * radius - d;
    double h_max = 0.0;
    sim.for_each_contact([&](const auto& c) { h_max = std::max(h_max, c.history.normal.max_overlap); });
    const double h_set = h_max * (1 - law.loading_stiffness / law.unloading_stiffness);
    INFO("unloading: h = " << h << ", h_max = " << h_max << ", h_set = " << h_set);
    REQUIRE(h < h_max);
    REQUIRE(h > h_set);
    REQUIRE(h_max == Approx(h_peak).epsilon(1e-9));
    REQUIRE(sim.mean_pressure() ==
            Approx(lattice_pressure(law.unloading_stiffness * (h - h_set), d)).epsilon(1e-9));
    // Below the loading line at the same overlap: the cycle dissipates (1 - k1/k2 of the peak work).
    REQUIRE(sim.mean_pressure() < lattice_pressure(law.loading_stiffness * h, d));

    // Release past the set: no contact carries force, and the store keeps every plastic set.
    advance_at_rate(sim, 20.0, 400);
    REQUIRE(2 * radius - spacing_of(sim) < h_set);
    REQUIRE(sim.contacts_in_touch() == 0);
    REQUIRE(sim.mean_pressure() == 0.0);
    std::size_t remembered = 0;
    sim.for_each_listed_pair([&](std::size_t, std::size_t, const auto&, const auto& history) {
        remembered += history_is_active(history) && history.normal.max_overlap == Approx(h_max).epsilon(1e-9);
    });
    REQUIRE(remembered == contacts);
}
