// Tsuji's dashpot (contact/normal_dashpot.hpp) and its calibration (contact/tsuji_damping.hpp):
// the scaled impact's restitution e(alpha) against an independent fixed-step integration, the
// inverse alpha(e) round trip, the polynomial fit's miss measured, the force as Hertz plus
// eta dh/dt, the lane kernel to the bit, the composition with the elastic-plastic adhesive law,
// and bad restitutions refused by name.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <span>
#include <vector>
#include <string>

#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/lanes/normal_dashpot_lanes.hpp"
#include "powdem/contact/law_test_harness.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/contact/normal_dashpot.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/contact/tsuji_damping.hpp"

using namespace powdem;

namespace {

// The scaled impact x'' = -x^(3/2) - alpha x^(1/4) x' by classical RK4 at a fixed step, the
// return to x = 0 interpolated linearly in the last step: independent of odeint and its dense output.
double rk4_restitution(double alpha, double dt) {
    auto force = [alpha](double x, double v) {
        const double p = std::max(x, 0.0);
        return -p * std::sqrt(p) - alpha * std::sqrt(std::sqrt(p)) * v;
    };
    double x = 0.0, v = 1.0, t = 0.0;
    for (;;) {
        const double k1x = v, k1v = force(x, v);
        const double k2x = v + 0.5 * dt * k1v, k2v = force(x + 0.5 * dt * k1x, v + 0.5 * dt * k1v);
        const double k3x = v + 0.5 * dt * k2v, k3v = force(x + 0.5 * dt * k2x, v + 0.5 * dt * k2v);
        const double k4x = v + dt * k3v, k4v = force(x + dt * k3x, v + dt * k3v);
        const double xn = x + dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
        const double vn = v + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
        t += dt;
        if (xn < 0.0 && t > 0.5) {
            const double s = x / (x - xn);  // fraction of the step to the return
            return -(v + s * (vn - v));
        }
        x = xn;
        v = vn;
    }
}

PairProperties<double> fig3_pair() {
    const Material<double> m = fig3_material<double>();
    return make_pair_properties(m, 150e-6, 150e-6);
}

}  // namespace

TEST_CASE("tsuji_restitution: the scaled Hertz impact with Tsuji's dashpot, against an independent RK4") {
    CHECK(tsuji_restitution(0.0) == Approx(1.0).epsilon(1e-9));  // no damping: elastic
    for (const double alpha : {0.05, 0.2, 0.340741, 0.8, 1.5}) {
        // RK4 with the linear interpolation of the return has a first-order error in the step
        // from the kink of x^(3/2) at x = 0; at dt = 1e-5 it is below 1e-7 (halving dt changes it by less).
        const double reference = rk4_restitution(alpha, 1e-5);
        INFO("alpha = " << alpha << ", RK4 " << reference);
        CHECK(std::abs(rk4_restitution(alpha, 2e-5) - reference) < 2e-7);
        CHECK(tsuji_restitution(alpha) == Approx(reference).margin(3e-7));
    }
    // e falls monotonically with alpha, to 0 once the contact no longer returns.
    double last = 1.0;
    for (double alpha = 0.1; alpha <= 2.0; alpha += 0.1) {
        const double e = tsuji_restitution(alpha);
        CHECK(e < last);
        last = e;
    }
    CHECK(tsuji_restitution(3.0) == 0.0);
}

TEST_CASE("tsuji_damping_factor: alpha(e) is the inverse of e(alpha); the polynomial fit misses the set e") {
    for (const double e : {0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99, 1.0}) {
        const double alpha = tsuji_damping_factor(e);
        INFO("e = " << e << ", alpha = " << alpha << ", polynomial " << tsuji_polynomial_factor(e));
        CHECK(tsuji_restitution(alpha) == Approx(e).margin(1e-9));  // the root's tolerance: 2^-40 in alpha
    }
    // The fit, with the dashpot written as LAMMPS's `damping tsuji` writes it (eta = alpha
    // sqrt(m_pq (4/3) E_pq a)), rebounds at 0.616 for a set 0.5 (docs/theory.md section 9).
    CHECK(tsuji_restitution(tsuji_polynomial_factor(0.5)) == Approx(0.6161).margin(5e-4));
    // The fit is close to the exact factor over sqrt(2), i.e. to a dashpot written with the particle
    // mass 2 m_pq of two equal spheres in place of m_pq: within the fit's own scatter, measured here.
    double worst = 0.0;
    for (double e = 0.1; e <= 0.951; e += 0.05) {
        worst = std::max(worst, std::abs(tsuji_polynomial_factor(e) * std::sqrt(2.0) / tsuji_damping_factor(e) - 1.0));
    }
    INFO("largest |alpha_fit sqrt(2) / alpha - 1| over e in [0.1, 0.95]: " << worst);
    CHECK(worst < 0.03);
    CHECK(tsuji_damping_factor(0.5) == Approx(0.48177).margin(2e-5));
}

