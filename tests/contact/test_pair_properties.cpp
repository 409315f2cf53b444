// Pair properties (Eq. 1-3), the species mixing table (docs/theory.md section 1) and every
// bad-parameter case of the contact building blocks: each one throws powdem::invalid_parameter
// whose message names the parameter, its value and the allowed range.

#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "powdem/contact/material.hpp"
#include "powdem/contact/mesarovic_johnson.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/contact/plastic_similarity.hpp"
#include "powdem/contact/species_table.hpp"
#include "powdem/core/error.hpp"

using Catch::Matchers::Contains;
using powdem::Material;
using powdem::PairProperties;
using powdem::SpeciesTable;

namespace {

template <class T>
T relative_difference(T got, T expected) {
    return std::abs(got - expected) / std::abs(expected);
}

// The message format of core/error.hpp is "powdem: <name> = <value> is outside the allowed range
// <range>" (SpeciesTable's hard-hard override inserts "for a hard-hard pair" after the value); we
// check the name and value as one piece ending in a space (so that "-1" cannot match "-1.5") and
// the range separately.
template <class F>
void require_invalid_parameter(F&& make, const std::string& name, const std::string& value,
                               const std::string& range) {
    INFO("expected powdem::invalid_parameter for " << name << " = " << value << ", range " << range);
    REQUIRE_THROWS_AS(make(), powdem::invalid_parameter);
    REQUIRE_THROWS_WITH(make(), Contains(name + " = " + value + " ") && Contains(range));
}

// Paper's soft material (Table 1 / Fig. 3) and a second soft species, plus two hard (elastic)
// species; the hard ones carry a nonzero w of their own to show that the mixing rules ignore it
// where section 1 says hard-hard pairs never adhere.
template <class T>
Material<T> soft_a() { return {T(120e9), T(0.34), T(400e6), T(7800), T(0.5)}; }
template <class T>
Material<T> soft_b() { return {T(200e9), T(0.25), T(300e6), T(8000), T(2)}; }
template <class T>
Material<T> hard_h() { return {T(1200e9), T(0.34), std::numeric_limits<T>::infinity(), T(7800), T(0.3)}; }
template <class T>
Material<T> hard_g() { return {T(600e9), T(0.2), std::numeric_limits<T>::infinity(), T(3900), T(4)}; }

struct MaterialCase {
    std::string name, value, range;
};

// Every way a Material field can leave its range: (field setter, name, printed value, range).
template <class T>
std::vector<std::pair<std::function<void(Material<T>&)>, MaterialCase>> bad_material_cases() {
    constexpr T inf = std::numeric_limits<T>::infinity();
    const T nan = std::numeric_limits<T>::quiet_NaN();
    const std::string positive = "(0, +inf)";
    const std::string nu_range = "(-1, 0.5)";
    const std::string yield_range = "(0, +inf]";
    const std::string w_range = "[0, +inf)";
    return {
        {[](Material<T>& m) { m.youngs_modulus = T(0); }, {"youngs_modulus", "0", positive}},
        {[](Material<T>& m) { m.youngs_modulus = T(-1); }, {"youngs_modulus", "-1", positive}},
        {[nan](Material<T>& m) { m.youngs_modulus = nan; }, {"youngs_modulus", "nan", positive}},
        {[](Material<T>& m) { m.youngs_modulus = inf; }, {"youngs_modulus", "+inf", positive}},
        {[](Material<T>& m) { m.youngs_modulus = -inf; }, {"youngs_modulus", "-inf", positive}},
        {[](Material<T>& m) { m.poisson_ratio = T(-1); }, {"poisson_ratio", "-1", nu_range}},
        {[](Material<T>& m) { m.poisson_ratio = T(-1.5); }, {"poisson_ratio", "-1.5", nu_range}},
        {[](Material<T>& m) { m.poisson_ratio = T(0.5); }, {"poisson_ratio", "0.5", nu_range}},
        {[](Material<T>& m) { m.poisson_ratio = T(0.75); }, {"poisson_ratio", "0.75", nu_range}},
        {[nan](Material<T>& m) { m.poisson_ratio = nan; }, {"poisson_ratio", "nan", nu_range}},
        {[](Material<T>& m) { m.poisson_ratio = inf; }, {"poisson_ratio", "+inf", nu_range}},
        {[](Material<T>& m) { m.yield_stress = T(0); }, {"yield_stress", "0", yield_range}},
        {[](Material<T>& m) { m.yield_stress = T(-400); }, {"yield_stress", "-400", yield_range}},
        {[nan](Material<T>& m) { m.yield_stress = nan; }, {"yield_stress", "nan", yield_range}},
        {[](Material<T>& m) { m.yield_stress = -inf; }, {"yield_stress", "-inf", yield_range}},
        {[](Material<T>& m) { m.mass_density = T(0); }, {"mass_density", "0", positive}},
        {[](Material<T>& m) { m.mass_density = T(-7800); }, {"mass_density", "-7800", positive}},
        {[nan](Material<T>& m) { m.mass_density = nan; }, {"mass_density", "nan", positive}},
        {[](Material<T>& m) { m.mass_density = inf; }, {"mass_density", "+inf", positive}},
        {[](Material<T>& m) { m.work_of_adhesion = T(-0.25); }, {"work_of_adhesion", "-0.25", w_range}},
        {[nan](Material<T>& m) { m.work_of_adhesion = nan; }, {"work_of_adhesion", "nan", w_range}},
        {[](Material<T>& m) { m.work_of_adhesion = inf; }, {"work_of_adhesion", "+inf", w_range}},
    };
}

}  // namespace

