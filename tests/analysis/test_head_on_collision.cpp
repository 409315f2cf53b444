// The head-on collision of two spheres (analysis/head_on_collision.hpp), the unit-level validation
// of the contact laws in motion: Hertz against its closed forms; Hertz with Tsuji's dashpot
// returning the set restitution at every speed; the elastic-plastic law against an independent
// quadrature of its own loading and unloading curves, against Thornton's analysis (where it
// departs, and that it keeps his v^(-1/4) law), and adhesion that lowers the rebound.

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <vector>

#include "powdem/analysis/head_on_collision.hpp"
#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/lanes/normal_dashpot_lanes.hpp"
#include "powdem/contact/law_test_harness.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/contact/normal_dashpot.hpp"
#include "powdem/contact/plastic_similarity.hpp"

using namespace powdem;

namespace {

constexpr double radius = 150e-6;

PairProperties<double> fig3_pair(double w = 0.0) {
    Material<double> m = fig3_material<double>();
    m.work_of_adhesion = w;
    return make_pair_properties(m, radius, radius);
}

// Two equal spheres of the Fig. 3 material: m_pq = m / 2.
double reduced_mass() {
    return fig3_material<double>().mass_density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius / 2.0;
}

using EPA = ElasticPlasticAdhesive<double>;

// e^2 = (work the unloading curve returns) / (1/2 m v^2), by the trapezoid rule over the law's own
// curves (law_test_harness drive): h_max where the loading work reaches 1/2 m v^2, then the law
// unloaded from there until it lets go. Independent of the collision's time integration.
double quadrature_restitution(const PairProperties<double>& pair, double m, double v) {
    const EPA law;
    const double energy = 0.5 * m * v * v;
    EPA::history_type history{};
    const int n = 200000;
    const double top = 3.0 * hertz_impact_max_overlap(pair, m, v);  // beyond any h_max: plasticity only shortens it
    double work = 0.0, h_prev = 0.0, n_prev = 0.0, h_max = 0.0;
    for (int i = 1; i <= n && work < energy; ++i) {
        const double h = top * i / n;
        const double f = law.evaluate(h, pair, history).force;
        const double piece = 0.5 * (f + n_prev) * (h - h_prev);
        if (work + piece >= energy) {  // the last piece, cut where the work reaches the energy
            h_max = h_prev + (h - h_prev) * (energy - work) / piece;
            break;
        }
        work += piece;
        h_prev = h;
        n_prev = f;
    }
    REQUIRE(h_max > 0.0);
    EPA::history_type unload{};
    (void)law.evaluate(h_max, pair, unload);  // the loaded state at h_max (loading is path-independent)
    double returned = 0.0;
    h_prev = h_max;
    n_prev = law.evaluate(h_max, pair, unload).force;
    for (int i = 1; i <= n; ++i) {
        const double h = h_max * (1.0 - 1.2 * i / n);
        const NormalResponse<double> r = law.evaluate(h, pair, unload);
        if (!in_contact(r.state)) break;
        returned += 0.5 * (r.force + n_prev) * (h_prev - h);
        h_prev = h;
        n_prev = r.force;
    }
    return std::sqrt(std::max(returned, 0.0) / energy);
}

}  // namespace

TEST_CASE("head_on_collision: Hertz against its closed forms for the contact time and the largest overlap") {
    const ContactModel<Hertz<double>> model;
    const PairProperties<double> pair = fig3_pair();
    const double m = reduced_mass();
    for (const double v : {1e-3, 0.1, 10.0}) {
        const CollisionResult<double> r = head_on_collision(model, pair, m, v);
        INFO("v = " << v);
        // Elastic: the rebound speed is the impact speed to the integrator's error (second order,
        // 4000 steps per contact: ~1e-7), the end of contact to one step (1/4000 of it).
        CHECK(r.restitution == Approx(1.0).margin(1e-6));
        CHECK(r.contact_time == Approx(hertz_impact_duration(pair, m, v)).epsilon(2.5e-4));
        CHECK(r.max_overlap == Approx(hertz_impact_max_overlap(pair, m, v)).epsilon(1e-6));
        CHECK(r.max_force == Approx(Hertz<double>::force(hertz_impact_max_overlap(pair, m, v), pair)).epsilon(2e-6));
        CHECK_FALSE(r.captured);
    }
    // The constant of the contact time: (4/5) B(2/5, 1/2) = 2.9432 (Johnson, Contact Mechanics, Eq. 11.24).
    CHECK(hertz_impact_duration(pair, m, 1.0) / (hertz_impact_max_overlap(pair, m, 1.0) / 1.0) == Approx(2.9432).margin(1e-4));
}

TEST_CASE("head_on_collision: Hertz with Tsuji's dashpot returns the set restitution at every speed") {
    const PairProperties<double> pair = fig3_pair();
    const double m = reduced_mass();
    for (const double e : {0.1, 0.5, 0.9}) {
        const ContactModel<NormalDashpot<Hertz<double>>> model(NormalDashpot<Hertz<double>>(Hertz<double>{}, e));
        for (const double v : {1e-4, 1e-2, 1.0, 30.0}) {
            CollisionSettings<double> coarse, fine;
            coarse.steps_per_contact = 4000;
            fine.steps_per_contact = 16000;
            const double e_coarse = head_on_collision(model, pair, m, v, coarse).restitution;
            const double e_fine = head_on_collision(model, pair, m, v, fine).restitution;
            INFO("e = " << e << ", v = " << v << ": " << e_coarse << " (4000 steps), " << e_fine << " (16000)");
            // The step error (the dashpot sees the half-step velocity) shrinks with the step: the fine
            // run is closer, and within 2e-5 of e (measured 1.9e-5 at 4000 steps for e = 0.5).
            CHECK(std::abs(e_fine - e) <= std::abs(e_coarse - e) + 1e-12);
            CHECK(e_fine == Approx(e).margin(2e-5));
        }
    }
}

