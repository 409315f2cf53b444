// detail::arc_cosine (contact/detail/arc_cosine.hpp), the crown's arc in the adhesive unloading law
// and its lane kernel: its error in ulps against long double acos over [-1, 1] (a dense grid, random
// points, the approach to +-1 and both sides of the reduction's seam at +-1/2), its exact values,
// NaN outside the domain, and the two-step form a lane loop runs giving the same bits as the call.
//
// Set POWDEM_TEST_REPORT=1 to print the largest error observed.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "powdem/contact/detail/arc_cosine.hpp"
#include "powdem/contact/lanes/lane_math.hpp"

namespace {

using ld = long double;

void report(const std::string& line) {
    if (std::getenv("POWDEM_TEST_REPORT")) WARN(line);
}

// |got - acos(s)| in units of the spacing of T at acos(s); the reference is long double's acos,
// whose own error (about 2^-64 relative) is 2^-11 of a double ulp.
template <class T>
ld ulp_error(T s) {
    const ld exact = std::acos(static_cast<ld>(s));
    const T rounded = static_cast<T>(exact);
    const ld spacing = static_cast<ld>(std::nextafter(rounded, std::numeric_limits<T>::infinity())) - static_cast<ld>(rounded);
    return std::fabs(static_cast<ld>(powdem::detail::arc_cosine(s)) - exact) / spacing;
}

template <class T>
std::vector<T> arguments() {
    std::vector<T> s;
    for (int i = 0; i <= 200000; ++i) s.push_back(static_cast<T>(-1.0 + 2.0 * i / 200000.0));
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    for (int i = 0; i < 200000; ++i) s.push_back(static_cast<T>(uniform(rng)));
    // The approach to +-1, where acos(s) ~ sqrt(2 (1 - s)) is small or pi - small.
    for (int k = 1; k < std::numeric_limits<T>::digits; ++k) {
        s.push_back(T(1) - std::ldexp(T(1), -k));
        s.push_back(-(T(1) - std::ldexp(T(1), -k)));
    }
    // Both sides of the seam at |s| = 1/2, a few ulps each way.
    for (const T seam : {T(0.5), T(-0.5)}) {
        T below = seam, above = seam;
        for (int k = 0; k < 16; ++k) {
            s.push_back(below);
            s.push_back(above);
            below = std::nextafter(below, T(-2));
            above = std::nextafter(above, T(2));
        }
    }
    // Tiny arguments, where acos is pi/2 to the last bit.
    for (const T tiny : {std::numeric_limits<T>::denorm_min(), std::numeric_limits<T>::min(), std::numeric_limits<T>::epsilon()}) {
        s.push_back(tiny);
        s.push_back(-tiny);
    }
    return s;
}

}  // namespace

TEMPLATE_TEST_CASE("arc_cosine is within 1.5 ulp of acos on [-1, 1]", "[arc_cosine]", float, double) {
    using T = TestType;
    ld worst = 0;
    T worst_at = 0;
    for (const T s : arguments<T>()) {
        const ld e = ulp_error(s);
        if (e > worst) {
            worst = e;
            worst_at = s;
        }
    }
    report("arc_cosine<" + std::string(sizeof(T) == 4 ? "float" : "double") + ">: largest error " +
           std::to_string(static_cast<double>(worst)) + " ulp at s = " + std::to_string(static_cast<double>(worst_at)));
    // The bound: the polynomial's own error is below 2^-60 (2^-30 for float) of asin (the fit's
    // script); the rest is rounding, half an ulp for the result and at most about one more carried
    // from the root, the polynomial's sum and, for s < 0, pi - acos(|s|). The script measures 1.10.
    CHECK(worst <= 1.5L);
}

TEMPLATE_TEST_CASE("arc_cosine's exact values and domain", "[arc_cosine]", float, double) {
    using T = TestType;
    using powdem::detail::arc_cosine;
    CHECK(arc_cosine(T(1)) == T(0));
    CHECK(arc_cosine(T(-1)) == std::numbers::pi_v<T>);
    CHECK(arc_cosine(T(0)) == std::numbers::pi_v<T> / T(2));
    CHECK(arc_cosine(-T(0)) == std::numbers::pi_v<T> / T(2));
    const T nan = std::numeric_limits<T>::quiet_NaN(), inf = std::numeric_limits<T>::infinity();
    for (const T outside : {nan, -nan, inf, -inf, std::nextafter(T(1), T(2)), std::nextafter(T(-1), T(-2)), T(3)}) {
        INFO("s = " << outside);
        CHECK(std::isnan(arc_cosine(outside)));
    }
}

TEMPLATE_TEST_CASE("arc_cosine in lanes gives the bits of the call", "[arc_cosine][lanes]", float, double) {
    using T = TestType;
    using namespace powdem;
    const std::vector<T> s = arguments<T>();
    LaneColumn<T> in{}, root{}, out{};
    for (std::size_t first = 0; first < s.size(); first += lane_width) {
        for (int k = 0; k < lane_width; ++k) in[k] = first + k < s.size() ? s[first + k] : T(0.25);
        for (int k = 0; k < lane_width; ++k) root[k] = detail::arc_cosine_reduced(in[k]);
        sqrt_lanes<T>(root);
        for (int k = 0; k < lane_width; ++k) out[k] = detail::arc_cosine_from_root(in[k], root[k]);
        for (int k = 0; k < lane_width; ++k) {
            if (out[k] != detail::arc_cosine(in[k])) FAIL("s = " << in[k] << ": lanes " << out[k] << ", call " << detail::arc_cosine(in[k]));
        }
    }
    SUCCEED("every lane matched");
}

TEST_CASE("arc_cosine of long double is std::acos", "[arc_cosine]") {
    static_assert(!powdem::detail::arc_cosine_is_polynomial<long double>);
    for (const ld s : {-1.0L, -0.3L, 0.0L, 0.7L, 1.0L}) CHECK(powdem::detail::arc_cosine(s) == std::acos(s));
}
