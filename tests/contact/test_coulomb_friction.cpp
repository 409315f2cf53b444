// CoulombFriction (Eq. 14, docs/theory.md section 4): the sticking spring T = -k_t xi, the Coulomb bound
// under random loading including tensile N (both TensileSliding rules), the spring kept in the
// contact plane as the normal turns, its reset out of contact, the sliding direction, and the
// validation of its parameters.
//
// Set POWDEM_TEST_REPORT=1 to print the largest error each test observed.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Geometry>  // cross products

#include "powdem/contact/concepts.hpp"
#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/law_test_harness.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/contact/normal_response.hpp"
#include "powdem/contact/pair_properties.hpp"

namespace {

using powdem::CoulombFriction;
using powdem::NormalResponse;
using powdem::NormalState;
using powdem::PairProperties;
using powdem::TangentialSpring;
using powdem::TensileSliding;
using powdem::Vector3;
namespace harness = powdem::harness;

template <class T>
constexpr T eps = std::numeric_limits<T>::epsilon();

template <class T>
void report(const char* what, double value) {
    if (std::getenv("POWDEM_TEST_REPORT")) {
        std::printf("[report] %-72s %-6s %.3e\n", what, sizeof(T) == sizeof(float) ? "float" : "double", value);
    }
}

template <class T>
PairProperties<T> fig3_pair() {
    return powdem::make_pair_properties(powdem::fig3_material<T>(), T(150e-6), T(150e-6));
}

// A contact carrying N on a contact of radius a, on a branch that touches.
template <class T>
NormalResponse<T> touching(T force, T radius, NormalState state = NormalState::unloading) {
    return {force, radius, state};
}

template <class T>
T relative_difference(const Vector3<T>& a, const Vector3<T>& b) {
    return (a - b).norm() / std::max(a.norm(), b.norm());
}

}  // namespace

TEMPLATE_TEST_CASE("CoulombFriction: the law satisfies TangentialLaw with a flat three-component history",
                   "[contact][coulomb_friction]", float, double) {
    using T = TestType;
    STATIC_REQUIRE(powdem::TangentialLaw<CoulombFriction<T>>);
    STATIC_REQUIRE(std::is_trivially_copyable_v<TangentialSpring<T>>);
    STATIC_REQUIRE(sizeof(TangentialSpring<T>) == 3 * sizeof(T));
    const TangentialSpring<T> fresh{};
    REQUIRE(fresh.vector().isZero(0));  // default-constructed = a contact never sheared
}

TEMPLATE_TEST_CASE("CoulombFriction: sticking gives T = -k_t xi with k_t = ratio * 2 E a",
                   "[contact][coulomb_friction]", float, double) {
    using T = TestType;
    const auto pair = fig3_pair<T>();
    const T a = T(50e-6);
    const Vector3<T> n = Vector3<T>(1, 2, -2) / T(3);                   // unit, exactly representable
    const Vector3<T> t1 = Vector3<T>(2, 1, 2) / T(3);                   // unit, orthogonal to n
    const Vector3<T> t2 = n.cross(t1);
    T worst = 0;
    for (const T ratio : {T(0.25), T(1), T(2)}) {
        const CoulombFriction<T> law(T(0.1), ratio);
        const T k = ratio * T(2) * pair.effective_modulus * a;  // Eq. 14's sticking stiffness
        // The stiffness is the same whatever branch the normal law is on (section 4).
        for (const NormalState state : {NormalState::elastic, NormalState::plastic, NormalState::unloading, NormalState::reformed}) {
            const auto normal = touching(T(10), a, state);
            REQUIRE(law.stiffness(normal, pair) == k);
            TangentialSpring<T> spring;
            // Two increments in the plane, plus out-of-plane parts the law must drop.
            const Vector3<T> d1 = T(1e-9) * t1 + T(3e-9) * n;
            const Vector3<T> d2 = T(-2e-9) * t2 - T(5e-9) * n;
            (void)law.evaluate(n, d1, normal, pair, spring);
            const Vector3<T> force = law.evaluate(n, d2, normal, pair, spring);
            const Vector3<T> xi = T(1e-9) * t1 - T(2e-9) * t2;  // the accumulated in-plane displacement
            const Vector3<T> expected = -k * xi;
            const T err = relative_difference(force, expected);
            worst = std::max(worst, err);
            INFO("ratio " << ratio << ", state " << powdem::to_string(state) << ": T = " << force.transpose()
                          << ", expected " << expected.transpose());
            REQUIRE(force.norm() < law.sliding_limit(normal.force));  // still sticking
            // Projection, rescale and two additions: a few roundings of the vector.
            REQUIRE(err <= 16 * eps<T>);
            REQUIRE(relative_difference<T>(spring.vector(), xi) <= 16 * eps<T>);
        }
    }
    report<T>("Coulomb sticking force vs -k_t xi (rel)", worst);
}

