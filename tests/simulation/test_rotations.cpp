// Optional rotations: a frictional contact spins the spheres while the total angular momentum
// (orbital + spin) is conserved, and a scene without rotations stores no rotational state.

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/species_table.hpp"
#include "powdem/integrate/damping.hpp"
#include "powdem/simulation/simulation.hpp"

using namespace powdem;

namespace {

using Model = ContactModel<Hertz<double>, CoulombFriction<double>>;
template <bool Rotations>
using Sim = Simulation<Model, NoDamping<double>, Rotations>;

constexpr double pair_radius = 1e-4;  // of touching_pair's spheres
constexpr double pair_overlap = 2e-7;

// Two equal elastic spheres overlapping by pair_overlap along x in the middle of a large cell (no
// periodic image in reach, no wrapping during a short run), at rest.
template <bool Rotations>
Sim<Rotations> touching_pair(const SimulationSettings<double>& settings = {}) {
    const double r = pair_radius;
    const Material<double> glass{70e9, 0.25, std::numeric_limits<double>::infinity(), 2500, 0};
    const std::array<Vector3<double>, 2> x{Vector3<double>(5e-4, 5e-4, 5e-4),
                                           Vector3<double>(5e-4 + 2 * r - pair_overlap, 5e-4, 5e-4)};
    const std::array<double, 2> radii{r, r};
    const std::array<std::uint32_t, 2> species{0, 0};
    return Sim<Rotations>(Model{Hertz<double>{}, CoulombFriction<double>{0.3}}, SpeciesTable<double>({glass}),
                          PeriodicCell<double>::cube(1e-3), x, radii, species, NoDamping<double>{}, settings);
}

// touching_pair, sliding past each other along y.
template <bool Rotations>
Sim<Rotations> grazing_pair() {
    Sim<Rotations> sim = touching_pair<Rotations>();
    sim.set_velocity(0, Vector3<double>(0, 0.01, 0));
    sim.set_velocity(1, Vector3<double>(0, -0.01, 0));
    return sim;
}

template <class S>
Vector3<double> angular_momentum(const S& sim) {
    const auto& p = sim.particles();
    Vector3<double> l = Vector3<double>::Zero();
    for (std::size_t i = 0; i < p.size(); ++i) {
        l += p.mass[i] * p.position[i].cross(p.velocity[i]);
        if (p.has_rotations()) l += p.moment_of_inertia(i) * p.angular_velocity[i];
    }
    return l;
}

}  // namespace

TEST_CASE("With rotations a sliding contact spins the spheres and conserves total angular momentum", "[simulation][rotations]") {
    auto sim = grazing_pair<true>();
    const Vector3<double> l0 = angular_momentum(sim);
    for (int i = 0; i < 400; ++i) sim.step();
    const Vector3<double> l1 = angular_momentum(sim);
    const auto& w = sim.particles().angular_velocity;
    INFO("spin z " << w[0].z() << " " << w[1].z() << ", L0 " << l0.transpose() << ", L1 " << l1.transpose());
    // Friction opposes the sliding: both spheres spin the same way about z (the contact drags the
    // right side of sphere 0 down and the left side of sphere 1 up).
    REQUIRE(w[0].z() < 0);
    REQUIRE(w[1].z() < 0);
    REQUIRE(w[0].z() == Approx(w[1].z()).epsilon(1e-9));  // symmetric pair, equal lever arms
    // Equal and opposite forces at one contact point: no net torque about any origin, so L is
    // conserved up to rounding of the sums (1e-9 of the orbital momentum's scale).
    REQUIRE((l1 - l0).norm() <= 1e-9 * l0.norm());
}

TEST_CASE("Without rotations no rotational state is stored and the spin stays zero", "[simulation][rotations]") {
    auto sim = grazing_pair<false>();
    for (int i = 0; i < 50; ++i) sim.step();
    REQUIRE_FALSE(sim.particles().has_rotations());
    REQUIRE(sim.particles().angular_velocity.capacity() == 0);
    REQUIRE(sim.particles().torque.capacity() == 0);
}

TEST_CASE("powdem::cross is Eigen's cross product to the bit", "[simulation]") {
    // The engine's torques and spins use core/types.hpp's cross (so that it need not include
    // <Eigen/Geometry>); it must do Eigen's arithmetic exactly, or rotating runs would change.
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1e3, 1e3);
    for (int k = 0; k < 1000; ++k) {
        const Vector3<double> a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
        REQUIRE(cross<double>(a, b) == a.cross(b));
        const Vector3<float> af = a.cast<float>(), bf = b.cast<float>();
        REQUIRE(cross<float>(af, bf) == af.cross(bf));
    }
}

