// ElasticPlasticAdhesive, the chained normal law of one soft contact (docs/theory.md sections 2-3),
// followed through a whole life on the paper's Fig. 3 pair (E = 120 GPa, nu = 0.34,
// Sigma = 400 MPa, R = 150 um both, w = 0.5 J/m^2, h0/R = 0.15) and compared with an independent
// long-double restatement of the model that shares no code with the library. Then its energy
// balance and its force continuity, through powdem::harness.
//
// Numbers of the Fig. 3 contact, for orientation: r_pq = 75 um, E_pq = 67.8 GPa, h_y = 1.07 um,
// a0 = 69.5 um, N0 = 18.2 N, 2 p0 a0 / E_pq = 2.46 um, c = 4.67e-4, x_snap = 0.106, pull-off
// load -9.2e-3 N, adhesion step at the onset of unloading 0.535 N.
//
// Set POWDEM_TEST_REPORT=1 to print the largest error each test observed.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "powdem/contact/adhesion_regime.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/law_test_harness.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/contact/mesarovic_johnson.hpp"
#include "powdem/contact/normal_response.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/contact/plastic_similarity.hpp"

namespace {

using powdem::AdhesionModel;
using powdem::AdhesionRegime;
using powdem::ElasticPlasticAdhesive;
using powdem::ElasticPlasticHistory;
using powdem::NormalResponse;
using powdem::NormalState;
using powdem::PairProperties;
namespace harness = powdem::harness;

using LD = long double;
constexpr LD pi = std::numbers::pi_v<LD>;

template <class T>
constexpr LD eps = std::numeric_limits<T>::epsilon();

template <class T>
const char* type_name() {
    return sizeof(T) == sizeof(float) ? "float" : "double";
}

// Prints the largest error a test observed when POWDEM_TEST_REPORT is set (for the validation table).
template <class T>
void report(const char* what, LD value) {
    if (std::getenv("POWDEM_TEST_REPORT")) std::printf("[report] %-72s %-6s %.3Le\n", what, type_name<T>(), value);
}

std::string state_name(NormalState s) { return std::string(powdem::to_string(s)); }

template <class T>
std::string w_label(T w) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%g", double(w));
    return buffer;
}

// docs/theory.md sections 1-3 restated in long double from the material constants: two identical
// spheres of radius R (Eq. 1: r = R/2; Eq. 2: E_pq = E / (2 (1 - nu^2)); Eq. 3), Hertz, Eq. 4-5,
// h_y, Eq. 6, Eq. 10 and its inverse, Eq. 11, and the displacement-consistent recovery of
// section 3 (i).
struct Reference {
    LD r{};      // r_pq
    LD e{};      // E_pq
    LD sigma{};  // Sigma_pq
    LD w{};      // work of adhesion
    LD c2 = 1.43L;

    static Reference identical_spheres(LD radius, LD youngs, LD nu, LD yield, LD w) {
        return {radius / 2, youngs / (2 * (1 - nu * nu)), yield, w};
    }
    static Reference fig3(LD radius = 150e-6L, LD w = 0.5L) {
        return identical_spheres(radius, 120e9L, 0.34L, 400e6L, w);
    }

    LD p0() const { return 3 * sigma; }
    LD hertz(LD h) const { return h > 0 ? 4.0L / 3.0L * e * std::sqrt(r) * h * std::sqrt(h) : 0; }
    LD hertz_stiffness(LD h) const { return h > 0 ? 2 * e * std::sqrt(r * h) : 0; }
    LD plastic(LD h) const { return 6 * pi * c2 * sigma * r * h; }  // Eq. 4-5
    LD yield_overlap() const {
        const LD s = 9 * pi * c2 * sigma / (2 * e);
        return r * s * s;
    }
    LD a0(LD h0) const { return std::sqrt(2 * c2 * r * h0); }  // Eq. 5
    LD n0(LD h0) const { return pi * p0() * a0(h0) * a0(h0); }
    LD full_recovery(LD h0) const { return 2 * p0() * a0(h0) / e; }  // h_u(0), Eq. 10
    LD residual(LD h0) const { return h0 - full_recovery(h0); }
    LD c(LD h0) const { return pi * w * e / ((2 * pi - 4) * p0() * p0() * a0(h0)); }  // Eq. 6
    LD recovered(LD h0, LD x) const { return full_recovery(h0) * std::sqrt(1 - x * x); }  // Eq. 10
    LD x_of(LD h0, LD h) const {  // Eq. 10 inverted, with h_u = h0 - h (Eq. 9)
        const LD s = (h0 - h) / full_recovery(h0);
        if (s <= 0) return 1;
        return s >= 1 ? 0 : std::sqrt(1 - s * s);
    }
    LD load_no_adhesion(LD h0, LD x) const {  // first term of Eq. 11
        const LD a = a0(h0);
        return 2 * p0() * a * a * (std::asin(x) - x * std::sqrt(1 - x * x));
    }
    // The same at an overlap h, from s = h_u / h_u(0) = sqrt(1 - x^2) directly (asin x = acos s):
    // near x = 1 the x-based form rounds s^2 away even in long double.
    LD load_no_adhesion_at(LD h0, LD h) const {
        const LD a = a0(h0);
        const LD s = std::clamp((h0 - h) / full_recovery(h0), LD(0), LD(1));
        const LD x = std::sqrt((1 - s) * (1 + s));
        return 2 * p0() * a * a * (std::acos(s) - x * s);
    }
    LD adhesion_step(LD h0) const {  // 2 sqrt(2 pi w E_pq) a0^(3/2)
        return 2 * std::sqrt(2 * pi * w * e) * std::pow(a0(h0), 1.5L);
    }
    LD load(LD h0, LD x) const { return load_no_adhesion(h0, x) - adhesion_step(h0) * std::pow(x, 1.5L); }  // Eq. 11
    // d^2 N_u / dx^2, for the size of a sampling error next to the load extremum.
    LD load_second_derivative(LD h0, LD x) const {
        const LD a = a0(h0);
        return 2 * p0() * a * a * (4 * x - 2 * x * x * x) / std::pow(1 - x * x, 1.5L) -
               0.75L * adhesion_step(h0) / std::sqrt(x);
    }
    // Section 3 (i): h_u(x) + sqrt(2 pi w a / E_pq), and the punch band where a stays a0.
    LD punch(LD h0) const { return std::sqrt(2 * pi * w * a0(h0) / e); }
    LD consistent_recovered(LD h0, LD x) const { return recovered(h0, x) + punch(h0) * std::sqrt(x); }
};

// Root in (0, 1) of x^3 / (1 - x^2) = k by bisection (independent of the library's toms748).
LD cube_ratio_root(LD k) {
    LD lo = 0, hi = 1;
    for (int i = 0; i < 200; ++i) {
        const LD m = (lo + hi) / 2;
        (m * m * m > k * (1 - m * m) ? hi : lo) = m;
    }
    return (lo + hi) / 2;
}
LD snap_x(LD c) { return cube_ratio_root(9.0L / 4.0L * (pi - 2) * c); }  // Eq. 13, exact root
LD failure_x(LD c) { return cube_ratio_root((pi - 2) * c / 4); }         // section 3 (i)

// Composite Simpson rule on [a, b] with n (even) intervals.
template <class F>
LD simpson(F f, LD a, LD b, int n) {
    const LD d = (b - a) / n;
    LD sum = f(a) + f(b);
    for (int i = 1; i < n; ++i) sum += (i % 2 ? 4 : 2) * f(a + i * d);
    return sum * d / 3;
}

// The Fig. 3 pair (w may be changed to reach other c) and its reference.
template <class T>
struct Fig3 {
    T radius = T(150e-6);
    PairProperties<T> pair;
    T h0;
    Reference ref;
    explicit Fig3(T w = T(0.5), T particle_radius = T(150e-6)) : radius(particle_radius) {
        auto material = powdem::fig3_material<T>();
        material.work_of_adhesion = w;
        pair = powdem::make_pair_properties(material, radius, radius);
        h0 = T(0.15) * radius;
        ref = Reference::fig3(LD(radius), LD(w));
    }
    // The force resolution of any law on this pair: rounding of N0-sized terms, and of the overlap
    // itself (an ulp of h0 moves N by the elastic stiffness 2 E a0 times it).
    LD resolution() const {
        return 32 * eps<T> * (ref.n0(LD(h0)) + 2 * ref.e * ref.a0(LD(h0)) * LD(h0));
    }
    // What the law loses near x = 1: it evaluates sqrt(1 - x^2) from the rounded x = a/a0, which
    // costs ~eps/s there (s = h_u / h_u(0)), at most ~sqrt(2 eps) (the test "the force just below h0 is as accurate as the overlap allows" checks the fix).
    // The law evaluates Eq. 11 from s = h_u / h_u(0) (exact near x = 1), so what is left near the
    // onset is the rounding of a few operations on N0 and the reference's own x-based form, which
    // loses ~eps_LD / s in long double: both far below the pair's force resolution.
    LD near_onset_loss(LD s) const {
        const LD a = ref.a0(LD(h0));
        constexpr LD eps_ld = std::numeric_limits<LD>::epsilon();
        return 2 * ref.p0() * a * a * (4 * eps<T> + 4 * eps_ld / std::max(s, std::sqrt(eps_ld)));
    }
};

template <class T, AdhesionModel M = AdhesionModel::paper>
using Law = ElasticPlasticAdhesive<T, M>;

template <class T>
struct Record {
    T h;
    NormalResponse<T> response;
    ElasticPlasticHistory<T> history;  // after this point
};