TEMPLATE_TEST_CASE("Eq. 1-3: effective radius, effective modulus and contact yield stress match closed forms",
                   "[contact][pair_properties][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    constexpr T inf = std::numeric_limits<T>::infinity();

    SECTION("Eq. 1 on exactly representable radii") {
        // 1*3/(1+3) = 0.75 and r r/(2r) = r/2 are exact in binary: the only rounding is the
        // final division, so 1 ulp suffices.
        REQUIRE(relative_difference(powdem::effective_radius(T(1), T(3)), T(0.75)) <= eps);
        REQUIRE(relative_difference(powdem::effective_radius(T(150e-6), T(150e-6)), T(75e-6)) <= 2 * eps);
        // Symmetric in p and q, and a sphere on a much larger one sees its own radius:
        // r_pq = r_p / (1 + r_p / r_q) (a different arrangement of Eq. 1).
        REQUIRE(powdem::effective_radius(T(15e-6), T(150e-6)) == powdem::effective_radius(T(150e-6), T(15e-6)));
        const T rp = T(15e-6), rq = T(2e-3);
        // 3 roundings in each arrangement.
        REQUIRE(relative_difference(powdem::effective_radius(rp, rq), rp / (T(1) + rp / rq)) <= 6 * eps);
    }

    SECTION("Eq. 2 on exactly representable moduli") {
        // nu = 0.25: 1 - nu^2 = 0.9375 exactly. (1-nu^2)/E = 0.5 and 0.25, so E_pq = 4/3.
        Material<T> p{T(1.875), T(0.25), T(1), T(1), T(0)};
        Material<T> q{T(3.75), T(0.25), T(1), T(1), T(0)};
        INFO("E_pq = " << powdem::effective_modulus(p, q));
        REQUIRE(relative_difference(powdem::effective_modulus(p, q), T(4) / T(3)) <= 2 * eps);
        REQUIRE(powdem::effective_modulus(p, q) == powdem::effective_modulus(q, p));
    }

    SECTION("Eq. 2 for the paper's materials against E_p E_q / ((1-nu^2)(E_p+E_q))") {
        // Same nu on both sides, written as a product over a sum (an arrangement the header does
        // not use). About 8 roundings in the two forms together.
        const auto s = soft_a<T>();
        const auto h = hard_h<T>();
        const T one_minus_nu2 = T(1) - s.poisson_ratio * s.poisson_ratio;
        const T expected_ss = s.youngs_modulus / (T(2) * one_minus_nu2);
        const T expected_sh = s.youngs_modulus * h.youngs_modulus / (one_minus_nu2 * (s.youngs_modulus + h.youngs_modulus));
        INFO("soft-soft " << powdem::effective_modulus(s, s) << " expected " << expected_ss);
        REQUIRE(relative_difference(powdem::effective_modulus(s, s), expected_ss) <= 8 * eps);
        INFO("soft-hard " << powdem::effective_modulus(s, h) << " expected " << expected_sh);
        REQUIRE(relative_difference(powdem::effective_modulus(s, h), expected_sh) <= 8 * eps);
        // The Fig. 3 value, 120 GPa / (2 (1 - 0.34^2)) = 67.8426051560379 GPa (hand computed).
        REQUIRE(relative_difference(powdem::effective_modulus(s, s), T(67.8426051560379e9)) <= 8 * eps);
    }

    SECTION("Eq. 3 and p0 = 3 Sigma_pq") {
        const auto pair_ab = powdem::make_pair_properties(soft_a<T>(), T(1e-4), soft_b<T>(), T(2e-4), T(1));
        REQUIRE(pair_ab.yield_stress == T(300e6));
        REQUIRE(pair_ab.contact_pressure() == T(3) * T(300e6));
        REQUIRE_FALSE(pair_ab.is_elastic());
        const auto pair_ah = powdem::make_pair_properties(soft_a<T>(), T(1e-4), hard_h<T>(), T(2e-4), T(1));
        REQUIRE(pair_ah.yield_stress == T(400e6));
        const auto pair_hg = powdem::make_pair_properties(hard_h<T>(), T(1e-4), hard_g<T>(), T(2e-4), T(1));
        REQUIRE(pair_hg.yield_stress == inf);
        REQUIRE(pair_hg.is_elastic());
        REQUIRE(pair_hg.contact_pressure() == inf);
    }

    SECTION("make_pair_properties: w of the pair, and none for hard-hard") {
        const auto pair_ab = powdem::make_pair_properties(soft_a<T>(), T(1e-4), soft_b<T>(), T(2e-4), T(1.25));
        REQUIRE(pair_ab.work_of_adhesion == T(1.25));
        REQUIRE(relative_difference(pair_ab.effective_radius, T(2e-8) / T(3e-4)) <= 4 * eps);
        const auto pair_hg = powdem::make_pair_properties(hard_h<T>(), T(1e-4), hard_g<T>(), T(2e-4), T(1.25));
        REQUIRE(pair_hg.work_of_adhesion == T(0));
        // The same-species overload takes the material's own w ...
        REQUIRE(powdem::make_pair_properties(soft_a<T>(), T(1e-4), T(1e-4)).work_of_adhesion == T(0.5));
        // ... except for a hard material, which never adheres to itself.
        REQUIRE(powdem::make_pair_properties(hard_h<T>(), T(1e-4), T(1e-4)).work_of_adhesion == T(0));
    }
}

