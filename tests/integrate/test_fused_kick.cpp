// The fused first half of a step (kick_drift_deform) against the separate operations it stands
// for, and the Damping concept against policies that meet it and ones that do not.

#include <catch2/catch.hpp>

#include <cstddef>
#include <random>
#include <vector>

#include "powdem/cell/affine_deformation.hpp"
#include "powdem/integrate/damping.hpp"
#include "powdem/integrate/velocity_verlet.hpp"

using namespace powdem;

namespace {

struct Cloud {
    std::vector<Vector3<double>> x, v, f;
    std::vector<double> m;
};

// Random positions, velocities (of both signs, some exactly zero: the sign branch of local
// damping), forces and masses spread over three decades.
Cloud random_cloud(std::size_t n, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Cloud c;
    for (std::size_t i = 0; i < n; ++i) {
        c.x.emplace_back(u(rng), u(rng), u(rng));
        c.v.emplace_back(i % 7 == 0 ? 0.0 : u(rng), u(rng), u(rng));
        c.f.emplace_back(1e3 * u(rng), 1e3 * u(rng), 1e3 * u(rng));
        c.m.push_back(std::pow(10.0, 3.0 * (u(rng) + 1.0) / 2.0) * 1e-6);
    }
    return c;
}

// A policy whose call may throw: not a Damping (the particle loops must not throw).
struct ThrowingDamping {
    Vector3<double> operator()(const Vector3<double>& f, const Vector3<double>&, double) const { return f; }
};
// A policy that cannot be called on a const object: not a Damping (one policy is shared).
struct MutatingDamping {
    Vector3<double> operator()(const Vector3<double>& f, const Vector3<double>&, double) noexcept { return f; }
};

template <class D>
void require_fused_equals_separate(const D& damping) {
    const Cloud start = random_cloud(1000, 7);
    const double dt = 3.7e-6;
    // A general displacement-gradient increment (compression, shear and rotation together).
    Matrix3<double> l;
    l << -300.0, 40.0, 0.0, 10.0, -250.0, 25.0, -5.0, 0.0, 120.0;
    const Matrix3<double> increment = displacement_gradient_increment(l, dt);

    Cloud fused = start;
    kick_drift_deform<double>(fused.x, fused.v, fused.f, fused.m, dt, increment, damping);

    Cloud separate = start;
    half_kick<double>(separate.v, separate.f, separate.m, dt, damping);
    drift<double>(separate.x, separate.v, dt);
    apply_affine_motion<double>(increment, separate.x);

    std::size_t different = 0;
    for (std::size_t i = 0; i < start.x.size(); ++i) {
        different += static_cast<std::size_t>(fused.x[i] != separate.x[i] || fused.v[i] != separate.v[i]);
    }
    INFO("particles whose fused result differs from half_kick + drift + apply_affine_motion: " << different);
    REQUIRE(different == 0);  // the same operations in the same order: equal to the bit
    // And the step did something: a test of a no-op would pass trivially.
    REQUIRE(fused.x[1] != start.x[1]);
    REQUIRE(fused.v[1] != start.v[1]);
}

}  // namespace

TEST_CASE("kick_drift_deform equals half_kick, drift and apply_affine_motion to the bit", "[integrate]") {
    SECTION("local damping") { require_fused_equals_separate(LocalDamping<double>(0.3)); }
    SECTION("viscous damping") { require_fused_equals_separate(ViscousDamping<double>(1e-3)); }
    SECTION("no damping") { require_fused_equals_separate(NoDamping<double>{}); }
}

TEST_CASE("damped_half_kick is the kick of one particle, for translations and rotations alike", "[integrate]") {
    const LocalDamping<double> damping(0.5);
    Vector3<double> v(1.0, -2.0, 0.0);
    const Vector3<double> f(4.0, 4.0, -4.0);
    damped_half_kick(v, f, 2.0, 0.5, damping);
    // Local damping, F_k - alpha |F_k| sign(v_k): x pushes along v (4 - 2 = 2), y pushes against
    // it (4 + 2 = 6), z has v = 0 (-4 kept). v += (h / m) F' with h / m = 0.25.
    INFO("v = " << v.transpose());
    REQUIRE(v == Vector3<double>(1.5, -0.5, -1.0));  // exact in binary: quarters of small integers
}

TEST_CASE("The Damping concept accepts powdem's policies and rejects throwing or mutating ones", "[integrate]") {
    STATIC_REQUIRE(Damping<NoDamping<double>, double>);
    STATIC_REQUIRE(Damping<LocalDamping<double>, double>);
    STATIC_REQUIRE(Damping<ViscousDamping<float>, float>);
    STATIC_REQUIRE_FALSE(Damping<ThrowingDamping, double>);
    STATIC_REQUIRE_FALSE(Damping<MutatingDamping, double>);
    STATIC_REQUIRE_FALSE(Damping<LocalDamping<double>, int>);  // the scalar must be floating-point
}
