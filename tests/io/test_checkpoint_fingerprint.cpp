// Checkpoint fingerprints (issue 11): a State records the inputs its simulation was built from
// (core/parameter_fingerprint.hpp, simulation/simulation_fingerprint.hpp), a checkpoint stores
// them, and restore_state refuses a state of other inputs, naming the first difference with both
// values, unless told to accept it. Before, a restore with another friction coefficient (or any
// other parameter) was accepted silently: every "is refused" check below failed on that code.
// No tolerance anywhere: values are compared as exact text, trajectories as bits.

#include <catch2/catch.hpp>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/io/checkpoint.hpp"
#include "powdem/packing/random_packing.hpp"
#include "powdem/simulation/simulation.hpp"

using namespace powdem;

namespace {

using Model = ContactModel<ElasticPlasticAdhesive<double>, CoulombFriction<double>>;
using Sim = Simulation<Model, LocalDamping<double>>;

// The inputs of one simulation; each test changes one of them.
struct Inputs {
    double friction = 0.3;
    double similarity_constant = PlasticSimilarity<double>::default_similarity_constant;
    Material<double> soft = fig3_material<double>();
    double hard_soft_w = -1;  // < 0: the mixing rule's
    double mass_scaling = 100;
    double damping = 0.7;
    int threads = 1;
};

// 60 spheres at D = 0.35, two species (all particles soft): enough contacts to carry histories.
const Packing<double>& packing() {
    static const Packing<double> p = [] {
        PackingRequest<double> request;
        request.particles = 60;
        request.relative_density = 0.35;
        request.radii = {0.8e-4, 1.2e-4};
        request.seed = 11;
        return random_loose_packing(request);
    }();
    return p;
}

SpeciesTable<double> species_of(const Inputs& in) {
    Material<double> hard = in.soft;
    hard.yield_stress = std::numeric_limits<double>::infinity();
    hard.work_of_adhesion = 0;
    SpeciesTable<double> table({in.soft, hard});
    if (in.hard_soft_w >= 0) table.set_work_of_adhesion(0, 1, in.hard_soft_w);
    return table;
}

Sim make_simulation(const Inputs& in) {
    SimulationSettings<double> settings;
    settings.mass_scaling = in.mass_scaling;
    settings.threads = in.threads;
    const Packing<double>& p = packing();
    return Sim(Model(ElasticPlasticAdhesive<double>(PlasticSimilarity<double>(in.similarity_constant)),
                     CoulombFriction<double>{in.friction}),
               species_of(in), p.cell, p.positions, p.radii, p.species, LocalDamping<double>(in.damping), settings);
}

// The test's compaction: isostatic at 300 /s for 6000 steps (D = 0.35 to about 0.6 with the x100
// mass scaling), which leaves plastic contacts for replace_species to restart.
constexpr std::uint64_t compaction_steps = 6000;
void compact(Sim& sim) {
    sim.set_velocity_gradient(-300.0 * Matrix3<double>::Identity());
    sim.advance(compaction_steps);
}

bool same_bits(const std::vector<Vector3<double>>& a, const std::vector<Vector3<double>>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
        for (int k = 0; k < 3; ++k) {
            if (std::bit_cast<std::uint64_t>(a[i][k]) != std::bit_cast<std::uint64_t>(b[i][k])) return false;
        }
    }
    return true;
}

struct TempFile {
    std::filesystem::path path = std::filesystem::temp_directory_path() /
                                 ("powdem_fingerprint_test_" + std::to_string(std::random_device{}()) + ".ckpt");
    ~TempFile() {
        std::error_code ignored;
        std::filesystem::remove(path, ignored);
    }
};

}  // namespace

