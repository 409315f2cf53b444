// The crown profile u(r, a) of a receded contact (Eq. 7-8, docs/theory.md section 3), checked against an
// independent Boussinesq quadrature of the receded pressure, Johnson's uniform-pressure solution,
// Eq. 10, the crown height of Eq. 6, the far-field point load, and its continuity at r = a and
// across r = a0 (where the library switches to the reciprocal-modulus transformation).
//
// Set POWDEM_TEST_REPORT=1 to print the largest error each test observed.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <boost/math/quadrature/tanh_sinh.hpp>
#include <boost/math/special_functions/ellint_1.hpp>
#include <boost/math/special_functions/ellint_2.hpp>

#include "powdem/contact/crown_profile.hpp"
#include "powdem/contact/mesarovic_johnson.hpp"

using powdem::ElasticUnloading;

namespace {

using ld = long double;
constexpr ld pi_ld = std::numbers::pi_v<ld>;
constexpr ld eps_ld = std::numeric_limits<ld>::epsilon();

void report(const std::string& line) {
    if (std::getenv("POWDEM_TEST_REPORT")) WARN(line);
}

// The Fig. 3 contact's p0, a0, E (docs/theory.md section 8); w plays no part in the profile.
template <class T>
ElasticUnloading<T> fig3_contact() {
    return ElasticUnloading<T>(T(1.2e9), T(69.471217061456466e-6), T(67.842605156037992e9), T(0.5));
}

// Complete elliptic integral of the first kind from the complementary modulus k' by the
// arithmetic-geometric mean, K = pi / (2 AGM(1, k')). It never forms k, so K keeps full precision
// where the ring-load kernel is log-singular (K ~ ln(4/k') as k' -> 0; the AGM converges there
// too, in ~log2(ln(1/k')) extra steps). Independent of Boost.Math's ellint_1.
ld complete_k_from_complement(ld k_prime) {
    ld a = 1, b = std::max(k_prime, std::numeric_limits<ld>::min());  // k' = 0 only at a node on the singularity
    for (int i = 0; i < 100 && a - b > 4 * eps_ld * a; ++i) {
        const ld mean = (a + b) / 2;
        b = std::sqrt(a * b);
        a = mean;
    }
    return pi_ld / (a + b);
}

// The receded pressure over p0, p(s)/p0 = (2/pi) atan(sqrt((x^2 - s^2)/(1 - x^2))), lengths in a0,
// given x^2 - s^2 (formed by the caller from a distance, so that s -> x keeps its digits).
ld receded_pressure(ld x, ld x2_minus_s2) {
    if (x == 1) return 1;  // not yet receded: uniform p0
    return 2 / pi_ld * std::atan(std::sqrt(x2_minus_s2 / ((1 - x) * (1 + x))));
}

// The combined surface displacement of an axisymmetric pressure, in units of p0 a0 / E, at
// rho = r / a0 for contact radius x = a / a0:
//   u(rho) = (4/pi) [ int_0^min(rho,x) p(s) (s/rho) K(s/rho) ds + int_rho^x p(s) K(rho/s) ds ]
// (ring loads, Landen-transformed kernel). Each log singularity (s = rho) is moved to t = 0 of its
// own variable t and k' is computed from t; the sqrt edge of p at s = x likewise.
ld boussinesq_displacement(ld rho, ld x) {
    static boost::math::quadrature::tanh_sinh<ld> integrator;  // integrate(f, a, b) is not const in Boost 1.74
    auto integrate = [](auto f, ld length) {
        if (!(length > 0)) return ld(0);
        ld error = 0;
        return integrator.integrate(f, ld(0), length, ld(1e-18), &error);
    };
    ld inner = 0, outer = 0;
    if (rho > 0 && rho <= x) {  // s = rho - t
        inner = integrate(
            [&](ld t) {
                const ld q = t / rho;
                return receded_pressure(x, (x - rho + t) * (x + rho - t)) * (1 - q) *
                       complete_k_from_complement(std::sqrt(q * (2 - q)));
            },
            rho);
    } else if (rho > x) {  // s = x - t
        inner = integrate(
            [&](ld t) {
                const ld s = x - t;
                return receded_pressure(x, t * (2 * x - t)) * (s / rho) *
                       complete_k_from_complement(std::sqrt((rho - x + t) * (rho + s)) / rho);
            },
            x);
    }
    if (rho < x) {  // split at the midpoint: s = rho + t near rho, s = x - t near x
        const ld mid = (rho + x) / 2;
        outer = integrate(
                    [&](ld t) {
                        const ld s = rho + t;
                        return receded_pressure(x, (x - s) * (x + s)) *
                               complete_k_from_complement(std::sqrt(t * (2 * rho + t)) / s);
                    },
                    mid - rho) +
                integrate(
                    [&](ld t) {
                        const ld s = x - t;
                        return receded_pressure(x, t * (2 * x - t)) *
                               complete_k_from_complement(std::sqrt((x - rho - t) * (s + rho)) / s);
                    },
                    x - mid);
    }
    return 4 / pi_ld * (inner + outer);
}

// Condition number of the library's formulation at (rho, x): the sum of the magnitudes of the terms
// it subtracts, over the result. Eq. 7: E(rho), (pi/2) sqrt(1-x^2); Eq. 8: E(phi, rho),
// phi sqrt(1-x^2); for rho > 1 the reciprocal-modulus terms rho E(beta, 1/rho) and
// (rho - 1/rho) F(beta, 1/rho) replace E(phi, rho).
ld profile_condition(ld rho, ld x) {
    using boost::math::ellint_1;
    using boost::math::ellint_2;
    const ld root = std::sqrt((1 - x) * (1 + x));
    if (rho <= x) {
        const ld e = rho >= 1 ? ld(1) : ellint_2(rho);
        return (e + pi_ld / 2 * root) / std::abs(e - pi_ld / 2 * root);
    }
    const ld phi = std::atan2(x, std::sqrt((rho - x) * (rho + x)));
    if (rho <= 1) {
        const ld e = ellint_2(rho, phi);
        return (e + phi * root) / std::abs(e - phi * root);
    }
    const ld beta = std::atan2(x, root);
    const ld t1 = rho * ellint_2(1 / rho, beta), t2 = (rho - 1 / rho) * ellint_1(1 / rho, beta), t3 = phi * root;
    return (t1 + t2 + t3) / std::abs(t1 - t2 - t3);
}

// u in units of p0 a0 / E, evaluated in T through the library.
template <class T>
ld library_profile(const ElasticUnloading<T>& contact, T r, T a) {
    const ld unit = ld(contact.contact_pressure()) * ld(contact.plastic_contact_radius()) / ld(contact.effective_modulus());
    return ld(powdem::crown_profile(contact, r, a)) / unit;
}

}  // namespace