TEMPLATE_TEST_CASE("SpeciesTable mixing: hard-hard w = 0, soft-hard = soft w, soft-soft geometric mean, overrides",
                   "[contact][species_table][validation]", float, double) {
    using T = TestType;
    constexpr T eps = std::numeric_limits<T>::epsilon();
    enum : std::size_t { A = 0, B = 1, H = 2, G = 3 };
    SpeciesTable<T> table({soft_a<T>(), soft_b<T>(), hard_h<T>(), hard_g<T>()});
    REQUIRE(table.size() == 4);
    const T r_p = T(40e-6), r_q = T(120e-6);

    SECTION("default rules") {
        REQUIRE(table.pair(H, H, r_p, r_q).work_of_adhesion == T(0));  // hard materials carry w = 0.3, 4
        REQUIRE(table.pair(H, G, r_p, r_q).work_of_adhesion == T(0));
        REQUIRE(table.pair(G, H, r_p, r_q).work_of_adhesion == T(0));
        REQUIRE(table.pair(A, H, r_p, r_q).work_of_adhesion == T(0.5));
        REQUIRE(table.pair(H, A, r_p, r_q).work_of_adhesion == T(0.5));
        REQUIRE(table.pair(B, G, r_p, r_q).work_of_adhesion == T(2));
        REQUIRE(table.pair(G, B, r_p, r_q).work_of_adhesion == T(2));
        // sqrt(0.5 * 2) = 1: one correctly rounded sqrt of an exact product.
        REQUIRE(table.pair(A, B, r_p, r_q).work_of_adhesion == T(1));
        REQUIRE(table.pair(B, A, r_p, r_q).work_of_adhesion == T(1));
        // Same soft species: the geometric mean is the species' own w (sqrt(w^2) is exact for
        // these w; allow 1 ulp for a general one).
        REQUIRE(relative_difference(table.pair(A, A, r_p, r_q).work_of_adhesion, T(0.5)) <= eps);
        REQUIRE(relative_difference(table.pair(B, B, r_p, r_q).work_of_adhesion, T(2)) <= eps);
    }

    SECTION("the table agrees with make_pair_properties on E_pq, Sigma_pq and r_pq") {
        const std::vector<Material<T>> m{soft_a<T>(), soft_b<T>(), hard_h<T>(), hard_g<T>()};
        for (std::size_t p = 0; p < 4; ++p) {
            for (std::size_t q = 0; q < 4; ++q) {
                const auto from_table = table.checked_pair(p, q, r_p, r_q);
                const auto direct = powdem::make_pair_properties(m[p], r_p, m[q], r_q, from_table.work_of_adhesion);
                INFO("species " << p << ", " << q);
                REQUIRE(from_table.effective_modulus == direct.effective_modulus);
                REQUIRE(from_table.yield_stress == direct.yield_stress);
                REQUIRE(from_table.effective_radius == direct.effective_radius);
                REQUIRE(from_table.work_of_adhesion == direct.work_of_adhesion);
                REQUIRE(from_table.is_elastic() == (m[p].is_elastic() && m[q].is_elastic()));
            }
        }
    }

    SECTION("override of a soft pair applies to both orders") {
        table.set_work_of_adhesion(A, B, T(3));
        REQUIRE(table.pair(A, B, r_p, r_q).work_of_adhesion == T(3));
        REQUIRE(table.pair(B, A, r_p, r_q).work_of_adhesion == T(3));
        REQUIRE(table.pair(A, A, r_p, r_q).work_of_adhesion == T(0.5));  // others untouched
        table.set_work_of_adhesion(H, A, T(0.125));
        REQUIRE(table.pair(A, H, r_p, r_q).work_of_adhesion == T(0.125));
        table.set_work_of_adhesion(A, A, T(0));
        REQUIRE(table.pair(A, A, r_p, r_q).work_of_adhesion == T(0));
    }

    SECTION("friction and the tangential stiffness ratio: unset (NaN, the law's) until a pair sets them, both orders") {
        REQUIRE(std::isnan(table.pair(A, B, r_p, r_q).friction_coefficient));
        REQUIRE(std::isnan(table.pair(A, B, r_p, r_q).tangential_stiffness_ratio));
        table.set_friction(A, H, T(0.3));
        table.set_tangential_stiffness_ratio(H, A, T(0.7));
        REQUIRE(table.pair(A, H, r_p, r_q).friction_coefficient == T(0.3));
        REQUIRE(table.pair(H, A, r_p, r_q).friction_coefficient == T(0.3));
        REQUIRE(table.pair(A, H, r_p, r_q).tangential_stiffness_ratio == T(0.7));
        REQUIRE(std::isnan(table.pair(A, A, r_p, r_q).friction_coefficient));  // others untouched
        table.set_friction(H, H, T(0));  // a frictionless pair is allowed, hard or soft
        REQUIRE(table.pair(H, H, r_p, r_q).friction_coefficient == T(0));
        table.set_friction(A, H, std::numeric_limits<T>::quiet_NaN());  // NaN removes the override
        REQUIRE(std::isnan(table.pair(H, A, r_p, r_q).friction_coefficient));
        require_invalid_parameter([&] { table.set_friction(A, B, T(-0.5)); }, "friction_coefficient", "-0.5", "[0, +inf)");
        require_invalid_parameter([&] { table.set_tangential_stiffness_ratio(A, B, T(0)); }, "tangential_stiffness_ratio", "0",
                                  "(0, +inf)");
        require_invalid_parameter([&] { table.set_friction(A, 9, T(0.1)); }, "species", "9", "[0, 3]");
        REQUIRE(std::isnan(table.pair(A, B, r_p, r_q).friction_coefficient));  // a refused override leaves the table as it was
    }

    SECTION("a hard-hard override may only confirm w = 0") {
        REQUIRE_NOTHROW(table.set_work_of_adhesion(H, G, T(0)));
        require_invalid_parameter([&] { table.set_work_of_adhesion(H, G, T(1)); }, "work_of_adhesion", "1", "[0, 0]");
        require_invalid_parameter([&] { table.set_work_of_adhesion(H, H, T(0.5)); }, "work_of_adhesion", "0.5", "[0, 0]");
        // A rejected override leaves the table as it was.
        REQUIRE(table.pair(H, G, r_p, r_q).work_of_adhesion == T(0));
        REQUIRE(table.pair(H, H, r_p, r_q).work_of_adhesion == T(0));
    }
}

