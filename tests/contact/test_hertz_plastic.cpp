// Loading of a contact (docs/theory.md section 2): Hertz and Storåkers' plastic similarity (Eq. 4-5),
// the switch at h_y and its force continuity, checked against closed forms, numerical
// derivatives and an independent bisection for the crossing.
//
// Set POWDEM_TEST_REPORT=1 to print the largest error each test observed.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <sstream>

#include "powdem/contact/hertz.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/contact/plastic_similarity.hpp"

using powdem::Hertz;
using powdem::PairProperties;
using powdem::PlasticSimilarity;

namespace {

template <class... Parts>
void report(const Parts&... parts) {
    if (!std::getenv("POWDEM_TEST_REPORT")) return;
    std::ostringstream line;
    (line << ... << parts);
    WARN(line.str());
}

template <class T>
T rel_diff(T got, T expected) {
    return std::abs(got - expected) / std::abs(expected);
}

// The paper's Fig. 3 pair: two R = 150 um spheres of E = 120 GPa, nu = 0.34, Sigma = 400 MPa.
template <class T>
PairProperties<T> fig3_pair() {
    return powdem::make_pair_properties(powdem::fig3_material<T>(), T(150e-6), T(150e-6));
}

template <class T>
PairProperties<T> hard_pair() {
    const powdem::Material<T> hard{T(1200e9), T(0.34), std::numeric_limits<T>::infinity(), T(7800), T(0)};
    return powdem::make_pair_properties(hard, T(150e-6), T(150e-6));
}

// Central difference with step h eps^(1/3): truncation ~ step^2 f'''/6 and rounding ~ eps f/step
// balance at a relative error of order eps^(2/3).
template <class T, class F>
T central_difference(F&& f, T h) {
    const T step = h * std::cbrt(std::numeric_limits<T>::epsilon());
    return (f(h + step) - f(h - step)) / (T(2) * step);
}

}  // namespace

TEMPLATE_TEST_CASE("Hertz: force and contact radius equal the closed forms, stiffness is dN/dh",
                   "[contact][hertz][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    const Hertz<T> law;
    powdem::NoHistory none;

    SECTION("exactly representable case: E = 3/4, r = 1, h = 4 gives N = 8, a = 2") {
        PairProperties<T> pair{T(1), T(0.75), std::numeric_limits<T>::infinity(), T(0)};
        // (4/3)(3/4) sqrt(1) 4 sqrt(4): 4/3 is the only inexact operand, a few ulps.
        REQUIRE(rel_diff(Hertz<T>::force(T(4), pair), T(8)) <= 4 * eps);
        REQUIRE(Hertz<T>::contact_radius(T(4), pair) == T(2));
        REQUIRE(law.stiffness(T(4), pair, none) == T(3));  // 2 E a
    }

    SECTION("Fig. 3 pair: N = 4 E a^3 / (3 r) with a^2 = r h, and the stiffness") {
        const auto pair = fig3_pair<T>();
        const T r = pair.effective_radius, e = pair.effective_modulus;
        double worst_force = 0, worst_stiffness = 0;
        for (T h : {T(1e-9), T(3e-8), T(1e-7), T(1e-6), T(1.06e-6), T(5e-6), T(22.5e-6)}) {
            const T a = Hertz<T>::contact_radius(h, pair);
            // a^2 = r h: one sqrt and one product, 2 ulps on a^2 = r h.
            REQUIRE(rel_diff(a * a, r * h) <= 4 * eps);
            // Hertz in terms of a (Johnson, Contact Mechanics, Eq. 4.22), an arrangement the header
            // does not use: about 10 roundings between the two.
            const T expected = T(4) * e * a * a * a / (T(3) * r);
            const T got = Hertz<T>::force(h, pair);
            worst_force = std::max(worst_force, double(rel_diff(got, expected) / eps));
            INFO("h = " << h << " N = " << got << " expected " << expected);
            REQUIRE(rel_diff(got, expected) <= 12 * eps);
            // Stiffness against the numerical derivative; tolerance 4 eps^(2/3) from the central
            // difference's truncation (step^2/24 relative for h^(3/2)) and rounding (2/3 eps/step).
            const T numerical = central_difference([&](T s) { return Hertz<T>::force(s, pair); }, h);
            const T analytic = law.stiffness(h, pair, none);
            worst_stiffness = std::max(worst_stiffness, double(rel_diff(analytic, numerical)));
            INFO("stiffness " << analytic << " numerical " << numerical);
            REQUIRE(rel_diff(analytic, numerical) <= 4 * std::pow(eps, T(2) / T(3)));
        }
        report("Hertz closed form: largest relative error ", worst_force, " eps; stiffness vs central difference ",
               worst_stiffness);
    }

    SECTION("no force, no contact, no range without overlap") {
        const auto pair = fig3_pair<T>();
        for (T h : {T(0), T(-1e-6), -std::numeric_limits<T>::infinity()}) {
            REQUIRE(Hertz<T>::force(h, pair) == T(0));
            REQUIRE(Hertz<T>::contact_radius(h, pair) == T(0));
            const auto response = law.evaluate(h, pair, none);
            REQUIRE(response.force == T(0));
            REQUIRE(response.state == powdem::NormalState::separated);
        }
        REQUIRE(law.evaluate(T(1e-6), pair, none).state == powdem::NormalState::elastic);
        REQUIRE(law.evaluate(T(1e-6), pair, none).force == Hertz<T>::force(T(1e-6), pair));
        REQUIRE(law.interaction_range(pair) == T(0));
    }
}

