// Numerical stability where the closed forms cancel (issue 2, "Numerical stability"): the library's
// float and double evaluations against long double evaluations of INDEPENDENT formulations, so
// that a flaw in the library's formula cannot hide in its own long double instantiation.
//
//   quantity                         reference (long double)
//   asin(x) - x sqrt(1-x^2)          (phi - sin phi)/2, phi = 2 asin x, 40-term Taylor series in phi
//   Eq. 12 load                      the same series + the adhesion term
//   snap root (Eq. 13)               Newton on x^3 + k x^2 - k from x = 1 (not toms748)
//   zero-load root (Eq. 20)          bisection on the series
//   Eq. 10 and its inverse near 1    h_u(0) sin(acos x), cos(asin s)
//   crown profile (Eq. 7-8)          Carlson symmetric forms R_F, R_D (DLMF 19.25.9), valid for
//                                    r > a0 without the reciprocal-modulus transformation
//
// Each check requires |error| <= (a few ulps) x (a stated condition number kappa). Set
// POWDEM_TEST_REPORT=1 to print the largest error each test observed.

#include <catch2/catch.hpp>

#include "segment_reference.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <boost/math/special_functions/ellint_1.hpp>
#include <boost/math/special_functions/ellint_2.hpp>
#include <boost/math/special_functions/ellint_rd.hpp>
#include <boost/math/special_functions/ellint_rf.hpp>

#include "powdem/contact/crown_profile.hpp"
#include "powdem/contact/detail/circular_segment.hpp"
#include "powdem/contact/mesarovic_johnson.hpp"

using powdem::ElasticUnloading;

