// ElasticPlasticAdhesive::unloading_branch, the law's own description of an unloading branch
// (docs/theory.md section 3): every landmark it reports is checked against the law's evaluate()
// along a driven path (zero load at the reported Eq. 20 overlap, the snap at the reported overlap
// at the reported pull-off load, the re-touch at the reported overlap), and its constants against
// the law's history. On the paper's Fig. 3 pair (c = 4.7e-4) and with w = 50 J/m^2 (c = 0.047),
// for the three adhesion models, in float and double. And normalised_unloading_curve, the paper's
// Fig. 2 (Eq. 12 against Eq. 10), against a long-double restatement of Eq. 12.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "powdem/contact/adhesion_regime.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/law_test_harness.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/contact/mesarovic_johnson.hpp"
#include "powdem/contact/normal_response.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/core/error.hpp"
#include "segment_reference.hpp"

namespace {

using powdem::AdhesionModel;
using powdem::ElasticPlasticAdhesive;
using powdem::ElasticPlasticHistory;
using powdem::NormalState;
using powdem::PairProperties;
namespace harness = powdem::harness;

template <class T>
constexpr T eps = std::numeric_limits<T>::epsilon();

// The Fig. 3 pair with work of adhesion w, loaded plastically to h0 = 0.15 R.
template <class T>
struct Loaded {
    PairProperties<T> pair;
    T h0 = T(0.15) * T(150e-6);
    ElasticPlasticHistory<T> plastic;  // right at h0, before any unloading

