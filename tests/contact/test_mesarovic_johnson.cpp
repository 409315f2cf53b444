// Mesarovic-Johnson elastic unloading with adhesion (docs/theory.md section 3: Eq. 6, 9-13, 20 and the
// displacement-consistent variant), checked against closed forms, an independent quadrature of the
// receded pressure, an independent series for asin(x) - x sqrt(1-x^2), numerical derivatives and
// the small-c asymptotics derived below.
//
// Set POWDEM_TEST_REPORT=1 to print the largest error each test observed.

#include <catch2/catch.hpp>

#include "segment_reference.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <boost/math/quadrature/tanh_sinh.hpp>

#include "powdem/contact/adhesion_regime.hpp"
#include "powdem/contact/crown_profile.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/contact/mesarovic_johnson.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/contact/plastic_similarity.hpp"

using powdem::ElasticUnloading;

namespace {

using ld = long double;
constexpr ld pi_ld = std::numbers::pi_v<ld>;

void report(const std::string& line) {
    if (std::getenv("POWDEM_TEST_REPORT")) WARN(line);
}

template <class T>
T rel_diff(T got, T expected) {
    return std::abs(got - expected) / std::abs(expected);
}

using powdem_test::segment_reference;

// The Fig. 3 contact (docs/theory.md section 8): R = 150 um, E = 120 GPa, nu = 0.34, Sigma = 400 MPa,
// w = 0.5 J/m^2, loaded plastically to h0 / R = 0.15.
template <class T>
struct Fig3 {
    powdem::PairProperties<T> pair = powdem::make_pair_properties(powdem::fig3_material<T>(), T(150e-6), T(150e-6));
    powdem::PlasticSimilarity<T> law{};
    T h0 = T(0.15) * T(150e-6);
    T a0 = law.plastic_contact_radius(h0, pair);
    ElasticUnloading<T> contact{pair.contact_pressure(), a0, pair.effective_modulus, pair.work_of_adhesion};
};

// The Fig. 3 contact's p0, a0 and E with the w that gives adhesion parameter c (Eq. 6 inverted).
template <class T>
ElasticUnloading<T> contact_with_c(T c) {
    const Fig3<T> f;
    const T p0 = f.pair.contact_pressure(), e = f.pair.effective_modulus;
    const T w = c * (T(2) * std::numbers::pi_v<T> - T(4)) * p0 * p0 * f.a0 / (std::numbers::pi_v<T> * e);
    return ElasticUnloading<T>(p0, f.a0, e, w);
}

std::vector<double> log_space(double lo, double hi, int n) {
    std::vector<double> v;
    for (int i = 0; i < n; ++i) v.push_back(lo * std::pow(hi / lo, double(i) / double(n - 1)));
    return v;
}

// dF/dx at x in long double by Richardson-extrapolated central differences with steps q x and
// q x / 2: truncation O(q^4), rounding ~ 1e-19 |F| / (q x). Long double because the functions
// tested here carry their information in a small part of their value (h_u near x = 0 is
// h_u(0) (1 - x^2/2)), which float cannot difference finely enough.
template <class F>
ld richardson_slope(F&& f, ld x, ld q) {
    auto central = [&](ld step) { return (f(x + step) - f(x - step)) / (2 * step); };
    const ld coarse = central(q * x), fine = central(q * x / 2);
    return (4 * fine - coarse) / 3;
}

}  // namespace

TEMPLATE_TEST_CASE("Eq. 10: recovered indentation is 2 p0 a0 / E at x = 0, zero at x = 1, and h_u(0) sqrt(1-x^2)",
                   "[contact][mesarovic_johnson][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    SECTION("exactly representable case p0 = 3, a0 = 2, E = 4: h_u(0) = 3") {
        const ElasticUnloading<T> u(T(3), T(2), T(4), T(0));
        REQUIRE(u.recovered_indentation(T(0)) == T(3));
        REQUIRE(u.full_recovery() == T(3));
        REQUIRE(u.recovered_indentation(T(1)) == T(0));
        // 3-4-5 triangle: sqrt(1 - 0.6^2) = 0.8; 0.6 and 0.8 are rounded, 3 ulps.
        REQUIRE(rel_diff(u.recovered_indentation(T(0.6)), T(2.4)) <= 3 * eps);
    }
    SECTION("Fig. 3 contact against the hand-computed 2 p0 a0 / E = 2.4576137747660839476 um") {
        const Fig3<T> f;
        // The inputs (R, E, nu, Sigma, h0) are rounded to T; ~16 roundings from them to h_u(0).
        REQUIRE(rel_diff(f.contact.recovered_indentation(T(0)), T(2.4576137747660839476e-6)) <= 16 * eps);
        REQUIRE(f.contact.recovered_indentation(T(1)) == T(0));
        // a0^2 = 2 c2 r h0 (Eq. 5) against 40-digit value 69.471217061456466181 um.
        REQUIRE(rel_diff(f.a0, T(69.471217061456466181e-6)) <= 8 * eps);
    }
}