TEMPLATE_TEST_CASE("Crown profile (Eq. 7-8) equals the Boussinesq integral of the receded pressure, r in [0, 3 a0]",
                   "[contact][crown_profile][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    const auto contact = fig3_contact<T>();
    const T a0 = contact.plastic_contact_radius();
    double worst = 0, worst_kappa = 0;
    int points = 0;
    for (double xd : {0.05, 0.3, 0.6, 0.9, 0.99, 1.0}) {
        std::vector<double> rhos;
        for (int i = 0; i <= 60; ++i) rhos.push_back(0.05 * i);
        for (double near : {xd * (1 - 1e-3), xd * (1 + 1e-3), 1 - 1e-3, 1 + 1e-3, 1.0}) rhos.push_back(near);
        for (double rhod : rhos) {
            const T a = T(xd) * a0, r = T(rhod) * a0;
            // The exact ratios the library sees (r and a are rounded to T).
            const ld rho = ld(r) / ld(a0), x = ld(a) / ld(a0);
            const ld reference = boussinesq_displacement(rho, x);
            const ld got = library_profile(contact, r, a);
            const ld kappa = profile_condition(rho, x);
            const double rel = double(std::abs(got - reference) / reference);
            INFO("a/a0 = " << double(x) << " r/a0 = " << double(rho) << " library " << double(got)
                           << " quadrature " << double(reference) << " kappa " << double(kappa));
            // 16 ulps per unit of condition number: Boost's elliptic integrals (a few ulps each), the
            // rounding of r/a0 and of the scale, and the sensitivity to r/a0 near the log-singular
            // slope at r = a0 when a = a0 (|r u'/u| <= ~7 on this grid). The quadrature agrees with a
            // Carlson-form evaluation to 3e-16 (worst, a/a0 = 0.05) and far better elsewhere: 1e-15.
            REQUIRE(rel <= 16 * double(eps) * double(kappa) + 1e-15);
            worst = std::max(worst, rel / double(eps));
            worst_kappa = std::max(worst_kappa, rel / (double(eps) * double(kappa)));
            ++points;
        }
    }
    report("crown profile vs Boussinesq quadrature (" + std::to_string(points) + " points): largest relative error " +
           std::to_string(worst) + " eps, " + std::to_string(worst_kappa) + " eps x kappa");
}