TEST_CASE("A simulation's fingerprint names every input and follows replace_species", "[io][checkpoint][fingerprint]") {
    Sim sim = make_simulation({});
    const ParameterFingerprint f = sim.parameter_fingerprint();
    std::vector<std::string> names;
    for (const auto& e : f.entries()) names.push_back(e.name);
    for (const char* expected :
         {"model.normal.adhesion_model", "model.normal.loading.similarity_constant", "model.tangential.friction_coefficient",
          "model.tangential.stiffness_ratio", "model.tangential.tensile_sliding", "species[0].youngs_modulus",
          "species[0].poisson_ratio", "species[0].yield_stress", "species[0].mass_density", "species[0].work_of_adhesion",
          "species[1].yield_stress", "species_pair[0][0].work_of_adhesion", "species_pair[0][1].work_of_adhesion",
          "species_pair[1][1].work_of_adhesion", "settings.time_step", "settings.time_step_safety", "settings.mass_scaling",
          "settings.skin_ratio", "settings.max_overlap_ratio", "settings.energy_blow_up_factor",
          "settings.time_step_update_every", "settings.deformation", "settings.reorder_particles", "damping.coefficient"}) {
        INFO("entry " << expected);
        REQUIRE(std::find(names.begin(), names.end(), expected) != names.end());
    }
    // Values are exact text: the shortest form that reads back to the same bits.
    INFO("entry 2: " << f.entries()[2].name << " = " << f.entries()[2].value);
    REQUIRE(f.entries()[2].value == "0.3");
    // Threads are not an input of the trajectory (bit-identical for every count).
    Inputs two_threads;
    two_threads.threads = 2;
    REQUIRE(make_simulation(two_threads).parameter_fingerprint() == f);
    REQUIRE(make_simulation(two_threads).parameter_fingerprint().hash() == f.hash());

    // The fingerprint is of the simulation as it is now: replace_species changes it.
    Inputs dry;
    dry.soft.work_of_adhesion = 0;
    Sim compacting = make_simulation(dry);
    REQUIRE(compacting.parameter_fingerprint() != f);
    REQUIRE(compacting.parameter_fingerprint().hash() != f.hash());
    compacting.replace_species(species_of({}));
    REQUIRE(compacting.parameter_fingerprint() == f);

    // A law without visit_parameters is described by its type only: Hertz reports nothing.
    using Elastic = Simulation<ContactModel<Hertz<double>>, NoDamping<double>>;
    const Packing<double>& p = packing();
    const Elastic elastic(ContactModel<Hertz<double>>{}, species_of({}), p.cell, p.positions, p.radii, p.species,
                          NoDamping<double>{});
    const ParameterFingerprint described = elastic.parameter_fingerprint();
    for (const auto& e : described.entries()) {
        INFO(e.name);
        REQUIRE(e.name.rfind("model.", 0) == std::string::npos);
        REQUIRE(e.name.rfind("damping.", 0) == std::string::npos);
    }
    REQUIRE(described.entries().size() == species_fingerprint(species_of({})).entries().size() +
                                                                     settings_fingerprint(SimulationSettings<double>{}).entries().size());
}

TEST_CASE("restore_state refuses a state of other parameters, naming the first difference", "[io][checkpoint][fingerprint]") {
    const Sim::State state = make_simulation({}).capture_state();

    struct Case {
        const char* what;
        Inputs inputs;
        std::string message;
    };
    std::vector<Case> cases;
    {
        Inputs in;
        in.friction = 0.2;
        cases.push_back({"a law parameter", in, "checkpoint was written with model.tangential.friction_coefficient = 0.3, this simulation has 0.2"});
    }
    {
        Inputs in;
        in.similarity_constant = 1.5;
        cases.push_back({"the plastic similarity constant", in,
                         "checkpoint was written with model.normal.loading.similarity_constant = 1.43, this simulation has 1.5"});
    }
    {
        Inputs in;
        in.soft.youngs_modulus = 100e9;
        cases.push_back({"a material field", in, "checkpoint was written with species[0].youngs_modulus = 1.2e+11, this simulation has 1e+11"});
    }
    {
        Inputs in;
        in.hard_soft_w = 0.25;  // the mixing rule gives the soft w, 0.5
        cases.push_back({"a species pair override", in,
                         "checkpoint was written with species_pair[0][1].work_of_adhesion = 0.5, this simulation has 0.25"});
    }
    {
        Inputs in;
        in.mass_scaling = 50;
        cases.push_back({"a setting", in, "checkpoint was written with settings.mass_scaling = 100, this simulation has 50"});
    }
    {
        Inputs in;
        in.damping = 0.5;
        cases.push_back({"the damping coefficient", in, "checkpoint was written with damping.coefficient = 0.7, this simulation has 0.5"});
    }
    for (const Case& c : cases) {
        INFO(c.what);
        Sim other = make_simulation(c.inputs);
        const auto before = other.particles().position;
        REQUIRE_THROWS_AS(other.restore_state(state), invalid_parameter);
        REQUIRE_THROWS_WITH(other.restore_state(state), Catch::Contains(c.message) &&
                                                            Catch::Contains("accept_different_parameters"));
        // Refused before anything was touched.
        REQUIRE(other.step_count() == 0);
        REQUIRE(same_bits(other.particles().position, before));
        // An explicit override restores it.
        REQUIRE_NOTHROW(other.restore_state(state, RestoreOptions{.accept_different_parameters = true}));
        REQUIRE(same_bits(other.particles().position, state.particles.position));
    }
}