TEMPLATE_TEST_CASE("Inverse of Eq. 10 returns x from h_u(x) to the precision h_u carries, for x in [1e-4, 1]",
                   "[contact][mesarovic_johnson][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    const Fig3<T> f;
    double worst_abs_x2 = 0, worst_rel_upper = 0;
    for (double xd : log_space(1e-4, 1, 81)) {
        const T x = T(xd);
        const T h = f.contact.recovered_indentation(x);
        const T back = f.contact.radius_ratio(h);
        INFO("x = " << x << " back = " << back);
        // h_u ~ sqrt(1 - x^2) stores 1 - x^2 to ~2 ulps; x = sqrt(1 - s^2) can then recover x^2 only
        // to an absolute 2 eps (x below sqrt(eps) is indistinguishable from 0: intrinsic, not a
        // flaw of the inverse). Tolerance 4 eps on x^2.
        const T dx2 = std::abs(back * back - x * x);
        worst_abs_x2 = std::max(worst_abs_x2, double(dx2 / eps));
        REQUIRE(dx2 <= 4 * eps);
        if (x >= T(0.5)) {
            // Where 1 - x^2 is O(1) or small the inverse is well conditioned: 3 ulps relative.
            worst_rel_upper = std::max(worst_rel_upper, double(rel_diff(back, x) / eps));
            REQUIRE(rel_diff(back, x) <= 3 * eps);
        }
    }
    REQUIRE(f.contact.radius_ratio(T(0)) == T(1));
    REQUIRE(f.contact.radius_ratio(f.contact.full_recovery()) == T(0));
    REQUIRE(f.contact.radius_ratio(T(2) * f.contact.full_recovery()) == T(0));  // clamped
    REQUIRE(f.contact.radius_ratio(-f.contact.full_recovery()) == T(1));        // clamped
    report("inverse of Eq. 10: largest |x_back^2 - x^2| = " + std::to_string(worst_abs_x2) +
           " eps; largest relative error of x for x >= 0.5: " + std::to_string(worst_rel_upper) + " eps");
}

TEMPLATE_TEST_CASE("First term of Eq. 11 equals the tanh-sinh integral of 2 pi r p(r) over the receded contact",
                   "[contact][mesarovic_johnson][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    const Fig3<T> f;
    const ld p0 = f.contact.contact_pressure(), a0 = f.contact.plastic_contact_radius();
    static boost::math::quadrature::tanh_sinh<ld> integrator;  // integrate(f, a, b) is not const in Boost 1.74
    double worst = 0;
    for (double xd : {1e-4, 1e-3, 0.01, 0.05, 0.2, 0.4, 0.5, 0.6, 0.8, 0.9, 0.99, 0.9999}) {
        const T x = T(xd);
        const ld xl = x, a = xl * a0;
        // p(r) = (2 p0 / pi) atan(sqrt((a^2 - r^2) / (a0^2 - a^2))), r = a t; both differences of
        // squares in factored form so that t -> 1 and x -> 1 keep their digits.
        auto integrand = [&](ld t) {
            const ld ratio = xl * xl * (1 - t) * (1 + t) / ((1 - xl) * (1 + xl));
            return 2 * pi_ld * a * a * t * (2 * p0 / pi_ld) * std::atan(std::sqrt(ratio));
        };
        ld error = 0;
        const ld reference = integrator.integrate(integrand, ld(0), ld(1), ld(1e-17), &error);
        const T got = f.contact.load_without_adhesion(x);
        const double rel = double(std::abs(ld(got) - reference) / reference);
        worst = std::max(worst, rel / double(eps));
        INFO("x = " << x << " Eq. 11 first term " << got << " quadrature " << double(reference) << " (est. error "
                    << double(error) << ")");
        // The library's f(x) is good to ~2 ulps (series below x = 1/2, direct above with at most a
        // factor ~6 cancellation at x = 1/2), times 2 p0 a0^2: 16 ulps. Quadrature error < 1e-15.
        REQUIRE(rel <= 16 * double(eps) + 1e-15);
    }
    report("Eq. 11 first term vs quadrature of p(r): largest relative error " + std::to_string(worst) + " eps");
}