TEMPLATE_TEST_CASE("Every bad Material field is rejected with its name, value and range, on every construction path",
                   "[contact][pair_properties][errors]", float, double) {
    using T = TestType;
    for (const auto& [mutate, expected] : bad_material_cases<T>()) {
        Material<T> bad = soft_a<T>();
        mutate(bad);
        INFO("case " << expected.name << " = " << expected.value);
        require_invalid_parameter([&] { powdem::validate(bad); }, expected.name, expected.value, expected.range);
        require_invalid_parameter([&] { (void)powdem::make_pair_properties(bad, T(1e-4), soft_a<T>(), T(1e-4), T(0)); },
                                  expected.name, expected.value, expected.range);
        require_invalid_parameter([&] { (void)powdem::make_pair_properties(soft_a<T>(), T(1e-4), bad, T(1e-4), T(0)); },
                                  expected.name, expected.value, expected.range);
        require_invalid_parameter([&] { (void)powdem::make_pair_properties(bad, T(1e-4), T(1e-4)); }, expected.name,
                                  expected.value, expected.range);
        require_invalid_parameter([&] { SpeciesTable<T> t({soft_a<T>(), bad}); }, expected.name, expected.value,
                                  expected.range);
    }
    // The limits themselves: yield_stress = +inf is an elastic material, nu just inside both ends.
    Material<T> ok = soft_a<T>();
    ok.yield_stress = std::numeric_limits<T>::infinity();
    REQUIRE_NOTHROW(powdem::validate(ok));
    ok.poisson_ratio = std::nextafter(T(-1), T(0));
    REQUIRE_NOTHROW(powdem::validate(ok));
    ok.poisson_ratio = std::nextafter(T(0.5), T(0));
    REQUIRE_NOTHROW(powdem::validate(ok));
    ok.work_of_adhesion = T(0);
    REQUIRE_NOTHROW(powdem::validate(ok));
}

