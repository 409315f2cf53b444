// The engine's two ways through the pair loop (issue 5): a model with a lane kernel
// (ContactModel of Hertz or the elastic-plastic adhesive law, with Coulomb friction) evaluated
// lanes at a time, and the same model hidden behind a wrapper without one, evaluated contact by
// contact. Both must give the same forces, stress and contacts from the same state, and the same
// trajectory but for rounding through compaction, rebuilds, plastic loading, adhesive unloading
// and snaps. On a build without SIMD selects (baseline x86-64, lanes_vectorise false) both take
// the contact-by-contact path and must agree to the bit.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/packing/random_packing.hpp"
#include "powdem/simulation/simulation.hpp"
#include "simulation_scenes.hpp"

using namespace powdem;

namespace {

// The model M without its lane kernel: the engine then evaluates it contact by contact.
template <class M>
struct ContactByContact {
    using scalar_type = typename M::scalar_type;
    using history_type = typename M::history_type;
    static constexpr bool has_tangential = M::has_tangential;
    M model;
    ContactForce<scalar_type> evaluate(const ContactKinematics<scalar_type>& k, const PairProperties<scalar_type>& pair,
                                       history_type& h) const noexcept {
        return model.evaluate(k, pair, h);
    }
    scalar_type stiffness(scalar_type h, const PairProperties<scalar_type>& pair, const history_type& history) const noexcept {
        return model.stiffness(h, pair, history);
    }
    scalar_type interaction_range(const PairProperties<scalar_type>& pair) const noexcept {
        return model.interaction_range(pair);
    }
};

using HertzModel = ContactModel<Hertz<double>, CoulombFriction<double>>;
using AdhesiveModel = ContactModel<ElasticPlasticAdhesive<double>, CoulombFriction<double>>;

// 600 polydisperse Fig. 3 spheres (pair properties differ from pair to pair: the lanes carry them
// per contact), compacted fast with mass scaling.
const Packing<double>& packing() {
    static const Packing<double> p = powdem_sim_test::loose_packing(600, 0.35, {0.8e-4, 1.2e-4}, 5);
    return p;
}

template <class Model>
Simulation<Model, LocalDamping<double>> make(const Model& model) {
    SimulationSettings<double> settings;
    settings.mass_scaling = 100.0;
    settings.reorder_particles = true;
    return powdem_sim_test::make_simulation(model, fig3_material<double>(), packing(), LocalDamping<double>(0.7), settings);
}

template <class S>
void run_scene(S& sim) {
    sim.set_velocity_gradient(-3000.0 * Matrix3<double>::Identity());
    while (sim.relative_density() < 0.60) sim.step();
    sim.set_velocity_gradient(300.0 * Matrix3<double>::Identity());
    sim.advance(150);
}

template <class Model>
void compare(const Model& model) {
    auto lanes = make(model);
    auto scalar = make(ContactByContact<Model>{model});
    INFO("lanes vectorise on this build: " << lanes_vectorise);
    run_scene(lanes);
    run_scene(scalar);
    INFO("steps " << lanes.step_count() << ", contacts " << lanes.contacts_in_touch() << ", rebuilds "
                  << lanes.neighbours().build_count());
    REQUIRE(lanes.step_count() == scalar.step_count());
    REQUIRE(lanes.step_count() > 200);
    REQUIRE(lanes.neighbours().build_count() > 2);
    REQUIRE(lanes.contacts_in_touch() > 500);
    // The two differ by rounding only (FMA contraction may differ between the lane loops and the
    // scalar law, 1e-16 relative per operation), which the chaos of a dense packing amplifies over
    // ~400 steps. Bound: 1e-9 of the mean radius, as the re-numbering test (test_parallel_determinism).
    double worst = 0.0;
    for (std::size_t k = 0; k < lanes.particles().size(); ++k) {
        const Vector3<double> d = lanes.particles().position[k] - scalar.particles().position[k];
        worst = std::max(worst, lanes.cell().minimum_image(d).norm());
    }
    INFO("largest position difference " << worst << " m");
    CHECK(worst < 1e-9 * 1e-4);
    CHECK(lanes.contacts_in_touch() == scalar.contacts_in_touch());
    CHECK(lanes.mean_pressure() == Approx(scalar.mean_pressure()).epsilon(1e-9));
    if (!lanes_vectorise) CHECK(worst == 0.0);
}

}  // namespace

TEST_CASE("Hertz + Coulomb: lanes and contact-by-contact give the same trajectory", "[simulation][lanes]") {
    STATIC_REQUIRE(HertzModel::has_lane_kernel);
    compare(HertzModel(Hertz<double>{}, CoulombFriction<double>{0.3}));
}

TEST_CASE("Adhesive elastic-plastic + Coulomb: lanes and contact-by-contact give the same trajectory", "[simulation][lanes]") {
    STATIC_REQUIRE(AdhesiveModel::has_lane_kernel);
    compare(AdhesiveModel(ElasticPlasticAdhesive<double>{}, CoulombFriction<double>{0.3}));
}