TEMPLATE_TEST_CASE("CoulombFriction: random loading never exceeds the Coulomb limit, tensile N included",
                   "[contact][coulomb_friction]", float, double) {
    using T = TestType;
    const auto pair = fig3_pair<T>();
    const Vector3<T> n = Vector3<T>(T(0.48), T(0.6), T(0.64));  // unit: 0.48^2 + 0.6^2 + 0.64^2 = 1
    for (const TensileSliding rule : {TensileSliding::absolute_load, TensileSliding::free}) {
        const CoulombFriction<T> law(T(0.1), T(1), rule);
        std::mt19937 rng(20030901u);
        std::uniform_real_distribution<double> unit(-1.0, 1.0);
        std::uniform_real_distribution<double> decade(-11.0, -6.0);
        std::vector<harness::TangentialStep<T>> steps;
        for (int i = 0; i < 20000; ++i) {
            // N from -20 to 20 N (the Fig. 3 contact reaches N0 = 18 N and adheres down to a few N),
            // a from 1 to 70 um, increments of 1e-11 to 1e-6 m in any direction (normal part included).
            const T force = T(20 * unit(rng));
            const T radius = T(1e-6 + 69e-6 * (unit(rng) + 1) / 2);
            const Vector3<T> direction = Vector3<T>(T(unit(rng)), T(unit(rng)), T(unit(rng))).normalized();
            steps.push_back({touching(force, radius), T(std::pow(10.0, decade(rng))) * direction});
        }
        const auto ratios = harness::coulomb_ratios(law, pair, n, std::span<const harness::TangentialStep<T>>(steps));
        T worst = 0;
        int sliding = 0, sticking = 0;
        for (std::size_t i = 0; i < ratios.size(); ++i) {
            INFO("rule " << (rule == TensileSliding::free ? "free" : "absolute_load") << ", step " << i << ": N = "
                         << steps[i].normal.force << ", |T| / limit = " << ratios[i]);
            // Scaling the force onto the limit rounds to a few eps; nothing else may exceed it.
            REQUIRE(ratios[i] <= T(1) + 4 * eps<T>);
            worst = std::max(worst, ratios[i] - T(1));
            if (ratios[i] >= T(1) - 4 * eps<T>) ++sliding;
            else ++sticking;
            if (rule == TensileSliding::free && !(steps[i].normal.force > T(0))) REQUIRE(ratios[i] == T(0));
        }
        INFO("sliding steps " << sliding << ", sticking steps " << sticking);
        REQUIRE(sliding > 1000);   // the sequence really exercises both regimes
        REQUIRE(sticking > 1000);
        report<T>((std::string("Coulomb |T|/limit - 1, ") + (rule == TensileSliding::free ? "free" : "absolute_load")).c_str(),
                  double(worst));
    }
}

TEMPLATE_TEST_CASE("CoulombFriction: the sliding limit for tensile N is the documented one",
                   "[contact][coulomb_friction]", float, double) {
    using T = TestType;
    const CoulombFriction<T> absolute(T(0.1));  // the default rule
    const CoulombFriction<T> free(T(0.1), T(1), TensileSliding::free);
    REQUIRE(absolute.tensile_sliding() == TensileSliding::absolute_load);
    REQUIRE(absolute.sliding_limit(T(5)) == T(0.1) * T(5));
    REQUIRE(absolute.sliding_limit(T(-5)) == T(0.1) * T(5));  // an adhered contact in tension resists sliding
    REQUIRE(free.sliding_limit(T(5)) == T(0.1) * T(5));
    REQUIRE(free.sliding_limit(T(-5)) == T(0));  // no resistance in tension

    // Driven hard in tension: absolute_load slides at mu |N|, free carries nothing and keeps no spring.
    const auto pair = fig3_pair<T>();
    const Vector3<T> n = Vector3<T>::UnitZ();
    const auto tensile = touching(T(-2), T(40e-6));
    TangentialSpring<T> sa, sf;
    const Vector3<T> d(T(1e-6), 0, 0);
    const Vector3<T> fa = absolute.evaluate(n, d, tensile, pair, sa);
    const Vector3<T> ff = free.evaluate(n, d, tensile, pair, sf);
    REQUIRE(std::abs(fa.norm() - T(0.2)) <= 4 * eps<T> * T(0.2));
    REQUIRE(ff.isZero(0));
    REQUIRE(sf.vector().isZero(0));
}