    template <class Law>
    Loaded(const Law& law, T w) {
        auto material = powdem::fig3_material<T>();
        material.work_of_adhesion = w;
        pair = powdem::make_pair_properties(material, T(150e-6), T(150e-6));
        REQUIRE(law.evaluate(h0, pair, plastic).state == NormalState::plastic);
    }
    // The force resolution of the law on this pair: rounding of N0-sized terms, and of the overlap
    // itself (an ulp of h0 moves N by the elastic stiffness 2 E a0 times it).
    template <class Law>
    T resolution(const Law& law) const {
        const T n0 = law.loading().plastic_force(h0, pair);
        return T(32) * eps<T> * (n0 + law.stiffness(h0, pair, plastic) * h0);
    }
};

// The law's response at overlap h after unloading from h0 straight to it.
template <class Law, class T>
powdem::NormalResponse<T> unloaded_to(const Law& law, const Loaded<T>& contact, T h) {
    auto history = contact.plastic;
    return law.evaluate(h, contact.pair, history);
}

bool same_history(const ElasticPlasticHistory<double>& a, const ElasticPlasticHistory<double>& b) {
    return a.max_indentation == b.max_indentation && a.adhesion_parameter == b.adhesion_parameter &&
           a.detach_radius_ratio == b.detach_radius_ratio && a.touch_indentation == b.touch_indentation &&
           a.state == b.state && a.detachment_exact == b.detachment_exact;
}

template <class T, AdhesionModel M>
void check_against_the_law(T w) {
    const ElasticPlasticAdhesive<T, M> law;
    const Loaded<T> contact(law, w);
    const auto b = law.unloading_branch(contact.pair, contact.plastic);
    const T h0 = contact.h0;
    const T resolution = contact.resolution(law);
    // Where the law's landmarks can sit off the reported overlaps: an ulp of h (~eps h0) and the
    // inverse of Eq. 10 near small x (eps/x^2 in x, i.e. ~eps h_u(0) in h); 64 eps h0 is above both.
    const T dh = T(64) * eps<T> * h0;
    INFO("w = " << w << ", adhesion model " << powdem::to_string(M) << ", c = " << b.adhesion_parameter
                << ", x_detach = " << b.detach_radius_ratio << ", detach at " << b.detach_overlap << " m, touch at "
                << b.touch_overlap << " m");

    // The branch constants are the law's own, computed by the same code: equal exactly.
    auto unloading = contact.plastic;
    REQUIRE(law.evaluate(h0 * T(0.9999), contact.pair, unloading).state == NormalState::unloading);
    const auto detachment = law.detachment(contact.pair, unloading);
    REQUIRE(b.adhesion_parameter == unloading.adhesion_parameter);
    REQUIRE(b.detach_radius_ratio == detachment.radius_ratio);
    REQUIRE(b.touch_overlap == detachment.touch_indentation);
    REQUIRE(b.regime == powdem::classify_adhesion(b.adhesion_parameter));
    REQUIRE(b.max_indentation == h0);
    // Asked on the branch itself, the law reports the same branch.
    const auto again = law.unloading_branch(contact.pair, unloading);
    REQUIRE(again.detach_overlap == b.detach_overlap);
    REQUIRE(again.touch_overlap == b.touch_overlap);

    // overlap_at is the law's map from x to h: evaluated there, the law has a = x a0. An ulp of h
    // moves x by ~eps h0 / (h_u(0) x^2) relative; the consistent variant's root adds ~8 eps.
    const T a0 = law.plastic_contact_radius(contact.pair, contact.plastic);
    const T hu0 = b.unloading.full_recovery();
    for (const T x : {T(0.3), T(0.6), T(0.9)}) {
        if (x <= b.detach_radius_ratio) continue;
        const auto r = unloaded_to(law, contact, b.overlap_at(x));
        INFO("x = " << x << ": a / a0 = " << r.contact_radius / a0);
        REQUIRE(r.state == NormalState::unloading);
        REQUIRE(std::abs(r.contact_radius / a0 - x) <= T(64) * eps<T> * x * (T(1) + h0 / (hu0 * x * x)));
    }

    // The loss of contact happens at the reported overlap.
    const auto above = unloaded_to(law, contact, b.detach_overlap + dh);
    const auto below = unloaded_to(law, contact, b.detach_overlap - dh);
    INFO("just above the loss: " << powdem::to_string(above.state) << ", N = " << above.force << " N; pull-off load "
                                 << b.pull_off_load << " N");
    REQUIRE(above.state == NormalState::unloading);
    REQUIRE(below.state == NormalState::detached);
    REQUIRE(below.force == T(0));

    if (!b.adhesive()) {
        // No tensile part: the branch unloads to zero load at the residual overlap (Eq. 10, x = 0).
        REQUIRE(b.detach_radius_ratio == T(0));
        REQUIRE(b.detach_overlap == b.residual_overlap());
        REQUIRE(b.pull_off_load == T(0));
        REQUIRE(b.zero_load_radius_ratio.value() == T(0));
        REQUIRE(b.zero_load_overlap.value() == b.residual_overlap());
        REQUIRE(above.force >= T(0));
        REQUIRE(above.force <= resolution);
    } else {
        REQUIRE(above.force < T(0));
        if constexpr (M == AdhesionModel::paper) {
            // The load is stationary at the snap (Eq. 13): dh moves it by far less than the
            // rounding, which near the snap grows as eps/x^2 (x is recovered from 1 - x^2).
            const T tol = resolution + T(64) * eps<T> / (b.detach_radius_ratio * b.detach_radius_ratio) * std::abs(b.pull_off_load);
            REQUIRE(std::abs(above.force - b.pull_off_load) <= tol);
        } else {
            // The consistent variant fails at a fold (dh/da = 0), not at the load's minimum: an
            // overlap d above it moves x by ~sqrt(2 d / |h''|), so the force approaches the reported
            // pull-off load as sqrt(d): 100 times closer, 10 times nearer (5 allows for rounding).
            const T far = std::abs(unloaded_to(law, contact, b.detach_overlap + T(1e-2) * hu0).force - b.pull_off_load);
            const T near = std::abs(unloaded_to(law, contact, b.detach_overlap + T(1e-4) * hu0).force - b.pull_off_load);
            INFO("|N - pull-off| at 1e-2 h_u(0) above the fold: " << far << " N, at 1e-4 h_u(0): " << near << " N");
            REQUIRE(near < far / T(5));
        }
        // Zero load (Eq. 20) at the reported overlap, compressive above it and tensile below.
        REQUIRE(b.zero_load_overlap.has_value());
        const T zero = *b.zero_load_overlap;
        const T width = zero - b.detach_overlap;  // the tensile part
        REQUIRE(width > T(0));
        const auto at_zero = unloaded_to(law, contact, zero);
        INFO("N at the reported zero-load overlap " << at_zero.force << " N (resolution " << resolution << " N)");
        REQUIRE(at_zero.state == NormalState::unloading);
        REQUIRE(std::abs(at_zero.force) <= resolution);
        REQUIRE(unloaded_to(law, contact, zero + T(0.05) * width).force > T(0));
        REQUIRE(unloaded_to(law, contact, zero - T(0.05) * width).force < T(0));
    }

    // Re-touch at the reported overlap, after the contact was lost.
    auto detached = contact.plastic;
    REQUIRE(law.evaluate(b.detach_overlap - T(0.01) * h0, contact.pair, detached).state == NormalState::detached);
    auto still_apart = detached;
    auto touching = detached;
    const auto under = law.evaluate(b.touch_overlap - dh, contact.pair, still_apart);
    const auto over = law.evaluate(b.touch_overlap + dh, contact.pair, touching);
    INFO("just above the re-touch: " << powdem::to_string(over.state) << ", N = " << over.force << " N");
    REQUIRE(under.state == NormalState::detached);
    REQUIRE(under.force == T(0));
    REQUIRE(over.state == NormalState::reformed);
    REQUIRE(over.force >= T(0));  // re-formed contacts carry no adhesion
}

}  // namespace