TEMPLATE_TEST_CASE("Eq. 10 from Eq. 7: u(0, a0) - u(0, a) = h_u(a) for a/a0 in [1e-4, 1]",
                   "[contact][crown_profile][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    const auto contact = fig3_contact<T>();
    const T a0 = contact.plastic_contact_radius();
    const T u_full = powdem::crown_profile(contact, T(0), a0);
    // u(0, a0) = (4 p0 a0 / (pi E)) E(0) = 2 p0 a0 / E: the centre of a uniformly loaded disc.
    REQUIRE(std::abs(u_full - contact.full_recovery()) <= 4 * eps * contact.full_recovery());
    double worst = 0;
    for (int i = 0; i <= 40; ++i) {
        const T x = T(std::pow(10.0, -4.0 + 0.1 * i));
        const T difference = u_full - powdem::crown_profile(contact, T(0), x * a0);
        const T expected = contact.recovered_indentation(x);
        INFO("x = " << x << " u(0,a0) - u(0,a) = " << difference << " h_u = " << expected);
        // A difference of two O(u(0,a0)) numbers: error measured against u(0,a0), 8 ulps.
        REQUIRE(std::abs(difference - expected) <= 8 * eps * u_full);
        worst = std::max(worst, double(std::abs(difference - expected) / (eps * u_full)));
    }
    REQUIRE(powdem::crown_profile(contact, T(0), a0) - powdem::crown_profile(contact, T(0), a0) == T(0));
    report("Eq. 10 from Eq. 7: largest |difference - h_u| " + std::to_string(worst) + " eps x u(0, a0)");
}

TEMPLATE_TEST_CASE("At a = a0 the profile is Johnson's uniform-pressure displacement, inside and outside",
                   "[contact][crown_profile][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    using boost::math::ellint_1;
    using boost::math::ellint_2;
    const auto contact = fig3_contact<T>();
    const T a0 = contact.plastic_contact_radius();
    double worst = 0;
    for (int i = 1; i <= 60; ++i) {
        const T r = T(0.05 * i) * a0;
        const ld rho = ld(r) / ld(a0);
        ld johnson, kappa;
        if (rho <= 1) {  // (4 p0 a0 / (pi E)) E(r/a0)
            johnson = 4 / pi_ld * (rho >= 1 ? ld(1) : ellint_2(rho));
            kappa = 1;
        } else {  // (4 p0 r / (pi E)) [E(a0/r) - (1 - a0^2/r^2) K(a0/r)], Johnson (1985) Eq. 3.42
            const ld k = 1 / rho, e = ellint_2(k), kk = (1 - k) * (1 + k) * ellint_1(k);
            johnson = 4 * rho / pi_ld * (e - kk);
            kappa = (e + kk) / (e - kk);
        }
        const ld got = library_profile(contact, r, a0);
        const double rel = double(std::abs(got - johnson) / johnson);
        INFO("r/a0 = " << double(rho) << " library " << double(got) << " Johnson " << double(johnson));
        // Boost's E and K (a few ulps each), the scale, r/a0: 16 ulps per unit of the cancellation
        // E - (1 - k^2) K (kappa <= 20 at r = 3 a0).
        REQUIRE(rel <= 16 * double(eps) * double(kappa));
        worst = std::max(worst, rel / (double(eps) * double(kappa)));
    }
    report("a = a0 vs Johnson's uniform pressure: largest relative error " + std::to_string(worst) + " eps x kappa");
}

TEMPLATE_TEST_CASE("Crown height u(0, a0) - u(a0, a0) = (2 pi - 4) p0 a0 / (pi E) = delta_c of Eq. 6",
                   "[contact][crown_profile][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    constexpr T pi = std::numbers::pi_v<T>;
    for (const auto& contact : {fig3_contact<T>(), ElasticUnloading<T>(T(3), T(2), T(5), T(0))}) {
        const T a0 = contact.plastic_contact_radius();
        const T crown = powdem::crown_profile(contact, T(0), a0) - powdem::crown_profile(contact, a0, a0);
        const T expected = (T(2) * pi - T(4)) * contact.contact_pressure() * a0 / (pi * contact.effective_modulus());
        INFO("crown height " << crown << " expected " << expected);
        // Difference of 2 p0 a0/E and (4/pi) p0 a0/E: error ~ 4 ulps of each, 16 ulps of delta_c.
        REQUIRE(std::abs(crown - expected) <= 16 * eps * expected);
        REQUIRE(std::abs(contact.crown_height() - expected) <= 4 * eps * expected);
        report("crown height: relative error " + std::to_string(double(std::abs(crown - expected) / (eps * expected))) +
               " eps");
    }
}

