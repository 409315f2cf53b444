// Simulation::replace_species: switching the work of adhesion on mid-run equals, to the bit, the
// way it was done before it existed (capture the state, restart the unloading branches with the
// new w, build a new simulation with the new table and restore the state); a refused replacement
// leaves the run exactly as it was. Every comparison is of bits: no tolerance.

#include <catch2/catch.hpp>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <vector>

#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/packing/random_packing.hpp"
#include "powdem/simulation/simulation.hpp"

using namespace powdem;

namespace {

using Model = ContactModel<ElasticPlasticAdhesive<double>, CoulombFriction<double>>;
using Sim = Simulation<Model, LocalDamping<double>>;

Material<double> without_adhesion(Material<double> m) {
    m.work_of_adhesion = 0.0;
    return m;
}

// Two species (the second twice as stiff and harder), so that the pair properties differ from
// pair to pair and a table of one species is too short for some particles.
SpeciesTable<double> table(bool adhesion) {
    Material<double> soft = fig3_material<double>();
    Material<double> hard = soft;
    hard.youngs_modulus *= 2.0;
    hard.yield_stress *= 3.0;
    if (!adhesion) return SpeciesTable<double>({without_adhesion(soft), without_adhesion(hard)});
    return SpeciesTable<double>({soft, hard});
}

// 100 polydisperse spheres at D = 0.35 of both species; mass upscaling x100 as in the checkpoint
// test, so that the compaction takes a few thousand steps and makes most contacts plastic.
const Packing<double>& packing() {
    static const Packing<double> p = [] {
        PackingRequest<double> request;
        request.particles = 100;
        request.relative_density = 0.35;
        request.radii = {0.8e-4, 1.2e-4};
        request.species_volume_fractions = {0.6, 0.4};
        request.seed = 11;
        return random_loose_packing(request);
    }();
    return p;
}

SimulationSettings<double> settings(bool reorder) {
    SimulationSettings<double> s;
    s.mass_scaling = 100.0;
    s.reorder_particles = reorder;
    return s;
}

Model model() { return Model(ElasticPlasticAdhesive<double>{}, CoulombFriction<double>{0.3}); }

// Isostatic compaction at 300 /s to D = 0.62 without adhesion, then expansion at 300 /s for
// `unloading_steps`, so that the contacts sit on unloading branches when adhesion is switched on.
Sim compacted_then_unloading(bool reorder, int unloading_steps) {
    const Packing<double>& p = packing();
    Sim sim(model(), table(false), p.cell, p.positions, p.radii, p.species, LocalDamping<double>(0.7), settings(reorder));
    sim.set_velocity_gradient(-300.0 * Matrix3<double>::Identity());
    while (sim.relative_density() < 0.62) sim.step();
    sim.set_velocity_gradient(300.0 * Matrix3<double>::Identity());
    sim.advance(static_cast<std::uint64_t>(unloading_steps));
    return sim;
}

// The way before replace_species: through a state, the unloading branches restarted with the new
// pair properties by hand, and a new simulation with the new table.
Sim replaced_through_state(Sim& sim, const SpeciesTable<double>& species, bool reorder) {
    Sim::State state = sim.capture_state();
    const auto& law = sim.model().normal();
    const Particles<double>& q = state.particles;
    for (std::size_t p = 0; p < state.pairs.size(); ++p) {
        const std::size_t i = state.pairs[p].first, j = state.pairs[p].second;
        law.restart_unloading_branch(species.pair(q.species[i], q.species[j], q.radius[i], q.radius[j]),
                                     state.histories[p].normal);
    }
    Sim fresh(sim.model(), species, PeriodicCell<double>(state.cell_matrix), q.position, q.radius, q.species,
              LocalDamping<double>(0.7), settings(reorder));
    // The state was captured with the old table: restored into the new one on purpose.
    fresh.restore_state(state, RestoreOptions{.accept_different_parameters = true});
    return fresh;
}

template <class V>
bool same_bits(const std::vector<V>& a, const std::vector<V>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(V)) == 0);
}
bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

// Everything a trajectory is made of, bit for bit.
void require_same_run(Sim& a, Sim& b) {
    const Sim::State sa = a.capture_state(), sb = b.capture_state();
    INFO("step " << sa.step << " / " << sb.step);
    REQUIRE(sa.step == sb.step);
    CHECK(same_bits(sa.particles.position, sb.particles.position));
    CHECK(same_bits(sa.particles.velocity, sb.particles.velocity));
    CHECK(same_bits(sa.particles.force, sb.particles.force));
    CHECK(same_bits(sa.particles.mass, sb.particles.mass));
    CHECK(same_bits(sa.histories, sb.histories));
    CHECK(std::memcmp(sa.virial.data(), sb.virial.data(), sizeof(double) * 9) == 0);
    CHECK(same_bits(sa.time_step, sb.time_step));
    CHECK(same_bits(sa.external_work, sb.external_work));
    REQUIRE(sa.contacts_in_touch == sb.contacts_in_touch);
}

std::size_t contacts_in_tension(const Sim& sim) {
    std::size_t n = 0;
    sim.for_each_contact([&](const auto& c) { n += static_cast<std::size_t>(c.force.normal.force < 0.0); });
    return n;
}

}  // namespace

TEST_CASE("replace_species equals a restart through a state with the new table, to the bit", "[simulation]") {
    for (const bool reorder : {false, true}) {
        INFO("reorder_particles = " << reorder);
        Sim sim = compacted_then_unloading(reorder, 20);
        Sim old_way_source = sim;  // the same run, taken the old way

        // The switch has something to act on: contacts on an unloading branch.
        std::size_t unloading = 0;
        sim.for_each_listed_pair([&](std::size_t, std::size_t, const auto&, const auto& h) {
            unloading += static_cast<std::size_t>(h.normal.state == NormalState::unloading);
        });
        INFO("contacts on an unloading branch at the switch: " << unloading);
        REQUIRE(unloading > 20);

        sim.replace_species(table(true));
        Sim old_way = replaced_through_state(old_way_source, table(true), reorder);
        REQUIRE(sim.species().material(0).work_of_adhesion == fig3_material<double>().work_of_adhesion);

        // Adhesion now acts while the packing expands: contacts go into tension, which without
        // adhesion (the run not switched) none can.
        Sim not_switched = old_way_source;
        std::size_t most_in_tension = 0, most_in_tension_without = 0;
        for (int chunk = 0; chunk < 150; ++chunk) {
            sim.advance(10);
            old_way.advance(10);
            not_switched.advance(10);
            most_in_tension = std::max(most_in_tension, contacts_in_tension(sim));
            most_in_tension_without = std::max(most_in_tension_without, contacts_in_tension(not_switched));
        }
        require_same_run(sim, old_way);
        INFO("most contacts in tension after the switch: " << most_in_tension << ", without it: " << most_in_tension_without);
        REQUIRE(most_in_tension > 0);  // the new w is in use, not just stored
        REQUIRE(most_in_tension_without == 0);
    }
}

TEST_CASE("A refused replace_species leaves the run unchanged", "[simulation]") {
    Sim sim = compacted_then_unloading(false, 100);
    Sim untouched = sim;
    // Particles of species 1 are outside a table of one species.
    const SpeciesTable<double> too_short({fig3_material<double>()});
    REQUIRE_THROWS_WITH(sim.replace_species(too_short),
                        Catch::Contains("replace_species") && Catch::Contains("species 1") && Catch::Contains("[0, 0]"));
    REQUIRE(sim.species().size() == 2);
    sim.advance(300);
    untouched.advance(300);
    require_same_run(sim, untouched);
}