TEMPLATE_TEST_CASE("Bad radii, pair work of adhesion and species indices are rejected with name, value and range",
                   "[contact][pair_properties][species_table][errors]", float, double) {
    using T = TestType;
    constexpr T inf = std::numeric_limits<T>::infinity();
    const T nan = std::numeric_limits<T>::quiet_NaN();
    const auto m = soft_a<T>();
    const std::string positive = "(0, +inf)";

    SECTION("radius_p and radius_q <= 0, NaN, inf") {
        for (const auto& [value, text] : std::vector<std::pair<T, std::string>>{
                 {T(0), "0"}, {T(-0.25), "-0.25"}, {nan, "nan"}, {inf, "+inf"}, {-inf, "-inf"}}) {
            require_invalid_parameter([&] { (void)powdem::make_pair_properties(m, value, m, T(1e-4), T(0)); },
                                      "radius_p", text, positive);
            require_invalid_parameter([&] { (void)powdem::make_pair_properties(m, T(1e-4), m, value, T(0)); },
                                      "radius_q", text, positive);
            require_invalid_parameter([&] { (void)powdem::make_pair_properties(m, value, T(1e-4)); }, "radius_p",
                                      text, positive);
            require_invalid_parameter([&] { (void)powdem::make_pair_properties(m, T(1e-4), value); }, "radius_q",
                                      text, positive);
            SpeciesTable<T> table({m});
            require_invalid_parameter([&] { (void)table.checked_pair(0, 0, value, T(1e-4)); }, "radius_p", text,
                                      positive);
            require_invalid_parameter([&] { (void)table.checked_pair(0, 0, T(1e-4), value); }, "radius_q", text,
                                      positive);
        }
    }

    SECTION("pair work_of_adhesion < 0, NaN, inf") {
        SpeciesTable<T> table({m, soft_b<T>()});
        for (const auto& [value, text] : std::vector<std::pair<T, std::string>>{
                 {T(-0.25), "-0.25"}, {nan, "nan"}, {inf, "+inf"}, {-inf, "-inf"}}) {
            require_invalid_parameter([&] { (void)powdem::make_pair_properties(m, T(1e-4), m, T(1e-4), value); },
                                      "work_of_adhesion", text, "[0, +inf)");
            require_invalid_parameter([&] { table.set_work_of_adhesion(0, 1, value); }, "work_of_adhesion", text,
                                      "[0, +inf)");
        }
    }

    SECTION("species index out of range") {
        SpeciesTable<T> table({m, soft_b<T>(), hard_h<T>()});
        require_invalid_parameter([&] { (void)table.checked_pair(3, 0, T(1e-4), T(1e-4)); }, "species", "3", "[0, 2]");
        require_invalid_parameter([&] { (void)table.checked_pair(0, 7, T(1e-4), T(1e-4)); }, "species", "7", "[0, 2]");
        require_invalid_parameter([&] { table.set_work_of_adhesion(3, 0, T(1)); }, "species", "3", "[0, 2]");
        require_invalid_parameter([&] { table.set_work_of_adhesion(1, 42, T(1)); }, "species", "42", "[0, 2]");
        require_invalid_parameter([&] { (void)table.material(3); }, "species", "3", "[0, 2]");
        REQUIRE_NOTHROW(table.checked_pair(2, 2, T(1e-4), T(1e-4)));
    }

    SECTION("an empty species table") {
        REQUIRE_THROWS_AS(SpeciesTable<T>(std::vector<Material<T>>{}), powdem::invalid_parameter);
        REQUIRE_THROWS_WITH(SpeciesTable<T>(std::vector<Material<T>>{}), Contains("number of materials = 0") &&
                                                                             Contains("[1, +inf)"));
    }
}