namespace {

using ld = long double;
constexpr ld pi_ld = std::numbers::pi_v<ld>;
constexpr ld eps_ld = std::numeric_limits<ld>::epsilon();

template <class... Parts>
void report(const Parts&... parts) {
    if (!std::getenv("POWDEM_TEST_REPORT")) return;
    std::ostringstream line;
    (line << ... << parts);
    WARN(line.str());
}

std::vector<double> log_space(double lo, double hi, int n) {
    std::vector<double> v;
    for (int i = 0; i < n; ++i) v.push_back(lo * std::pow(hi / lo, double(i) / double(n - 1)));
    return v;
}

using powdem_test::segment_reference;

// Root in (0, 1) of x^3 + k x^2 - k (Eq. 13 and the consistent variant): Newton from x = 1. The
// cubic is increasing and convex on [0, 1], so the iterates decrease monotonically to the root.
ld cube_ratio_root_reference(ld k) {
    ld x = 1;
    for (int i = 0; i < 400; ++i) {
        const ld step = (x * x * (x + k) - k) / (x * (3 * x + 2 * k));
        x -= step;
        if (std::abs(step) <= eps_ld * x) break;
    }
    return x;
}

// Root of f(x) = s x^(3/2) (Eq. 20) by bisection on the reference series.
ld zero_load_root_reference(ld c) {
    const ld s = std::sqrt(2 * c * (2 * pi_ld - 4));
    ld lo = 0, hi = 1;
    for (int i = 0; i < 200 && hi - lo > eps_ld * hi; ++i) {
        const ld mid = (lo + hi) / 2;
        (segment_reference(mid) < s * mid * std::sqrt(mid) ? lo : hi) = mid;
    }
    return (lo + hi) / 2;
}

// Eq. 7-8 in units of p0 a0 / E at rho = r/a0, x = a/a0 through Carlson's forms:
//   E(k)       = R_F(0, 1-k^2, 1) - (k^2/3) R_D(0, 1-k^2, 1)
//   E(phi, k)  = sin(phi) R_F(c^2, D^2, 1) - (k^2 sin^3(phi) / 3) R_D(c^2, D^2, 1),
// c^2 = cos^2(phi) = (rho-x)(rho+x)/rho^2 and D^2 = 1 - k^2 sin^2(phi) = 1 - x^2 (k sin(phi) = x), which
// stays valid for k = rho > 1: no reciprocal-modulus transformation, no Legendre-form integrals.
ld profile_reference(ld rho, ld x) {
    using boost::math::ellint_rd;
    using boost::math::ellint_rf;
    const ld d2 = (1 - x) * (1 + x);
    if (rho <= x) {
        const ld m = (1 - rho) * (1 + rho);
        const ld e = m == 0 ? ld(1) : ellint_rf(ld(0), m, ld(1)) - rho * rho / 3 * ellint_rd(ld(0), m, ld(1));
        return 4 / pi_ld * (e - pi_ld / 2 * std::sqrt(d2));
    }
    const ld c2 = (rho - x) * (rho + x) / (rho * rho);
    const ld e = x / rho * ellint_rf(c2, d2, ld(1)) - x * x * x / (3 * rho) * ellint_rd(c2, d2, ld(1));
    // phi = asin(x/rho) written as atan2 so that r -> a keeps phi's digits (E above uses sin(phi)
    // and cos^2(phi) directly, so an error in phi would enter here at first order).
    const ld phi = std::atan2(x, std::sqrt((rho - x) * (rho + x)));
    return 4 / pi_ld * (e - phi * std::sqrt(d2));
}

// Condition number of the library's formulation (sum of |terms| over |result|), as in
// test_crown_profile.cpp, plus the sensitivity |rho du/drho / u| to the rounding of r/a0 inside
// the library (log-singular at r = a0 when a = a0).
ld profile_condition(ld rho, ld x) {
    using boost::math::ellint_1;
    using boost::math::ellint_2;
    const ld root = std::sqrt((1 - x) * (1 + x));
    const ld u = profile_reference(rho, x) * pi_ld / 4;
    ld terms;
    if (rho <= x) {
        terms = (rho >= 1 ? ld(1) : ellint_2(rho)) + pi_ld / 2 * root;
    } else {
        const ld phi = std::atan2(x, std::sqrt((rho - x) * (rho + x)));
        if (rho <= 1) {
            terms = ellint_2(rho, phi) + phi * root;
        } else {
            const ld beta = std::atan2(x, root);
            terms = rho * ellint_2(1 / rho, beta) + (rho - 1 / rho) * ellint_1(1 / rho, beta) + phi * root;
        }
    }
    const ld h = rho * ld(1e-7);
    const ld sensitivity =
        rho > 0 ? std::abs(rho * (profile_reference(rho + h, x) - profile_reference(rho - h, x)) / (2 * h) / (u * 4 / pi_ld))
                : ld(0);
    return terms / std::abs(u) + sensitivity;
}

}  // namespace

TEMPLATE_TEST_CASE("Stability: asin(x) - x sqrt(1-x^2) to a few ulps for x in [1e-4, 1] (the naive form fails)",
                   "[contact][numerical_stability][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    // The reference itself: against the naive formula in long double where that one is good
    // (its error ~1e-19 / x^3 relative, so x >= 0.1 gives ~1e-16).
    for (double xd : log_space(0.1, 1, 10)) {
        const ld x = xd;
        REQUIRE(std::abs(segment_reference(x) / (std::asin(x) - x * std::sqrt((1 - x) * (1 + x))) - 1) <= 1e-15);
    }
    double worst = 0, worst_kappa = 0, kappa_max = 0;
    for (double xd : log_space(1e-4, 1, 241)) {
        const T x = T(xd);
        const ld reference = segment_reference(ld(x));
        const T got = powdem::detail::circular_segment(x);
        const double rel = double(std::abs(ld(got) - reference) / reference);
        // kappa: 1 where the library sums its series (x < 1/2); above, the cancellation of the direct
        // form, (asin x + x sqrt(1-x^2)) / f. 4 ulps per unit.
        const ld xl = x;
        const ld kappa = x < powdem::detail::circular_segment_series_limit<T>
                             ? ld(1)
                             : (std::asin(xl) + xl * std::sqrt((1 - xl) * (1 + xl))) / reference;
        INFO("x = " << x << " library " << got << " reference " << double(reference) << " kappa " << double(kappa));
        REQUIRE(rel <= 4 * double(eps) * double(kappa));
        worst = std::max(worst, rel / double(eps));
        worst_kappa = std::max(worst_kappa, rel / (double(eps) * double(kappa)));
        kappa_max = std::max(kappa_max, double(kappa));
        // f(x)/x^3 (what Eq. 20's root finder uses) to the same accuracy.
        const ld over_cube = reference / (xl * xl * xl);
        REQUIRE(double(std::abs(ld(powdem::detail::circular_segment_over_cube(x)) - over_cube) / over_cube) <=
                4 * double(eps) * double(kappa));
    }
    // The test can see the flaw it guards against: the naive form at x = 1e-3 loses ~1/x^2 ulps.
    const T x = T(1e-3);
    const T naive = std::asin(x) - x * std::sqrt(T(1) - x * x);
    REQUIRE(std::abs(ld(naive) / segment_reference(ld(x)) - 1) > 1000 * ld(eps));
    report("circular_segment: largest relative error ", worst, " eps (", worst_kappa, " eps x kappa, kappa <= ",
           kappa_max, ")");
}

