// The analytical springback of a monosize compact (docs/theory.md section 7, Eq. 16-21): Eq. 16 values
// and its inverse; Eq. 18 re-derived from Eq. 16-17 and the full elastic recovery of Eq. 10; Eq. 19
// as the first-order form of Eq. 18 with the derived rate; Eq. 20-21 against an independent root
// and against Eq. 17 to first order; the c-limits; and the validation of the inputs.
//
// Set POWDEM_TEST_REPORT=1 to print the largest error each test observed.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <optional>
#include <vector>

#include "powdem/analysis/springback.hpp"
#include "powdem/contact/adhesion_regime.hpp"
#include "powdem/contact/mesarovic_johnson.hpp"

namespace {

using LD = long double;
constexpr LD pi = std::numbers::pi_v<LD>;
constexpr LD Di = 0.637L;  // random close packing (section 6)
constexpr LD c2 = 1.43L;

template <class T>
constexpr LD eps = std::numeric_limits<T>::epsilon();

template <class T>
void report(const char* what, LD value) {
    if (std::getenv("POWDEM_TEST_REPORT")) {
        std::printf("[report] %-72s %-6s %.3Le\n", what, sizeof(T) == sizeof(float) ? "float" : "double", value);
    }
}

// The paper's reference material (docs/theory.md section 8): E_pq of two identical spheres, p0 = 3 Sigma.
constexpr LD fig3_modulus = 120e9L / (2 * (1 - 0.34L * 0.34L));
constexpr LD fig3_pressure = 3 * 400e6L;
constexpr LD fig3_radius = 150e-6L;

// Eq. 16 and Eq. 18 restated in long double.
LD eq16(LD radius, LD d0) { return 2 * radius * (1 - std::cbrt(Di / d0)); }
LD mean_a0(LD radius, LD d0) { return std::sqrt(c2 * radius * eq16(radius, d0)); }  // Eq. 5, r = R/2
// The strain of Eq. 18 is 3 ln(1 + eps18): eps18 = p0 a0 / (E R) (D0/Di)^(1/3).
LD eps18(LD p0, LD e, LD radius, LD d0) { return p0 * mean_a0(radius, d0) / (e * radius) * std::cbrt(d0 / Di); }

// Eq. 20 by bisection on asin(x) - x sqrt(1-x^2) - sqrt(2 c (2 pi - 4)) x^(3/2) (negative below the root).
LD eq20_root(LD c) {
    const LD s = std::sqrt(2 * c * (2 * pi - 4));
    LD lo = 0, hi = 1;
    for (int i = 0; i < 200; ++i) {
        const LD m = (lo + hi) / 2;
        (std::asin(m) - m * std::sqrt(1 - m * m) - s * m * std::sqrt(m) < 0 ? lo : hi) = m;
    }
    return (lo + hi) / 2;
}

}  // namespace

TEMPLATE_TEST_CASE("springback: Eq. 16 gives the mean indentation at D0", "[analysis][springback]", float, double) {
    using T = TestType;
    const T radius = T(150e-6);
    // 2 (1 - (0.637 / D0)^(1/3)), evaluated to 30 digits elsewhere (mpmath).
    const std::vector<std::pair<T, LD>> table{{T(0.70), 0.0618957833132997289967957011988L},
                                              {T(0.80), 0.146270004218677876476630633794L},
                                              {T(0.90), 0.21763914007895614270180000156L},
                                              {T(0.95), 0.249473842421693418830101313284L},
                                              {T(1.0), 0.279149510209670301567173611575L}};
    LD worst = 0;
    for (const auto& [d0, expected] : table) {
        const T h0 = powdem::mean_indentation(radius, d0);
        // The reference uses the exact decimal D0; T(D0) differs by eps, which moves h0/R by
        // (2/3) (Di/D0)^(1/3) eps / (h0/R) relative.
        const LD err = std::abs(LD(h0) / LD(radius) - expected) / expected;
        worst = std::max(worst, err);
        INFO("D0 = " << d0 << ": h0/R = " << h0 / radius << ", expected " << double(expected));
        REQUIRE(err <= 8 * eps<T> / expected);
    }
    // The paper's Fig. 3 contact: h0/R = 0.15 is "typical of D0 = 0.80".
    REQUIRE(powdem::mean_indentation(radius, T(0.80)) / radius == Approx(0.15).epsilon(0.03));
    // No indentation at random close packing; a different Di moves the origin.
    REQUIRE(powdem::mean_indentation(radius, T(0.637)) == T(0));
    REQUIRE(powdem::mean_indentation(radius, T(0.8), T(0.8)) == T(0));
    // Monotone in D0.
    T previous = -1;
    for (int i = 0; i <= 100; ++i) {
        const T h0 = powdem::mean_indentation(radius, T(0.637) + T(0.363) * T(i) / T(100));
        REQUIRE(h0 > previous);
        previous = h0;
    }
    report<T>("springback Eq. 16 vs 30-digit values (rel)", worst);
}

