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

template <bool Rotations>
Sim<Rotations> grazing_pair() {
    // Two equal elastic spheres slightly overlapping along x in the middle of a large cell (no
    // periodic image in reach, no wrapping during the run), sliding past each other along y.
    const double r = 1e-4;
    const Material<double> glass{70e9, 0.25, std::numeric_limits<double>::infinity(), 2500, 0};
    const std::array<Vector3<double>, 2> x{Vector3<double>(5e-4, 5e-4, 5e-4), Vector3<double>(5e-4 + 2 * r - 2e-7, 5e-4, 5e-4)};
    const std::array<double, 2> radii{r, r};
    const std::array<std::uint32_t, 2> species{0, 0};
    Sim<Rotations> sim(Model{Hertz<double>{}, CoulombFriction<double>{0.3}}, SpeciesTable<double>({glass}),
                       PeriodicCell<double>::cube(1e-3), x, radii, species, NoDamping<double>{});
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