TEMPLATE_TEST_CASE("Stability: Eq. 12 load to a few ulps x its cancellation, c in [1e-6, 0.5], x in [1e-4, 1]",
                   "[contact][numerical_stability][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    double worst = 0, worst_kappa = 0;
    int points = 0;
    for (double cd : log_space(1e-6, 0.5, 31)) {
        const T c = T(cd);
        for (double xd : log_space(1e-4, 1, 81)) {
            const T x = T(xd);
            const ld xl = x, cl = c;
            const ld first = 2 / pi_ld * segment_reference(xl);
            const ld second = 4 * std::sqrt((1 - 2 / pi_ld) * cl / pi_ld) * xl * std::sqrt(xl);
            const ld reference = first - second;
            // kappa = (|first| + |second|) / |N|: the two terms cancel at the zero-load radius. Each
            // term is good to ~4 ulps (segment series, sqrt, powers).
            const ld kappa = (first + second) / std::abs(reference);
            const T got = powdem::normalised_unloading_load(x, c);
            const double rel = double(std::abs(ld(got) - reference) / std::abs(reference));
            INFO("c = " << c << " x = " << x << " library " << got << " reference " << double(reference) << " kappa "
                        << double(kappa));
            REQUIRE(rel <= 4 * double(eps) * double(kappa));
            worst = std::max(worst, rel / double(eps));
            worst_kappa = std::max(worst_kappa, rel / (double(eps) * double(kappa)));
            ++points;
        }
    }
    report("Eq. 12 load (", points, " points): largest relative error ", worst, " eps, ", worst_kappa,
           " eps x kappa");
}

TEMPLATE_TEST_CASE("Stability: snap root (Eq. 13) and consistent failure root to a few ulps for c in [1e-6, 0.5]",
                   "[contact][numerical_stability][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    double worst_snap = 0, worst_consistent = 0;
    for (double cd : log_space(1e-6, 0.5, 61)) {
        const T c = T(cd);
        // d ln x / d ln k = 1 / (3 + 2x^2/(1-x^2)) <= 1/3: the rounding of k in T costs < 1 ulp of x,
        // toms748 stops within 2 ulps: 4 ulps.
        const ld snap = cube_ratio_root_reference(ld(9) / 4 * (pi_ld - 2) * ld(c));
        const double e_snap = double(std::abs(ld(powdem::snap_radius_ratio(c)) - snap) / snap);
        const ld consistent = cube_ratio_root_reference((pi_ld - 2) / 4 * ld(c));
        const double e_consistent = double(std::abs(ld(powdem::consistent_failure_radius_ratio(c)) - consistent) / consistent);
        INFO("c = " << c << " snap " << double(snap) << " consistent " << double(consistent));
        REQUIRE(e_snap <= 4 * double(eps));
        REQUIRE(e_consistent <= 4 * double(eps));
        worst_snap = std::max(worst_snap, e_snap / double(eps));
        worst_consistent = std::max(worst_consistent, e_consistent / double(eps));
    }
    report("snap root: largest relative error ", worst_snap, " eps; consistent failure root: ", worst_consistent,
           " eps");
}