TEST_CASE("set_angular_velocities starts the spheres spinning, and a bad list is refused by name", "[simulation][rotations]") {
    auto sim = grazing_pair<true>();
    const std::array<Vector3<double>, 2> w{Vector3<double>(0, 0, 50.0), Vector3<double>(10.0, 0, 0)};
    const double translational = sim.kinetic_energy();
    sim.set_angular_velocities(w);
    const auto& p = sim.particles();
    REQUIRE(p.angular_velocity[0] == w[0]);
    REQUIRE(p.angular_velocity[1] == w[1]);
    // kinetic_energy() counts the spin: (1/2) I w^2 per sphere on top of the translational part
    // (1e-12: the sums' rounding).
    const double spin = 0.5 * (p.moment_of_inertia(0) * w[0].squaredNorm() + p.moment_of_inertia(1) * w[1].squaredNorm());
    REQUIRE(sim.kinetic_energy() == Approx(translational + spin).epsilon(1e-12));
    // The spin about z moves the first sphere's contact point, so friction brakes it within a step.
    sim.step();
    REQUIRE(p.angular_velocity[0].z() != 50.0);

    const std::array<Vector3<double>, 1> too_few{Vector3<double>::Zero()};
    REQUIRE_THROWS_WITH(sim.set_angular_velocities(too_few),
                        Catch::Contains("angular_velocities has 1 entries, allowed exactly 2"));
    const std::array<Vector3<double>, 2> bad{Vector3<double>::Zero(), Vector3<double>(0, std::nan(""), 0)};
    REQUIRE_THROWS_WITH(sim.set_angular_velocities(bad), Catch::Contains("angular_velocities: the entry of particle 1 is not finite"));
}

TEST_CASE("spin_lever_arm: the spin enters the sliding velocity at r - h/2 by default, at r with SpinLeverArm::radius",
          "[simulation][rotations]") {
    // Two touching spheres at rest, the first spinning about z: in one step the friction spring
    // stretches by arm w dt along y (the contact normal is x), arm = r - h/2 or r.
    const double r = pair_radius, h = pair_overlap, w = 40.0, dt = 1e-9;
    auto elongation_after_one_step = [&](SpinLeverArm arm) {
        SimulationSettings<double> settings;
        settings.time_step = dt;
        settings.spin_lever_arm = arm;
        Sim<true> sim = touching_pair<true>(settings);
        const std::array<Vector3<double>, 2> spins{Vector3<double>(0, 0, w), Vector3<double>::Zero()};
        sim.set_angular_velocities(spins);
        sim.step();
        double elongation = 0;
        sim.for_each_listed_pair([&](std::size_t, std::size_t, const auto&, const auto& history) {
            elongation = std::hypot(history.tangential.elongation[0], history.tangential.elongation[1],
                                    history.tangential.elongation[2]);
        });
        return elongation;
    };
    // The half-step spin and the overlap move by O(dt) within the step (the normal force pushes
    // the spheres apart by ~1e-6 of h here, the torque slows the spin by less): 1e-5 covers both
    // and keeps the two arms, 1e-3 apart, well separated.
    REQUIRE(elongation_after_one_step(SpinLeverArm::contact_point) == Approx((r - h / 2) * w * dt).epsilon(1e-5));
    REQUIRE(elongation_after_one_step(SpinLeverArm::radius) == Approx(r * w * dt).epsilon(1e-5));

    SimulationSettings<double> bad;
    bad.spin_lever_arm = static_cast<SpinLeverArm>(7);
    REQUIRE_THROWS_WITH(validated_settings(bad), Catch::Contains("spin_lever_arm = 7"));
}

TEST_CASE("spin_lever_arm is part of the fingerprint only when it is not the default", "[simulation][rotations]") {
    SimulationSettings<double> s;
    const ParameterFingerprint before = settings_fingerprint(s);
    s.spin_lever_arm = SpinLeverArm::radius;
    const ParameterFingerprint after = settings_fingerprint(s);
    REQUIRE(after.entries().size() == before.entries().size() + 1);
    REQUIRE(after.entries().back().name == "settings.spin_lever_arm");
}