TEMPLATE_TEST_CASE("Onset of unloading: load(1) = N0 = pi p0 a0^2 = N_p(h0) without adhesion; the drop is 2 sqrt(2 pi w E) a0^(3/2)",
                   "[contact][mesarovic_johnson][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    constexpr T pi = std::numbers::pi_v<T>;
    const Fig3<T> f;
    const T p0 = f.contact.contact_pressure(), a0 = f.a0, e = f.pair.effective_modulus, w = f.pair.work_of_adhesion;
    const T n_loading = f.law.plastic_force(f.h0, f.pair);  // end of the plastic loading (Eq. 4)
    const T n0 = f.contact.initial_load();

    // N0 = pi p0 a0^2 = 18.194533853265287541 N (40-digit value); inputs rounded to T: 16 ulps.
    REQUIRE(rel_diff(n0, T(18.194533853265287541)) <= 16 * eps);
    // Loading and unloading meet: 6 pi c2 Sigma r h0 (Eq. 4-5) is pi p0 a0^2 through a0 = sqrt(2 c2 r h0).
    REQUIRE(rel_diff(n0, n_loading) <= 8 * eps);
    REQUIRE(rel_diff(n0, pi * p0 * a0 * a0) <= 4 * eps);

    const ElasticUnloading<T> no_adhesion(p0, a0, e, T(0));
    // At x = 1 the receded pressure is the uniform p0: 2 p0 a0^2 (pi/2) = N0 to a few ulps.
    REQUIRE(rel_diff(no_adhesion.load(T(1)), n0) <= 4 * eps);
    REQUIRE(no_adhesion.adhesion_load(T(1)) == T(0));
    REQUIRE(rel_diff(f.contact.load_without_adhesion(T(1)), n0) <= 4 * eps);

    // The drop from the loading curve (which neglects adhesion) to the unloading curve.
    const T drop = n_loading - f.contact.load(T(1));
    const T expected = std::sqrt(T(8) * pi * w * e * a0 * a0 * a0);  // 2 sqrt(2 pi w E) a0^(3/2), rearranged
    const T amplification = n0 / expected;  // the drop is the difference of two O(N0) numbers
    INFO("drop " << drop << " expected " << expected << " (N0 / drop = " << amplification << ")");
    // Each of the two loads carries ~8 ulps of N0.
    REQUIRE(rel_diff(drop, expected) <= 16 * eps * amplification);
    // 40-digit value 0.53464258904595066183 N.
    REQUIRE(rel_diff(expected, T(0.53464258904595066183)) <= 16 * eps);
    REQUIRE(rel_diff(-f.contact.adhesion_load(T(1)), expected) <= 8 * eps);
    // At any x the adhesion term is that of a flat punch of radius a = x a0.
    for (T x : {T(0.01), T(0.3), T(0.77)}) {
        const T a = x * a0;
        REQUIRE(rel_diff(-f.contact.adhesion_load(x), std::sqrt(T(8) * pi * w * e * a * a * a)) <= 8 * eps);
    }
    report("onset drop: relative error " + std::to_string(double(rel_diff(drop, expected) / eps)) +
           " eps (amplification N0/drop = " + std::to_string(double(amplification)) + ")");
}

TEMPLATE_TEST_CASE("Eq. 12 equals Eq. 11 divided by N0 for c from 1e-6 to 2 and x from 1e-4 to 1",
                   "[contact][mesarovic_johnson][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    double worst = 0;
    for (double cd : {1e-6, 1e-4, 8.5e-3, 0.1, 0.5, 2.0}) {
        const auto contact = contact_with_c(T(cd));
        const T c = contact.adhesion_parameter();
        REQUIRE(rel_diff(c, T(cd)) <= 16 * eps);
        const T n0 = contact.initial_load();
        for (double xd : log_space(1e-4, 1, 41)) {
            const T x = T(xd);
            const T eq11 = contact.load(x) / n0;
            const T eq12 = powdem::normalised_unloading_load(x, c);
            // Near the zero-load radius the two terms cancel; the error is measured against the
            // magnitude of the terms, 16 ulps of that.
            const T terms = (std::abs(contact.load_without_adhesion(x)) + std::abs(contact.adhesion_load(x))) / n0;
            INFO("c = " << c << " x = " << x << " Eq. 11 / N0 = " << eq11 << " Eq. 12 = " << eq12);
            REQUIRE(std::abs(eq11 - eq12) <= 16 * eps * terms);
            worst = std::max(worst, double(std::abs(eq11 - eq12) / (eps * terms)));
        }
    }
    report("Eq. 12 vs Eq. 11 / N0: largest difference " + std::to_string(worst) + " eps x (sum of |terms|)");
}

