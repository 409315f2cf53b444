// The laws' stored energy (`potential`, docs/theory.md section 10) against an independent
// quadrature of their own forces: U(h_a) - U(h_b) = integral of N dh along a branch, the law's
// evaluate() called at every node on a copy of the branch's history (adaptive Gauss-Kronrod over
// pieces that keep the jumps, the zero load and the snap at their ends). Hertz, the
// elastic-plastic law in its three adhesion models on the Fig. 3 pair and at w = 50 J/m^2, the
// re-formed contact, and Coulomb's spring.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <boost/math/special_functions/beta.hpp>

#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/contact/normal_dashpot.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/contact/unloading_energy.hpp"

namespace {

using namespace powdem;

constexpr double radius = 150e-6;

PairProperties<double> fig3_pair(double w) {
    auto m = fig3_material<double>();
    m.work_of_adhesion = w;
    return make_pair_properties(m, radius, radius);
}

// integral of f from a to b, adaptive 61-point Gauss-Kronrod to 1e-13 relative.
template <class F>
double integrate(F&& f, double a, double b) {
    return boost::math::quadrature::gauss_kronrod<double, 61>::integrate(f, a, b, 15, 1e-13);
}

// The force along a fixed branch: the law at h with a copy of `history` (the branch's state).
template <class Law, class History>
auto force_on_branch(const Law& law, const PairProperties<double>& pair, const History& history) {
    return [&law, &pair, history](double h) {
        History copy = history;
        return law.evaluate(h, pair, copy).force;
    };
}

template <class Law, class History>
double potential_at(const Law& law, const PairProperties<double>& pair, History history, double h) {
    (void)law.evaluate(h, pair, history);
    return law.potential(h, pair, history);
}

}  // namespace

TEST_CASE("Hertz potential: (2/5) N h, the integral of its force", "[contact][energy]") {
    const auto pair = fig3_pair(0);
    const Hertz<double> law;
    for (const double h : {1e-9, 1e-7, 3e-6, 2e-5}) {
        const double quadrature = integrate([&](double s) { return Hertz<double>::force(s, pair); }, 0.0, h);
        INFO("h = " << h);
        // Tolerance: the quadrature's 1e-13 and a few roundings of h^(5/2).
        REQUIRE(law.potential(h, pair, NoHistory{}) == Approx(quadrature).epsilon(1e-12));
    }
    REQUIRE(law.potential(0.0, pair, NoHistory{}) == 0.0);
    REQUIRE(law.potential(-1e-6, pair, NoHistory{}) == 0.0);
    // A dashpot stores nothing of its own.
    const NormalDashpot<Hertz<double>> damped(law, 0.5);
    REQUIRE(damped.potential(3e-6, pair, NoHistory{}) == law.potential(3e-6, pair, NoHistory{}));
}

