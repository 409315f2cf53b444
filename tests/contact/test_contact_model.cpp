// ContactModel: a normal law composed with a tangential law. What a scene does not use costs no
// history; the composed forces are the separate laws' forces; the stiffness is the larger one; and a
// user's own law (here a linear spring with cohesion acting at a distance) composes like powdem's.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
#include <vector>

#include "powdem/contact/concepts.hpp"
#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/law_test_harness.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/contact/no_law.hpp"
#include "powdem/contact/pair_properties.hpp"

namespace {

using powdem::ContactForce;
using powdem::ContactKinematics;
using powdem::ContactModel;
using powdem::CoulombFriction;
using powdem::ElasticPlasticAdhesive;
using powdem::ElasticPlasticHistory;
using powdem::Hertz;
using powdem::NoNormalForce;
using powdem::NormalResponse;
using powdem::NormalState;
using powdem::NoTangentialForce;
using powdem::PairProperties;
using powdem::TangentialSpring;
using powdem::Vector3;
namespace harness = powdem::harness;

template <class T>
PairProperties<T> fig3_pair() {
    return powdem::make_pair_properties(powdem::fig3_material<T>(), T(150e-6), T(150e-6));
}

// A user's own normal law: a linear spring with a cohesive tail reaching a gap `range` beyond
// contact, N = k h - f for h >= 0 and N = -f (1 + h / range) for -range < h < 0 (continuous, zero
// at h = -range). It remembers the deepest overlap, only to show that a user's history composes.
template <class T>
struct LinearCohesiveSpring {
    using scalar_type = T;
    struct history_type {
        T deepest{};
        static constexpr bool swap_symmetric = true;  // a scalar: nothing to reverse on re-numbering
        [[nodiscard]] bool active() const noexcept { return deepest > T(0); }
    };
    T stiffness_value;  // k, N/m
    T cohesion;         // f, N
    T range;            // m

    NormalResponse<T> evaluate(T h, const PairProperties<T>& pair, history_type& history) const noexcept {
        history.deepest = std::max(history.deepest, h);
        if (!(h > -range)) return {T(0), T(0), NormalState::separated};
        const T force = h >= T(0) ? stiffness_value * h - cohesion : -cohesion * (T(1) + h / range);
        // A nominal contact radius that opens with the cohesive zone, so that friction can act.
        return {force, std::sqrt(pair.effective_radius * (h + range)), NormalState::elastic};
    }
    T stiffness(T, const PairProperties<T>&, const history_type&) const noexcept {
        return std::max(stiffness_value, cohesion / range);
    }
    T interaction_range(const PairProperties<T>&) const noexcept { return range; }
};

// Not laws: one without an interaction range, one whose history is not trivially copyable.
template <class T>
struct NoRange {
    using scalar_type = T;
    using history_type = powdem::NoHistory;
    NormalResponse<T> evaluate(T, const PairProperties<T>&, history_type&) const noexcept { return {}; }
    T stiffness(T, const PairProperties<T>&, const history_type&) const noexcept { return T(0); }
};
template <class T>
struct HeapHistory {
    using scalar_type = T;
    using history_type = std::vector<T>;
    NormalResponse<T> evaluate(T, const PairProperties<T>&, history_type&) const noexcept { return {}; }
    T stiffness(T, const PairProperties<T>&, const history_type&) const noexcept { return T(0); }
    T interaction_range(const PairProperties<T>&) const noexcept { return T(0); }
};

// Field by field (padding bytes carry no meaning).
template <class T>
bool same_history(const ElasticPlasticHistory<T>& a, const ElasticPlasticHistory<T>& b) {
    return a.max_indentation == b.max_indentation && a.adhesion_parameter == b.adhesion_parameter &&
           a.detach_radius_ratio == b.detach_radius_ratio && a.touch_indentation == b.touch_indentation &&
           a.state == b.state && a.detachment_exact == b.detachment_exact;
}

// A path of overlaps with tangential motion and a slowly turning normal: load, unload through the
// snap, reload past h0. Tangential increments large enough to slide now and then.
template <class T>
std::vector<ContactKinematics<T>> contact_path(T h0, int n) {
    std::vector<ContactKinematics<T>> path;
    const std::vector<T> waypoints{T(0), h0, T(0.8) * h0, T(1.1) * h0, T(0)};
    const auto overlaps = harness::piecewise_linear_path<T>(waypoints, n);
    for (std::size_t i = 0; i < overlaps.size(); ++i) {
        const T angle = T(1e-3) * T(i);
        ContactKinematics<T> k;
        k.overlap = overlaps[i];
        k.normal = Vector3<T>(std::cos(angle), std::sin(angle), 0);
        k.tangential_increment = Vector3<T>(T(0), T(0), T(2e-9) * std::sin(T(0.01) * T(i))) + T(1e-10) * k.normal;
        path.push_back(k);
    }
    return path;
}

}  // namespace