TEMPLATE_TEST_CASE("CoulombFriction: gross sliding opposes the displacement and shortens the spring",
                   "[contact][coulomb_friction]", float, double) {
    using T = TestType;
    const auto pair = fig3_pair<T>();
    const T mu = T(0.1), force = T(12), a = T(60e-6);
    const CoulombFriction<T> law(mu);
    const auto normal = touching(force, a, NormalState::plastic);
    const T k = law.stiffness(normal, pair);
    const Vector3<T> n = Vector3<T>::UnitX();
    const Vector3<T> t = Vector3<T>(0, 3, 4) / T(5);
    TangentialSpring<T> spring;
    // Ten times the sticking range mu N / k in one step: gross sliding (Eq. 14).
    const T range = mu * force / k;
    const Vector3<T> slide = law.evaluate(n, T(10) * range * t, normal, pair, spring);
    INFO("T = " << slide.transpose() << ", mu N = " << mu * force);
    REQUIRE(std::abs(slide.norm() - mu * force) <= 4 * eps<T> * mu * force);  // |T| = mu N
    REQUIRE(slide.normalized().dot(t) <= T(-1) + 4 * eps<T>);                   // along -t: opposes the motion
    REQUIRE(std::abs(spring.vector().norm() - range) <= 4 * eps<T> * range);    // shortened to the limit
    // Continued sliding the same way stays at the limit; a small step back sticks again, unloading the spring.
    const Vector3<T> more = law.evaluate(n, range * t, normal, pair, spring);
    REQUIRE(relative_difference(more, slide) <= 8 * eps<T>);
    const Vector3<T> back = law.evaluate(n, T(-0.25) * range * t, normal, pair, spring);
    const Vector3<T> expected = T(-0.75) * mu * force * t;
    INFO("after a step back T = " << back.transpose() << ", expected " << expected.transpose());
    REQUIRE(relative_difference(back, expected) <= 16 * eps<T>);
    report<T>("Coulomb sticking after reversal vs -k (xi - d) (rel)", double(relative_difference(back, expected)));
}