TEMPLATE_TEST_CASE_SIG("ElasticPlasticAdhesive potential: the integral of the unloading force down to zero load",
                       "[contact][energy]", ((AdhesionModel A), A), (AdhesionModel::paper), (AdhesionModel::none),
                       (AdhesionModel::displacement_consistent)) {
    using Law = ElasticPlasticAdhesive<double, A>;
    const Law law;
    const double w = GENERATE(0.5, 50.0);
    const auto pair = fig3_pair(w);
    const double h0 = 0.15 * radius;
    ElasticPlasticHistory<double> plastic;
    REQUIRE(law.evaluate(h0, pair, plastic).state == NormalState::plastic);
    const double top = law.potential(h0, pair, plastic);
    const auto branch = law.unloading_branch(pair, plastic);
    INFO("w = " << w << ", c = " << branch.adhesion_parameter << ", U(h0) = " << top << " J");
    REQUIRE(top > 0);

    // The unloading history just below h0 (the branch's constants set), for the force nodes.
    ElasticPlasticHistory<double> unloading = plastic;
    (void)law.evaluate(h0 * (1 - 1e-12), pair, unloading);
    REQUIRE(unloading.state == NormalState::unloading);
    const auto force = force_on_branch(law, pair, unloading);

    // U is continuous at the onset of unloading (the force jump of the paper's model is at fixed h).
    // Tolerance: the stiffness 2 E a0 times the 1e-12 h0 step, against U(h0).
    REQUIRE(potential_at(law, pair, plastic, h0 * (1 - 1e-12)) == Approx(top).epsilon(1e-9));

    // Zero where the load is zero (Eq. 20), and never negative above the loss of contact.
    const double h_zero = branch.zero_load_overlap.value_or(branch.residual_overlap());
    const double u_zero = potential_at(law, pair, plastic, h_zero);
    REQUIRE(std::abs(u_zero) <= 1e-9 * top);  // the zero-load root's precision, through U's slope there (~0)
    const double h_end = std::max(branch.detach_overlap, branch.residual_overlap());
    const auto samples = branch.sample_overlaps(40);
    for (const double h : samples) {
        if (h <= h_end) continue;
        REQUIRE(potential_at(law, pair, plastic, h) >= -1e-9 * top);
    }

    // Differences against the quadrature of the force. The pieces end at h0, the zero load and the
    // loss of contact, where the force has its kinks, so that each piece is smooth.
    std::vector<double> nodes{h_end * (1 + 1e-12) + 1e-18, h_zero, 0.5 * (h_zero + h0), h0 * (1 - 1e-12)};
    std::sort(nodes.begin(), nodes.end());
    nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
    for (std::size_t i = 0; i + 1 < nodes.size(); ++i) {
        const double lo = nodes[i], hi = nodes[i + 1];
        if (!(hi > lo)) continue;
        const double quadrature = integrate(force, lo, hi);
        const double difference = potential_at(law, pair, plastic, hi) - potential_at(law, pair, plastic, lo);
        INFO("piece [" << lo << ", " << hi << "] m");
        // Tolerance: 1e-10 of U(h0). The quadrature meets 1e-13; the law's inverse of Eq. 10 near
        // x = 1 and the consistent variant's root each round at ~1e-12 of h0 through 2 E a0.
        REQUIRE(difference == Approx(quadrature).margin(1e-10 * top));
    }
}

TEST_CASE("ElasticPlasticAdhesive potential: a re-formed contact stores its branch without adhesion", "[contact][energy]") {
    using Law = ElasticPlasticAdhesive<double, AdhesionModel::paper>;
    const Law law;
    const auto pair = fig3_pair(50.0);
    const double h0 = 0.15 * radius;
    ElasticPlasticHistory<double> h;
    (void)law.evaluate(h0, pair, h);
    const auto branch = law.unloading_branch(pair, h);
    // Unload through the snap, then come back above the re-touch overlap.
    const double below = branch.detach_overlap - 1e-3 * (h0 - branch.detach_overlap);
    for (int i = 0; i <= 2000; ++i) (void)law.evaluate(h0 + (below - h0) * i / 2000.0, pair, h);
    REQUIRE(h.state == NormalState::detached);
    REQUIRE(law.potential(below, pair, h) == 0.0);
    const double a = branch.touch_overlap + 0.3 * (h0 - branch.touch_overlap);
    const double b = branch.touch_overlap + 0.9 * (h0 - branch.touch_overlap);
    ElasticPlasticHistory<double> at_a = h, at_b = h;
    REQUIRE(law.evaluate(a, pair, at_a).state == NormalState::reformed);
    REQUIRE(law.evaluate(b, pair, at_b).state == NormalState::reformed);
    const double quadrature = integrate(force_on_branch(law, pair, at_a), a, b);
    // Tolerance: 1e-10 of the difference, the quadrature's and the inverse of Eq. 10's rounding.
    REQUIRE(law.potential(b, pair, at_b) - law.potential(a, pair, at_a) == Approx(quadrature).epsilon(1e-10));
    // From a = 0: the energy the non-adhesive branch stores at the re-touch overlap is what the
    // re-touch creates (the force there jumps from 0, docs/theory.md section 3).
    const ElasticUnloading<double> dry(pair.contact_pressure(), law.plastic_contact_radius(pair, h), pair.effective_modulus, 0.0);
    ElasticPlasticHistory<double> at_touch = h;
    const double just_above = branch.touch_overlap * (1 + 1e-12);
    REQUIRE(law.evaluate(just_above, pair, at_touch).state == NormalState::reformed);
    REQUIRE(law.potential(just_above, pair, at_touch) ==
            Approx(unloading_work(dry, dry.radius_ratio(h0 - just_above))).epsilon(1e-12));
    REQUIRE(law.potential(just_above, pair, at_touch) > 0);
}