TEMPLATE_TEST_CASE("Stability: Eq. 20 zero-load root to a few ulps for c in [1e-6, 0.5]",
                   "[contact][numerical_stability][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    double worst = 0;
    for (double cd : log_space(1e-6, 0.5, 31)) {
        const T c = T(cd);
        const auto root = powdem::zero_load_radius_ratio(c);
        REQUIRE(root.has_value());
        const ld reference = zero_load_root_reference(ld(c));
        // d ln x / d ln s = 1 / (x f'/f - 3/2) <= 2/3: s's rounding costs ~1.3 ulps, toms748 2 ulps.
        const double rel = double(std::abs(ld(*root) - reference) / reference);
        INFO("c = " << c << " library " << *root << " reference " << double(reference));
        REQUIRE(rel <= 4 * double(eps));
        worst = std::max(worst, rel / double(eps));
    }
    report("Eq. 20 root: largest relative error ", worst, " eps");
}

TEMPLATE_TEST_CASE("Stability: Eq. 10 and its inverse near x = 1 (and everywhere) to a few ulps x their conditioning",
                   "[contact][numerical_stability][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    const ElasticUnloading<T> contact(T(1.2e9), T(69.471217061456466e-6), T(67.842605156037992e9), T(0.5));
    const ld full = contact.full_recovery();
    double worst_forward = 0, worst_inverse = 0, worst_inverse_kappa = 0;

    // Forward, x -> 1: h_u = h_u(0) sin(acos x). With x exact, sqrt((1-x)(1+x)) has condition 1/2
    // (1 - x is exact for x >= 1/2); the naive sqrt(1 - x*x) would have 1/(1-x^2). 3 ulps.
    for (int j = 1; j < std::numeric_limits<T>::digits; ++j) {
        const T x = T(1) - std::ldexp(T(1), -j) * T(0.75);  // 1 - 0.75 2^-j, exact in T
        const ld reference = full * std::sin(std::acos(ld(x)));
        const double rel = double(std::abs(ld(contact.recovered_indentation(x)) - reference) / reference);
        INFO("x = 1 - " << double(1 - ld(x)) << " h_u = " << contact.recovered_indentation(x) << " reference "
                        << double(reference));
        REQUIRE(rel <= 3 * double(eps));
        worst_forward = std::max(worst_forward, rel / double(eps));
    }
    {   // The check sees the flaw it guards against: the naive sqrt(1 - x*x) loses ~eps/(2(1-x)) near
        // x = 1 (x*x rounds); on these x (with a full mantissa, so that x*x is inexact) it fails.
        double naive_worst = 0;
        for (double gap : {1.2345e-3, 1.2345e-4, 1.2345e-5}) {
            const T x = T(1) - T(gap);
            const ld naive = full * ld(std::sqrt(T(1) - x * x));
            naive_worst = std::max(naive_worst, double(std::abs(naive / (full * std::sin(std::acos(ld(x)))) - 1)));
        }
        INFO("naive form: largest relative error " << naive_worst / double(eps) << " eps");
        REQUIRE(naive_worst > 100 * double(eps));
    }

    // Inverse: x = cos(asin s), s = h / h_u(0). A relative error d of s (one division) moves x by
    // (s/x)^2 d: kappa = 1 + (s/x)^2, tiny near x = 1 (small h), large near x = 0. 3 ulps x kappa.
    std::vector<double> fractions;
    for (int j = 1; j <= 2 * std::numeric_limits<T>::digits10; ++j) fractions.push_back(std::pow(10.0, -j));
    for (double s : log_space(1e-4, 1 - 1e-4, 41)) fractions.push_back(s);
    for (int j = 2; j <= std::numeric_limits<T>::digits10; ++j) fractions.push_back(1 - std::pow(10.0, -j));
    for (double fraction : fractions) {
        const T h = T(fraction) * contact.full_recovery();
        const ld s = ld(h) / full;
        if (!(s < 1)) continue;
        const ld reference = std::cos(std::asin(s));
        const ld kappa = 1 + s * s / (reference * reference);
        const double rel = double(std::abs(ld(contact.radius_ratio(h)) - reference) / reference);
        INFO("h / h_u(0) = " << double(s) << " x = " << contact.radius_ratio(h) << " reference " << double(reference)
                             << " kappa " << double(kappa));
        REQUIRE(rel <= 3 * double(eps) * double(kappa));
        worst_inverse = std::max(worst_inverse, s < ld(0.5) ? rel / double(eps) : 0.0);
        worst_inverse_kappa = std::max(worst_inverse_kappa, rel / (double(eps) * double(kappa)));
    }
    report("Eq. 10 near x = 1: largest relative error ", worst_forward, " eps; inverse for h < h_u(0)/2 (x > 0.87): ",
           worst_inverse, " eps; inverse everywhere: ", worst_inverse_kappa, " eps x kappa");
}

