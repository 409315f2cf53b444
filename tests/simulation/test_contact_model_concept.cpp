// The SimulationContactModel concept: powdem's models satisfy it, a type missing any required
// member does not (and the part that fails is the one named after that member), and a user's own
// minimal model, with neither a lane kernel nor the pair_properties_changed hook, runs.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/simulation/simulation.hpp"
#include "simulation_scenes.hpp"

using namespace powdem;

namespace {

// A linear normal spring k h, no history, no friction: the smallest model a user could write.
struct LinearSpring {
    using scalar_type = double;
    struct history_type {
        bool operator==(const history_type&) const = default;
    };
    static constexpr bool has_tangential = false;
    double k = 1e3;  // N/m
    ContactForce<double> evaluate(const ContactKinematics<double>& c, const PairProperties<double>&,
                                  history_type&) const noexcept {
        ContactForce<double> f;
        f.normal.state = c.overlap > 0 ? NormalState::elastic : NormalState::separated;
        f.normal.force = c.overlap > 0 ? k * c.overlap : 0.0;
        return f;
    }
    double stiffness(double, const PairProperties<double>&, const history_type&) const noexcept { return k; }
    double interaction_range(const PairProperties<double>&) const noexcept { return 0.0; }
};

// LinearSpring with one requirement broken each.
struct NoScalar {
    struct history_type {};
};
struct HistoryNotTriviallyCopyable : LinearSpring {
    struct history_type {
        std::vector<double> data;
    };
};
struct ThrowingEvaluate : LinearSpring {
    ContactForce<double> evaluate(const ContactKinematics<double>&, const PairProperties<double>&, history_type&) const {
        return {};
    }
};
struct NoStiffness {
    using scalar_type = double;
    using history_type = LinearSpring::history_type;
    static constexpr bool has_tangential = false;
    ContactForce<double> evaluate(const ContactKinematics<double>&, const PairProperties<double>&,
                                  history_type&) const noexcept {
        return {};
    }
    double interaction_range(const PairProperties<double>&) const noexcept { return 0.0; }
};
struct NoRange {
    using scalar_type = double;
    using history_type = LinearSpring::history_type;
    static constexpr bool has_tangential = false;
    ContactForce<double> evaluate(const ContactKinematics<double>&, const PairProperties<double>&,
                                  history_type&) const noexcept {
        return {};
    }
    double stiffness(double, const PairProperties<double>&, const history_type&) const noexcept { return 1.0; }
};
struct NoTangentialFlag {
    using scalar_type = double;
    using history_type = LinearSpring::history_type;
    ContactForce<double> evaluate(const ContactKinematics<double>&, const PairProperties<double>&,
                                  history_type&) const noexcept {
        return {};
    }
    double stiffness(double, const PairProperties<double>&, const history_type&) const noexcept { return 1.0; }
    double interaction_range(const PairProperties<double>&) const noexcept { return 0.0; }
};
struct LaneKernelDeclaredNotProvided : LinearSpring {
    static constexpr bool has_lane_kernel = true;
};

}  // namespace

TEST_CASE("powdem's contact models satisfy SimulationContactModel", "[simulation]") {
    STATIC_REQUIRE(SimulationContactModel<ContactModel<Hertz<double>>>);
    STATIC_REQUIRE(SimulationContactModel<ContactModel<Hertz<float>, CoulombFriction<float>>>);
    STATIC_REQUIRE(SimulationContactModel<ContactModel<ElasticPlasticAdhesive<double>, CoulombFriction<double>>>);
    STATIC_REQUIRE(model_has_pair_properties_hook<ContactModel<ElasticPlasticAdhesive<double>>>);
    STATIC_REQUIRE(SimulationContactModel<LinearSpring>);
    STATIC_REQUIRE_FALSE(model_has_pair_properties_hook<LinearSpring>);
    STATIC_REQUIRE_FALSE(model_uses_lanes<LinearSpring>);
}