TEMPLATE_TEST_CASE("ContactModel: a scene without friction or plasticity keeps no history",
                   "[contact][contact_model]", float, double) {
    using T = TestType;
    using Plain = ContactModel<Hertz<T>>;
    STATIC_REQUIRE(std::is_same_v<typename Plain::tangential_law, NoTangentialForce<T>>);
    STATIC_REQUIRE(!Plain::has_tangential);
    STATIC_REQUIRE(std::is_empty_v<typename Plain::history_type>);
    STATIC_REQUIRE(std::is_trivially_copyable_v<typename Plain::history_type>);

    // Each part takes only the room it needs.
    using Adhesive = ContactModel<ElasticPlasticAdhesive<T>>;
    STATIC_REQUIRE(!Adhesive::has_tangential);
    STATIC_REQUIRE(sizeof(typename Adhesive::history_type) == sizeof(ElasticPlasticHistory<T>));
    using Frictional = ContactModel<Hertz<T>, CoulombFriction<T>>;
    STATIC_REQUIRE(Frictional::has_tangential);
    STATIC_REQUIRE(sizeof(typename Frictional::history_type) == sizeof(TangentialSpring<T>));
    using Full = ContactModel<ElasticPlasticAdhesive<T>, CoulombFriction<T>>;
    STATIC_REQUIRE(Full::has_tangential);
    STATIC_REQUIRE(std::is_same_v<decltype(std::declval<typename Full::history_type>().normal), ElasticPlasticHistory<T>>);
    STATIC_REQUIRE(std::is_same_v<decltype(std::declval<typename Full::history_type>().tangential), TangentialSpring<T>>);
    STATIC_REQUIRE(std::is_trivially_copyable_v<typename Full::history_type>);

    // The empty model still works: Hertz force, no tangential force.
    const auto pair = fig3_pair<T>();
    const Plain model;
    typename Plain::history_type history;
    ContactKinematics<T> k;
    k.overlap = T(1e-7);
    k.tangential_increment = Vector3<T>(0, T(1e-9), 0);
    const ContactForce<T> f = model.evaluate(k, pair, history);
    REQUIRE(f.normal.force == Hertz<T>::force(k.overlap, pair));
    REQUIRE(f.tangential.isZero(0));
    REQUIRE(model.interaction_range(pair) == T(0));
}