TEMPLATE_TEST_CASE("Eq. 6: c closed form, scaling, c = w / (p0 delta_c) with delta_c the crown height of Eq. 7",
                   "[contact][mesarovic_johnson][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    const Fig3<T> f;
    const T c = f.contact.adhesion_parameter();
    // 40-digit value of pi w E / ((2 pi - 4) p0^2 a0) for the Fig. 3 contact; inputs rounded to T.
    INFO("c = " << c);
    REQUIRE(rel_diff(c, T(4.665668011894380786e-4)) <= 16 * eps);
    REQUIRE(c == powdem::adhesion_parameter(f.pair.work_of_adhesion, f.pair.effective_modulus,
                                            f.pair.contact_pressure(), f.a0));
    // Inversely proportional to a0 (hence to particle size), proportional to w and E, to 1/p0^2.
    const T p0 = f.contact.contact_pressure(), a0 = f.a0, e = f.pair.effective_modulus, w = f.pair.work_of_adhesion;
    REQUIRE(rel_diff(ElasticUnloading<T>(p0, T(2) * a0, e, w).adhesion_parameter(), c / T(2)) <= 4 * eps);
    REQUIRE(rel_diff(ElasticUnloading<T>(p0, a0, e, T(3) * w).adhesion_parameter(), T(3) * c) <= 4 * eps);
    REQUIRE(rel_diff(ElasticUnloading<T>(T(2) * p0, a0, e, w).adhesion_parameter(), c / T(4)) <= 4 * eps);
    REQUIRE(ElasticUnloading<T>(p0, a0, e, T(0)).adhesion_parameter() == T(0));

    // delta_c from the crown profile itself (Eq. 7 at r = 0 and r = a0, both at a = a0), not from
    // the closed form: E(0) - E(1) = pi/2 - 1 in units of 4 p0 a0 / (pi E).
    const T crown = powdem::crown_profile(f.contact, T(0), a0) - powdem::crown_profile(f.contact, a0, a0);
    INFO("crown height from Eq. 7: " << crown << ", closed form " << f.contact.crown_height());
    REQUIRE(rel_diff(crown, f.contact.crown_height()) <= 16 * eps);  // a difference of two O(1.6 delta_c) values
    REQUIRE(rel_diff(f.contact.crown_height(), T(8.930482529070672595e-7)) <= 16 * eps);
    // The meaning of Eq. 6: the work of adhesion over the work p0 delta_c of the crown.
    REQUIRE(rel_diff(w / (p0 * crown), c) <= 32 * eps);
    report("Eq. 6: c vs 40-digit value " + std::to_string(double(rel_diff(c, T(4.665668011894380786e-4)) / eps)) +
           " eps; c vs w/(p0 delta_c) with delta_c from Eq. 7: " + std::to_string(double(rel_diff(w / (p0 * crown), c) / eps)) +
           " eps");
}

TEST_CASE("Adhesion regimes of Eq. 6's c are classified at the model's stated limits",
          "[contact][adhesion_regime]") {
    using powdem::AdhesionRegime;
    using powdem::classify_adhesion;
    REQUIRE(classify_adhesion(0.0) == AdhesionRegime::none);
    REQUIRE(classify_adhesion(1e-6) == AdhesionRegime::asymptotic);
    REQUIRE(classify_adhesion(0.0084) == AdhesionRegime::asymptotic);
    REQUIRE(classify_adhesion(0.0086) == AdhesionRegime::elastic_unloading);
    REQUIRE(classify_adhesion(0.1) == AdhesionRegime::elastic_unloading);
    REQUIRE(classify_adhesion(0.11) == AdhesionRegime::beyond_model);
    REQUIRE(classify_adhesion(0.54) == AdhesionRegime::beyond_model);
    REQUIRE(classify_adhesion(0.541) == AdhesionRegime::tensile_at_onset);
    REQUIRE(classify_adhesion(2.0) == AdhesionRegime::tensile_at_onset);
    REQUIRE(classify_adhesion(2.1) == AdhesionRegime::plastic_separation);
    REQUIRE(powdem::outside_model(classify_adhesion(0.2)));
    REQUIRE_FALSE(powdem::outside_model(classify_adhesion(0.05)));
    REQUIRE(std::abs(powdem::zero_load_root_adhesion_limit<double> - 0.54034184008487566005) <= 4e-16);
    REQUIRE(contact_with_c(0.05).adhesion_regime() == AdhesionRegime::elastic_unloading);
}