TEMPLATE_TEST_CASE("Plastic similarity (Eq. 4-5): N_p = p0 pi a^2 with a^2 = 2 c2 r h, linear with slope 6 pi c2 Sigma r",
                   "[contact][plastic_similarity][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    constexpr T pi = std::numbers::pi_v<T>;
    const auto pair = fig3_pair<T>();
    const T r = pair.effective_radius, sigma = pair.yield_stress;

    for (T c2 : {T(1.43), T(1), T(2.5)}) {
        const PlasticSimilarity<T> law(c2);
        REQUIRE(law.similarity_constant() == c2);
        const T slope = T(6) * pi * c2 * sigma * r;
        double worst = 0;
        for (T h : {T(1e-7), T(1e-6), T(5e-6), T(22.5e-6), T(40e-6)}) {
            const T a = law.plastic_contact_radius(h, pair);
            const T n = law.plastic_force(h, pair);
            INFO("c2 = " << c2 << " h = " << h);
            // Eq. 5: pi a^2 = 2 pi c2 r h; sqrt then square, 4 ulps.
            REQUIRE(rel_diff(a * a, T(2) * c2 * r * h) <= 4 * eps);
            // Eq. 4: the uniform pressure p0 = 3 Sigma over the area pi a^2 (from Eq. 5). ~8 roundings.
            REQUIRE(rel_diff(n, pair.contact_pressure() * pi * a * a) <= 8 * eps);
            worst = std::max(worst, double(rel_diff(n, pair.contact_pressure() * pi * a * a) / eps));
            // Linear through the origin: the secant slope from h to 2h and from 0 to h is the
            // same constant. The secant divides a difference of two O(N) values by h, so its
            // error is ~ 2 eps N / (N) -> 8 ulps.
            const T secant = (law.plastic_force(T(2) * h, pair) - n) / h;
            REQUIRE(rel_diff(secant, slope) <= 8 * eps);
            REQUIRE(rel_diff(n / h, slope) <= 8 * eps);
        }
        REQUIRE(rel_diff(law.plastic_stiffness(pair), slope) <= 4 * eps);
        REQUIRE(law.plastic_force(T(0), pair) == T(0));
        report("Eq. 4-5 (c2 = ", c2, "): largest relative error of N_p against p0 pi a^2: ", worst, " eps");
    }
}