TEMPLATE_TEST_CASE("CoulombFriction: the spring stays in the contact plane when the normal turns",
                   "[contact][coulomb_friction]", float, double) {
    using T = TestType;
    const auto pair = fig3_pair<T>();
    const CoulombFriction<T> law(T(0.1));
    const auto normal = touching(T(1e3), T(50e-6));  // a large N: the spring never slides here
    const T pi = std::numbers::pi_v<T>;
    const T d = T(1e-8);
    SECTION("the normal turns towards the spring: the spring turns with the plane") {
        T worst_plane = 0, worst_length = 0, worst_rotation = 0;
        TangentialSpring<T> spring;
        (void)law.evaluate(Vector3<T>::UnitX(), Vector3<T>(0, d, 0), normal, pair, spring);
        for (int i = 1; i <= 90; ++i) {  // 1 degree per step, about z, a quarter turn in all
            const T theta = T(i) * pi / T(180);
            const Vector3<T> n(std::cos(theta), std::sin(theta), 0);
            const Vector3<T> force = law.evaluate(n, Vector3<T>::Zero(), normal, pair, spring);
            const Vector3<T> xi = spring.vector();
            const Vector3<T> rotated = d * Vector3<T>(-std::sin(theta), std::cos(theta), 0);
            INFO("theta = " << i << " deg: xi = " << xi.transpose() << ", xi.n = " << xi.dot(n));
            worst_plane = std::max(worst_plane, std::abs(xi.dot(n)) / d);
            worst_length = std::max(worst_length, std::abs(xi.norm() - d) / d);
            worst_rotation = std::max(worst_rotation, relative_difference(xi, rotated));
            // Each step projects and rescales once: rounding accumulates over the steps.
            REQUIRE(std::abs(xi.dot(n)) <= 8 * eps<T> * d);
            REQUIRE(std::abs(xi.norm() - d) <= T(i) * 4 * eps<T> * d);
            // In the plane of n and xi, projecting onto the new plane and restoring the length is the rotation.
            REQUIRE(relative_difference(xi, rotated) <= T(i) * 8 * eps<T>);
            REQUIRE(relative_difference<T>(force, -law.stiffness(normal, pair) * xi) <= 4 * eps<T>);
        }
        report<T>("Coulomb spring |xi.n| / |xi|, normal turning a quarter turn", double(worst_plane));
        report<T>("Coulomb spring length change over the quarter turn (rel)", double(worst_length));
        report<T>("Coulomb spring vs exact rotation over the quarter turn (rel)", double(worst_rotation));
    }
    SECTION("the normal turns about the spring: the spring does not change") {
        TangentialSpring<T> spring;
        (void)law.evaluate(Vector3<T>::UnitX(), Vector3<T>(0, d, 0), normal, pair, spring);
        for (int i = 1; i <= 90; ++i) {
            const T theta = T(i) * pi / T(180);
            const Vector3<T> n(std::cos(theta), 0, std::sin(theta));  // about y, the spring's direction
            (void)law.evaluate(n, Vector3<T>::Zero(), normal, pair, spring);
            REQUIRE(relative_difference<T>(spring.vector(), Vector3<T>(0, d, 0)) <= T(i) * 4 * eps<T>);
        }
    }
    SECTION("random turns and shear: always in the plane, length kept by each rotation") {
        std::mt19937 rng(14u);
        std::normal_distribution<double> gauss(0.0, 1.0);
        T worst_plane = 0, worst_length = 0;
        TangentialSpring<T> spring;
        Vector3<T> n = Vector3<T>::UnitZ();
        for (int i = 0; i < 2000; ++i) {
            const T before = spring.vector().norm();
            // Turn the normal by up to ~2 degrees; no increment: the length must survive the rotation.
            const Vector3<T> kick(T(0.02 * gauss(rng)), T(0.02 * gauss(rng)), T(0.02 * gauss(rng)));
            n = (n + kick).normalized();
            (void)law.evaluate(n, Vector3<T>::Zero(), normal, pair, spring);
            const Vector3<T> xi = spring.vector();
            INFO("step " << i << ": |xi| before " << before << ", after " << xi.norm() << ", xi.n = " << xi.dot(n));
            REQUIRE(std::abs(xi.dot(n)) <= 8 * eps<T> * std::max(xi.norm(), T(1e-30)));
            REQUIRE(std::abs(xi.norm() - before) <= 8 * eps<T> * before);
            worst_plane = std::max(worst_plane, xi.norm() > 0 ? std::abs(xi.dot(n)) / xi.norm() : T(0));
            worst_length = std::max(worst_length, before > 0 ? std::abs(xi.norm() - before) / before : T(0));
            // Then shear it a little (stays well inside the Coulomb limit).
            const Vector3<T> shear(T(1e-10 * gauss(rng)), T(1e-10 * gauss(rng)), T(1e-10 * gauss(rng)));
            (void)law.evaluate(n, shear, normal, pair, spring);
        }
        REQUIRE(spring.vector().norm() > T(0));
        report<T>("Coulomb spring |xi.n| / |xi|, random turns", double(worst_plane));
        report<T>("Coulomb spring length change per random turn (rel)", double(worst_length));
    }
}

TEMPLATE_TEST_CASE("CoulombFriction: the spring is reset when the contact is not in touch",
                   "[contact][coulomb_friction]", float, double) {
    using T = TestType;
    const auto pair = fig3_pair<T>();
    const CoulombFriction<T> law(T(0.1));
    const Vector3<T> n = Vector3<T>::UnitY();
    const Vector3<T> shear(T(2e-9), 0, T(1e-9));
    for (const NormalResponse<T> apart : {NormalResponse<T>{T(0), T(0), NormalState::detached},
                                          NormalResponse<T>{T(0), T(0), NormalState::separated},
                                          NormalResponse<T>{T(0), T(0), NormalState::reformed}}) {  // a = 0
        INFO("state " << powdem::to_string(apart.state) << ", a = " << apart.contact_radius);
        TangentialSpring<T> spring;
        const auto contact = touching(T(10), T(40e-6));
        (void)law.evaluate(n, shear, contact, pair, spring);
        REQUIRE(spring.vector().norm() > T(0));
        // Out of touch: no force, whatever the increment, and the spring is gone.
        REQUIRE(law.evaluate(n, shear, apart, pair, spring).isZero(0));
        REQUIRE(spring.vector().isZero(0));
        // Back in touch it starts from nothing: no force without a new increment.
        REQUIRE(law.evaluate(n, Vector3<T>::Zero(), contact, pair, spring).isZero(0));
    }
}