TEMPLATE_TEST_CASE("springback: relative_density_at_overlap inverts Eq. 16", "[analysis][springback]", float, double) {
    using T = TestType;
    const T radius = T(150e-6);
    LD worst = 0;
    for (int i = 0; i <= 200; ++i) {
        const T d0 = T(0.637) + T(0.363) * T(i) / T(200);
        const T back = powdem::relative_density_at_overlap(radius, powdem::mean_indentation(radius, d0));
        const LD err = std::abs(LD(back) - LD(d0)) / LD(d0);
        worst = std::max(worst, err);
        INFO("D0 = " << d0 << ", back " << back);
        REQUIRE(err <= 16 * eps<T>);  // a cube root, a cube and a handful of roundings
    }
    report<T>("springback Eq. 16 inverse round trip (rel)", worst);
}

TEMPLATE_TEST_CASE("springback: Eq. 18 is Eq. 17 after the full elastic recovery of Eq. 10",
                   "[analysis][springback]", float, double) {
    using T = TestType;
    const T radius = T(150e-6);
    const T e = T(fig3_modulus), p0 = T(fig3_pressure);
    LD worst = 0;
    for (const T d0 : {T(0.70), T(0.80), T(0.90), T(0.95)}) {
        const T h0 = powdem::mean_indentation(radius, d0);
        const T a0 = powdem::mean_plastic_contact_radius(radius, d0);
        // Eq. 5 with r_pq = R/2 at the mean indentation.
        REQUIRE(std::abs(LD(a0) - std::sqrt(c2 * LD(radius) * LD(h0))) <= 8 * eps<T> * LD(a0));
        // Unload every contact to a = 0: the overlap falls by h_u(0) = 2 p0 a0 / E (Eq. 10), and
        // Eq. 17 gives the density there; its log strain is Eq. 18.
        const powdem::ElasticUnloading<T> u(p0, a0, e, T(0));
        const T d = powdem::relative_density_at_overlap(radius, h0 - u.full_recovery());
        const LD strain = std::log(LD(d0) / LD(d));
        const T e0u = powdem::cohesionless_springback(p0, e, radius, d0);
        const LD err = std::abs(LD(e0u) - strain) / strain;
        worst = std::max(worst, err);
        INFO("D0 = " << d0 << ": Eq. 18 " << e0u << ", ln(D0/D) from Eq. 17 " << double(strain));
        REQUIRE(d < d0);
        // ln of a ratio within e0u of 1 loses eps / e0u, on top of a few roundings.
        REQUIRE(err <= 32 * eps<T> / strain);
        // And against the long-double restatement.
        const LD reference = 3 * std::log1p(eps18(LD(p0), LD(e), LD(radius), LD(d0)));
        REQUIRE(std::abs(LD(e0u) - reference) <= 32 * eps<T> * reference);
    }
    report<T>("springback Eq. 18 vs Eq. 17 + Eq. 10 (rel)", worst);
}