TEST_CASE("unloading_work: the series and the closed form meet at x = 1/2", "[contact][energy]") {
    const ElasticUnloading<double> u(1.2e9, 3e-5, 6.7e10, 0.0);
    const double below = unloading_work(u, std::nextafter(0.5, 0.0));
    const double above = unloading_work(u, 0.5);
    // Tolerance: the closed form's cancellation at x = 1/2 (~100 eps) against a one-ulp step in x.
    REQUIRE(below == Approx(above).epsilon(1e-13));
    // W(1) = A H (1 - 1/3) (sqrt(1 - 1) asin 1 = 0): the work of the whole cohesionless unloading.
    const double a0 = 3e-5;
    const double whole = 2 * 1.2e9 * a0 * a0 * u.full_recovery() * (2.0 / 3.0);
    REQUIRE(unloading_work(u, 1.0) == Approx(whole).epsilon(1e-14));
}

TEST_CASE("CoulombFriction potential: the spring's (1/2) k_t |xi|^2 = |T|^2 / (2 k_t) while it sticks", "[contact][energy]") {
    const auto pair = fig3_pair(0);
    const CoulombFriction<double> friction(0.5);
    TangentialSpring<double> spring;
    const NormalResponse<double> normal{1.0, 1e-5, NormalState::elastic};
    const Vector3<double> n(0, 0, 1);
    const Vector3<double> t = friction.evaluate(n, Vector3<double>(1e-9, 2e-9, 0), normal, pair, spring);
    const double k = friction.stiffness(normal, pair);
    REQUIRE(t.norm() < 0.5 * normal.force);  // sticking
    // Tolerance: rounding of the three products.
    REQUIRE(friction.potential(normal, pair, spring) == Approx(t.squaredNorm() / (2 * k)).epsilon(1e-14));
}

TEST_CASE("The stored energy's reference: Eq. 20's zero load, by Newton or by the bracketed root", "[contact][energy]") {
    for (const double c : {1e-9, 4.7e-4, 0.01, 0.047, 0.2, 0.5}) {
        const double exact = zero_load_radius_ratio(c).value();
        INFO("c = " << c);
        // Tolerance: Newton stops at steps of 1e-10 x (quadratic convergence: the error is far
        // smaller); W is stationary at the root, so this moves the stored energy by ~1e-20.
        REQUIRE(energy_reference_radius_ratio(c) == Approx(exact).epsilon(1e-10));
    }
    REQUIRE(energy_reference_radius_ratio(0.0) == 0.0);
    REQUIRE(energy_reference_radius_ratio(0.6) == 1.0);  // tensile at a = a0 already: no zero load
    // The incomplete-beta integral: its series below x = 1/2 meets Boost's above, and x = 1.
    const double below = detail::adhesive_work_integral(std::nextafter(0.5, 0.0));
    REQUIRE(below == Approx(detail::adhesive_work_integral(0.5)).epsilon(1e-14));
    REQUIRE(detail::adhesive_work_integral(1.0) ==
            Approx(detail::adhesive_work_integral(std::nextafter(1.0, 0.0))).epsilon(1e-7));  // I'(1) is infinite: sqrt(2 ulp)
    // Against Boost's incomplete beta, B(x^2; 7/4, 1/2) / 2, over the quadrature's range.
    for (const double x : {0.5, 0.6, 0.8, 0.83, 0.95, 0.981, 0.999}) {  // each quadrature, and its end
        INFO("x = " << x);
        // Tolerance: 15-point Gauss-Legendre to ~eps of the integral (see the header), and Boost's own.
        REQUIRE(detail::adhesive_work_integral(x) == Approx(boost::math::beta(1.75, 0.5, x * x) / 2).epsilon(1e-14));
    }
    // Near x = 1 Boost's argument x^2 rounds by eps, which its slope (1 - x^2)^(-1/2) = 2e4 turns
    // into 2e-12: the tolerance is Boost's.
    REQUIRE(detail::adhesive_work_integral(1 - 1e-9) == Approx(boost::math::beta(1.75, 0.5, (1 - 1e-9) * (1 - 1e-9)) / 2).epsilon(1e-11));
}
