// Velocity Verlet with the contact laws: energy conservation, convergence order, stability limit.

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <vector>

#include "powdem/contact/hertz.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/integrate/critical_time_step.hpp"
#include "powdem/integrate/damping.hpp"
#include "powdem/integrate/mass_scaling.hpp"
#include "powdem/integrate/velocity_verlet.hpp"

using namespace powdem;

namespace {

// Two equal spheres approaching head-on along x, interacting through Hertz or a linear spring.
struct TwoBody {
    double radius = 1e-4;
    double mass = 0.0;
    PairProperties<double> pair{};
    double spring = 0.0;  // > 0: a bonded linear spring k h (tensile too) instead of Hertz
    std::array<Vector3<double>, 2> x{}, v{}, f{};
    std::array<double, 2> m{};

    explicit TwoBody(double approach_speed) {
        const Material<double> steel{210e9, 0.3, std::numeric_limits<double>::infinity(), 7800, 0};
        pair = make_pair_properties(steel, radius, radius);
        mass = 7800 * 4.0 / 3.0 * 3.141592653589793 * radius * radius * radius;
        m = {mass, mass};
        x[0] = {0, 0, 0};
        x[1] = {2 * radius + 1e-7, 0, 0};
        v[0] = {approach_speed / 2, 0, 0};
        v[1] = {-approach_speed / 2, 0, 0};
        forces();
    }
    double overlap() const { return 2 * radius - (x[1] - x[0]).norm(); }
    double force_of(double h) const { return spring > 0 ? spring * h : Hertz<double>::force(h, pair); }
    double potential() const {
        const double h = overlap();
        if (spring > 0) return 0.5 * spring * h * h;
        if (!(h > 0)) return 0.0;
        return 0.4 * Hertz<double>::force(h, pair) * h;  // integral of c h^(3/2) = (2/5) c h^(5/2)
    }
    double energy() const { return 0.5 * mass * (v[0].squaredNorm() + v[1].squaredNorm()) + potential(); }
    void forces() {
        const Vector3<double> n = (x[1] - x[0]).normalized();
        const double N = force_of(overlap());
        f[0] = -N * n;
        f[1] = N * n;
    }
    template <class Damping>
    void step(double dt, const Damping& damping) {
        velocity_verlet_step<double>(x, v, f, m, dt, damping, [this] { forces(); });
    }
};

double collision_time_scale(const TwoBody& b, double speed) {
    // Hertz collision duration ~ 2.87 (mu^2 / (R E^2 v))^(1/5) with mu the reduced mass.
    const double mu = b.mass / 2;
    return 2.87 * std::pow(mu * mu / (b.pair.effective_radius * b.pair.effective_modulus * b.pair.effective_modulus * speed), 0.2);
}

}  // namespace

TEST_CASE("Undamped Hertz collision conserves energy with an error shrinking as dt^2", "[integrate]") {
    // Across a collision the energy error of velocity Verlet is O(dt^2); halving dt must quarter
    // the worst relative error. Measured order reported; required in [1.8, 2.2] (second order,
    // with some room for the non-smooth start of the Hertz force at h = 0).
    const double speed = 0.5;
    std::vector<double> errors;
    std::vector<double> steps;
    for (int refinement = 0; refinement < 4; ++refinement) {
        TwoBody b(speed);
        const double t_c = collision_time_scale(b, speed);
        const double dt = t_c / (50.0 * std::pow(2.0, refinement));
        const double e0 = b.energy();
        double worst = 0;
        for (double t = 0; t < 2 * t_c; t += dt) {
            b.step(dt, NoDamping<double>{});
            worst = std::max(worst, std::abs(b.energy() - e0) / e0);
        }
        errors.push_back(worst);
        steps.push_back(dt);
    }
    for (std::size_t i = 1; i < errors.size(); ++i) {
        const double order = std::log(errors[i - 1] / errors[i]) / std::log(steps[i - 1] / steps[i]);
        INFO("dt " << steps[i] << " worst relative energy error " << errors[i] << " order " << order);
        CHECK(order > 1.8);
        CHECK(order < 2.2);
    }
    INFO("finest worst relative energy error " << errors.back());
    REQUIRE(errors.back() < 1e-4);  // at t_c/400 the collision is resolved well
}