TEMPLATE_TEST_CASE("CoulombFriction: bad parameters throw invalid_parameter naming the parameter",
                   "[contact][coulomb_friction]", float, double) {
    using T = TestType;
    const T nan = std::numeric_limits<T>::quiet_NaN();
    const T inf = std::numeric_limits<T>::infinity();
    for (const T mu : {T(-0.1), T(-0.0) - T(1e-30), nan, inf}) {
        INFO("friction_coefficient = " << mu);
        REQUIRE_THROWS_AS(CoulombFriction<T>(mu), powdem::invalid_parameter);
        REQUIRE_THROWS_WITH(CoulombFriction<T>(mu), Catch::Contains("friction_coefficient") && Catch::Contains("[0, +inf)"));
    }
    for (const T ratio : {T(0), T(-1), nan, inf}) {
        INFO("stiffness_ratio = " << ratio);
        REQUIRE_THROWS_AS(CoulombFriction<T>(T(0.1), ratio), powdem::invalid_parameter);
        REQUIRE_THROWS_WITH(CoulombFriction<T>(T(0.1), ratio), Catch::Contains("stiffness_ratio") && Catch::Contains("(0, +inf)"));
    }
    REQUIRE_THROWS_WITH(CoulombFriction<T>(T(-0.5)), Catch::Contains("-0.5"));  // the value is named too
    // mu = 0 is a frictionless contact, not an error: it never carries a tangential force.
    const CoulombFriction<T> frictionless(T(0));
    TangentialSpring<T> spring;
    REQUIRE(frictionless.evaluate(Vector3<T>::UnitZ(), Vector3<T>(T(1e-9), 0, 0), touching(T(5), T(3e-5)), fig3_pair<T>(), spring)
                .isZero(0));
}

TEMPLATE_TEST_CASE("CoulombFriction: a pair's own mu and stiffness ratio override the law's", "[contact][friction]", float, double) {
    using T = TestType;
    const CoulombFriction<T> law(T(0.1), T(1));
    PairProperties<T> pair = fig3_pair<T>();
    const NormalResponse<T> normal = touching(T(2), T(5e-6));
    const Vector3<T> n = Vector3<T>::UnitX();
    // Unset (NaN, the default): the law's.
    CHECK(std::isnan(pair.friction_coefficient));
    CHECK(law.friction_coefficient(pair) == T(0.1));
    CHECK(law.stiffness_ratio(pair) == T(1));
    pair.friction_coefficient = T(0.4);
    pair.tangential_stiffness_ratio = T(0.5);
    CHECK(law.friction_coefficient(pair) == T(0.4));
    CHECK(law.sliding_limit(T(2), pair) == T(0.4) * T(2));
    CHECK(law.stiffness(normal, pair) == T(0.5) * T(2) * pair.effective_modulus * T(5e-6));
    // Sticking: k_t at the pair's ratio.
    TangentialSpring<T> spring;
    const Vector3<T> small(T(0), T(1e-10), T(0));
    const Vector3<T> stick = law.evaluate(n, small, normal, pair, spring);
    CHECK(stick.y() == Approx(-T(0.5) * T(2) * pair.effective_modulus * T(5e-6) * T(1e-10)).epsilon(1e-5));
    // Sliding: at the pair's mu, 4 times the law's.
    TangentialSpring<T> slide;
    const Vector3<T> large(T(0), T(1e-4), T(0));
    CHECK(law.evaluate(n, large, normal, pair, slide).norm() == Approx(T(0.4) * T(2)).epsilon(1e-5));
    pair.friction_coefficient = T(0);  // a frictionless pair in a frictional model
    TangentialSpring<T> none;
    CHECK(law.evaluate(n, large, normal, pair, none).norm() == T(0));
}