TEMPLATE_TEST_CASE("springback: Eq. 19 is the first-order form of Eq. 18", "[analysis][springback]", float, double) {
    using T = TestType;
    // With eps = p0 a0 / (E R) (D0/Di)^(1/3): Eq. 18 = 3 ln(1 + eps), Eq. 19 = 3 eps, so
    //   Eq. 19 - Eq. 18 = 3 (eps^2/2 - eps^3/3 + ...)  and  (Eq. 19 - Eq. 18) / Eq. 19^2 = 1/6 - eps/9 + O(eps^2):
    // the two agree to first order, the relative difference shrinks like eps ~ p0/E.
    // In float the difference of the two drowns in rounding below p0/E ~ 1e-2.
    const std::vector<LD> ratios = sizeof(T) == sizeof(float) ? std::vector<LD>{1e-1L, 3e-2L, 1e-2L}
                                                                : std::vector<LD>{1e-1L, 1e-2L, 1e-3L, 1e-4L};
    const T radius = T(150e-6), e = T(120e9);
    LD worst = 0;
    for (const T d0 : {T(0.70), T(0.80), T(0.95)}) {
        LD previous_gap = 0;
        for (const LD ratio : ratios) {
            const T p0 = T(ratio * 120e9L);
            const LD e18 = powdem::cohesionless_springback(p0, e, radius, d0);
            const LD e19 = powdem::cohesionless_springback_small_strain(p0, e, d0);
            const LD epsilon = e19 / 3;
            const LD second_order = (e19 - e18) / (e19 * e19);
            const LD gap = std::abs(second_order - 1.0L / 6.0L);
            INFO("D0 = " << d0 << ", p0/E = " << double(ratio) << ": Eq. 18 " << double(e18) << ", Eq. 19 " << double(e19)
                         << ", (19 - 18)/19^2 = " << double(second_order));
            REQUIRE(e19 > e18);  // ln(1 + eps) < eps
            // The next term, -eps/9, within 20% (the O(eps^2) term is eps^2/12), plus the rounding of a
            // difference of two strains of size 3 eps, each good to a few eps_T: 8 eps_T / (3 eps).
            REQUIRE(std::abs(gap - epsilon / 9) <= 0.2L * epsilon / 9 + 8 * eps<T> / (3 * epsilon));
            worst = std::max(worst, std::abs(e19 - e18) / e18);
            if (previous_gap > 0) REQUIRE(gap < previous_gap);
            previous_gap = gap;
            // The leading term itself: (Eq. 19 - Eq. 18) / Eq. 18 = (eps / 2)(1 - eps/6 + ...), the
            // difference (3 eps^2 / 2) carrying the rounding of the two strains, 16 eps_T / eps relative.
            REQUIRE(((e19 - e18) / e18) / (epsilon / 2) == Approx(1).epsilon(epsilon + 16 * eps<T> / epsilon));
        }
    }
    report<T>("springback (Eq.19 - Eq.18)/Eq.18 at the largest p0/E", worst);
}

TEMPLATE_TEST_CASE("springback: Eq. 21 with adhesion", "[analysis][springback]", float, double) {
    using T = TestType;
    const T e0u = powdem::cohesionless_springback(T(fig3_pressure), T(fig3_modulus), T(fig3_radius), T(0.8));
    // c = 0: no adhesion, Eq. 21 is Eq. 18.
    REQUIRE(powdem::adhesive_springback(e0u, T(0)) == std::optional<T>(e0u));

    // Against an independent root of Eq. 20, and decreasing in c.
    LD worst = 0;
    T previous = e0u;
    for (int i = 0; i <= 60; ++i) {
        const T c = T(1e-6L * std::pow(0.5L / 1e-6L, i / 60.0L));  // 1e-6 to 0.5, log-spaced
        const auto eu = powdem::adhesive_springback(e0u, c);
        REQUIRE(eu.has_value());
        const LD x0 = eq20_root(LD(c));
        const LD expected = LD(e0u) * std::sqrt(1 - x0 * x0);
        const LD err = std::abs(LD(*eu) - expected) / expected;
        worst = std::max(worst, err);
        INFO("c = " << c << ": eu = " << *eu << ", expected " << double(expected) << ", x0 = " << double(x0));
        // Eq. 20's root is found to a few eps; sqrt(1 - x0^2) amplifies that by x0^2 / (1 - x0^2).
        REQUIRE(err <= 16 * eps<T> * (1 + x0 * x0 / (1 - x0 * x0)));
        REQUIRE(*eu < previous);  // more adhesion, less springback
        previous = *eu;
    }
    report<T>("springback Eq. 21 vs independent Eq. 20 root (rel)", worst);

    // Up to the limit c = pi^2 / (16 (pi - 2)) = 0.540 the springback vanishes; above, no root.
    const LD limit = pi * pi / (16 * (pi - 2));
    REQUIRE(std::abs(LD(powdem::zero_load_root_adhesion_limit<T>) - limit) <= 2 * eps<T> * limit);
    const auto near_limit = powdem::adhesive_springback(e0u, T(0.999L * limit));
    REQUIRE(near_limit.has_value());
    REQUIRE(*near_limit < T(0.2) * e0u);
    REQUIRE(powdem::adhesive_springback(e0u, T(0.54)).has_value());
    for (const T c : {T(0.541), T(1), T(10), T(1e3)}) {
        INFO("c = " << c);
        REQUIRE_FALSE(powdem::adhesive_springback(e0u, c).has_value());
    }
}