TEMPLATE_TEST_CASE("Eq. 13: the exact snap ratio solves x^3/(1-x^2) = (9/4)(pi-2)c and is the minimum of the load",
                   "[contact][mesarovic_johnson][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    double worst_residual = 0, worst_slope = 0;
    for (double cd : log_space(1e-6, 0.5, 25)) {
        const T c = T(cd);
        const T x = powdem::snap_radius_ratio(c);
        REQUIRE(x > T(0));
        REQUIRE(x < T(1));
        // Residual in long double. A relative error d of x changes x^3/(1-x^2) by
        // kappa d, kappa = 3 + 2x^2/(1-x^2); the root finder stops within ~2 ulps and k is rounded in
        // T, so 4 eps kappa.
        const ld xl = x, k = ld(9) / 4 * (pi_ld - 2) * ld(c);
        const ld lhs = xl * xl * xl / ((1 - xl) * (1 + xl));
        const ld kappa = 3 + 2 * xl * xl / ((1 - xl) * (1 + xl));
        const double residual = double(std::abs(lhs / k - 1) / kappa);
        worst_residual = std::max(worst_residual, residual / double(eps));
        INFO("c = " << c << " x_snap = " << x << " residual / kappa = " << residual);
        REQUIRE(residual <= 4 * double(eps));

        // dN/dx = 0 there: the numerical slope (of the long double Eq. 12 at the same c) against
        // the size of the first term's slope, (2/pi) 2x^2/sqrt(1-x^2). A root off by 2 ulps of x
        // leaves a slope N'' 2 eps x = 3 eps of that scale (N'' = (6/pi) x at the minimum, small c);
        // 8 eps, plus 1e-13 for the difference quotient (q = 1e-4: truncation ~1e-16 f^(5) for
        // x up to 0.8, rounding ~1e-19 |N| / (1e-4 x scale) < 1e-14).
        auto load_ld = [c](ld s) { return powdem::normalised_unloading_load(s, ld(c)); };
        const ld slope = richardson_slope(load_ld, xl, ld(1e-4));
        const ld slope_scale = 4 / pi_ld * xl * xl / std::sqrt((1 - xl) * (1 + xl));
        worst_slope = std::max(worst_slope, double(std::abs(slope) / slope_scale) / double(eps));
        INFO("dN/dx = " << double(slope) << " scale " << double(slope_scale));
        REQUIRE(double(std::abs(slope) / slope_scale) <= 8 * double(eps) + 1e-13);
        auto load = [c](T s) { return powdem::normalised_unloading_load(s, c); };
        // A minimum: lower than at x (1 +- 1%) (the curvature (6/pi) x makes the difference
        // ~1e-4 of |N|, far above rounding) and than anywhere on a grid over (0, 1].
        const T n_snap = load(x);
        REQUIRE(n_snap < T(0));
        REQUIRE(n_snap < load(x * T(0.99)));
        REQUIRE(n_snap < load(x * T(1.01)));
        for (int i = 1; i <= 400; ++i) {
            const T s = T(i) / T(400);
            INFO("grid x = " << s);
            REQUIRE(load(s) >= n_snap - 4 * eps * std::abs(n_snap));
        }
    }
    // The contact's own snap uses its c.
    const auto contact = contact_with_c(T(0.01));
    REQUIRE(contact.snap_radius_ratio() == powdem::snap_radius_ratio(contact.adhesion_parameter()));
    REQUIRE(contact.snap_load() == contact.load(contact.snap_radius_ratio()));
    REQUIRE(powdem::snap_radius_ratio(T(0)) == T(0));
    report("Eq. 13 exact snap: largest residual " + std::to_string(worst_residual) +
           " eps x kappa; largest |dN/dx| / slope scale " + std::to_string(worst_slope) + " eps");
}