TEST_CASE("Checkpoint files carry the fingerprint: a mismatch is refused, identical inputs resume to the bit",
          "[io][checkpoint][fingerprint]") {
    TempFile file;
    Sim reference = make_simulation({});
    compact(reference);
    save_checkpoint(file.path, reference.capture_state());
    reference.advance(300);

    const Checkpoint<Sim::State> ck = load_checkpoint<Sim::State>(file.path);
    REQUIRE(ck.state.parameters == make_simulation({}).parameter_fingerprint());
    REQUIRE(ck.state.parameters.hash() == make_simulation({}).parameter_fingerprint().hash());

    Inputs slippery;
    slippery.friction = 0.2;
    Sim other = make_simulation(slippery);
    REQUIRE_THROWS_WITH(other.restore_state(ck.state),
                        Catch::Contains("model.tangential.friction_coefficient = 0.3, this simulation has 0.2"));

    Sim resumed = make_simulation({});
    resumed.restore_state(ck.state);
    resumed.advance(300);
    REQUIRE(resumed.step_count() == reference.step_count());
    REQUIRE(same_bits(resumed.particles().position, reference.particles().position));
    REQUIRE(same_bits(resumed.particles().velocity, reference.particles().velocity));
    REQUIRE(same_bits(resumed.particles().force, reference.particles().force));
    REQUIRE(std::bit_cast<std::uint64_t>(resumed.external_work()) == std::bit_cast<std::uint64_t>(reference.external_work()));
}

TEST_CASE("A compaction with w = 0 continues with w through replace_species, to the bit", "[io][checkpoint][fingerprint]") {
    // powdem-compact's --from-compacted: the state at D0 is written before w is switched on, read
    // into a simulation of the same (dry) species, and replace_species switches w as the
    // uninterrupted run does. A simulation built wet refuses it, naming w.
    Inputs dry;
    dry.soft.work_of_adhesion = 0;
    Sim uninterrupted = make_simulation(dry);
    compact(uninterrupted);
    const Sim::State at_d0 = uninterrupted.capture_state();
    INFO("contacts in touch at the end of the compaction: " << at_d0.contacts_in_touch);
    REQUIRE(at_d0.contacts_in_touch > 20);

    Sim wet = make_simulation({});
    REQUIRE_THROWS_WITH(wet.restore_state(at_d0),
                        Catch::Contains("checkpoint was written with species[0].work_of_adhesion = 0, this simulation has 0.5"));

    const auto unload = [](Sim& sim) {
        sim.replace_species(species_of({}));
        sim.set_velocity_gradient(300.0 * Matrix3<double>::Identity());
        sim.advance(400);
    };
    unload(uninterrupted);

    Sim continued = make_simulation(dry);
    continued.restore_state(at_d0);
    unload(continued);
    REQUIRE(same_bits(continued.particles().position, uninterrupted.particles().position));
    REQUIRE(same_bits(continued.particles().velocity, uninterrupted.particles().velocity));
    REQUIRE(continued.parameter_fingerprint() == make_simulation({}).parameter_fingerprint());
}

TEST_CASE("The first difference of fingerprints of different lengths names the entry one side lacks",
          "[io][checkpoint][fingerprint]") {
    // A table of two species written, one read: the second species' first field is missing here.
    const SpeciesTable<double> one({fig3_material<double>()});
    const ParameterFingerprint two = species_fingerprint(species_of({}));
    const auto missing = first_parameter_difference(two, species_fingerprint(one));
    REQUIRE(missing.has_value());
    INFO(*missing);
    REQUIRE(*missing == "checkpoint was written with species[1].youngs_modulus = 1.2e+11, this simulation has (absent)");
    // The other way round: an entry only this simulation has.
    const auto extra = first_parameter_difference(species_fingerprint(one), two);
    REQUIRE(extra.has_value());
    INFO(*extra);
    REQUIRE(*extra == "checkpoint was written with species[1].youngs_modulus = (absent), this simulation has 1.2e+11");
    REQUIRE_FALSE(first_parameter_difference(two, two).has_value());
}