TEMPLATE_TEST_CASE("springback: Eq. 21 is Eq. 17 at the zero-load radius, to first order", "[analysis][springback]",
                   float, double) {
    using T = TestType;
    // Unloading only to x0 = (a/a0)_0 recovers h_u(x0) = h_u(0) sqrt(1 - x0^2): Eq. 17 then gives
    // 3 ln(1 + eps y), y = sqrt(1 - x0^2), against Eq. 21's y 3 ln(1 + eps); the two differ by
    // (3/2) eps^2 y (1 - y) + O(eps^3).
    const T radius = T(fig3_radius), e = T(fig3_modulus), p0 = T(fig3_pressure);
    LD worst = 0;
    for (const T d0 : {T(0.75), T(0.85)}) {
        const T h0 = powdem::mean_indentation(radius, d0);
        const T a0 = powdem::mean_plastic_contact_radius(radius, d0);
        const T e0u = powdem::cohesionless_springback(p0, e, radius, d0);
        const LD epsilon = eps18(LD(p0), LD(e), LD(radius), LD(d0));
        for (const T c : {T(1e-4), T(1e-2), T(0.1), T(0.4)}) {
            const T x0 = *powdem::zero_load_radius_ratio(c);
            const powdem::ElasticUnloading<T> u(p0, a0, e, T(0));
            const T d = powdem::relative_density_at_overlap(radius, h0 - u.recovered_indentation(x0));
            const LD from_eq17 = std::log(LD(d0) / LD(d));
            const LD eu = *powdem::adhesive_springback(e0u, c);
            const LD y = std::sqrt(1 - LD(x0) * LD(x0));
            const LD predicted = 1.5L * epsilon * epsilon * y * (1 - y);
            INFO("D0 = " << d0 << ", c = " << c << ": Eq. 17 " << double(from_eq17) << ", Eq. 21 " << double(eu)
                         << ", predicted difference " << double(predicted));
            // The O(eps^3) remainder, and the log of a ratio within e0u of 1 (eps_T / e0u).
            REQUIRE(std::abs((from_eq17 - eu) - predicted) <= 2 * epsilon * epsilon * epsilon + 64 * eps<T> / LD(e0u) * eu);
            worst = std::max(worst, std::abs(from_eq17 - eu) / from_eq17);
        }
    }
    report<T>("springback Eq. 21 vs Eq. 17 at x0 (rel, first-order agreement)", worst);
}

TEMPLATE_TEST_CASE("springback: the mean adhesion parameter is Eq. 6 at the mean a0", "[analysis][springback]",
                   float, double) {
    using T = TestType;
    const T c = powdem::mean_adhesion_parameter(T(0.5), T(fig3_modulus), T(fig3_pressure), T(fig3_radius), T(0.8));
    const LD a0 = mean_a0(fig3_radius, 0.8L);
    const LD expected = pi * 0.5L * fig3_modulus / ((2 * pi - 4) * fig3_pressure * fig3_pressure * a0);
    INFO("c-bar = " << c << ", expected " << double(expected));
    REQUIRE(std::abs(LD(c) - expected) <= 32 * eps<T> * expected);  // Eq. 6, 5 and 16: a few dozen roundings
    // c ~ 1/a0 ~ 1/R: ten times smaller particles adhere ten times more.
    const T small = powdem::mean_adhesion_parameter(T(0.5), T(fig3_modulus), T(fig3_pressure), T(fig3_radius / 10), T(0.8));
    REQUIRE(small / c == Approx(10).epsilon(1e-5));
    report<T>("springback c-bar vs Eq. 6 (rel)", std::abs(LD(c) - expected) / expected);
}