TEMPLATE_TEST_CASE("Eq. 13: approximate snap ratio converges to the exact one with relative difference (1/3) k^(2/3), k = (9/4)(pi-2)c",
                   "[contact][mesarovic_johnson][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    // x^3 = k (1 - x^2) and x_approx = k^(1/3) give x_approx / x = (1 - x^2)^(-1/3)
    // = 1 + x^2/3 + 2x^4/9 + ..., and x^2 = k^(2/3) (1 + O(k^(2/3))): the relative difference is
    // (1/3) k^(2/3) (1 + O(k^(2/3))), shrinking like c^(2/3).
    double previous = std::numeric_limits<double>::infinity();
    double worst_ratio_error = 0;
    for (double cd : {1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6}) {
        const T c = T(cd);
        const T exact = powdem::snap_radius_ratio(c);
        const T approx = powdem::snap_radius_ratio_approx(c);
        const double k = 9.0 / 4.0 * (std::numbers::pi - 2) * cd;
        const double leading = std::cbrt(k * k) / 3;
        const double difference = double(approx - exact) / double(exact);
        INFO("c = " << cd << " exact " << exact << " approx " << approx << " relative difference " << difference
                    << " predicted " << leading);
        REQUIRE(difference > 0);
        REQUIRE(difference < previous);  // converging as c -> 0
        previous = difference;
        // Next order: 2x^4/9 / (x^2/3) = (2/3) x^2 ~ (2/3) k^(2/3) = 2 leading, plus the rounding of
        // the two ratios (~4 ulps each) over the difference.
        const double ratio_error = std::abs(difference / leading - 1);
        worst_ratio_error = std::max(worst_ratio_error, ratio_error);
        REQUIRE(ratio_error <= 2.5 * leading + 8 * double(eps) / difference);
    }
    report("snap exact vs approx: relative difference / ((1/3) k^(2/3)) - 1 at most " + std::to_string(worst_ratio_error) +
           " (within its O(k^(2/3)) bound)");
}

TEMPLATE_TEST_CASE("Pull-off load N_u(x_snap)/N0 tends to -(3/pi)(pi-2)c with relative error (3/10) k^(2/3)",
                   "[contact][mesarovic_johnson][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    // With f(x) = (2/3) x^3 + (1/5) x^5 + O(x^7), the minimum of (2/pi) f(x) - beta x^(3/2) is the
    // leading-order one plus (2/pi)(1/5) x^5 at the leading-order x (envelope theorem): relative
    // to -(3/pi)(pi-2)c that is -(2/15) x^5 / ((pi-2)c) = -(3/10) k^(2/3), k = (9/4)(pi-2)c.
    double previous = std::numeric_limits<double>::infinity();
    double worst = 0;
    for (double cd : {1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6}) {
        const auto contact = contact_with_c(T(cd));
        const T c = contact.adhesion_parameter();
        const T ratio = contact.snap_load() / contact.initial_load();
        const T via_eq12 = powdem::normalised_unloading_load(powdem::snap_radius_ratio(c), c);
        const T asymptote = powdem::pull_off_load_ratio_asymptote(c);
        REQUIRE(rel_diff(asymptote, T(-3) / std::numbers::pi_v<T> * (std::numbers::pi_v<T> - T(2)) * c) <= 4 * eps);
        const double k = 9.0 / 4.0 * (std::numbers::pi - 2) * double(c);
        const double predicted = -0.3 * std::cbrt(k * k);
        const double error = double(ratio) / double(asymptote) - 1;
        INFO("c = " << c << " N_snap/N0 = " << ratio << " asymptote " << asymptote << " relative error " << error
                    << " predicted " << predicted);
        // The minimum of the load is flat, so N there is as accurate as the load itself: the two
        // terms cancel by a factor ~2 (-1 = 1 - 2 in units of (3/pi)(pi-2)c): 16 ulps.
        REQUIRE(rel_diff(ratio, via_eq12) <= 16 * eps);
        REQUIRE(std::abs(error) < previous);
        previous = std::abs(error);
        // Next order is O(k^(4/3)): allow 1.5 k^(2/3) beyond the predicted term, plus rounding.
        const double deviation = std::abs(error - predicted);
        worst = std::max(worst, deviation / std::abs(predicted));
        REQUIRE(deviation <= 1.5 * std::cbrt(k * k) * std::abs(predicted) + 32 * double(eps));
    }
    report("pull-off: |(N_snap/N0)/asymptote - 1 - (-(3/10) k^(2/3))| / ((3/10) k^(2/3)) at most " + std::to_string(worst));
}