TEST_CASE("Velocity Verlet positions converge at second order", "[integrate]") {
    // Self-convergence on a smooth stretch of motion: a Hertz pair released from rest at an
    // overlap of 1 um, followed for a fraction of its rebound while it stays in contact (the
    // force is smooth there; the onset of contact at h = 0 is not, and would blur the order).
    // The differences between successive refinements must shrink by 4 per halving of dt.
    std::vector<double> finals;
    for (int refinement = 0; refinement < 4; ++refinement) {
        TwoBody b(0.0);
        b.x[1] = {2 * b.radius - 1e-6, 0, 0};
        b.forces();
        const double t_end = 0.2 * collision_time_scale(b, 0.5);
        const int n = static_cast<int>(40 * std::pow(2.0, refinement));
        const double dt = t_end / n;
        for (int i = 0; i < n; ++i) b.step(dt, NoDamping<double>{});
        REQUIRE(b.overlap() > 0);  // still on the smooth branch
        finals.push_back(b.x[1][0] - b.x[0][0]);
    }
    const double r1 = std::abs(finals[1] - finals[0]) / std::abs(finals[2] - finals[1]);
    const double r2 = std::abs(finals[2] - finals[1]) / std::abs(finals[3] - finals[2]);
    INFO("successive difference ratios " << r1 << " " << r2 << " (4 = second order)");
    REQUIRE(std::log2(r2) == Approx(2.0).margin(0.25));  // order 2 within 0.25
}

TEST_CASE("A linear contact is stable just below the two-body critical step and blows up just above", "[integrate]") {
    // For a linear spring between two masses the exact limit is 2 sqrt(mu / k); at 0.98 of it
    // the energy stays bounded, at 1.02 it grows without bound. The bound of CriticalTimeStep
    // (Gershgorin) must not exceed the exact limit.
    const double k = 1e6;
    auto run = [&](double fraction) {
        TwoBody b(0.0);
        b.spring = k;
        b.x[1] = {2 * b.radius - 1e-7, 0, 0};  // start compressed, at rest: a pure oscillation
        b.forces();
        const double dt = fraction * two_body_critical_time_step(b.mass, b.mass, k);
        const double e0 = b.energy();
        double worst = 0;
        for (int i = 0; i < 2000; ++i) {
            b.step(dt, NoDamping<double>{});
            worst = std::max(worst, b.energy() / e0);
        }
        return worst;
    };
    const double stable = run(0.98);
    const double unstable = run(1.02);
    INFO("max E/E0 at 0.98 dt_c: " << stable << ", at 1.02 dt_c: " << unstable);
    REQUIRE(stable < 30.0);      // bounded: Verlet's shadow energy oscillates, amplitude ~1/(1-(dt/dt_c)^2)
    REQUIRE(unstable > 100.0);   // exponential growth: the instability is visible, not silent

    std::array<double, 2> masses{1.0, 1.0};
    CriticalTimeStep<double> bound(masses);
    bound.add_contact(0, 1, k);
    REQUIRE(bound.value() <= two_body_critical_time_step(1.0, 1.0, k) * (1 + 1e-12));
}

TEST_CASE("Mass scaling by f raises the critical step by sqrt(f)", "[integrate]") {
    const MassScaling<double> scaling(100.0);
    REQUIRE(scaling.scaled_time_step(1e-8) == Approx(1e-7).epsilon(1e-14));
    const auto reach = MassScaling<double>::to_reach(1e-6, 1e-8);
    REQUIRE(reach.factor() == Approx(1e4).epsilon(1e-12));
    REQUIRE(MassScaling<double>::to_reach(1e-9, 1e-8).factor() == 1.0);  // never below physical mass
    REQUIRE_THROWS_WITH(MassScaling<double>(0.5), Catch::Contains("mass_scaling") && Catch::Contains("[1, +inf)"));
}

TEST_CASE("Local damping removes energy from a bouncing contact; viscous damping decays at 1/tau", "[integrate]") {
    TwoBody local(0.5);
    TwoBody free(0.5);
    const double t_c = collision_time_scale(local, 0.5);
    const double dt = t_c / 200;
    for (double t = 0; t < 2 * t_c; t += dt) {
        local.step(dt, LocalDamping<double>(0.3));
        free.step(dt, NoDamping<double>{});
    }
    INFO("rebound energy ratio with local damping " << local.energy() / free.energy());
    REQUIRE(local.energy() < 0.9 * free.energy());

    // A free particle under viscous damping: v(t) = v0 exp(-t / tau), Verlet to O(dt^2).
    std::array<Vector3<double>, 1> x{Vector3<double>::Zero()}, v{Vector3<double>::UnitX()}, f{Vector3<double>::Zero()};
    std::array<double, 1> m{2.0};
    const double tau = 1.0, h = 1e-3;
    for (int i = 0; i < 1000; ++i) velocity_verlet_step<double>(x, v, f, m, h, ViscousDamping<double>(tau), [] {});
    REQUIRE(v[0][0] == Approx(std::exp(-1.0)).epsilon(1e-3));  // O(h) = 1e-3 per unit time of explicit damping
    REQUIRE_THROWS_WITH(LocalDamping<double>(1.0), Catch::Contains("local_damping") && Catch::Contains("[0, 1)"));
    REQUIRE_THROWS_WITH(ViscousDamping<double>(-1.0), Catch::Contains("relaxation_time"));
}