TEMPLATE_TEST_CASE("springback: bad inputs throw invalid_parameter naming them", "[analysis][springback]", float,
                   double) {
    using T = TestType;
    const T nan = std::numeric_limits<T>::quiet_NaN();
    const T inf = std::numeric_limits<T>::infinity();
    const T r = T(150e-6), p0 = T(1.2e9), e = T(6.8e10);
    for (const T bad : {T(0), T(-1e-6), nan, inf}) {
        INFO("radius = " << bad);
        REQUIRE_THROWS_WITH(powdem::mean_indentation(bad, T(0.8)), Catch::Contains("radius"));
        REQUIRE_THROWS_AS(powdem::cohesionless_springback(p0, e, bad, T(0.8)), powdem::invalid_parameter);
    }
    for (const T bad : {T(0.5), T(0.636), T(1.01), nan}) {
        INFO("relative_density = " << bad);
        REQUIRE_THROWS_AS(powdem::mean_indentation(r, bad), powdem::invalid_parameter);
        REQUIRE_THROWS_WITH(powdem::mean_indentation(r, bad), Catch::Contains("relative_density"));
        REQUIRE_THROWS_WITH(powdem::cohesionless_springback_small_strain(p0, e, bad), Catch::Contains("relative_density"));
    }
    for (const T bad : {T(0), T(-1), nan, inf}) {
        INFO("p0 or E = " << bad);
        REQUIRE_THROWS_WITH(powdem::cohesionless_springback(bad, e, r, T(0.8)), Catch::Contains("contact_pressure"));
        REQUIRE_THROWS_WITH(powdem::cohesionless_springback(p0, bad, r, T(0.8)), Catch::Contains("effective_modulus"));
        REQUIRE_THROWS_WITH(powdem::cohesionless_springback_small_strain(bad, e, T(0.8)), Catch::Contains("contact_pressure"));
        REQUIRE_THROWS_WITH(powdem::cohesionless_springback_small_strain(p0, bad, T(0.8)), Catch::Contains("effective_modulus"));
    }
}

// Gaps found while writing these tests (see the report): these functions take inputs they do not
// check, and return a number where they should throw. A NaN or negative c in adhesive_springback
// is silently treated as c = 0 (zero_load_radius_ratio returns 0 for !(c > 0)), i.e. as a
// cohesionless compact.
TEMPLATE_TEST_CASE("springback: unchecked inputs are rejected too", "[analysis][springback]", float, double) {
    using T = TestType;
    const T nan = std::numeric_limits<T>::quiet_NaN();
    const T r = T(150e-6);
    // relative_density_at_overlap: radius, and an overlap in [0, 2R) (h >= 2R has no density).
    CHECK_THROWS_AS(powdem::relative_density_at_overlap(T(0), T(1e-6)), powdem::invalid_parameter);
    CHECK_THROWS_AS(powdem::relative_density_at_overlap(T(-r), T(1e-6)), powdem::invalid_parameter);
    CHECK_THROWS_AS(powdem::relative_density_at_overlap(r, T(2) * r), powdem::invalid_parameter);
    CHECK_THROWS_AS(powdem::relative_density_at_overlap(r, nan), powdem::invalid_parameter);
    // adhesive_springback: c and the cohesionless strain.
    CHECK_THROWS_AS(powdem::adhesive_springback(T(0.01), nan), powdem::invalid_parameter);
    CHECK_THROWS_AS(powdem::adhesive_springback(T(0.01), T(-0.1)), powdem::invalid_parameter);
    CHECK_THROWS_AS(powdem::adhesive_springback(nan, T(0.01)), powdem::invalid_parameter);
    CHECK_THROWS_AS(powdem::adhesive_springback(T(-0.01), T(0.01)), powdem::invalid_parameter);
    // mean_adhesion_parameter: w < 0 gives c < 0.
    CHECK_THROWS_AS(powdem::mean_adhesion_parameter(T(-0.5), T(6.8e10), T(1.2e9), r, T(0.8)), powdem::invalid_parameter);
    // The similarity constant and Di are parameters too.
    CHECK_THROWS_AS(powdem::mean_plastic_contact_radius(r, T(0.8), T(-1.43)), powdem::invalid_parameter);
    CHECK_THROWS_AS(powdem::mean_indentation(r, T(0.8), T(-0.637)), powdem::invalid_parameter);
    CHECK_THROWS_AS(powdem::mean_indentation(r, T(0.8), T(0)), powdem::invalid_parameter);
}