TEMPLATE_TEST_CASE("Far from the contact the profile is the Boussinesq point load N / (pi E r)",
                   "[contact][crown_profile][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    constexpr T pi = std::numbers::pi_v<T>;
    const auto contact = fig3_contact<T>();
    const T a0 = contact.plastic_contact_radius();
    // Expanding the ring kernel, (s/r) K(s/r) = (pi/2)(s/r)(1 + s^2/(4r^2) + ...), gives
    // u = N / (pi E r) (1 + <s^2>/(4 r^2) + O(r^-4)) with <s^2> <= a^2: the ratio exceeds 1 by at
    // most (a/r)^2/4 (1 + (a/r)^2).
    double worst = 0;
    for (T x : {T(0.3), T(0.7), T(1)}) {
        for (T rho : {T(5), T(10), T(20)}) {
            const T r = rho * a0, a = x * a0;
            const T ratio = powdem::crown_profile(contact, r, a) * pi * contact.effective_modulus() * r /
                            contact.load_without_adhesion(x);
            const T bound = (a / r) * (a / r) / T(4) * (T(1) + (a / r) * (a / r));
            // The reciprocal-modulus form cancels by ~ (r/a0)^2 / x^2 at large r: 8 ulps of that.
            const T rounding = T(8) * eps * rho * rho / (x * x);
            INFO("a/a0 = " << x << " r/a0 = " << rho << " u pi E r / N - 1 = " << ratio - T(1) << " bound " << bound);
            REQUIRE(ratio - T(1) >= -rounding);
            REQUIRE(ratio - T(1) <= bound + rounding);
            worst = std::max(worst, double((ratio - T(1)) / bound));
        }
    }
    report("far field: (u pi E r / N - 1) / ((a/r)^2/4 (1 + (a/r)^2)) at most " + std::to_string(worst));
}

TEMPLATE_TEST_CASE("u and du/dr are continuous at r = a: one-sided difference quotients converge to Eq. 7's slope",
                   "[contact][crown_profile][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    const auto contact = fig3_contact<T>();
    const T a0 = contact.plastic_contact_radius();
    // Absolute error of u in units of p0 a0/E: 8 ulps of the O(1) terms of Eq. 7-8.
    const ld u_error = 8 * ld(eps) * 2;
    // Finite differences down to the step where rounding (u_error / step) would swamp them.
    const int finest = std::numeric_limits<T>::digits10 / 2;
    double worst_outside_coefficient = 0, worst_value_jump = 0;
    for (double xd : {0.1, 0.5, 0.9, 0.99}) {
        const T a = T(xd) * a0;
        const ld x = ld(a) / ld(a0);
        // Eq. 7's slope at r = a, from dE/dk = (E(k) - K(k))/k: (4/pi)(E(x) - K(x))/x in units of p0/E
        // (all slopes here are du/d(r/a0) in units of p0 a0/E).
        const ld slope = 4 / pi_ld * (boost::math::ellint_2(x) - boost::math::ellint_1(x)) / x;
        const ld u_a = library_profile(contact, a, a);
        // u itself: Eq. 7 at r = a against Eq. 8 at the next representable r.
        const ld u_next = library_profile(contact, std::nextafter(a, T(1)), a);
        const ld jump = std::abs(u_next - u_a);
        worst_value_jump = std::max(worst_value_jump, double(jump / u_error));
        INFO("a/a0 = " << xd << " u(a) = " << double(u_a) << " u(a+) = " << double(u_next));
        REQUIRE(jump <= 2 * u_error);
        ld previous_out = 0, previous_in = 0;
        for (int j = 1; j <= finest; ++j) {
            const T step = a * T(std::pow(10.0, -j));
            const ld h = ld(step) / ld(a0);
            const ld outside = (library_profile(contact, a + step, a) - u_a) / h;  // Eq. 8
            const ld inside = (u_a - library_profile(contact, a - step, a)) / h;   // Eq. 7
            const ld e_out = std::abs(outside - slope) / std::abs(slope);
            const ld e_in = std::abs(inside - slope) / std::abs(slope);
            const ld rounding = 2 * u_error / (h * std::abs(slope));
            const ld q = ld(step) / ld(a);
            INFO("step/a = " << double(q) << " outside slope error " << double(e_out) << " inside " << double(e_in)
                             << " rounding bound " << double(rounding));
            // Outside, the sqrt edge of the pressure makes u - tangent ~ (r - a)^(3/2): the error
            // falls like sqrt(step), coefficient <= 3 (observed 1.0 .. 2.8 for these a/a0).
            REQUIRE(e_out <= 3 * std::sqrt(q) + rounding);
            // Inside, Eq. 7 is analytic: the error falls like step, coefficient <= 0.2/(1 - x) + 1.
            REQUIRE(e_in <= (ld(0.2) / (1 - x) + 1) * q + rounding);
            if (j > 1) {
                // Converging: each decade at least halves the outside error (sqrt(10) expected) and
                // divides the inside one by 4 (10 expected, less before step < a0 - a).
                REQUIRE(e_out <= previous_out / 2 + 2 * rounding);
                REQUIRE(e_in <= previous_in / 4 + 2 * rounding);
            }
            previous_out = e_out;
            previous_in = e_in;
            if (rounding < e_out / 100) worst_outside_coefficient = std::max(worst_outside_coefficient, double(e_out / std::sqrt(q)));
        }
    }
    report("continuity at r = a: value jump <= " + std::to_string(worst_value_jump) +
           " x 16 eps p0 a0/E; outside slope error / sqrt(step/a) <= " + std::to_string(worst_outside_coefficient));
}