TEMPLATE_TEST_CASE("unloading_branch: the reported landmarks are where evaluate() finds them",
                   "[contact][elastic_plastic_adhesive][unloading_branch]", float, double) {
    using T = TestType;
    for (const T w : {T(0.5), T(50), T(0)}) {
        check_against_the_law<T, AdhesionModel::paper>(w);
        check_against_the_law<T, AdhesionModel::displacement_consistent>(w);
        check_against_the_law<T, AdhesionModel::none>(w);
    }
}

TEST_CASE("unloading_branch: the query leaves the history alone and needs a plastic past",
          "[contact][elastic_plastic_adhesive][unloading_branch]") {
    const ElasticPlasticAdhesive<double> law;
    const Loaded<double> contact(law, 0.5);
    // A fresh plastic history (no unloading yet) and one partly unloaded, Eq. 13 not yet settled.
    auto unloading = contact.plastic;
    REQUIRE(law.evaluate(contact.h0 * 0.9999, contact.pair, unloading).state == NormalState::unloading);
    for (const auto& history : {contact.plastic, unloading}) {
        const auto before = history;
        (void)law.unloading_branch(contact.pair, history);
        INFO("state " << powdem::to_string(history.state));
        REQUIRE(same_history(history, before));
    }
    // An elastic (never plastic) contact has no unloading branch.
    ElasticPlasticHistory<double> elastic;
    REQUIRE(law.evaluate(0.01 * contact.h0, contact.pair, elastic).state == NormalState::elastic);
    try {
        (void)law.unloading_branch(contact.pair, elastic);
        FAIL("no exception for a never-plastic history");
    } catch (const powdem::invalid_parameter& e) {
        const std::string what = e.what();
        INFO(what);
        REQUIRE(what.find("max_indentation = 0") != std::string::npos);
    }
}

TEMPLATE_TEST_CASE("unloading_branch: sample_overlaps resolves the tensile part down to the pull-off load",
                   "[contact][elastic_plastic_adhesive][unloading_branch]", float, double) {
    using T = TestType;
    constexpr int points = 100;
    for (const T w : {T(0.5), T(50)}) {
        const ElasticPlasticAdhesive<T> law;
        const Loaded<T> contact(law, w);
        const auto b = law.unloading_branch(contact.pair, contact.plastic);
        auto overlaps = b.sample_overlaps(points);
        INFO("w = " << w << ", c = " << b.adhesion_parameter);
        // points + 1 over the whole branch, points + 1 over the tensile part, one past the snap.
        REQUIRE(overlaps.size() == std::size_t(2 * points + 3));
        REQUIRE(*std::max_element(overlaps.begin(), overlaps.end()) == contact.h0);
        std::sort(overlaps.begin(), overlaps.end(), std::greater<>());
        auto history = contact.plastic;
        const auto samples = harness::drive_from(law, contact.pair, std::span<const T>(overlaps), history);
        const auto tensile = std::count_if(samples.begin(), samples.end(), [](const auto& s) {
            return s.state == NormalState::unloading && s.force < T(0);
        });
        // The tensile-part samples are uniform in x from 5 % above Eq. 20's x0 down to the snap:
        // those below x0 are tensile (one may sit on the boundary).
        const T x0 = b.zero_load_radius_ratio.value();
        const T x_snap = b.detach_radius_ratio;
        const double below_x0 = points * double((x0 - x_snap) / (T(1.05) * x0 - x_snap));
        INFO(tensile << " tensile samples, " << below_x0 << " expected from the tensile part alone");
        REQUIRE(double(tensile) >= below_x0 - 1);
        REQUIRE(below_x0 > 0.5 * points);  // most of them: the sampling does resolve the tensile part
        // The last sample (just past the snap) is detached; the one at x_detach itself sits on the
        // boundary and may go either way.
        REQUIRE(samples.back().state == NormalState::detached);
        const auto attached = std::find_if(samples.rbegin(), samples.rend(),
                                           [](const auto& s) { return s.state == NormalState::unloading; });
        REQUIRE(attached - samples.rbegin() <= 2);
        const auto& last = *attached;
        // The last attached sample is a relative 1e-9 above x_snap (float: 1e4 eps), where the load
        // is stationary: it is the pull-off load to the rounding of the snap test above.
        const T tol = contact.resolution(law) + T(64) * eps<T> / (x_snap * x_snap) * std::abs(b.pull_off_load);
        INFO("last attached N = " << last.force << " N, pull-off load " << b.pull_off_load << " N");
        REQUIRE(std::abs(last.force - b.pull_off_load) <= tol);
    }
    const ElasticPlasticAdhesive<T, AdhesionModel::none> cohesionless;
    const Loaded<T> contact(cohesionless, T(0.5));
    REQUIRE(cohesionless.unloading_branch(contact.pair, contact.plastic).sample_overlaps(10).size() == 11);
    REQUIRE_THROWS_AS(cohesionless.unloading_branch(contact.pair, contact.plastic).sample_overlaps(0), powdem::invalid_parameter);
}