TEMPLATE_TEST_CASE("Eq. 20: the zero-load ratio solves its equation, exists just below c = pi^2/(16(pi-2)) and not above",
                   "[contact][mesarovic_johnson][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    const T limit = powdem::zero_load_root_adhesion_limit<T>;
    double worst = 0;
    for (double cd : log_space(1e-6, 0.5, 30)) {
        const T c = T(cd);
        const auto root = powdem::zero_load_radius_ratio(c);
        REQUIRE(root.has_value());
        const ld x = *root;
        REQUIRE(x > 0);
        REQUIRE(x < 1);
        // G(x) = f(x) / x^(3/2) = sqrt(2 c (2 pi - 4)), with f from the independent phi-series. A
        // relative error d of x changes G by kappa d, kappa = x f'/f - 3/2 (>= 3/2, f' = 2x^2/sqrt(1-x^2)),
        // and s = sqrt(...) is rounded in T: tolerance 4 eps (kappa + 1).
        const ld fx = segment_reference(x);
        const ld s = std::sqrt(2 * ld(c) * (2 * pi_ld - 4));
        const ld kappa = x * 2 * x * x / std::sqrt((1 - x) * (1 + x)) / fx - ld(1.5);
        const double residual = double(std::abs(fx / (x * std::sqrt(x)) / s - 1));
        worst = std::max(worst, residual / (double(eps) * double(kappa + 1)));
        INFO("c = " << c << " x0 = " << double(x) << " residual " << residual << " kappa " << double(kappa));
        REQUIRE(residual <= 4 * double(eps) * double(kappa + 1));
        // And Eq. 12 vanishes there (relative to the size of its terms, 8 ulps of that).
        const T terms = T(2) / std::numbers::pi_v<T> * powdem::detail::circular_segment(T(x));
        REQUIRE(std::abs(powdem::normalised_unloading_load(T(x), c)) <= 8 * eps * T(kappa + 1) * terms);
    }
    REQUIRE(powdem::zero_load_radius_ratio(T(0)) == std::optional<T>(T(0)));
    // Just below the limit: a root, close to x = 1 (for c = limit (1 - 1e-3), 1 - x0 ~ 8e-8).
    const auto below = powdem::zero_load_radius_ratio(limit * (T(1) - T(1e-3)));
    REQUIRE(below.has_value());
    REQUIRE(*below > T(0.99));
    REQUIRE(*below <= T(1));
    const auto further_below = powdem::zero_load_radius_ratio(limit * T(0.9));
    REQUIRE(further_below.has_value());
    REQUIRE(*further_below < *below);
    // Above it the contact is tensile already at a = a0: no root.
    for (T c : {limit * (T(1) + T(1e-3)), T(0.6), T(1), T(2), T(100)}) {
        INFO("c = " << c);
        REQUIRE_FALSE(powdem::zero_load_radius_ratio(c).has_value());
        REQUIRE(powdem::normalised_unloading_load(T(1), c) < T(0));
    }
    report("Eq. 20 root: largest residual " + std::to_string(worst) + " eps x (kappa + 1)");
}