TEMPLATE_TEST_CASE("ContactModel: composed forces equal the separate laws' forces",
                   "[contact][contact_model]", float, double) {
    using T = TestType;
    const auto pair = fig3_pair<T>();
    const ElasticPlasticAdhesive<T> normal_law;
    const CoulombFriction<T> friction(T(0.1));
    const ContactModel<ElasticPlasticAdhesive<T>, CoulombFriction<T>> model(normal_law, friction);
    typename decltype(model)::history_type history;
    ElasticPlasticHistory<T> normal_history;
    TangentialSpring<T> spring;
    int sliding = 0, states_seen = 0;
    NormalState last = NormalState::separated;
    for (const auto& k : contact_path(T(0.15) * T(150e-6), 400)) {
        const ContactForce<T> f = model.evaluate(k, pair, history);
        const NormalResponse<T> n = normal_law.evaluate(k.overlap, pair, normal_history);
        const Vector3<T> t = friction.evaluate(k.normal, k.tangential_increment, n, pair, spring);
        INFO("h = " << k.overlap << ", state " << powdem::to_string(n.state));
        // The same calls in the same order: identical results, not merely close.
        REQUIRE(f.normal.force == n.force);
        REQUIRE(f.normal.contact_radius == n.contact_radius);
        REQUIRE(f.normal.state == n.state);
        REQUIRE(f.tangential == t);
        REQUIRE(same_history(history.normal, normal_history));
        REQUIRE(history.tangential.elongation == spring.elongation);
        // Newton's third law is the caller's: on the first particle, -N n + T.
        REQUIRE(f.on_first(k.normal) == (-n.force * k.normal + t).eval());
        if (t.norm() > T(0) && t.norm() >= friction.sliding_limit(n.force) * (T(1) - T(1e-5))) ++sliding;
        if (n.state != last) ++states_seen;
        last = n.state;
    }
    REQUIRE(sliding > 0);       // the path slides now and then ...
    REQUIRE(states_seen >= 5);  // ... and visits elastic, plastic, unloading, detached, plastic again
}

TEMPLATE_TEST_CASE("ContactModel: the stiffness is the larger of the two and does not advance the state",
                   "[contact][contact_model]", float, double) {
    using T = TestType;
    const auto pair = fig3_pair<T>();
    const T h0 = T(0.15) * T(150e-6);
    for (const T ratio : {T(0.2), T(3)}) {  // tangential softer, then stiffer, than the normal law
        const ElasticPlasticAdhesive<T> normal_law;
        const CoulombFriction<T> friction(T(0.1), ratio);
        const ContactModel<ElasticPlasticAdhesive<T>, CoulombFriction<T>> model(normal_law, friction);
        typename decltype(model)::history_type history;
        for (const T h : {T(0.5e-6), h0, T(0.95) * h0}) {  // elastic, plastic, unloading
            ContactKinematics<T> k;
            k.overlap = h;
            (void)model.evaluate(k, pair, history);
            // Query at the same overlap and at one beyond h0: neither may change the history.
            for (const T query : {h, T(1.2) * h0}) {
                const auto before = history;
                const T stiffness = model.stiffness(query, pair, history);
                auto scratch = history.normal;
                const T kn = normal_law.stiffness(query, pair, history.normal);
                const T kt = friction.stiffness(normal_law.evaluate(query, pair, scratch), pair);
                INFO("ratio " << ratio << ", h = " << h << ", query " << query << ": k = " << stiffness << ", kn = " << kn
                              << ", kt = " << kt);
                REQUIRE(stiffness == std::max(kn, kt));
                REQUIRE(same_history(before.normal, history.normal));
                REQUIRE(before.tangential.elongation == history.tangential.elongation);
            }
        }
    }
    // Without friction, the normal stiffness alone.
    const ContactModel<Hertz<T>> hertz;
    typename ContactModel<Hertz<T>>::history_type none;
    REQUIRE(hertz.stiffness(T(1e-6), pair, none) == Hertz<T>{}.stiffness(T(1e-6), pair, powdem::NoHistory{}));
}