TEMPLATE_TEST_CASE("Bad similarity constant and ElasticUnloading arguments are rejected with name, value and range",
                   "[contact][plastic_similarity][mesarovic_johnson][errors]", float, double) {
    using T = TestType;
    constexpr T inf = std::numeric_limits<T>::infinity();
    const T nan = std::numeric_limits<T>::quiet_NaN();
    const std::string positive = "(0, +inf)";
    const std::vector<std::pair<T, std::string>> non_positive{
        {T(0), "0"}, {T(-1.5), "-1.5"}, {nan, "nan"}, {inf, "+inf"}, {-inf, "-inf"}};

    SECTION("similarity_constant <= 0, NaN, inf") {
        for (const auto& [value, text] : non_positive) {
            require_invalid_parameter([&] { powdem::PlasticSimilarity<T> law(value); }, "similarity_constant", text,
                                      positive);
        }
        REQUIRE(powdem::PlasticSimilarity<T>().similarity_constant() == T(1.43));
    }

    SECTION("ElasticUnloading: contact_pressure, plastic_contact_radius, effective_modulus, work_of_adhesion") {
        const T p0 = T(1.2e9), a0 = T(70e-6), e = T(68e9), w = T(0.5);
        for (const auto& [value, text] : non_positive) {
            require_invalid_parameter([&] { powdem::ElasticUnloading<T> u(value, a0, e, w); }, "contact_pressure",
                                      text, positive);
            require_invalid_parameter([&] { powdem::ElasticUnloading<T> u(p0, value, e, w); },
                                      "plastic_contact_radius", text, positive);
            require_invalid_parameter([&] { powdem::ElasticUnloading<T> u(p0, a0, value, w); }, "effective_modulus",
                                      text, positive);
        }
        for (const auto& [value, text] : std::vector<std::pair<T, std::string>>{
                 {T(-1.5), "-1.5"}, {nan, "nan"}, {inf, "+inf"}, {-inf, "-inf"}}) {
            require_invalid_parameter([&] { powdem::ElasticUnloading<T> u(p0, a0, e, value); }, "work_of_adhesion",
                                      text, "[0, +inf)");
        }
        REQUIRE_NOTHROW(powdem::ElasticUnloading<T>(p0, a0, e, T(0)));
    }
}