TEMPLATE_TEST_CASE("Loading switches from Hertz to plastic at h_y, where the force is continuous",
                   "[contact][plastic_similarity][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    const PlasticSimilarity<T> law;
    const auto pair = fig3_pair<T>();
    const T hy = law.yield_indentation(pair);

    SECTION("h_y matches the hand-computed Fig. 3 value and the crossing found by bisection") {
        // r (9 pi c2 Sigma / (2 E))^2 for r = 75 um, E = 120 GPa / (2 (1 - 0.34^2)), Sigma = 400 MPa,
        // c2 = 1.43, computed with 40 digits (mpmath). The inputs themselves are rounded to T
        // (each 1/2 ulp; h_y ~ r Sigma^2 c2^2 / E^2 amplifies to ~4 ulps) plus ~10 roundings.
        const T expected = T(1.065548104771715950204475918232202665275e-6);
        INFO("h_y = " << hy << " expected " << expected);
        REQUIRE(rel_diff(hy, expected) <= 16 * eps);

        // Independent of the h_y formula: bisect Hertz(h) - N_p(h), negative below the crossing.
        T lo = hy / T(4), hi = hy * T(4);
        REQUIRE(Hertz<T>::force(lo, pair) < law.plastic_force(lo, pair));
        REQUIRE(Hertz<T>::force(hi, pair) > law.plastic_force(hi, pair));
        for (int i = 0; i < 200 && hi - lo > eps * hi; ++i) {
            const T mid = lo + (hi - lo) / T(2);
            (Hertz<T>::force(mid, pair) < law.plastic_force(mid, pair) ? lo : hi) = mid;
        }
        // Near h_y, Hertz - N_p = N_p ((h/h_y)^(1/2) - 1): a force error of e moves the crossing by
        // 2e, so ~8 ulps of forces give ~16 ulps of h.
        INFO("bisection crossing " << lo << " .. " << hi);
        REQUIRE(rel_diff(lo, hy) <= 16 * eps);
        report("h_y: hand value ", rel_diff(hy, expected) / eps, " eps, bisection ", rel_diff(lo, hy) / eps, " eps");
    }

    SECTION("Hertz(h_y) == N_p(h_y) to rounding and the loading curve is the lower of the two") {
        const T hertz = Hertz<T>::force(hy, pair);
        const T plastic = law.plastic_force(hy, pair);
        // N_p(h_y) = 0.86165115842451792573 N (mpmath, same inputs as above).
        INFO("Hertz(h_y) = " << hertz << ", N_p(h_y) = " << plastic);
        // h_y's own rounding (~4 ulps) moves Hertz by 1.5x and N_p by 1x of it: 8 ulps.
        REQUIRE(rel_diff(hertz, plastic) <= 8 * eps);
        REQUIRE(rel_diff(plastic, T(0.86165115842451792573)) <= 16 * eps);
        report("force continuity at h_y: |Hertz - N_p| / N_p = ", rel_diff(hertz, plastic) / eps, " eps");
        // Across the switch the loading force changes only by its slope times the step.
        const T below = law.loading_force(hy * (T(1) - T(16) * eps), pair);
        const T above = law.loading_force(hy * (T(1) + T(16) * eps), pair);
        REQUIRE(rel_diff(above, below) <= 48 * eps);  // 32 ulps of h at slope <= 1.5, plus 8 above
        // The monotonic loading curve is min(Hertz, plastic) on both sides.
        for (T f : {T(1e-3), T(0.1), T(0.5), T(0.99), T(1.01), T(2), T(10), T(21)}) {
            const T h = f * hy;
            INFO("h / h_y = " << f);
            REQUIRE(law.loading_force(h, pair) == std::min(Hertz<T>::force(h, pair), law.plastic_force(h, pair)));
            const T a_expected = f <= T(1) ? Hertz<T>::contact_radius(h, pair) : law.plastic_contact_radius(h, pair);
            REQUIRE(law.loading_contact_radius(h, pair) == a_expected);
        }
    }

    SECTION("the contact radius is NOT continuous at h_y: it jumps by sqrt(2 c2) (docs/theory.md section 2)") {
        // Hertz a^2 = r h, similarity a^2 = 2 c2 r h: the model switches the force continuously
        // but not the radius. Documented here so that nobody mistakes it for a bug.
        const T a_hertz = Hertz<T>::contact_radius(hy, pair);
        const T a_plastic = law.plastic_contact_radius(hy, pair);
        REQUIRE(rel_diff(a_plastic / a_hertz, std::sqrt(T(2) * T(1.43))) <= 8 * eps);
    }

    SECTION("a hard pair never yields: h_y = +inf and the loading curve is Hertz") {
        const auto hard = hard_pair<T>();
        REQUIRE(law.yield_indentation(hard) == std::numeric_limits<T>::infinity());
        for (T h : {T(1e-9), T(1e-6), T(1e-4), T(1e-3)}) {
            REQUIRE(law.loading_force(h, hard) == Hertz<T>::force(h, hard));
            REQUIRE(law.loading_contact_radius(h, hard) == Hertz<T>::contact_radius(h, hard));
        }
    }
}

TEST_CASE("yield_impact_speed: a head-on Hertz impact at that speed reaches exactly h_y", "[contact]") {
    // Proves: integrating m_pq h'' = -N_H(h) from h = 0 at the speed v_y (velocity Verlet, 2e5 steps
    // over the loading half of the impact) gives a maximum overlap of h_y to 1e-6 relative (the
    // scheme's O(dt^2) error at this step is ~1e-9; the peak is found to within one step, whose
    // overlap change there is ~1e-10 relative); 0.9 v_y stays below h_y. The Fig. 3 pair: 3.67 m/s.
    const auto pair = fig3_pair<double>();
    const PlasticSimilarity<double> law;
    const double mass = 7800 * 4.0 / 3.0 * std::numbers::pi * std::pow(150e-6, 3);
    const double reduced = mass / 2;
    const double vy = law.yield_impact_speed(pair, reduced);
    const double hy = law.yield_indentation(pair);
    auto peak = [&](double v) {
        // The loading half lasts ~1.47 h_max / v (Hertz); 2e5 steps over 2 h_y / v.
        const double dt = 2 * hy / v / 2e5;
        double h = 0, u = v, a = 0, top = 0;
        while (u > 0) {
            h += u * dt + 0.5 * a * dt * dt;
            const double a_new = -Hertz<double>::force(h, pair) / reduced;
            u += 0.5 * (a + a_new) * dt;
            a = a_new;
            top = std::max(top, h);
        }
        return top;
    };
    INFO("v_y = " << vy << " m/s, h_y = " << hy << " m");
    CHECK(vy == Approx(3.67).epsilon(0.01));  // the figure docs/theory.md quotes (3 digits)
    CHECK(rel_diff(peak(vy), hy) < 1e-6);
    CHECK(peak(0.9 * vy) < hy);
    REQUIRE_THROWS(law.yield_impact_speed(pair, 0.0));
}