TEST_CASE("tsuji_damping_factor: a restitution outside [1e-3, 1] is refused by name") {
    for (const double e : {0.0, 1e-4, 1.01, -0.5, std::numeric_limits<double>::quiet_NaN()}) {
        CHECK_THROWS_WITH(tsuji_damping_factor(e), Catch::Contains("restitution") && Catch::Contains("[0.001"));
        CHECK_THROWS_AS(NormalDashpot<Hertz<double>>(Hertz<double>{}, e), invalid_parameter);
    }
}

TEST_CASE("NormalDashpot<Hertz>: Hertz plus alpha sqrt(m (4/3) E a) dh/dt, nothing apart or without a mass") {
    static_assert(NormalLawSeesMotion<NormalDashpot<Hertz<double>>>);
    static_assert(!NormalLawSeesMotion<Hertz<double>>);
    static_assert(ContactModel<NormalDashpot<Hertz<double>>>::sees_motion);
    static_assert(!ContactModel<Hertz<double>>::sees_motion);
    const PairProperties<double> pair = fig3_pair();
    const NormalDashpot<Hertz<double>> dashpot(Hertz<double>{}, 0.5);
    const double alpha = tsuji_damping_factor(0.5);
    CHECK(dashpot.damping_factor() == alpha);
    CHECK(dashpot.damping_ratio() == Approx(alpha / std::sqrt(6.0)));
    NoHistory none;
    ContactKinematics<double> k;
    k.overlap = 1e-6;
    k.effective_mass = 7e-9;
    k.overlap_rate = 0.3;
    const double a = std::sqrt(pair.effective_radius * k.overlap);
    const double expected = Hertz<double>::force(k.overlap, pair) +
                            alpha * std::sqrt(4.0 / 3.0 * k.effective_mass * pair.effective_modulus * a) * k.overlap_rate;
    const NormalResponse<double> r = dashpot.evaluate(k, pair, none);
    CHECK(r.force == Approx(expected).epsilon(1e-14));
    CHECK(r.contact_radius == Approx(a).epsilon(1e-15));
    k.overlap_rate = -0.3;  // separating: the dashpot pulls
    CHECK(dashpot.evaluate(k, pair, none).force < Hertz<double>::force(k.overlap, pair));
    k.effective_mass = 0.0;  // a caller without masses: Hertz alone
    CHECK(dashpot.evaluate(k, pair, none).force == Hertz<double>::force(k.overlap, pair));
    k.effective_mass = 7e-9;
    k.overlap = -1e-7;  // apart: no force, whatever the rate
    CHECK(dashpot.evaluate(k, pair, none).force == 0.0);
    CHECK(dashpot.evaluate(k, pair, none).state == NormalState::separated);
    // The critical step of the damped contact: 2 sqrt(m/k) (sqrt(1 + z^2) - z), so the stiffness grows.
    const double z = dashpot.damping_ratio();
    CHECK(dashpot.stiffness(1e-6, pair, none) ==
          Approx(Hertz<double>{}.stiffness(1e-6, pair, none) / std::pow(std::sqrt(1 + z * z) - z, 2)));
}