TEST_CASE("to_string(AdhesionModel) names the enumerator", "[contact][elastic_plastic_adhesive]") {
    REQUIRE(powdem::to_string(AdhesionModel::none) == "none");
    REQUIRE(powdem::to_string(AdhesionModel::paper) == "paper");
    REQUIRE(powdem::to_string(AdhesionModel::displacement_consistent) == "displacement_consistent");
}

TEMPLATE_TEST_CASE("normalised_unloading_curve: Eq. 12 against Eq. 10 from x = 1 down to the snap",
                   "[contact][mesarovic_johnson][unloading_branch]", float, double) {
    using T = TestType;
    using LD = long double;
    constexpr int points = 200;
    for (const T c : {T(0), T(0.01), T(0.1), T(0.6)}) {
        const auto curve = powdem::normalised_unloading_curve(c, points);
        INFO("c = " << c << ", " << curve.size() << " points");
        REQUIRE(curve.front().radius_ratio == T(1));
        LD worst = 0;
        for (std::size_t i = 0; i < curve.size(); ++i) {
            const auto& p = curve[i];
            if (i > 0) REQUIRE(p.radius_ratio < curve[i - 1].radius_ratio);  // falling, no repeats
            // Eq. 12 in long double from the independent segment series; the float/double terms are
            // O(1) (segment <= pi/2, adhesion term <= 4 sqrt(c)), so a few eps absolute.
            const LD x = p.radius_ratio;
            const LD eq12 = 2 / std::numbers::pi_v<LD> * powdem_test::segment_reference(x) -
                            4 * std::sqrt((1 - 2 / std::numbers::pi_v<LD>) * LD(c) / std::numbers::pi_v<LD>) * x * std::sqrt(x);
            worst = std::max(worst, std::abs(LD(p.load_ratio) - eq12));
            REQUIRE(std::abs(LD(p.recovered_ratio) - std::sqrt((1 - x) * (1 + x))) <= 4 * eps<T>);
        }
        INFO("max |N/N0 - Eq. 12| = " << double(worst));
        REQUIRE(worst <= 16 * eps<T>);
        if (c == T(0)) {
            // Cohesionless: points + 1 uniform in x from 1 to 0, never tensile.
            REQUIRE(curve.size() == std::size_t(points + 1));
            REQUIRE(curve.back().radius_ratio == T(0));
            REQUIRE(curve.back().load_ratio == T(0));
            continue;
        }
        // The last point is the snap, where the tensile load is largest (Eq. 13 is dN/da = 0).
        const T x_snap = powdem::snap_radius_ratio(c);
        REQUIRE(curve.back().radius_ratio == x_snap);
        const auto lowest = std::min_element(curve.begin(), curve.end(),
                                             [](const auto& a, const auto& b) { return a.load_ratio < b.load_ratio; });
        // Within a step of the snap the load differs from its minimum by N'' dx^2 / 2 (N'' < 2 N0 here).
        const T dx = (T(1) - x_snap) / T(points);
        REQUIRE(curve.back().load_ratio <= lowest->load_ratio + dx * dx);
        const auto tensile = std::count_if(curve.begin(), curve.end(), [](const auto& p) { return p.load_ratio < T(0); });
        INFO(tensile << " tensile points");
        if (const auto x0 = powdem::zero_load_radius_ratio(c)) {
            // points + 1 more over the tensile part (from 1.05 x0 to the snap): all but those above x0 tensile.
            REQUIRE(double(tensile) >= points * double((*x0 - x_snap) / (T(1.05) * *x0 - x_snap)) - 1);
        } else {
            // c > 0.540: tensile already at x = 1 (Eq. 20 has no root); both sets span [x_snap, 1].
            REQUIRE(curve.front().load_ratio < T(0));
            REQUIRE(curve.size() == std::size_t(points + 1));
            REQUIRE(tensile == points + 1);
        }
    }
    REQUIRE_THROWS_AS(powdem::normalised_unloading_curve(T(-0.1), points), powdem::invalid_parameter);
    REQUIRE_THROWS_AS(powdem::normalised_unloading_curve(T(0.1), 0), powdem::invalid_parameter);
}