TEMPLATE_TEST_CASE("ContactModel: a user's own law with an interaction range composes",
                   "[contact][contact_model]", float, double) {
    using T = TestType;
    using User = LinearCohesiveSpring<T>;
    STATIC_REQUIRE(powdem::NormalLaw<User>);
    STATIC_REQUIRE(!powdem::NormalLaw<NoRange<T>>);
    STATIC_REQUIRE(!powdem::NormalLaw<HeapHistory<T>>);
    STATIC_REQUIRE(powdem::NormalLaw<NoNormalForce<T>>);
    STATIC_REQUIRE(powdem::TangentialLaw<NoTangentialForce<T>>);

    const auto pair = fig3_pair<T>();
    const User user{T(1e6), T(0.05), T(1e-7)};
    const CoulombFriction<T> friction(T(0.3));
    const ContactModel<User, CoulombFriction<T>> model(user, friction);
    REQUIRE(model.interaction_range(pair) == T(1e-7));  // sets the neighbour cutoff

    typename decltype(model)::history_type history;
    typename User::history_type own;
    TangentialSpring<T> spring;
    const Vector3<T> n = Vector3<T>::UnitZ();
    const auto overlaps = harness::piecewise_linear_path<T>(std::vector<T>{T(-2e-7), T(1e-7), T(-0.5e-7), T(-2e-7)}, 300);
    bool pulled_at_a_distance = false;
    for (const T h : overlaps) {
        ContactKinematics<T> k;
        k.overlap = h;
        k.normal = n;
        k.tangential_increment = Vector3<T>(T(1e-10), 0, 0);
        const auto f = model.evaluate(k, pair, history);
        const auto expected = user.evaluate(h, pair, own);
        const Vector3<T> t = friction.evaluate(n, k.tangential_increment, expected, pair, spring);
        INFO("h = " << h << ": N = " << f.normal.force);
        REQUIRE(f.normal.force == expected.force);
        REQUIRE(f.tangential == t);
        REQUIRE(history.normal.deepest == own.deepest);
        if (h < T(0) && f.normal.force < T(0)) pulled_at_a_distance = true;
        if (!(h > -user.range)) REQUIRE(f.normal.force == T(0));
    }
    REQUIRE(pulled_at_a_distance);
    REQUIRE(history.normal.deepest == *std::max_element(overlaps.begin(), overlaps.end()));

    // The harness accepts it like any powdem law: continuous, and conservative over a closed cycle.
    const auto samples = harness::drive(user, pair, std::span<const T>(overlaps));
    const T tolerance = 64 * std::numeric_limits<T>::epsilon() * user.cohesion;  // rounding of N-sized terms
    REQUIRE(harness::force_discontinuities<T>(samples, T(0), tolerance).empty());
    const T work = harness::work_done_on_contact<T>(samples);
    INFO("W = " << work << " J, bound " << harness::work_quadrature_bound<T>(samples));
    // Trapezoids are exact on the linear pieces; only the step over the kink at h = 0 errs, within
    // the quadrature bound.
    REQUIRE(std::abs(work) <= harness::work_quadrature_bound<T>(samples));
}

TEMPLATE_TEST_CASE("ContactModel: either part may be the empty law", "[contact][contact_model]", float, double) {
    using T = TestType;
    const auto pair = fig3_pair<T>();
    // Friction without a normal law: never in touch, so never a tangential force.
    using FrictionOnly = ContactModel<NoNormalForce<T>, CoulombFriction<T>>;
    STATIC_REQUIRE(FrictionOnly::has_tangential);
    STATIC_REQUIRE(sizeof(typename FrictionOnly::history_type) == sizeof(TangentialSpring<T>));
    const FrictionOnly model(NoNormalForce<T>{}, CoulombFriction<T>(T(0.1)));
    typename FrictionOnly::history_type history;
    ContactKinematics<T> k;
    k.overlap = T(1e-6);
    k.tangential_increment = Vector3<T>(0, T(1e-9), 0);
    const auto f = model.evaluate(k, pair, history);
    REQUIRE(f.normal.force == T(0));
    REQUIRE(f.tangential.isZero(0));
    REQUIRE(model.stiffness(k.overlap, pair, history) == T(0));
    // And neither: a model that does nothing and holds nothing.
    using Nothing = ContactModel<NoNormalForce<T>>;
    STATIC_REQUIRE(std::is_empty_v<typename Nothing::history_type>);
    typename Nothing::history_type empty;
    REQUIRE(Nothing{}.evaluate(k, pair, empty).on_first(k.normal).isZero(0));
}