TEST_CASE("A type missing a required member fails the part of SimulationContactModel named after it", "[simulation]") {
    STATIC_REQUIRE_FALSE(detail::model_has_scalar_type<NoScalar>);
    STATIC_REQUIRE_FALSE(detail::model_has_history_type<HistoryNotTriviallyCopyable>);
    STATIC_REQUIRE_FALSE(detail::model_has_evaluate<ThrowingEvaluate>);
    STATIC_REQUIRE_FALSE(detail::model_has_stiffness<NoStiffness>);
    STATIC_REQUIRE_FALSE(detail::model_has_interaction_range<NoRange>);
    STATIC_REQUIRE_FALSE(detail::model_declares_has_tangential<NoTangentialFlag>);
    STATIC_REQUIRE_FALSE(detail::model_lane_kernel_consistent<LaneKernelDeclaredNotProvided>);
    // Each of them is therefore no SimulationContactModel, for that reason alone: the other parts hold.
    STATIC_REQUIRE(detail::model_has_evaluate<NoStiffness> && detail::model_has_interaction_range<NoStiffness>);
    STATIC_REQUIRE_FALSE(SimulationContactModel<NoScalar>);
    STATIC_REQUIRE_FALSE(SimulationContactModel<HistoryNotTriviallyCopyable>);
    STATIC_REQUIRE_FALSE(SimulationContactModel<ThrowingEvaluate>);
    STATIC_REQUIRE_FALSE(SimulationContactModel<NoStiffness>);
    STATIC_REQUIRE_FALSE(SimulationContactModel<NoRange>);
    STATIC_REQUIRE_FALSE(SimulationContactModel<NoTangentialFlag>);
    STATIC_REQUIRE_FALSE(SimulationContactModel<LaneKernelDeclaredNotProvided>);
}

TEST_CASE("A user's minimal model (no lane kernel, no hook) runs and keeps its energy", "[simulation]") {
    using namespace powdem_sim_test;
    // A row of spheres 1 % of the radius apart; the first is sent at 1 m/s into its neighbour and
    // the collisions run down the periodic row and around. Undamped linear springs: velocity
    // Verlet keeps the energy to O(dt^2) through every collision.
    const double r = 1e-3;
    Lattice l = simple_cubic(3, 2 * r * 1.01, r);
    SimulationSettings<double> settings;
    settings.time_step_safety = 0.05;
    Simulation<LinearSpring, NoDamping<double>> sim(LinearSpring{}, SpeciesTable<double>({soft_elastic()}), l.cell,
                                                    l.positions, l.radii, l.species, NoDamping<double>{}, settings);
    sim.set_velocity(0, Vector3<double>(0, 0, 1.0));
    auto energy = [&] {
        double e = sim.kinetic_energy();
        sim.for_each_contact([&](const auto& c) { e += 0.5 * 1e3 * c.overlap * c.overlap; });
        return e;
    };
    const double e0 = energy();
    double worst = 0.0;
    int steps_in_contact = 0;
    for (int s = 0; s < 2000; ++s) {
        sim.step();
        worst = std::max(worst, std::abs(energy() - e0));
        steps_in_contact += static_cast<int>(sim.contacts_in_touch() > 0);
    }
    INFO("largest energy error " << worst << " J of " << e0 << " J; steps in contact " << steps_in_contact);
    REQUIRE(steps_in_contact > 100);  // the law was exercised: several collisions of ~60 steps each
    // Verlet's energy error through a linear contact is ~(omega dt)^2 / 8 of the collision energy;
    // dt is 1/20 of half the two-body critical step 2 / omega (the engine's first-contact cap), so
    // omega dt = 0.05 and the error ~3e-4 per contact (7e-4 measured, with two at once): 1e-2
    // leaves room and still fails for a wrong force or a missed contact.
    REQUIRE(worst < 1e-2 * e0);
    // replace_species without the hook: histories are kept (empty here), masses follow the table.
    Material<double> denser = soft_elastic();
    denser.mass_density *= 2;
    const double m0 = sim.particles().mass[0];
    sim.replace_species(SpeciesTable<double>({denser}));
    REQUIRE(sim.particles().mass[0] == 2 * m0);  // doubling is exact in binary
}