TEST_CASE("NormalDashpot<Hertz>: the lane kernel gives evaluate() to the bit") {
    static_assert(LaneKernel<NormalDashpot<Hertz<double>>>);                       // Hertz has one
    static_assert(LaneKernel<NormalDashpot<ElasticPlasticAdhesive<double>>>);      // the adhesive law's kernel too
    static_assert(!LaneKernel<NormalDashpot<ElasticPlasticAdhesive<double, AdhesionModel::displacement_consistent>>>);
    using Lanes = ContactLanes<double>;
    const NormalDashpot<Hertz<double>> dashpot(Hertz<double>{}, 0.3);
    std::mt19937_64 random(5);
    std::uniform_real_distribution<double> overlap(-2e-6, 4e-6), rate(-1.0, 1.0), mass(1e-9, 1e-7), radius(5e-5, 2e-4);
    Lanes c;
    c.size = Lanes::width;
    std::vector<PairProperties<double>> pairs(Lanes::width);
    for (int k = 0; k < Lanes::width; ++k) {
        pairs[k] = make_pair_properties(fig3_material<double>(), radius(random), radius(random));
        c.overlap[k] = overlap(random);
        c.overlap_rate[k] = rate(random);
        c.effective_mass[k] = mass(random);
        c.set_pair(k, pairs[k]);
    }
    NoHistory none;
    lane_kernel<NormalDashpot<Hertz<double>>>::evaluate(
        dashpot, c, [&](int) -> NoHistory& { return none; }, [&](int k) { return pairs[k]; });
    int touching = 0;
    for (int k = 0; k < Lanes::width; ++k) {
        ContactKinematics<double> kin;
        kin.overlap = c.overlap[k];
        kin.overlap_rate = c.overlap_rate[k];
        kin.effective_mass = c.effective_mass[k];
        const NormalResponse<double> r = dashpot.evaluate(kin, pairs[k], none);
        INFO("lane " << k);
        CHECK(c.normal_force[k] == r.force);
        CHECK(c.contact_radius[k] == r.contact_radius);
        CHECK(c.touching[k] == (in_contact(r.state) ? 1.0 : 0.0));
        touching += in_contact(r.state);
    }
    CHECK(touching > 10);  // both branches visited
    CHECK(touching < Lanes::width - 10);
}

TEST_CASE("NormalDashpot composes with the elastic-plastic adhesive law: its branches, plus the dashpot") {
    using Law = ElasticPlasticAdhesive<double>;
    const NormalDashpot<Law> dashpot(Law{}, 0.5);
    const ContactModel<NormalDashpot<Law>> model(dashpot);
    static_assert(ContactModel<NormalDashpot<Law>>::sees_motion);
    Material<double> m = fig3_material<double>();
    m.work_of_adhesion = 0.5;
    const PairProperties<double> pair = make_pair_properties(m, 150e-6, 150e-6);
    Law::history_type bare{};
    ContactModel<NormalDashpot<Law>>::history_type damped{};
    const Law law;
    const double alpha = tsuji_damping_factor(0.5);
    // Load past yield, then unload: at every step the damped force is the bare one plus eta dh/dt
    // with the bare law's contact radius, and the histories stay equal (the dashpot keeps none).
    const double hy = PlasticSimilarity<double>{}.yield_indentation(pair);
    std::vector<double> path;
    for (int i = 1; i <= 40; ++i) path.push_back(5 * hy * i / 40.0);
    for (int i = 399; i >= -100; --i) path.push_back(5 * hy * i / 400.0);  // fine: the elastic recovery is a small part of h
    double previous = 0.0;
    int plastic = 0, unloading = 0;
    for (const double h : path) {
        ContactKinematics<double> k;
        k.overlap = h;
        k.overlap_rate = (h - previous) / 1e-8;
        k.effective_mass = 1e-8;
        previous = h;
        const NormalResponse<double> b = law.evaluate(h, pair, bare);
        const NormalResponse<double> d = model.evaluate(k, pair, damped).normal;
        INFO("h = " << h << ", state " << to_string(b.state));
        CHECK(d.state == b.state);
        CHECK(d.contact_radius == b.contact_radius);
        const double eta = in_contact(b.state) && b.contact_radius > 0
                               ? alpha * std::sqrt(4.0 / 3.0 * k.effective_mass * pair.effective_modulus * b.contact_radius)
                               : 0.0;
        CHECK(d.force == Approx(b.force + eta * k.overlap_rate).epsilon(1e-13).margin(1e-18));
        plastic += b.state == NormalState::plastic;
        unloading += b.state == NormalState::unloading;
    }
    CHECK(plastic > 10);
    CHECK(unloading > 10);
}

TEST_CASE("The law test harness drives a dashpot at rest (dh/dt = 0): the damped law's own curve") {
    using Law = ElasticPlasticAdhesive<double>;
    const Law law;
    const NormalDashpot<Law> dashpot(law, 0.2);
    const PairProperties<double> pair = fig3_pair();
    const double hy = PlasticSimilarity<double>{}.yield_indentation(pair);
    std::vector<double> path;
    for (int i = 0; i <= 50; ++i) path.push_back(4 * hy * i / 50.0);
    for (int i = 49; i >= 0; --i) path.push_back(4 * hy * i / 50.0);
    Law::history_type a{}, b{};
    const auto bare = harness::drive_from(law, pair, std::span<const double>(path), a);
    const auto damped = harness::drive_from(dashpot, pair, std::span<const double>(path), b);
    REQUIRE(bare.size() == damped.size());
    for (std::size_t i = 0; i < bare.size(); ++i) {
        CHECK(damped[i].force == bare[i].force);
        CHECK(damped[i].state == bare[i].state);
    }
}