TEMPLATE_TEST_CASE("u is continuous and smooth across r = a0 where the reciprocal-modulus transformation starts",
                   "[contact][crown_profile][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    const auto contact = fig3_contact<T>();
    const T a0 = contact.plastic_contact_radius();
    const ld u_error = 8 * ld(eps) * 2;  // as above, in p0 a0 / E
    const int finest = std::numeric_limits<T>::digits10 / 2;

    SECTION("a < a0: the surface is load-free at r = a0, so u is smooth: one-sided slopes agree to O(step)") {
        double worst_coefficient = 0;
        for (double xd : {0.1, 0.5, 0.9, 0.99}) {
            const T a = T(xd) * a0;
            const ld x = ld(a) / ld(a0);
            const ld u_a0 = library_profile(contact, a0, a);
            const ld u_next = library_profile(contact, std::nextafter(a0, T(1)), a);
            INFO("a/a0 = " << xd << " u(a0) = " << double(u_a0) << " u(a0+) = " << double(u_next));
            REQUIRE(std::abs(u_next - u_a0) <= 2 * u_error);
            ld previous = 0;
            for (int j = 1; j <= finest; ++j) {
                const T step = a0 * T(std::pow(10.0, -j));
                const ld h = ld(step) / ld(a0);
                const ld above = (library_profile(contact, a0 + step, a) - u_a0) / h;  // transformed branch
                const ld below = (u_a0 - library_profile(contact, a0 - step, a)) / h;  // direct branch
                const ld mean = (above + below) / 2;
                const ld mismatch = std::abs(above - below) / std::abs(mean);
                const ld rounding = 4 * u_error / (h * std::abs(mean));
                INFO("step/a0 = " << double(h) << " slope mismatch " << double(mismatch));
                // The mismatch is step u''/u', ~2 for a far from a0 and ~0.15/(1 - x) near it.
                REQUIRE(mismatch <= (ld(0.2) / (1 - x) + 3) * h + rounding);
                if (j > 1 && h < (1 - x) / 10) REQUIRE(mismatch <= previous / 5 + 2 * rounding);  // ~10 per decade
                previous = mismatch;
                if (rounding < mismatch / 100) worst_coefficient = std::max(worst_coefficient, double(mismatch / h));
            }
        }
        report("continuity across r = a0: slope mismatch / (step/a0) at most " + std::to_string(worst_coefficient));
    }

    SECTION("a = a0: the edge of the uniform load, u continuous with a log-singular slope") {
        const ld u_a0 = library_profile(contact, a0, a0);
        REQUIRE(std::abs(library_profile(contact, std::nextafter(a0, T(1)), a0) - u_a0) <= 2 * u_error);
        REQUIRE(std::abs(double(u_a0) - 4 / std::numbers::pi) <= 2 * double(u_error));  // (4/pi) E(1)
        for (int j = 1; j <= 2 * finest; ++j) {
            const T step = a0 * T(std::pow(10.0, -j));
            const ld h = ld(step) / ld(a0);
            // |u(a0 +- step) - u(a0)| ~ (2/pi)... h ln(1/h); bounded by h (1 + ln(1/h)) in p0 a0/E.
            const ld bound = h * (1 + std::log(1 / h)) + 2 * u_error;
            INFO("step/a0 = " << double(h));
            REQUIRE(std::abs(library_profile(contact, a0 + step, a0) - u_a0) <= bound);
            REQUIRE(std::abs(library_profile(contact, a0 - step, a0) - u_a0) <= bound);
        }
    }
}