TEMPLATE_TEST_CASE("Stability: crown profile near r = a and r = a0 to a few ulps x its condition number",
                   "[contact][numerical_stability][crown_profile][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    const ElasticUnloading<T> contact(T(1.2e9), T(69.471217061456466e-6), T(67.842605156037992e9), T(0.5));
    const ElasticUnloading<ld> contact_ld(contact.contact_pressure(), contact.plastic_contact_radius(),
                                          contact.effective_modulus(), contact.work_of_adhesion());
    const T a0 = contact.plastic_contact_radius();
    const ld unit = ld(contact.contact_pressure()) * ld(a0) / ld(contact.effective_modulus());
    double worst = 0, worst_kappa = 0, kappa_max = 0, worst_reference = 0;
    int points = 0;
    for (double xd : {0.1, 0.5, 0.9, 0.99, 0.999, 1.0}) {
        const T a = T(xd) * a0;
        std::vector<T> radii{a, a0};
        for (int j = 1; j < std::numeric_limits<T>::digits; j += 2) {
            const T d = std::ldexp(T(1), -j);
            for (T centre : {a, a0}) {
                radii.push_back(centre * (T(1) + d));
                radii.push_back(centre * (T(1) - d));
            }
        }
        for (const T r : radii) {
            const ld rho = ld(r) / ld(a0), x = ld(a) / ld(a0);
            if (rho == 1 && x == 1) continue;  // R_F(0, 0, 1) diverges; r = a = a0 is checked in the crown tests
            const ld reference = profile_reference(rho, x);
            // The reference against the library's own long double (validated against quadrature in
            // test_crown_profile.cpp): two formulations agreeing to 1e-15 x kappa.
            const ld kappa = profile_condition(rho, x);
            const ld own_ld = powdem::crown_profile(contact_ld, ld(r), ld(a)) / unit;
            worst_reference = std::max(worst_reference, double(std::abs(own_ld - reference) / std::abs(reference) / kappa));
            REQUIRE(double(std::abs(own_ld - reference) / std::abs(reference)) <= 1e-15 * double(kappa));

            const ld got = ld(powdem::crown_profile(contact, r, a)) / unit;
            const double rel = double(std::abs(got - reference) / std::abs(reference));
            INFO("a/a0 = " << double(x) << " r/a0 = " << double(rho) << " library " << double(got) << " reference "
                           << double(reference) << " kappa " << double(kappa));
            // Boost's elliptic integrals (a few ulps each), the scale and the atan2 of the library:
            // 8 ulps per unit of kappa.
            REQUIRE(rel <= 8 * double(eps) * double(kappa));
            worst = std::max(worst, rel / double(eps));
            worst_kappa = std::max(worst_kappa, rel / (double(eps) * double(kappa)));
            kappa_max = std::max(kappa_max, double(kappa));
            ++points;
        }
    }
    report("crown profile near r = a and r = a0 (", points, " points): largest relative error ", worst, " eps (",
           worst_kappa, " eps x kappa, kappa <= ", kappa_max, "); Carlson reference vs library long double ",
           worst_reference, " x kappa");
}