template <class L, class T>
std::vector<Record<T>> run(const L& law, const PairProperties<T>& pair, const std::vector<T>& path,
                           ElasticPlasticHistory<T>& history) {
    std::vector<Record<T>> out;
    out.reserve(path.size());
    for (const T h : path) {
        const auto r = law.evaluate(h, pair, history);
        out.push_back({h, r, history});
    }
    return out;
}

template <class T>
std::vector<T> path_through(std::initializer_list<T> waypoints, int points_per_segment) {
    const std::vector<T> w(waypoints);
    return harness::piecewise_linear_path<T>(w, points_per_segment);
}

// A contact loaded plastically to h0 (one evaluation is enough: h0 is the maximum).
template <class L, class T>
ElasticPlasticHistory<T> loaded_to(const L& law, const PairProperties<T>& pair, T h0) {
    ElasticPlasticHistory<T> history;
    const auto r = law.evaluate(h0, pair, history);
    REQUIRE(r.state == NormalState::plastic);
    return history;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Loading (docs/theory.md section 2)

TEMPLATE_TEST_CASE("ElasticPlasticAdhesive: elastic loading is Hertz below h_y", "[contact][elastic_plastic_adhesive]",
                   float, double) {
    using T = TestType;
    const Fig3<T> fig;
    const Law<T> law;
    const LD hy = fig.ref.yield_overlap();
    ElasticPlasticHistory<T> history;
    LD worst = 0;
    for (int i = 1; i <= 400; ++i) {
        const T h = T(hy * i / 401);  // below h_y by hy/401, far more than the rounding of h_y
        const auto r = law.evaluate(h, fig.pair, history);
        const LD expected = fig.ref.hertz(LD(h));
        const LD err = std::abs(LD(r.force) - expected) / expected;
        worst = std::max(worst, err);
        INFO("h = " << h << ", h/h_y = " << LD(h) / hy << ", N = " << r.force << ", Hertz " << double(expected));
        REQUIRE(r.state == NormalState::elastic);
        REQUIRE(history.max_indentation == T(0));
        // Eq. 1-2 and the Hertz formula take about a dozen roundings.
        REQUIRE(err <= 16 * eps<T>);
        REQUIRE(std::abs(LD(r.contact_radius) - std::sqrt(fig.ref.r * LD(h))) <= 8 * eps<T> * std::sqrt(fig.ref.r * LD(h)));
    }
    report<T>("EPA elastic loading vs Hertz (rel)", worst);
}

TEMPLATE_TEST_CASE("ElasticPlasticAdhesive: the switch to plastic at h_y keeps the force continuous",
                   "[contact][elastic_plastic_adhesive]", float, double) {
    using T = TestType;
    const Fig3<T> fig;
    const Law<T> law;
    const LD hy = fig.ref.yield_overlap();
    // h_y is where the two loading curves cross (independent check of the reference itself).
    REQUIRE(std::abs(fig.ref.hertz(hy) - fig.ref.plastic(hy)) <= 1e-15L * fig.ref.plastic(hy));

    const T law_hy = powdem::PlasticSimilarity<T>{}.yield_indentation(fig.pair);
    INFO("law h_y = " << law_hy << ", reference " << double(hy));
    REQUIRE(std::abs(LD(law_hy) - hy) <= 16 * eps<T> * hy);  // a dozen roundings in h_y

    // Across the switch by one ulp: elastic just at h_y, plastic just above, same force.
    ElasticPlasticHistory<T> history;
    const auto below = law.evaluate(law_hy, fig.pair, history);
    REQUIRE(below.state == NormalState::elastic);
    const T just_above = std::nextafter(law_hy, std::numeric_limits<T>::infinity());
    const auto above = law.evaluate(just_above, fig.pair, history);
    REQUIRE(above.state == NormalState::plastic);
    REQUIRE(history.max_indentation == just_above);
    const LD jump = std::abs(LD(above.force) - LD(below.force)) / LD(below.force);
    INFO("N(h_y) = " << below.force << ", N(h_y + ulp) = " << above.force);
    // The curves cross at h_y; one ulp of h moves N by ~1.5 eps, and each side rounds a few times.
    REQUIRE(jump <= 32 * eps<T>);
    report<T>("EPA force jump across h_y (rel)", jump);

    // Along a path through h_y the harness finds no jump beyond the law's own stiffness bound.
    const auto path = path_through<T>({T(0.5 * hy), T(1.5 * hy)}, 2000);
    const auto samples = harness::drive(law, fig.pair, path);
    const auto jumps = harness::force_discontinuities<T>(samples, T(64 * eps<T>), T(fig.resolution()));
    INFO("first jump at h = " << (jumps.empty() ? T(0) : jumps.front().overlap));
    REQUIRE(jumps.empty());
}

TEMPLATE_TEST_CASE("ElasticPlasticAdhesive: plastic loading is 6 pi c2 Sigma r h and h0 tracks the maximum",
                   "[contact][elastic_plastic_adhesive]", float, double) {
    using T = TestType;
    const Fig3<T> fig;
    const Law<T> law;
    const LD hy = fig.ref.yield_overlap();
    const T r = fig.radius;
    // Load to 0.10 R, back off to 0.09 R (h0 must stay), reload to 0.15 R (h0 must follow).
    const auto path = path_through<T>({T(1.01 * hy), T(0.10) * r, T(0.09) * r, T(0.10) * r, T(0.15) * r}, 500);
    ElasticPlasticHistory<T> history;
    const auto records = run(law, fig.pair, path, history);
    LD worst = 0;
    T max_so_far = 0;
    for (const auto& rec : records) {
        INFO("h/R = " << rec.h / r << ", state " << state_name(rec.response.state) << ", h0 = " << rec.history.max_indentation);
        if (rec.h >= max_so_far) {
            max_so_far = rec.h;
            REQUIRE(rec.response.state == NormalState::plastic);
            const LD expected = fig.ref.plastic(LD(rec.h));
            const LD err = std::abs(LD(rec.response.force) - expected) / expected;
            worst = std::max(worst, err);
            REQUIRE(err <= 16 * eps<T>);  // a product of six factors and the rounding of Eq. 1-3
            REQUIRE(std::abs(LD(rec.response.contact_radius) - fig.ref.a0(LD(rec.h))) <= 8 * eps<T> * fig.ref.a0(LD(rec.h)));
        } else {
            REQUIRE(rec.response.state == NormalState::unloading);
        }
        REQUIRE(rec.history.max_indentation == max_so_far);  // h0 is the largest overlap, exactly
    }
    REQUIRE(history.max_indentation == T(0.15) * r);
    report<T>("EPA plastic loading vs 6 pi c2 Sigma r h (rel)", worst);
}

// ---------------------------------------------------------------------------------------------
// Unloading (docs/theory.md section 3)

TEMPLATE_TEST_CASE("ElasticPlasticAdhesive: at the onset of unloading the force drops by the adhesion term",
                   "[contact][elastic_plastic_adhesive]", float, double) {
    using T = TestType;
    const Fig3<T> fig;
    const T h0 = fig.h0;
    const LD step = fig.ref.adhesion_step(LD(h0));  // 2 sqrt(2 pi w E_pq) a0^(3/2)
    const LD n0 = fig.ref.n0(LD(h0));
    const LD k = 2 * fig.ref.e * fig.ref.a0(LD(h0));  // elastic unloading stiffness at x = 1
    const LD H = fig.ref.full_recovery(LD(h0));
    const Law<T, AdhesionModel::paper> paper;
    const Law<T, AdhesionModel::none> none;
    const Law<T, AdhesionModel::displacement_consistent> consistent;

    LD worst_paper = 0, worst_consistent = 0;
    // Backing off by delta: small enough to be near x = 1, large enough to stay above rounding.
    for (const LD fraction : {1e-2L, 1e-3L, 1e-4L}) {
        const T h = T(LD(h0) - fraction * H);
        const LD delta = LD(h0) - LD(h);  // the step the law sees (h0 - h is exact here)
        auto hp = loaded_to(paper, fig.pair, h0);
        auto hn = loaded_to(none, fig.pair, h0);
        auto hc = loaded_to(consistent, fig.pair, h0);
        const auto np = paper.evaluate(h, fig.pair, hp);
        const auto nn = none.evaluate(h, fig.pair, hn);
        const auto nc = consistent.evaluate(h, fig.pair, hc);
        INFO("delta / h_u(0) = " << double(fraction) << ": N paper " << np.force << ", none " << nn.force
                                 << ", consistent " << nc.force << ", N0 " << double(n0) << ", adhesion step "
                                 << double(step));
        REQUIRE(np.state == NormalState::unloading);
        REQUIRE(nc.state == NormalState::unloading);
        // Without adhesion the onset is continuous: the drop is at most the elastic stiffness times delta.
        const LD drop_none = n0 - LD(nn.force);
        REQUIRE(drop_none >= -fig.resolution());
        REQUIRE(drop_none <= k * delta + fig.resolution() + fig.near_onset_loss(fraction));
        // The paper's law drops by the adhesion step at once, give or take the same elastic change.
        const LD drop_paper = n0 - LD(np.force);
        REQUIRE(std::abs(drop_paper - step) <= k * delta + fig.resolution() + fig.near_onset_loss(fraction));
        // It adds the tensile term -2 sqrt(2 pi w E) a^(3/2) at the same a = x a0:
        // the difference of the two laws is that term, which tends to the full step as x -> 1.
        const LD x = fig.ref.x_of(LD(h0), LD(h));
        const LD adhesion = LD(nn.force) - LD(np.force);
        const LD err_p = std::abs(adhesion - step * std::pow(x, 1.5L)) / step;
        worst_paper = std::max(worst_paper, err_p);
        // Both laws evaluate the shared first term identically; what differs is the rounding of the
        // adhesion term (x^(3/2) with x rounded to eps) and of the sum (eps N0).
        REQUIRE(err_p <= 16 * eps<T> + fig.resolution() / step);
        // and x^(3/2) = (1 - s^2)^(3/4) lies within s^2 of 1 (s = delta / h_u(0)).
        REQUIRE(std::abs(adhesion - step) <= fraction * fraction * step + 16 * eps<T> * step + fig.resolution());
        // The displacement-consistent variant: the punch gives way first at a = a0, stiffness 2 E a0,
        // so the drop is k delta, continuous.
        REQUIRE(delta < fig.ref.punch(LD(h0)));  // inside the punch band
        const LD drop_c = n0 - LD(nc.force);
        const LD err_c = std::abs(drop_c - k * delta) / (k * delta);
        worst_consistent = std::max(worst_consistent, err_c);
        REQUIRE(std::abs(drop_c - k * delta) <= fig.resolution());
        REQUIRE(nc.contact_radius == consistent.plastic_contact_radius(fig.pair, hc));  // a stays a0 in the band
    }
    report<T>("EPA onset drop paper - none vs 2 sqrt(2 pi w E) a^1.5 (rel)", worst_paper);
    report<T>("EPA onset drop consistent vs 2 E a0 delta (rel)", worst_consistent);
}

TEMPLATE_TEST_CASE("ElasticPlasticAdhesive: unloading follows Eq. 11 at x from the inverse of Eq. 10",
                   "[contact][elastic_plastic_adhesive]", float, double) {
    using T = TestType;
    const Fig3<T> fig;
    const T h0 = fig.h0;
    const Law<T> law;
    const LD H = fig.ref.full_recovery(LD(h0));
    const LD xs = snap_x(fig.ref.c(LD(h0)));
    auto history = loaded_to(law, fig.pair, h0);

    // The unloading of this h0 computed on its own, from p0, a0 (Eq. 5 at h0), E_pq and w.
    const powdem::ElasticUnloading<T> unloading(fig.pair.contact_pressure(),
                                                powdem::PlasticSimilarity<T>{}.plastic_contact_radius(h0, fig.pair),
                                                fig.pair.effective_modulus, fig.pair.work_of_adhesion);
    // From just below h0 to just above the snap (x = 1.02 x_snap).
    const T h_end = T(LD(h0) - fig.ref.recovered(LD(h0), 1.02L * xs));
    const auto path = path_through<T>({h0, h_end}, 4000);
    LD worst_ref = 0, worst_mj = 0, worst_eq10 = 0;
    for (std::size_t i = 1; i < path.size(); ++i) {
        const T h = path[i];
        const auto r = law.evaluate(h, fig.pair, history);
        const LD x = fig.ref.x_of(LD(h0), LD(h));
        const LD s = (LD(h0) - LD(h)) / H;
        const LD expected = fig.ref.load(LD(h0), x);
        const auto at = unloading.load_at_recovery(h0 - h);
        const T from_mj = at.load_without_adhesion + unloading.adhesion_load(at.radius_ratio);
        INFO("h_u / h_u(0) = " << double(s) << ", x = " << double(x) << ", N = " << r.force << ", reference "
                               << double(expected) << ", ElasticUnloading " << from_mj);
        REQUIRE(r.state == NormalState::unloading);
        REQUIRE(history.max_indentation == h0);
        // The law is ElasticUnloading at its own h0: same arithmetic, so equal to a few roundings.
        const LD err_mj = std::abs(LD(r.force) - LD(from_mj));
        worst_mj = std::max(worst_mj, err_mj / fig.ref.n0(LD(h0)));
        REQUIRE(err_mj <= 4 * eps<T> * fig.ref.n0(LD(h0)));
        // Against the long-double model: the force resolution of the pair, plus the loss near x = 1.
        const LD err = std::abs(LD(r.force) - expected);
        worst_ref = std::max(worst_ref, err / fig.ref.n0(LD(h0)));
        REQUIRE(err <= fig.resolution() + fig.near_onset_loss(s));
        // The contact radius put back into Eq. 10 gives the recovered indentation h0 - h.
        const LD xa = LD(r.contact_radius) / fig.ref.a0(LD(h0));
        const LD back = fig.ref.recovered(LD(h0), std::min(xa, 1.0L));
        worst_eq10 = std::max(worst_eq10, std::abs(back - (LD(h0) - LD(h))) / H);
        // x rounds to eps relative; Eq. 10 amplifies that by x^2/sqrt(1-x^2) <= 1/s near x = 1.
        REQUIRE(std::abs(back - (LD(h0) - LD(h))) <= 16 * eps<T> * H / std::max(s, std::sqrt(eps<T>)) + 16 * eps<T> * LD(h0));
    }
    // c of this branch (Eq. 6), kept in the history.
    REQUIRE(std::abs(LD(history.adhesion_parameter) - fig.ref.c(LD(h0))) <= 16 * eps<T> * fig.ref.c(LD(h0)));
    report<T>("EPA unloading vs long-double Eq. 11 (|dN|/N0)", worst_ref);
    report<T>("EPA unloading vs ElasticUnloading at h0 (|dN|/N0)", worst_mj);
    report<T>("EPA unloading a/a0 back through Eq. 10 (|dh|/h_u(0))", worst_eq10);
}

TEMPLATE_TEST_CASE("ElasticPlasticAdhesive: partial unload-reload retraces the same elastic curve",
                   "[contact][elastic_plastic_adhesive]", float, double) {
    using T = TestType;
    const Fig3<T> fig;
    const T h0 = fig.h0;
    const LD H = fig.ref.full_recovery(LD(h0));
    const T h_mid = T(LD(h0) - 0.6L * H);  // x = 0.8, well above the snap
    const auto down = path_through<T>({h0, h_mid}, 3000);
    const LD n0 = fig.ref.n0(LD(h0));

    auto check = [&](const auto& law, const char* name) {
        auto history = loaded_to(law, fig.pair, h0);
        // retrace_mismatch goes down to h_mid and back up, from the loaded state.
        const T mismatch = harness::retrace_mismatch(law, fig.pair, down, history);
        INFO(name << ": largest |N_down - N_up| = " << mismatch << " N (N0 = " << double(n0) << ")");
        // The elastic branch is a function of h for a fixed h0: nothing but rounding may differ.
        REQUIRE(LD(mismatch) <= 4 * eps<T> * n0);
        report<T>((std::string("EPA unload-reload retrace, ") + name + " (|dN|/N0)").c_str(), LD(mismatch) / n0);

        // Several cycles inside the branch, then on past h0: the same curve each time, h0 unchanged
        // until the reload passes it, then plastic again.
        const auto cycles = path_through<T>({h0, h_mid, T(LD(h0) - 0.3L * H), h_mid, T(LD(h0) - 0.1L * H)}, 500);
        const auto records = run(law, fig.pair, cycles, history);
        for (const auto& rec : records) {
            if (rec.h == h0) continue;
            auto fresh = loaded_to(law, fig.pair, h0);
            const auto once = law.evaluate(rec.h, fig.pair, fresh);
            INFO(name << ": h0 - h = " << (h0 - rec.h));
            REQUIRE(rec.response.state == NormalState::unloading);
            REQUIRE(rec.history.max_indentation == h0);
            REQUIRE(rec.response.force == once.force);  // no memory of the cycles: bitwise the same
        }
        const auto past = law.evaluate(T(1.01) * h0, fig.pair, history);
        REQUIRE(past.state == NormalState::plastic);
        REQUIRE(history.max_indentation == T(1.01) * h0);
    };
    check(Law<T, AdhesionModel::paper>{}, "paper");
    check(Law<T, AdhesionModel::displacement_consistent>{}, "displacement_consistent");
    check(Law<T, AdhesionModel::none>{}, "none");
}

TEMPLATE_TEST_CASE("ElasticPlasticAdhesive: the snap happens at x_snap (Eq. 13) at the pull-off load",
                   "[contact][elastic_plastic_adhesive]", float, double) {
    using T = TestType;
    for (const T w : {T(0.5), T(50)}) {  // the Fig. 3 contact (c = 4.7e-4) and w = 50 J/m^2 (c = 0.047)
        const Fig3<T> fig(w);
        const T h0 = fig.h0;
        const Law<T> law;
        const LD c = fig.ref.c(LD(h0));
        const LD xs = snap_x(c);
        const LD rec_s = fig.ref.recovered(LD(h0), xs);
        const LD n_snap = fig.ref.load(LD(h0), xs);  // pull-off load N_u(x_snap)
        auto history = loaded_to(law, fig.pair, h0);
        const auto path = path_through<T>({T(LD(h0) - 0.99L * rec_s), T(LD(h0) - 1.01L * rec_s)}, 1000);
        const auto records = run(law, fig.pair, path, history);

        std::size_t last = 0;
        while (last + 1 < records.size() && records[last + 1].response.state == NormalState::unloading) ++last;
        INFO("w = " << w << ", c = " << double(c) << ", x_snap = " << double(xs) << ", last attached sample " << last);
        REQUIRE(records[0].response.state == NormalState::unloading);
        REQUIRE(last + 1 < records.size());
        for (std::size_t i = last + 1; i < records.size(); ++i) {
            REQUIRE(records[i].response.state == NormalState::detached);
            REQUIRE(records[i].response.force == T(0));
        }
        const LD x_last = fig.ref.x_of(LD(h0), LD(records[last].h));
        const LD x_next = fig.ref.x_of(LD(h0), LD(records[last + 1].h));
        INFO("x of the last attached sample " << double(x_last) << ", of the first detached " << double(x_next));
        // Near the snap 1 - s ~ x^2/2, so a rounding eps of h_u or h_u(0) moves x by ~eps/x^2.
        const LD tol_x = 16 * eps<T> / (xs * xs);
        REQUIRE(x_last > xs * (1 - tol_x));
        REQUIRE(x_next <= xs * (1 + tol_x));
        // The load is stationary at the snap (dN/da = 0, Eq. 13): one step dx off costs N'' dx^2 / 2.
        const LD dx = x_last - xs;
        const LD curvature = std::max(std::abs(fig.ref.load_second_derivative(LD(h0), xs)),
                                      std::abs(fig.ref.load_second_derivative(LD(h0), x_last)));
        const LD err = std::abs(LD(records[last].response.force) - n_snap);
        INFO("N at the last attached sample " << records[last].response.force << ", pull-off load " << double(n_snap));
        REQUIRE(records[last].response.force < T(0));
        REQUIRE(err <= curvature * dx * dx / 2 * 1.01L + fig.resolution() + 64 * eps<T> / (xs * xs) * std::abs(n_snap));
        report<T>((std::string("EPA force at last attached vs pull-off, w=") + w_label(w) + " (rel)").c_str(),
                  err / std::abs(n_snap));
        report<T>((std::string("EPA x_last vs x_snap, w=") + w_label(w) + " (rel)").c_str(), (x_last - xs) / xs);
        // The branch's snap ratio, kept in the history, is the exact root of Eq. 13.
        REQUIRE(std::abs(LD(history.detach_radius_ratio) - xs) <= 16 * eps<T> * xs);
    }
}

TEMPLATE_TEST_CASE("ElasticPlasticAdhesive: after the snap there is no force until re-contact",
                   "[contact][elastic_plastic_adhesive]", float, double) {
    using T = TestType;
    const Fig3<T> fig;
    const T h0 = fig.h0;
    const Law<T> law;
    const LD xs = snap_x(fig.ref.c(LD(h0)));
    auto history = loaded_to(law, fig.pair, h0);
    const T h_detached = T(LD(h0) - 1.01L * fig.ref.recovered(LD(h0), xs));
    REQUIRE(law.evaluate(h_detached, fig.pair, history).state == NormalState::detached);

    // The paper's surfaces touch again where they snapped: h0 - h_u(x_snap), above the residual overlap.
    const T touch = history.touch_indentation;
    const LD expected_touch = LD(h0) - fig.ref.recovered(LD(h0), xs);
    INFO("touch overlap " << touch << ", expected " << double(expected_touch) << ", residual "
                          << double(fig.ref.residual(LD(h0))));
    REQUIRE(std::abs(LD(touch) - expected_touch) <= 16 * eps<T> * LD(h0));
    REQUIRE(LD(touch) > fig.ref.residual(LD(h0)));

    // Below the touch overlap, however close, out of reach or back: exactly no force.
    const T below = std::nextafter(touch, T(0));
    const auto path = path_through<T>({h_detached, T(-0.1) * fig.radius, below, T(0), below, T(0.5) * touch, below}, 700);
    for (const T h : path) {
        const auto r = law.evaluate(h, fig.pair, history);
        INFO("h = " << h << " (touch - h = " << (touch - h) << ")");
        REQUIRE(r.force == T(0));
        REQUIRE(r.contact_radius == T(0));
        REQUIRE(r.state == NormalState::detached);
        REQUIRE(history.max_indentation == h0);
    }
    REQUIRE(law.evaluate(touch, fig.pair, history).force == T(0));  // "touch" itself is still apart

    // Just past it the re-formed contact carries the no-adhesion load at x_snap (the paper's re-touch step).
    const auto r = law.evaluate(std::nextafter(touch, T(1)), fig.pair, history);
    REQUIRE(r.state == NormalState::reformed);
    const LD n_touch = fig.ref.load_no_adhesion(LD(h0), xs);
    const LD err = std::abs(LD(r.force) - n_touch) / n_touch;
    INFO("re-touch force " << r.force << ", expected " << double(n_touch));
    // x^3 near x_snap: three times the ~eps/x^2 relative error of x (see the snap test).
    REQUIRE(err <= 64 * eps<T> / (xs * xs));
    report<T>("EPA re-touch force vs 2 p0 a0^2 f(x_snap) (rel)", err);
}

TEMPLATE_TEST_CASE("ElasticPlasticAdhesive: re-contact follows the no-adhesion curve and turns plastic past h0",
                   "[contact][elastic_plastic_adhesive]", float, double) {
    using T = TestType;
    const Fig3<T> fig;
    const T h0 = fig.h0;
    const Law<T> law;
    const LD xs = snap_x(fig.ref.c(LD(h0)));
    auto history = loaded_to(law, fig.pair, h0);
    (void)law.evaluate(T(LD(h0) - 1.01L * fig.ref.recovered(LD(h0), xs)), fig.pair, history);
    REQUIRE(history.state == NormalState::detached);
    const T touch = history.touch_indentation;
    const auto detached = history;

    // Reload from re-touch to 1.2 h0: first term of Eq. 11 at the old h0, then plastic with h0 following.
    const T h1 = T(1.2) * h0;
    const auto path = path_through<T>({std::nextafter(touch, T(1)), h0, h1}, 2000);
    const auto records = run(law, fig.pair, path, history);
    LD worst_reformed = 0, worst_plastic = 0;
    for (const auto& rec : records) {
        INFO("h/h0 = " << rec.h / h0 << ", state " << state_name(rec.response.state) << ", N = " << rec.response.force);
        if (rec.h < h0) {
            REQUIRE(rec.response.state == NormalState::reformed);
            REQUIRE(rec.history.max_indentation == h0);
            const LD x = fig.ref.x_of(LD(h0), LD(rec.h));
            const LD s = (LD(h0) - LD(rec.h)) / fig.ref.full_recovery(LD(h0));
            const LD expected = fig.ref.load_no_adhesion(LD(h0), x);
            const LD err = std::abs(LD(rec.response.force) - expected);
            worst_reformed = std::max(worst_reformed, err / fig.ref.n0(LD(h0)));
            REQUIRE(rec.response.force > T(0));  // no adhesion on the re-formed contact
            // x^3 at small x carries 3 eps/x^2 of x's rounding; plus the pair's resolution and x ~ 1 loss.
            REQUIRE(err <= fig.resolution() + fig.near_onset_loss(s) + 64 * eps<T> / (xs * xs) * expected);
        } else {
            REQUIRE(rec.response.state == NormalState::plastic);
            REQUIRE(rec.history.max_indentation == rec.h);
            const LD expected = fig.ref.plastic(LD(rec.h));
            worst_plastic = std::max(worst_plastic, std::abs(LD(rec.response.force) - expected) / expected);
            REQUIRE(std::abs(LD(rec.response.force) - expected) <= 16 * eps<T> * expected);
        }
    }
    // Reaching h0 from the re-formed branch is continuous (N_u without adhesion at x = 1 is N0).
    const auto samples = harness::drive(law, fig.pair, path, detached);
    const auto jumps = harness::force_discontinuities<T>(samples, T(64 * eps<T>), T(fig.resolution() + fig.near_onset_loss(0)));
    INFO("first jump at h/h0 = " << (jumps.empty() ? T(0) : jumps.front().overlap / h0));
    REQUIRE(jumps.empty());
    REQUIRE(history.max_indentation == h1);
    report<T>("EPA re-formed branch vs first term of Eq. 11 (|dN|/N0)", worst_reformed);
    report<T>("EPA plastic reloading past h0 (rel)", worst_plastic);

    // Unloading from the new h0 starts a new branch: c and the snap of a0(h1), and the full adhesion step.
    const T h_back = T(LD(h1) * (1 - 1e-3L));
    const auto r = law.evaluate(h_back, fig.pair, history);
    REQUIRE(r.state == NormalState::unloading);
    const LD c1 = fig.ref.c(LD(h1));
    INFO("c at h1 = " << double(c1) << ", history " << history.adhesion_parameter);
    REQUIRE(std::abs(LD(history.adhesion_parameter) - c1) <= 16 * eps<T> * c1);
    REQUIRE(c1 < fig.ref.c(LD(h0)));  // c ~ 1/a0: a larger contact adheres relatively less
    const auto detachment = law.detachment(fig.pair, history);
    REQUIRE(std::abs(LD(detachment.radius_ratio) - snap_x(c1)) <= 16 * eps<T> * snap_x(c1));
    REQUIRE(std::abs(LD(detachment.touch_indentation) - (LD(h1) - fig.ref.recovered(LD(h1), snap_x(c1)))) <=
            16 * eps<T> * LD(h1));
    // Until the contact nears it, the history holds only the cheap upper bound of the snap ratio.
    REQUIRE_FALSE(history.detachment_exact);
    REQUIRE(history.detach_radius_ratio >= detachment.radius_ratio);
}

TEMPLATE_TEST_CASE("ElasticPlasticAdhesive: a contact never loaded past h_y unloads along Hertz without adhesion",
                   "[contact][elastic_plastic_adhesive]", float, double) {
    using T = TestType;
    const Fig3<T> fig;
    const Law<T> law;
    const LD hy = fig.ref.yield_overlap();
    const auto path = path_through<T>({T(0), T(0.9 * hy), T(-0.1 * hy), T(0.5 * hy), T(0)}, 400);
    ElasticPlasticHistory<T> history;
    const auto records = run(law, fig.pair, path, history);
    LD worst = 0;
    for (const auto& rec : records) {
        INFO("h/h_y = " << double(LD(rec.h) / hy) << ", state " << state_name(rec.response.state));
        REQUIRE(rec.response.state == (rec.h > T(0) ? NormalState::elastic : NormalState::separated));
        REQUIRE(rec.history.max_indentation == T(0));
        REQUIRE(rec.history.adhesion_parameter == T(0));
        REQUIRE(rec.response.force >= T(0));  // never tensile
        const LD expected = fig.ref.hertz(LD(rec.h));
        const LD err = std::abs(LD(rec.response.force) - expected);
        worst = std::max(worst, expected > 0 ? err / expected : err);
        REQUIRE(err <= 16 * eps<T> * expected);  // Hertz rounding, as for loading; 0 exactly when apart
    }
    // Reversible: the unloading leg retraces the loading leg exactly.
    const auto up = path_through<T>({T(0), T(0.9 * hy)}, 400);
    REQUIRE(harness::retrace_mismatch(law, fig.pair, up) == T(0));
    report<T>("EPA elastic-only unloading vs Hertz (rel)", worst);
}

TEMPLATE_TEST_CASE("ElasticPlasticAdhesive: hard-hard pairs are pure Hertz at any overlap",
                   "[contact][elastic_plastic_adhesive]", float, double) {
    using T = TestType;
    const T radius = T(150e-6);
    // The composites' hard particles: 10x the modulus, no yield. The w given is ignored (section 1).
    const powdem::Material<T> hard{T(1200e9), T(0.34), std::numeric_limits<T>::infinity(), T(7800), T(0.5)};
    const auto pair = powdem::make_pair_properties(hard, radius, radius);
    REQUIRE(pair.is_elastic());
    REQUIRE(pair.work_of_adhesion == T(0));
    const Reference ref = Reference::identical_spheres(LD(radius), 1200e9L, 0.34L, 1e30L, 0);
    const auto path = path_through<T>({T(0), T(0.15) * radius, T(-0.01) * radius, T(0.3) * radius, T(0)}, 500);

    LD worst = 0;
    auto check = [&](const auto& law, const char* name) {
        ElasticPlasticHistory<T> history;
        const auto records = run(law, pair, path, history);
        for (const auto& rec : records) {
            INFO(name << ": h/R = " << rec.h / radius << ", state " << state_name(rec.response.state));
            REQUIRE(rec.response.state == (rec.h > T(0) ? NormalState::elastic : NormalState::separated));
            REQUIRE(rec.history.max_indentation == T(0));
            const LD expected = ref.hertz(LD(rec.h));
            const LD err = std::abs(LD(rec.response.force) - expected);
            worst = std::max(worst, expected > 0 ? err / expected : err);
            REQUIRE(err <= 16 * eps<T> * expected);  // Hertz rounding
            const LD k = ref.hertz_stiffness(LD(rec.h));
            REQUIRE(std::abs(LD(law.stiffness(rec.h, pair, rec.history)) - k) <= 16 * eps<T> * k);
        }
    };
    check(Law<T, AdhesionModel::paper>{}, "paper");
    check(Law<T, AdhesionModel::displacement_consistent>{}, "displacement_consistent");
    check(Law<T, AdhesionModel::none>{}, "none");
    report<T>("EPA hard-hard pair vs Hertz (rel)", worst);
}

TEMPLATE_TEST_CASE("ElasticPlasticAdhesive: w = 0 and AdhesionModel::none agree and detach only at the residual overlap",
                   "[contact][elastic_plastic_adhesive]", float, double) {
    using T = TestType;
    const Fig3<T> adhesive;      // w = 0.5, which AdhesionModel::none must ignore
    const Fig3<T> dry(T(0));     // w = 0
    const T h0 = adhesive.h0;
    const auto path = path_through<T>({T(0), h0, T(0.5) * h0, T(1.1) * h0, T(0), T(0.95) * h0, T(-0.01) * h0}, 3000);

    ElasticPlasticHistory<T> hn, hp, hc;
    const auto none = run(Law<T, AdhesionModel::none>{}, adhesive.pair, path, hn);
    const auto paper = run(Law<T, AdhesionModel::paper>{}, dry.pair, path, hp);
    const auto consistent = run(Law<T, AdhesionModel::displacement_consistent>{}, dry.pair, path, hc);
    LD worst_consistent = 0;
    for (std::size_t i = 0; i < path.size(); ++i) {
        INFO("h/h0 = " << path[i] / h0 << ": none " << none[i].response.force << " (" << state_name(none[i].response.state)
                       << "), paper w=0 " << paper[i].response.force << " (" << state_name(paper[i].response.state)
                       << "), consistent w=0 " << consistent[i].response.force);
        // Same arithmetic (the adhesion term is -0 for w = 0): identical, not merely close.
        REQUIRE(paper[i].response.force == none[i].response.force);
        REQUIRE(paper[i].response.state == none[i].response.state);
        // The consistent variant reaches x by root finding instead of the closed-form inverse: equal
        // to the law's force resolution.
        REQUIRE(consistent[i].response.state == none[i].response.state);
        const LD diff = std::abs(LD(consistent[i].response.force) - LD(none[i].response.force));
        worst_consistent = std::max(worst_consistent, diff / adhesive.ref.n0(LD(h0)));
        REQUIRE(diff <= adhesive.resolution() + adhesive.near_onset_loss(0));
        REQUIRE(none[i].response.force >= T(0));  // nothing tensile without adhesion
        REQUIRE(none[i].history.adhesion_parameter == T(0));
    }
    // Detachment only once the whole elastic recovery is spent: at h0 - 2 p0 a0 / E, not before.
    // The path unloads twice to below the residual, from h0 and from 1.1 h0.
    int detachments = 0;
    for (std::size_t i = 1; i < path.size(); ++i) {
        if (none[i].response.state == NormalState::detached && none[i - 1].response.state == NormalState::unloading) {
            ++detachments;
            const LD h0_now = LD(none[i].history.max_indentation);
            const LD residual = adhesive.ref.residual(h0_now);
            INFO("detached between h = " << path[i - 1] << " and " << path[i] << ", residual overlap " << double(residual));
            // The residual overlap lies within the step, to its rounding (an ulp or so of h0).
            REQUIRE(LD(path[i]) <= residual + 16 * eps<T> * h0_now);
            REQUIRE(LD(path[i - 1]) > residual - 16 * eps<T> * h0_now);
            REQUIRE(none[i - 1].response.force >= T(0));
        }
    }
    REQUIRE(detachments == 2);
    REQUIRE(std::abs(LD(hn.touch_indentation) - adhesive.ref.residual(LD(T(1.1) * h0))) <= 16 * eps<T> * LD(h0));
    report<T>("EPA consistent(w=0) vs none (|dN|/N0)", worst_consistent);
}

TEMPLATE_TEST_CASE("ElasticPlasticAdhesive: the displacement-consistent variant fails where x^3/(1-x^2) = (pi-2)c/4",
                   "[contact][elastic_plastic_adhesive]", float, double) {
    using T = TestType;
    for (const T w : {T(0.5), T(50)}) {
        const Fig3<T> fig(w);
        const T h0 = fig.h0;
        const Law<T, AdhesionModel::displacement_consistent> law;
        const LD c = fig.ref.c(LD(h0));
        const LD xf = failure_x(c);
        const LD rho_f = fig.ref.consistent_recovered(LD(h0), xf);  // the largest recovery the contact sustains
        INFO("w = " << w << ", c = " << double(c) << ", x_fail = " << double(xf) << ", x_snap = " << double(snap_x(c)));
        REQUIRE(xf < snap_x(c));  // it holds on past the paper's snap ...
        REQUIRE(rho_f > fig.ref.recovered(LD(h0), snap_x(c)));  // ... to a larger recovered indentation

        auto history = loaded_to(law, fig.pair, h0);
        const auto path = path_through<T>({T(LD(h0) - 0.99L * rho_f), T(LD(h0) - 1.01L * rho_f)}, 1000);
        const auto records = run(law, fig.pair, path, history);
        std::size_t last = 0;
        while (last + 1 < records.size() && records[last + 1].response.state == NormalState::unloading) ++last;
        REQUIRE(records[0].response.state == NormalState::unloading);
        REQUIRE(last + 1 < records.size());
        const LD h_fail = LD(h0) - rho_f;
        INFO("failure overlap " << double(h_fail) << ", last attached h " << records[last].h << ", first detached h "
                                << records[last + 1].h);
        // dh/da = 0 at failure, so compare in h, where it is well conditioned: rho is a sum of two
        // terms each rounded to a few eps.
        const LD tol_h = 16 * eps<T> * (rho_f + LD(h0));
        REQUIRE(LD(records[last].h) > h_fail - tol_h);
        REQUIRE(LD(records[last + 1].h) <= h_fail + tol_h);
        for (std::size_t i = last + 1; i < records.size(); ++i) REQUIRE(records[i].response.force == T(0));
        // The reported contact radius solves the consistent recovery for the last attached overlap.
        const LD xa = LD(records[last].response.contact_radius) / fig.ref.a0(LD(h0));
        REQUIRE(xa >= xf * (1 - 64 * eps<T>));
        const LD rho_err = std::abs(fig.ref.consistent_recovered(LD(h0), xa) - (LD(h0) - LD(records[last].h)));
        REQUIRE(rho_err <= tol_h);
        REQUIRE(std::abs(LD(history.detach_radius_ratio) - xf) <= 16 * eps<T> * xf);
        report<T>((std::string("EPA consistent failure overlap in step, w=") + w_label(w) + " (|dh|/h_u)").c_str(),
                  rho_err / rho_f);

        // Failure opens a real gap: the surfaces meet again at the residual overlap, with zero force.
        const T touch = history.touch_indentation;
        const LD residual = fig.ref.residual(LD(h0));
        REQUIRE(std::abs(LD(touch) - residual) <= 16 * eps<T> * LD(h0));
        REQUIRE(LD(touch) > h_fail);  // between failure and re-touch the pair is apart
        for (const T h : path_through<T>({records[last + 1].h, std::nextafter(touch, T(0))}, 300)) {
            REQUIRE(law.evaluate(h, fig.pair, history).force == T(0));
        }
        REQUIRE(law.evaluate(touch, fig.pair, history).force == T(0));
        // Above it, the no-adhesion curve rises from zero: continuous re-touch.
        const auto up = path_through<T>({touch, T(LD(touch) + 0.05L * fig.ref.full_recovery(LD(h0)))}, 500);
        const auto samples = harness::drive(law, fig.pair, up, history);
        REQUIRE(samples.front().force == T(0));
        REQUIRE(samples[1].state == NormalState::reformed);
        const auto jumps = harness::force_discontinuities<T>(samples, T(64 * eps<T>), T(fig.resolution()));
        REQUIRE(jumps.empty());
        const LD x1 = fig.ref.x_of(LD(h0), LD(samples[1].overlap));
        REQUIRE(LD(samples[1].force) <= fig.ref.load_no_adhesion(LD(h0), x1) + fig.resolution());
    }
}

TEMPLATE_TEST_CASE("ElasticPlasticAdhesive: contacts outside the model's range of c are reported",
                   "[contact][elastic_plastic_adhesive]", float, double) {
    using T = TestType;
    // Where a branch stands (Eq. 6), given w or the particle size (c ~ w / a0 ~ w / R).
    auto regime_after_unloading = [](const Fig3<T>& fig, T* first_force = nullptr) {
        const Law<T> law;
        auto history = loaded_to(law, fig.pair, fig.h0);
        const auto r = law.evaluate(T(LD(fig.h0) * (1 - 1e-4L)), fig.pair, history);
        if (first_force) *first_force = r.force;
        INFO("c = " << history.adhesion_parameter << " (reference " << double(fig.ref.c(LD(fig.h0))) << ")");
        REQUIRE(std::abs(LD(history.adhesion_parameter) - fig.ref.c(LD(fig.h0))) <= 16 * eps<T> * fig.ref.c(LD(fig.h0)));
        return Law<T>::adhesion_regime(history);
    };
    // w that gives the wanted c for the Fig. 3 geometry (Eq. 6 solved for w).
    const Fig3<T> base;
    const LD a0 = base.ref.a0(LD(base.h0));
    auto w_for = [&](LD c) { return T(c * (2 * pi - 4) * base.ref.p0() * base.ref.p0() * a0 / (pi * base.ref.e)); };

    REQUIRE(regime_after_unloading(base) == AdhesionRegime::asymptotic);  // Fig. 3: c = 4.7e-4
    REQUIRE(regime_after_unloading(Fig3<T>(w_for(0.05L))) == AdhesionRegime::elastic_unloading);
    T onset{};
    const auto beyond = regime_after_unloading(Fig3<T>(w_for(0.2L)), &onset);
    REQUIRE(beyond == AdhesionRegime::beyond_model);
    REQUIRE(powdem::outside_model(beyond));
    REQUIRE(onset > T(0));  // below 0.540 the contact is still compressive at the onset
    const auto tensile = regime_after_unloading(Fig3<T>(w_for(1.0L)), &onset);
    REQUIRE(tensile == AdhesionRegime::tensile_at_onset);
    REQUIRE(onset < T(0));  // Eq. 12 at x = 1 is already negative: 1 - 4 sqrt((1 - 2/pi) c / pi) < 0
    REQUIRE(regime_after_unloading(Fig3<T>(w_for(3.0L))) == AdhesionRegime::plastic_separation);
    // The same through the particle size, at the paper's w = 0.5: c grows as 1/R.
    REQUIRE(regime_after_unloading(Fig3<T>(T(0.5), T(0.5e-6))) == AdhesionRegime::beyond_model);      // c = 0.14
    REQUIRE(regime_after_unloading(Fig3<T>(T(0.5), T(0.1e-6))) == AdhesionRegime::tensile_at_onset);  // c = 0.70
    // Without adhesion there is nothing to report.
    const Law<T, AdhesionModel::none> none;
    auto history = loaded_to(none, base.pair, base.h0);
    (void)none.evaluate(T(0.99) * base.h0, base.pair, history);
    REQUIRE(Law<T, AdhesionModel::none>::adhesion_regime(history) == AdhesionRegime::none);
}

// A defect found while writing these tests (see the report): the law evaluates Eq. 11 at
// x = radius_ratio(h_u) and then recomputes sqrt(1 - x^2) from the rounded x, although it equals
// s = h_u / h_u(0). Near x = 1 (just below h0, and on reloading towards h0) that loses up to
// ~sqrt(eps) relative in the no-adhesion load: 8e-3 N (4e-4 N0) in float for the Fig. 3 contact,
// as large as its pull-off load. The input itself only limits N to an ulp of h times 2 E a0.
TEMPLATE_TEST_CASE("ElasticPlasticAdhesive: the force just below h0 is as accurate as the overlap allows",
                   "[contact][elastic_plastic_adhesive]", float, double) {
    using T = TestType;
    const Fig3<T> fig;
    const T h0 = fig.h0;
    const Law<T, AdhesionModel::none> law;
    auto history = loaded_to(law, fig.pair, h0);
    LD worst = 0;
    T h = h0;
    for (int i = 0; i < 20000; ++i) {
        h = std::nextafter(h, T(0));
        const auto r = law.evaluate(h, fig.pair, history);
        worst = std::max(worst, std::abs(LD(r.force) - fig.ref.load_no_adhesion_at(LD(h0), LD(h))));
    }
    INFO("largest error " << double(worst) << " N, force resolution " << double(fig.resolution()) << " N");
    report<T>("EPA force within 20000 ulps below h0 (|dN|/N0)", worst / fig.ref.n0(LD(h0)));
    CHECK(worst <= fig.resolution());
}

// ---------------------------------------------------------------------------------------------
// Energy

namespace {

// Work the loading curve takes to h0: Hertz to h_y, then plastic (closed forms of section 2).
LD loading_work(const Reference& ref, LD h0) {
    const LD hy = ref.yield_overlap();
    return 8.0L / 15.0L * ref.e * std::sqrt(ref.r) * std::pow(hy, 2.5L) + 3 * pi * ref.c2 * ref.sigma * ref.r * (h0 * h0 - hy * hy);
}

// Work the unloading branch gives back, integral of N_u dh from the end of the branch to h0, by
// quadrature of Eq. 11 over h, with h = h0 - h_u(0) cos(theta) (x = sin(theta)), smooth in theta.
LD unloading_work(const Reference& ref, LD h0, AdhesionModel model) {
    const LD H = ref.full_recovery(h0);
    if (model == AdhesionModel::displacement_consistent) {
        const LD p = ref.punch(h0);  // the band where a = a0: N = N0 - 2 E a0 u, exactly integrable
        const LD band = ref.n0(h0) * p - ref.e * ref.a0(h0) * p * p;
        const LD theta_f = std::asin(failure_x(ref.c(h0)));
        auto integrand = [&](LD t) {
            const LD x = std::sin(t);  // -d(rho)/d(theta) for rho = H cos(theta) + p sqrt(sin(theta))
            return ref.load(h0, x) * (H * std::sin(t) - p * std::cos(t) / (2 * std::sqrt(x)));
        };
        return band + simpson(integrand, theta_f, pi / 2, 4000);
    }
    Reference r = ref;
    if (model == AdhesionModel::none) r.w = 0;
    const LD theta_end = model == AdhesionModel::none ? 0 : std::asin(snap_x(r.c(h0)));
    return simpson([&](LD t) { return r.load(h0, std::sin(t)) * H * std::sin(t); }, theta_end, pi / 2, 4000);
}

// Rounding of the trapezoid sum itself: each term adds eps of the running sum.
template <class T>
LD summation_rounding(std::span<const harness::LawSample<T>> samples) {
    LD total = 0;
    for (std::size_t i = 1; i < samples.size(); ++i) {
        total += std::abs(LD(samples[i].force) + LD(samples[i - 1].force)) / 2 * std::abs(LD(samples[i].overlap) - LD(samples[i - 1].overlap));
    }
    return 2 * eps<T> * LD(samples.size()) * total;
}

}  // namespace

TEMPLATE_TEST_CASE("ElasticPlasticAdhesive: a load-unload cycle dissipates the area between loading and unloading",
                   "[contact][elastic_plastic_adhesive][energy]", float, double) {
    using T = TestType;
    for (const T w : {T(0.5), T(50)}) {
        const Fig3<T> fig(w);
        const T h0 = fig.h0;
        // 0 -> h0 -> separation -> 0, with different steps up and down (3000 vs 4000 per leg) so
        // that nothing cancels by symmetry.
        std::vector<T> path = harness::piecewise_linear_path<T>(std::vector<T>{T(0), h0}, 3000);
        const auto down = harness::piecewise_linear_path<T>(std::vector<T>{h0, T(0)}, 4000);
        path.insert(path.end(), down.begin() + 1, down.end());

        auto check = [&](const auto& law, AdhesionModel model, const char* name) {
            const auto samples = harness::drive(law, fig.pair, std::span<const T>(path));
            REQUIRE(samples.back().state == NormalState::detached);
            const LD work = harness::work_done_on_contact<T>(samples);
            const LD expected = loading_work(fig.ref, LD(h0)) - unloading_work(fig.ref, LD(h0), model);
            const LD bound = harness::work_quadrature_bound<T>(samples) + summation_rounding<T>(samples);
            INFO(name << ", w = " << w << ": W = " << double(work) << " J, area " << double(expected)
                      << " J, loading work " << double(loading_work(fig.ref, LD(h0))) << " J, quadrature bound "
                      << double(bound));
            REQUIRE(work > 0);
            // Trapezoids over jumps (onset, snap) misplace at most J dh / 2 each: the harness bound.
            REQUIRE(std::abs(work - expected) <= bound);
            report<T>((std::string("EPA cycle work vs quadrature area, ") + name + ", w=" + w_label(w) + " (rel)").c_str(),
                      std::abs(work - expected) / expected);
        };
        check(Law<T, AdhesionModel::paper>{}, AdhesionModel::paper, "paper");
        check(Law<T, AdhesionModel::displacement_consistent>{}, AdhesionModel::displacement_consistent, "consistent");
        check(Law<T, AdhesionModel::none>{}, AdhesionModel::none, "none");
    }
}

TEMPLATE_TEST_CASE("ElasticPlasticAdhesive: Hertz cycles dissipate nothing beyond the quadrature error",
                   "[contact][elastic_plastic_adhesive][energy]", float, double) {
    using T = TestType;
    const Fig3<T> fig;
    const LD hy = fig.ref.yield_overlap();
    const T top = T(0.9 * hy);
    std::vector<T> path = harness::piecewise_linear_path<T>(std::vector<T>{T(0), top}, 200);
    const auto down = harness::piecewise_linear_path<T>(std::vector<T>{top, T(0)}, 300);
    path.insert(path.end(), down.begin() + 1, down.end());
    auto check = [&](const auto& samples, const char* name) {
        const LD work = harness::work_done_on_contact<T>(samples);
        const LD bound = harness::work_quadrature_bound<T>(samples) + summation_rounding<T>(samples);
        INFO(name << ": W = " << double(work) << " J, bound " << double(bound) << " J, loading work "
                  << double(8.0L / 15.0L * fig.ref.e * std::sqrt(fig.ref.r) * std::pow(LD(top), 2.5L)));
        REQUIRE(std::abs(work) <= bound);
        report<T>((std::string("EPA Hertz cycle |W| / quadrature bound, ") + name).c_str(), std::abs(work) / bound);
    };
    check(harness::drive(Law<T>{}, fig.pair, std::span<const T>(path)), "chained law below h_y");
    check(harness::drive(powdem::Hertz<T>{}, fig.pair, std::span<const T>(path)), "Hertz");
}

// The residual work of a reversible law is the trapezoid error: W = (dh_up^2 - dh_down^2) N'(h_max) / 12
// to leading order (Euler-Maclaurin), so it falls as dh^2. Double only: in float it is below rounding.
TEST_CASE("ElasticPlasticAdhesive: the Hertz cycle residual is the O(dh^2) trapezoid error",
          "[contact][elastic_plastic_adhesive][energy]") {
    using T = double;
    const Fig3<T> fig;
    const T top = T(0.9 * fig.ref.yield_overlap());
    LD previous = 0, worst = 0;
    for (const int n : {100, 200, 400, 800}) {
        std::vector<T> path = harness::piecewise_linear_path<T>(std::vector<T>{T(0), top}, n);
        const auto down = harness::piecewise_linear_path<T>(std::vector<T>{top, T(0)}, 2 * n);
        path.insert(path.end(), down.begin() + 1, down.end());
        const auto s = harness::drive(Law<T>{}, fig.pair, std::span<const T>(path));
        const LD work = harness::work_done_on_contact<T>(s);
        const LD up = LD(top) / n, dn = LD(top) / (2 * n);
        const LD predicted = (up * up - dn * dn) / 12 * fig.ref.hertz_stiffness(LD(top));
        const LD err = std::abs(work / predicted - 1);
        worst = std::max(worst, err);
        INFO("n = " << n << ": W = " << double(work) << " J, Euler-Maclaurin " << double(predicted) << " J");
        REQUIRE(work > 0);
        // The next term comes from the h^(3/2) start of Hertz, O(dh^(1/2)) relative to this one.
        REQUIRE(err <= 2 / std::sqrt(LD(n)));
        if (previous > 0) {
            INFO("ratio to the previous (half as fine) path " << double(previous / work));
            REQUIRE(previous / work == Approx(4).epsilon(0.1));  // second order
        }
        previous = work;
    }
    report<double>("EPA Hertz cycle residual vs Euler-Maclaurin (rel)", worst);
}

TEMPLATE_TEST_CASE("ElasticPlasticAdhesive: cycles after detachment create no work",
                   "[contact][elastic_plastic_adhesive][energy]", float, double) {
    using T = TestType;
    for (const T w : {T(0.5), T(50)}) {
        const Fig3<T> fig(w);
        const T h0 = fig.h0;
        // Cycles on the re-formed branch and out of contact, always below h0, uneven steps.
        const std::vector<T> waypoints{T(0), T(0.99) * h0, T(0.3) * h0, T(0.995) * h0, T(0.93) * h0, T(0.999) * h0, T(0)};
        const auto path = harness::piecewise_linear_path<T>(waypoints, 3001);
        auto check = [&](const auto& law, const char* name) {
            auto history = loaded_to(law, fig.pair, h0);
            (void)law.evaluate(T(0), fig.pair, history);  // unload through the snap
            REQUIRE(history.state == NormalState::detached);
            const auto samples = harness::drive(law, fig.pair, path, history);
            REQUIRE(std::any_of(samples.begin(), samples.end(), [](const auto& s) { return s.state == NormalState::reformed; }));
            const LD work = harness::work_done_on_contact<T>(samples);
            const LD bound = harness::work_quadrature_bound<T>(samples) + summation_rounding<T>(samples);
            INFO(name << ", w = " << w << ": W = " << double(work) << " J, bound " << double(bound) << " J");
            // The branch is a function of h: over closed cycles it stores and returns, it creates nothing.
            REQUIRE(work >= -bound);
            REQUIRE(std::abs(work) <= bound);
            report<T>((std::string("EPA re-formed cycles |W|/bound, ") + name + ", w=" + w_label(w)).c_str(),
                      std::abs(work) / bound);
        };
        check(Law<T, AdhesionModel::paper>{}, "paper");
        check(Law<T, AdhesionModel::displacement_consistent>{}, "consistent");
    }
}

// ---------------------------------------------------------------------------------------------
// Continuity over long paths through every regime

namespace {

// A path that visits every switch: load, unload partly, reload past h0 (from the unloading branch),
// unload through the snap, reload through the re-touch, back off, reload past h0 (from the
// re-formed branch), unload through the snap to apart, a last dip in and out.
template <class T>
std::vector<T> long_path(T h0, int points_per_segment) {
    const std::vector<T> w{T(0),         h0,          T(0.95) * h0, T(1.05) * h0, T(0.2) * h0, T(0.99) * h0,
                           T(0.5) * h0,  T(1.1) * h0, T(0),         T(0.3) * h0,  T(-0.1) * h0};
    return harness::piecewise_linear_path<T>(w, points_per_segment);
}

struct JumpCount {
    int onset = 0, reload = 0, snap = 0, touch = 0, untouch = 0;
};

// h0 behind each sample of a path that starts untouched and goes past h_y: the running maximum.
template <class T>
std::vector<T> running_maximum(const std::vector<T>& path) {
    std::vector<T> out(path.size());
    T m = T(0);
    for (std::size_t i = 0; i < path.size(); ++i) out[i] = m = std::max(m, path[i]);
    return out;
}

}  // namespace

TEMPLATE_TEST_CASE("ElasticPlasticAdhesive: the paper's law jumps only where documented, by the documented amounts",
                   "[contact][elastic_plastic_adhesive][continuity][validation]", float, double) {
    using T = TestType;
    // w = 50 (c = 0.047) makes every jump large against float rounding; the Fig. 3 contact (w = 0.5,
    // jumps down to 9e-3 N) needs the finer double resolution.
    std::vector<T> ws{T(50)};
    if constexpr (std::is_same_v<T, double>) ws.push_back(T(0.5));
    for (const T w : ws) {
        const Fig3<T> fig(w);
        const T h0 = fig.h0;
        const Law<T> law;
        // Steps of at most 1.1 h0 / n: 2 E a0 dh stays well below the smallest jump (9e-3 N at w = 0.5).
        const auto path = long_path(h0, w < T(1) ? 100000 : 20000);
        const auto samples = harness::drive(law, fig.pair, std::span<const T>(path));
        const auto h0_at = running_maximum(path);
        // Rounding of the force (resolution) and the law's loss near x = 1 (now avoided: see "the force just below h0 ...").
        const T abs_tol = T(fig.resolution() + fig.near_onset_loss(0));
        const auto jumps = harness::force_discontinuities<T>(samples, T(64 * eps<T>), abs_tol);
        JumpCount count;
        LD worst = 0;
        for (const auto& j : jumps) {
            const auto& p = samples[j.index - 1];
            const auto& q = samples[j.index];
            const LD h0_now = LD(h0_at[j.index - 1]);
            const LD step = std::abs(LD(q.force) - LD(p.force));
            // The elastic change over one step: at most 2 E a0 dh, a0 of the larger h0 around the step.
            const LD slack = 2 * fig.ref.e * fig.ref.a0(LD(h0_at[j.index])) * std::abs(LD(q.overlap) - LD(p.overlap)) + LD(abs_tol);
            LD documented = -1;
            INFO("w = " << w << ": jump " << state_name(j.from) << " -> " << state_name(j.to) << " at h/h0 = "
                        << j.overlap / h0 << ", step " << double(step) << " N");
            if (j.from == NormalState::plastic && j.to == NormalState::unloading) {
                ++count.onset;  // Eq. 11's adhesion term appears at once
                documented = fig.ref.adhesion_step(LD(p.overlap));
            } else if (j.from == NormalState::unloading && j.to == NormalState::plastic) {
                ++count.reload;  // the same step, crossed back when a partial reload passes h0
                documented = fig.ref.adhesion_step(h0_now);
            } else if (j.from == NormalState::unloading && j.to == NormalState::detached) {
                ++count.snap;  // Eq. 13: from the pull-off load to nothing
                documented = -fig.ref.load(h0_now, snap_x(fig.ref.c(h0_now)));
            } else if (j.from == NormalState::detached && j.to == NormalState::reformed) {
                ++count.touch;  // re-touch at the snap overlap: the no-adhesion load at x_snap
                documented = fig.ref.load_no_adhesion(h0_now, snap_x(fig.ref.c(h0_now)));
            } else if (j.from == NormalState::reformed && j.to == NormalState::detached) {
                ++count.untouch;  // the same step, crossed back
                documented = fig.ref.load_no_adhesion(h0_now, snap_x(fig.ref.c(h0_now)));
            }
            REQUIRE(documented > 0);  // any other jump is undocumented
            // Each jump is its documented size, give or take the elastic change over one step.
            REQUIRE(std::abs(step - documented) <= slack);
            worst = std::max(worst, std::abs(step - documented) / documented);
        }
        INFO("w = " << w << ": onset " << count.onset << ", reload " << count.reload << ", snap " << count.snap
                    << ", touch " << count.touch << ", untouch " << count.untouch);
        // The path crosses: 3 onsets, 1 reload past h0 from unloading, 2 snaps, 2 re-touches (on the
        // way to 0.99 h0 and again on the way to 1.1 h0), 1 back off below the touch overlap.
        REQUIRE(count.onset == 3);
        REQUIRE(count.reload == 1);
        REQUIRE(count.snap == 2);
        REQUIRE(count.touch == 2);
        REQUIRE(count.untouch == 1);
        report<T>((std::string("EPA paper law jump sizes vs documented, w=") + w_label(w) + " (rel)").c_str(), worst);
    }
}

TEMPLATE_TEST_CASE("ElasticPlasticAdhesive: the displacement-consistent law is continuous except at failure",
                   "[contact][elastic_plastic_adhesive][continuity][validation]", float, double) {
    using T = TestType;
    std::vector<T> ws{T(50)};
    if constexpr (std::is_same_v<T, double>) ws.push_back(T(0.5));
    for (const T w : ws) {
        const Fig3<T> fig(w);
        const T h0 = fig.h0;
        const Law<T, AdhesionModel::displacement_consistent> law;
        const auto path = long_path(h0, w < T(1) ? 100000 : 20000);
        const auto samples = harness::drive(law, fig.pair, std::span<const T>(path));
        const auto h0_at = running_maximum(path);
        const T abs_tol = T(fig.resolution() + fig.near_onset_loss(0));
        const auto jumps = harness::force_discontinuities<T>(samples, T(64 * eps<T>), abs_tol);
        int failures = 0, fold_steps = 0;
        LD worst = 0, widest_fold = 0;
        for (const auto& j : jumps) {
            const auto& p = samples[j.index - 1];
            const auto& q = samples[j.index];
            const LD h0_now = LD(h0_at[j.index - 1]);
            const LD step = std::abs(LD(q.force) - LD(p.force));
            const LD dh = std::abs(LD(q.overlap) - LD(p.overlap));
            // The fold of this branch: h(x) = h0 - rho(x) has its minimum at x_fail, where
            // rho(x) ~ rho_f - |rho''| (x - x_fail)^2 / 2 while N(x) keeps a finite slope N'(x_fail).
            const LD xf = failure_x(fig.ref.c(h0_now));
            const LD h_fail = h0_now - fig.ref.consistent_recovered(h0_now, xf);
            const LD rho2 = fig.ref.full_recovery(h0_now) / std::pow(1 - xf * xf, 1.5L) +
                            fig.ref.punch(h0_now) / (4 * std::pow(xf, 1.5L));
            INFO("w = " << w << ": jump " << state_name(j.from) << " -> " << state_name(j.to) << " at h/h0 = "
                        << j.overlap / h0 << ", step " << double(step) << " N, failure at h/h0 = "
                        << double(h_fail / LD(h0)));
            REQUIRE(j.from == NormalState::unloading);
            if (j.to == NormalState::unloading) {
                // So dN/dh = N' / rho' grows like 1/sqrt(h - h_fail): the law's stiffness bound 2 E a0 is
                // exceeded where h - h_fail < N'^2 / (2 |rho''| (2 E a0)^2) (leading order; x2 margin).
                // This is the fold itself, not a jump: a documented property of the variant (see report).
                ++fold_steps;
                const LD k = 2 * fig.ref.e * fig.ref.a0(h0_now);
                const LD dn = (fig.ref.load(h0_now, xf * (1 + 1e-6L)) - fig.ref.load(h0_now, xf)) / (xf * 1e-6L);
                const LD fold = dn * dn / (2 * rho2 * k * k);
                const LD distance = std::min(LD(p.overlap), LD(q.overlap)) - h_fail;
                widest_fold = std::max(widest_fold, distance / fold);
                REQUIRE(distance >= -dh);
                REQUIRE(distance <= 2 * fold);
                continue;
            }
            // Failure (dh/da = 0) releases the tensile load N_u(x_fail) at once.
            REQUIRE(j.to == NormalState::detached);
            ++failures;
            const LD documented = -fig.ref.load(h0_now, xf);
            // Over the last step before failure x moves by dx ~ sqrt(2 dh / |rho''|), N by N' dx.
            const LD dx = std::sqrt(2 * dh / rho2);
            const LD slope = std::abs(fig.ref.load(h0_now, xf + dx) - fig.ref.load(h0_now, xf)) / dx;
            REQUIRE(std::abs(step - documented) <= slope * dx + LD(abs_tol));
            worst = std::max(worst, std::abs(step - documented) / documented);
        }
        REQUIRE(failures == 2);  // unloading through failure from 1.05 h0 and from 1.1 h0
        report<T>((std::string("EPA consistent fold steps: farthest from failure / fold width, w=") + w_label(w)).c_str(),
                  widest_fold);
        report<T>((std::string("EPA consistent fold steps flagged (count), w=") + w_label(w)).c_str(), fold_steps);
        report<T>((std::string("EPA consistent failure jump vs |N_u(x_fail)|, w=") + w_label(w) + " (rel)").c_str(),
                  worst);
    }
}

TEMPLATE_TEST_CASE("ElasticPlasticAdhesive: without adhesion the law is continuous everywhere",
                   "[contact][elastic_plastic_adhesive][continuity][validation]", float, double) {
    using T = TestType;
    const Fig3<T> fig;
    const auto path = long_path(fig.h0, 20000);
    const auto samples = harness::drive(Law<T, AdhesionModel::none>{}, fig.pair, std::span<const T>(path));
    const auto jumps = harness::force_discontinuities<T>(samples, T(64 * eps<T>), T(fig.resolution() + fig.near_onset_loss(0)));
    INFO("first jump: " << (jumps.empty() ? std::string("none")
                                           : state_name(jumps.front().from) + " -> " + state_name(jumps.front().to)));
    REQUIRE(jumps.empty());
}

// ---------------------------------------------------------------------------------------------
// A branch begun under w = 0 and restarted with the pair's w (examples/powdem_compact shares one
// compaction among several w this way).
TEMPLATE_TEST_CASE("ElasticPlasticAdhesive: restart_unloading_branch makes a w = 0 branch the branch of w",
                   "[contact][elastic_plastic_adhesive]", float, double) {
    using T = TestType;
    for (const T w : {T(0.5), T(50)}) {
        const Fig3<T> fig(w);
        const Fig3<T> cohesionless(T(0));
        const Law<T> law;
        // Reference: loaded to h0 and unloaded a little under w all along.
        auto reference = loaded_to(law, fig.pair, fig.h0);
        const T start = fig.h0 * T(0.9999);
        (void)law.evaluate(start, fig.pair, reference);
        // The same contact unloaded to the same overlap under w = 0, then restarted with w.
        auto restarted = loaded_to(law, cohesionless.pair, fig.h0);
        (void)law.evaluate(start, cohesionless.pair, restarted);
        REQUIRE(restarted.adhesion_parameter == T(0));
        law.restart_unloading_branch(fig.pair, restarted);
        // Every branch constant is computed by the same code from the same inputs: equal exactly.
        REQUIRE(restarted.adhesion_parameter == reference.adhesion_parameter);
        REQUIRE(restarted.detach_radius_ratio == reference.detach_radius_ratio);
        REQUIRE(restarted.touch_indentation == reference.touch_indentation);
        REQUIRE(restarted.state == NormalState::unloading);
        // ... so the rest of the life, through the snap, is the same force for force.
        const auto path = path_through<T>({start, T(0.5) * fig.h0}, 2000);
        const auto a = run(law, fig.pair, path, reference);
        const auto b = run(law, fig.pair, path, restarted);
        bool snapped = false;
        for (std::size_t i = 0; i < a.size(); ++i) {
            REQUIRE(a[i].response.force == b[i].response.force);
            REQUIRE(a[i].response.state == b[i].response.state);
            snapped = snapped || a[i].response.state == NormalState::detached;
        }
        REQUIRE(snapped);  // the path reaches the snap, so Eq. 13's constants were exercised
        // A contact not in an unloading branch is left alone.
        auto plastic = loaded_to(law, cohesionless.pair, fig.h0);
        const auto before = plastic;
        law.restart_unloading_branch(fig.pair, plastic);
        REQUIRE(plastic.adhesion_parameter == before.adhesion_parameter);
        REQUIRE(plastic.state == NormalState::plastic);
    }
}