TEMPLATE_TEST_CASE("Consistent variant: failure ratio solves x^3/(1-x^2) = (pi-2)c/4 and is where d/dx[h_u + sqrt(2 pi w a / E)] = 0",
                   "[contact][mesarovic_johnson][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    constexpr T pi = std::numbers::pi_v<T>;
    double worst_residual = 0, worst_slope = 0;
    for (double cd : log_space(1e-6, 0.5, 15)) {
        const auto contact = contact_with_c(T(cd));
        const T c = contact.adhesion_parameter();
        const T x = contact.consistent_failure_radius_ratio();
        REQUIRE(x == powdem::consistent_failure_radius_ratio(c));
        const ld xl = x, k = (pi_ld - 2) / 4 * ld(c);
        const ld kappa = 3 + 2 * xl * xl / ((1 - xl) * (1 + xl));
        const double residual = double(std::abs(xl * xl * xl / ((1 - xl) * (1 + xl)) / k - 1) / kappa);
        worst_residual = std::max(worst_residual, residual / double(eps));
        INFO("c = " << c << " x_f = " << x);
        REQUIRE(residual <= 4 * double(eps));  // as for the snap root

        // The punch displacement is the closed form sqrt(2 pi w a / E), a = x a0.
        const T a = x * contact.plastic_contact_radius();
        REQUIRE(rel_diff(contact.punch_displacement(x), std::sqrt(T(2) * pi * contact.work_of_adhesion() * a /
                                                                  contact.effective_modulus())) <= 4 * eps);
        REQUIRE(contact.consistent_recovered_indentation(x) ==
                contact.recovered_indentation(x) + contact.punch_displacement(x));
        // d/dx of the consistent recovered indentation vanishes at the T root: numerical slope of
        // the same contact in long double against the size of one term's slope,
        // h_u(0) x / sqrt(1-x^2). At the maximum h'' = -1.5 h_u(0) (small x), so a root off by 2 ulps
        // leaves 3 eps of that scale: 8 eps, plus the difference quotient's rounding
        // ~1e-19 / (1e-3 x^2) (h_u holds x^2 only in its last digits; q = 1e-3 keeps it small) and
        // 1e-12 truncation (x <= 0.45 here).
        const ElasticUnloading<ld> contact_ld(contact.contact_pressure(), contact.plastic_contact_radius(),
                                              contact.effective_modulus(), contact.work_of_adhesion());
        auto h = [&](ld s) { return contact_ld.consistent_recovered_indentation(s); };
        const ld slope = richardson_slope(h, xl, ld(1e-3));
        const ld slope_scale = contact_ld.full_recovery() * xl / std::sqrt((1 - xl) * (1 + xl));
        const double quotient_error = 1e-12 + 1e-15 / double(xl * xl);
        worst_slope = std::max(worst_slope, double(std::abs(slope) / slope_scale) / double(eps));
        INFO("dh/dx = " << double(slope) << " scale " << double(slope_scale));
        REQUIRE(double(std::abs(slope) / slope_scale) <= 8 * double(eps) + quotient_error);
        // A maximum of the recovered indentation, i.e. a minimum of the overlap h = h0 - h_u (the
        // difference at +-1% is ~1e-4 x^2 h_u(0), resolved in long double, not in float).
        REQUIRE(h(xl) > h(xl * ld(0.99)));
        REQUIRE(h(xl) > h(xl * ld(1.01)));
        // Under displacement control it holds on past the load-controlled snap, to a smaller
        // radius, as in JKR: (pi-2)c/4 < (9/4)(pi-2)c.
        REQUIRE(x < contact.snap_radius_ratio());
    }
    report("consistent failure ratio: largest residual " + std::to_string(worst_residual) +
           " eps x kappa; largest |dh/dx| / slope scale " + std::to_string(worst_slope) + " eps");
}

TEMPLATE_TEST_CASE("The dimensionless Mesarovic-Johnson functions refuse a negative or NaN adhesion parameter",
                   "[contact][mesarovic_johnson][errors]", float, double) {
    using T = TestType;
    // A NaN must never come back as a plausible root (0 or 1): the public functions throw, naming c.
    const T nan = std::numeric_limits<T>::quiet_NaN();
    for (const T bad : {T(-1e-3), nan, std::numeric_limits<T>::infinity()}) {
        INFO("c = " << bad);
        REQUIRE_THROWS_WITH(powdem::snap_radius_ratio(bad), Catch::Contains("adhesion_parameter") && Catch::Contains("[0, +inf)"));
        REQUIRE_THROWS_WITH(powdem::consistent_failure_radius_ratio(bad), Catch::Contains("adhesion_parameter"));
        REQUIRE_THROWS_WITH(powdem::zero_load_radius_ratio(bad), Catch::Contains("adhesion_parameter"));
    }
    REQUIRE(powdem::snap_radius_ratio(T(0)) == T(0));
    REQUIRE(*powdem::zero_load_radius_ratio(T(0)) == T(0));
    // Eq. 10's inverse and Hertz propagate NaN instead of returning a valid-looking 1 or 0.
    const powdem::ElasticUnloading<T> u(T(1.2e9), T(7e-5), T(6.8e10), T(0.5));
    REQUIRE(std::isnan(u.radius_ratio(nan)));
    const auto pair = powdem::make_pair_properties(powdem::fig3_material<T>(), T(1.5e-4), T(1.5e-4));
    REQUIRE(std::isnan(powdem::Hertz<T>::force(nan, pair)));
}