TEST_CASE("head_on_collision: the elastic-plastic law against the quadrature of its own curves") {
    const ContactModel<EPA> model;
    const PairProperties<double> pair = fig3_pair();
    const double m = reduced_mass();
    const double vy = PlasticSimilarity<double>{}.yield_impact_speed(pair, m);
    // Below the yield impact speed the law is Hertz: e = 1.
    CHECK(head_on_collision(model, pair, m, 0.9 * vy).restitution == Approx(1.0).margin(1e-6));
    for (const double q : {1.05, 2.0, 10.0, 30.0}) {
        const CollisionResult<double> r = head_on_collision(model, pair, m, q * vy);
        const double reference = quadrature_restitution(pair, m, q * vy);
        INFO("v / v_y = " << q << ": collision " << r.restitution << ", quadrature " << reference);
        // Both converge to the same energy ratio: the quadrature to ~1e-9 (2e5 trapezoids), the
        // collision to its step error (measured below 3e-5 at 4000 steps per contact).
        CHECK(r.restitution == Approx(reference).margin(1e-4));
        CHECK(r.separation_overlap > 0.0);  // a permanent dent
    }
}

TEST_CASE("head_on_collision: the elastic-plastic law keeps Thornton's v^(-1/4) but rebounds lower, and jumps at v_y") {
    const ContactModel<EPA> model;
    const PairProperties<double> pair = fig3_pair();
    const double m = reduced_mass();
    const double vy = PlasticSimilarity<double>{}.yield_impact_speed(pair, m);
    // Fully plastic impacts: e ~ v^(-1/4), as Thornton's and Johnson's analyses (the plastic force
    // is linear in h, the unloading elastic from the contact radius reached).
    // 10 and 30 v_y: h_max = 0.064 and 0.19 R, within the laws' range.
    const double e10 = head_on_collision(model, pair, m, 10 * vy).restitution;
    const double e30 = head_on_collision(model, pair, m, 30 * vy).restitution;
    const double slope = std::log(e30 / e10) / std::log(3.0);
    INFO("d ln e / d ln v between 10 and 30 v_y: " << slope);
    CHECK(slope == Approx(-0.25).margin(0.005));  // measured -0.2505: the elastic share of h is ~1 % there
    // Each in its own yield speed, the law rebounds at 0.57 of Thornton's e from 10 v_y up
    // (docs/theory.md section 9: Storåkers' contact, 1.69 times Hertz's radius at the same h, makes
    // the unloading stiffer and the stored energy smaller).
    for (const double q : {10.0, 30.0}) {
        const double ratio = head_on_collision(model, pair, m, q * vy).restitution / thornton_restitution(q);
        INFO("v / v_y = " << q << ": e / e_Thornton = " << ratio);
        CHECK(ratio == Approx(0.57).margin(0.01));  // measured 0.574 and 0.569
    }
    // Thornton's e is continuous at V_y; the law's is not: just past v_y the contact takes
    // Storåkers' radius, and its elastic unloading returns about half the energy (e = 0.727).
    CHECK(thornton_restitution(1.01) > 0.99);
    CHECK(head_on_collision(model, pair, m, 1.01 * vy).restitution == Approx(0.727).margin(0.005));
}

TEST_CASE("head_on_collision: adhesion lowers the rebound of a plastic impact, most at low speed") {
    const ContactModel<EPA> model;
    const double m = reduced_mass();
    const PairProperties<double> bare = fig3_pair(0.0), sticky = fig3_pair(50.0);
    const double vy = PlasticSimilarity<double>{}.yield_impact_speed(bare, m);
    double last_ratio = 0.0;
    for (const double q : {1.5, 10.0, 30.0}) {
        const CollisionResult<double> a = head_on_collision(model, sticky, m, q * vy);
        const CollisionResult<double> b = head_on_collision(model, bare, m, q * vy);
        INFO("v / v_y = " << q << ": e(w = 50) " << a.restitution << ", e(w = 0) " << b.restitution);
        CHECK(a.restitution < b.restitution);
        CHECK(a.restitution / b.restitution > last_ratio);  // the neck's work matters less as the impact grows
        last_ratio = a.restitution / b.restitution;
        CHECK(a.contact_time > b.contact_time);            // the neck holds the pair longer
    }
}

TEST_CASE("head_on_collision: bad inputs are refused by name") {
    const ContactModel<Hertz<double>> model;
    CHECK_THROWS_WITH(head_on_collision(model, fig3_pair(), 0.0, 1.0), Catch::Contains("reduced_mass"));
    CHECK_THROWS_WITH(head_on_collision(model, fig3_pair(), 1e-9, -1.0), Catch::Contains("impact_speed"));
    CollisionSettings<double> s;
    s.steps_per_contact = 3;
    CHECK_THROWS_WITH(head_on_collision(model, fig3_pair(), 1e-9, 1.0, s), Catch::Contains("steps_per_contact"));
    CHECK_THROWS_WITH(thornton_restitution(0.0), Catch::Contains("speed_over_yield_speed"));
}
