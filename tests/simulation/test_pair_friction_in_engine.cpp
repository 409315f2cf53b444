// Per-pair friction (SpeciesTable::set_friction, set_tangential_stiffness_ratio) inside the
// engine: a table that gives every pair the law's own mu reproduces the law's trajectory to the
// bit, on the uniform path (one species, one radius) and the per-contact path (polydisperse, in
// lanes); a mixture whose unlike pairs are frictionless carries no tangential force on them; and
// replace_species switches friction on at a chosen point (a frictionless compaction followed by a
// frictional unloading).

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/simulation/simulation_fingerprint.hpp"
#include "simulation_scenes.hpp"

using namespace powdem_sim_test;

namespace {

using Model = ContactModel<Hertz<double>, CoulombFriction<double>>;

Simulation<Model, LocalDamping<double>> make(double law_mu, const SpeciesTable<double>& table, const Packing<double>& p) {
    SimulationSettings<double> settings;
    settings.mass_scaling = 100.0;
    return Simulation<Model, LocalDamping<double>>(Model(Hertz<double>{}, CoulombFriction<double>{law_mu}), table, p.cell,
                                                   p.positions, p.radii, p.species, LocalDamping<double>(0.7), settings);
}

template <class S>
void compact(S& sim) {
    sim.set_velocity_gradient(-3000.0 * Matrix3<double>::Identity());
    while (sim.relative_density() < 0.62) sim.step();
    sim.set_velocity_gradient(300.0 * Matrix3<double>::Identity());
    sim.advance(100);
}

template <class S>
double largest_difference(const S& a, const S& b) {
    double worst = 0.0;
    for (std::size_t k = 0; k < a.particles().size(); ++k) {
        worst = std::max(worst, a.cell().minimum_image(a.particles().position[k] - b.particles().position[k]).norm());
    }
    return worst;
}

}  // namespace

TEST_CASE("Per-pair friction equal to the law's gives the law's trajectory to the bit, uniform and per contact") {
    for (const bool polydisperse : {false, true}) {
        INFO((polydisperse ? "polydisperse (per-contact pairs)" : "monosize (one uniform pair)"));
        const Packing<double> p = polydisperse ? loose_packing(400, 0.35, {0.8e-4, 1.2e-4}, 3) : monosize_packing(400, 0.35, 1e-4, 3);
        const SpeciesTable<double> plain({fig3_material<double>()});
        SpeciesTable<double> overridden({fig3_material<double>()});
        overridden.set_friction(0, 0, 0.3);                   // the law below says 0.05: the pair's 0.3 rules
        overridden.set_tangential_stiffness_ratio(0, 0, 0.8);
        SpeciesTable<double> reference({fig3_material<double>()});
        reference.set_tangential_stiffness_ratio(0, 0, 0.8);  // the ratio alone, mu from the law
        auto by_law = make(0.3, reference, p);
        auto by_pair = make(0.05, overridden, p);
        compact(by_law);
        compact(by_pair);
        REQUIRE(by_law.step_count() == by_pair.step_count());
        REQUIRE(by_law.contacts_in_touch() > 300);
        CHECK(largest_difference(by_law, by_pair) == 0.0);
        CHECK(by_law.mean_pressure() == by_pair.mean_pressure());
        // And the pair's mu does act: the law's 0.05 alone gives another trajectory.
        auto law_only = make(0.05, reference, p);
        compact(law_only);
        CHECK(largest_difference(by_law, law_only) > 1e-9);
    }
}

TEST_CASE("A mixture whose unlike pairs are frictionless carries no tangential force on them") {
    Packing<double> p = monosize_packing(400, 0.35, 1e-4, 9);
    for (std::size_t i = 0; i < p.species.size(); ++i) p.species[i] = static_cast<std::uint32_t>(i % 2);
    Material<double> other = fig3_material<double>();
    other.youngs_modulus = 200e9;
    SpeciesTable<double> table({fig3_material<double>(), other});
    table.set_friction(0, 1, 0.0);
    auto sim = make(0.3, table, p);
    compact(sim);
    int unlike = 0, like_loaded = 0;
    sim.for_each_contact([&](const auto& c) {
        const bool mixed = sim.particles().species[c.first] != sim.particles().species[c.second];
        if (mixed) {
            ++unlike;
            CHECK(c.force.tangential.norm() == 0.0);
        } else if (c.force.tangential.norm() > 0.0) {
            ++like_loaded;
        }
    });
    CHECK(unlike > 100);
    CHECK(like_loaded > 100);
}

TEST_CASE("replace_species switches friction on: a frictionless compaction, then friction") {
    const Packing<double> p = monosize_packing(400, 0.35, 1e-4, 4);
    SpeciesTable<double> frictionless({fig3_material<double>()});
    frictionless.set_friction(0, 0, 0.0);
    auto sim = make(0.1, frictionless, p);
    compact(sim);
    double before = 0.0;
    sim.for_each_contact([&](const auto& c) { before = std::max(before, c.force.tangential.norm()); });
    CHECK(before == 0.0);
    sim.replace_species(SpeciesTable<double>({fig3_material<double>()}));  // the law's mu = 0.1 from here
    sim.advance(50);
    double after = 0.0;
    sim.for_each_contact([&](const auto& c) { after = std::max(after, c.force.tangential.norm()); });
    CHECK(after > 0.0);
}

TEST_CASE("The species fingerprint names a pair's friction overrides only where set") {
    auto names = [](const SpeciesTable<double>& t) {
        std::string all;
        const ParameterFingerprint f = species_fingerprint(t);
        for (const auto& e : f.entries()) all += e.name + "=" + e.value + "\n";
        return all;
    };
    SpeciesTable<double> table({fig3_material<double>()});
    const std::string plain = names(table);
    CHECK(plain.find("friction") == std::string::npos);  // a table without overrides keeps its old fingerprint
    table.set_friction(0, 0, 0.25);
    const std::string with = names(table);
    CHECK(with.find("species_pair[0][0].friction_coefficient=0.25") != std::string::npos);
    CHECK(with.find("tangential_stiffness_ratio") == std::string::npos);
    CHECK(species_fingerprint(table).hash() != species_fingerprint(SpeciesTable<double>({fig3_material<double>()})).hash());
}
