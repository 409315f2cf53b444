// A user's normal law with a non-trivial history (plastic_set_spring.hpp, written from the
// documented requirements alone) against the concepts: NormalLaw and ContactHistory accept it, and
// reject each variant that misses one documented member; ContactModel composes it with friction
// and gives its closed form. Running it in the engine: tests/simulation/test_user_law_in_engine.cpp.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <vector>

#include "plastic_set_spring.hpp"
#include "powdem/contact/concepts.hpp"
#include "powdem/contact/contact_history.hpp"
#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/contact/pair_properties.hpp"

using namespace powdem;
using user_law::PlasticSetSpring;

namespace {

using T = double;
using Good = PlasticSetSpring<T>;
using GoodHistory = Good::history_type;

// Histories that miss one requirement each.
struct HistoryWithoutActive {  // neither active() nor ==: may a store drop it?
    T max_overlap{};
    static constexpr bool swap_symmetric = true;
};
struct HistoryWithoutSwap {  // no swap_roles(), no swap_symmetric: what happens on re-numbering?
    T max_overlap{};
    [[nodiscard]] bool active() const noexcept { return max_overlap > T(0); }
};
struct HistoryNotTrivial {  // a user destructor: not trivially copyable
    T max_overlap{};
    static constexpr bool swap_symmetric = true;
    [[nodiscard]] bool active() const noexcept { return max_overlap > T(0); }
    ~HistoryNotTrivial() {}
};
struct HistoryNoDefault {  // no default state for a new pair
    explicit HistoryNoDefault(T h) : max_overlap(h) {}
    T max_overlap;
    static constexpr bool swap_symmetric = true;
    [[nodiscard]] bool active() const noexcept { return max_overlap > T(0); }
};
struct HistoryComparable {  // == instead of active(): also valid
    T max_overlap{};
    static constexpr bool swap_symmetric = true;
    bool operator==(const HistoryComparable&) const = default;
};
struct HistoryOriented {  // swap_roles() instead of swap_symmetric: also valid
    T offset[3]{};
    [[nodiscard]] bool active() const noexcept { return offset[0] != 0 || offset[1] != 0 || offset[2] != 0; }
    void swap_roles() noexcept {
        for (T& o : offset) o = -o;
    }
};

// The law with one member taken away (or one history swapped in), each in turn.
template <class History>
struct WithHistory : Good {
    using history_type = History;
    NormalResponse<T> evaluate(T, const PairProperties<T>&, history_type&) const noexcept { return {}; }
    T stiffness(T, const PairProperties<T>&, const history_type&) const noexcept { return T(0); }
};
struct WithoutScalarType {
    using history_type = GoodHistory;
    NormalResponse<T> evaluate(T, const PairProperties<T>&, history_type&) const noexcept { return {}; }
    T stiffness(T, const PairProperties<T>&, const history_type&) const noexcept { return T(0); }
    T interaction_range(const PairProperties<T>&) const noexcept { return T(0); }
};
struct IntegerScalarType {
    using scalar_type = int;
    using history_type = GoodHistory;
};
struct WithoutHistoryType {
    using scalar_type = T;
    NormalResponse<T> evaluate(T, const PairProperties<T>&) const noexcept { return {}; }
    T stiffness(T, const PairProperties<T>&) const noexcept { return T(0); }
    T interaction_range(const PairProperties<T>&) const noexcept { return T(0); }
};
struct WithoutEvaluate {
    using scalar_type = T;
    using history_type = GoodHistory;
    T stiffness(T, const PairProperties<T>&, const history_type&) const noexcept { return T(0); }
    T interaction_range(const PairProperties<T>&) const noexcept { return T(0); }
};
struct ThrowingEvaluate {  // evaluate() without noexcept: the engine's force loop may not throw
    using scalar_type = T;
    using history_type = GoodHistory;
    NormalResponse<T> evaluate(T, const PairProperties<T>&, history_type&) const { return {}; }
    T stiffness(T, const PairProperties<T>&, const history_type&) const noexcept { return T(0); }
    T interaction_range(const PairProperties<T>&) const noexcept { return T(0); }
};
struct MutatingEvaluate {  // evaluate() not const: laws are shared by every contact
    using scalar_type = T;
    using history_type = GoodHistory;
    NormalResponse<T> evaluate(T, const PairProperties<T>&, history_type&) noexcept { return {}; }
    T stiffness(T, const PairProperties<T>&, const history_type&) const noexcept { return T(0); }
    T interaction_range(const PairProperties<T>&) const noexcept { return T(0); }
};
struct WrongResponse {  // evaluate() returning the force alone
    using scalar_type = T;
    using history_type = GoodHistory;
    T evaluate(T, const PairProperties<T>&, history_type&) const noexcept { return T(0); }
    T stiffness(T, const PairProperties<T>&, const history_type&) const noexcept { return T(0); }
    T interaction_range(const PairProperties<T>&) const noexcept { return T(0); }
};
struct WithoutStiffness {
    using scalar_type = T;
    using history_type = GoodHistory;
    NormalResponse<T> evaluate(T, const PairProperties<T>&, history_type&) const noexcept { return {}; }
    T interaction_range(const PairProperties<T>&) const noexcept { return T(0); }
};
struct WithoutRange {
    using scalar_type = T;
    using history_type = GoodHistory;
    NormalResponse<T> evaluate(T, const PairProperties<T>&, history_type&) const noexcept { return {}; }
    T stiffness(T, const PairProperties<T>&, const history_type&) const noexcept { return T(0); }
};
struct NotCopyable : Good {
    NotCopyable() : Good{T(1), T(2)} {}
    NotCopyable(const NotCopyable&) = delete;
};

// A tangential law missing its stiffness, and one whose evaluate() may throw.
struct FrictionWithoutStiffness {
    using scalar_type = T;
    using history_type = TangentialSpring<T>;
    Vector3<T> evaluate(const Vector3<T>&, const Vector3<T>&, const NormalResponse<T>&, const PairProperties<T>&,
                        history_type&) const noexcept {
        return Vector3<T>::Zero();
    }
};
struct ThrowingFriction {
    using scalar_type = T;
    using history_type = TangentialSpring<T>;
    Vector3<T> evaluate(const Vector3<T>&, const Vector3<T>&, const NormalResponse<T>&, const PairProperties<T>&,
                        history_type&) const {
        return Vector3<T>::Zero();
    }
    T stiffness(const NormalResponse<T>&, const PairProperties<T>&) const noexcept { return T(0); }
};

PairProperties<T> soft_pair() { return make_pair_properties(fig3_material<T>(), T(150e-6), T(150e-6)); }

}  // namespace

TEST_CASE("user law: the concepts accept a law with a plastic-set history", "[contact][concepts]") {
    STATIC_REQUIRE(ContactHistory<GoodHistory>);
    STATIC_REQUIRE(NormalLaw<Good>);
    STATIC_REQUIRE(detail::check_normal_law<Good>());
    // The other documented ways to meet the history requirements.
    STATIC_REQUIRE(ContactHistory<HistoryComparable>);
    STATIC_REQUIRE(ContactHistory<HistoryOriented>);
    STATIC_REQUIRE(ContactHistory<NoHistory>);
    STATIC_REQUIRE(NormalLaw<WithHistory<HistoryComparable>>);
    STATIC_REQUIRE(NormalLaw<WithHistory<HistoryOriented>>);
    // powdem's own laws and the model's combined history are models too.
    STATIC_REQUIRE(TangentialLaw<CoulombFriction<T>>);
    STATIC_REQUIRE(ContactHistory<ContactModel<Good, CoulombFriction<T>>::history_type>);
}

TEST_CASE("user law: the concepts reject a history missing any documented requirement", "[contact][concepts]") {
    STATIC_REQUIRE_FALSE(ContactHistory<HistoryWithoutActive>);
    STATIC_REQUIRE_FALSE(ContactHistory<HistoryWithoutSwap>);
    STATIC_REQUIRE_FALSE(ContactHistory<HistoryNotTrivial>);
    STATIC_REQUIRE_FALSE(ContactHistory<HistoryNoDefault>);
    STATIC_REQUIRE_FALSE(NormalLaw<WithHistory<HistoryWithoutActive>>);
    STATIC_REQUIRE_FALSE(NormalLaw<WithHistory<HistoryWithoutSwap>>);
    STATIC_REQUIRE_FALSE(NormalLaw<WithHistory<HistoryNotTrivial>>);
    STATIC_REQUIRE_FALSE(NormalLaw<WithHistory<std::vector<T>>>);
}

TEST_CASE("user law: the concepts reject a law missing any documented member", "[contact][concepts]") {
    STATIC_REQUIRE_FALSE(NormalLaw<WithoutScalarType>);
    STATIC_REQUIRE_FALSE(NormalLaw<IntegerScalarType>);
    STATIC_REQUIRE_FALSE(NormalLaw<WithoutHistoryType>);
    STATIC_REQUIRE_FALSE(NormalLaw<WithoutEvaluate>);
    STATIC_REQUIRE_FALSE(NormalLaw<ThrowingEvaluate>);
    STATIC_REQUIRE_FALSE(NormalLaw<MutatingEvaluate>);
    STATIC_REQUIRE_FALSE(NormalLaw<WrongResponse>);
    STATIC_REQUIRE_FALSE(NormalLaw<WithoutStiffness>);
    STATIC_REQUIRE_FALSE(NormalLaw<WithoutRange>);
    STATIC_REQUIRE_FALSE(NormalLaw<NotCopyable>);
    STATIC_REQUIRE_FALSE(TangentialLaw<FrictionWithoutStiffness>);
    STATIC_REQUIRE_FALSE(TangentialLaw<ThrowingFriction>);
    STATIC_REQUIRE_FALSE(TangentialLaw<Good>);  // a normal law is not a tangential one
    STATIC_REQUIRE_FALSE(NormalLaw<CoulombFriction<T>>);
}

TEST_CASE("user law: composed with friction, the model gives the law's closed form and keeps its set",
          "[contact][concepts]") {
    const Good law{T(2e5), T(8e5)};  // k1, k2 in N/m
    const ContactModel<Good, CoulombFriction<T>> model(law, CoulombFriction<T>(T(0.3)));
    const PairProperties<T> pair = soft_pair();
    ContactModel<Good, CoulombFriction<T>>::history_type history;
    REQUIRE_FALSE(history_is_active(history));
    const T peak = T(2e-6);
    ContactKinematics<T> k;
    for (int i = 1; i <= 10; ++i) {  // load to the peak
        k.overlap = peak * T(i) / T(10);
        const ContactForce<T> f = model.evaluate(k, pair, history);
        INFO("loading, h = " << k.overlap);
        REQUIRE(f.normal.force == law.loading_stiffness * k.overlap);  // N = k1 h, one product
        REQUIRE(f.normal.contact_radius == std::sqrt(pair.effective_radius * k.overlap));
    }
    REQUIRE(history.normal.max_overlap == peak);
    REQUIRE(history_is_active(history));
    // Unload half way: the stiffer line through (h_max, k1 h_max).
    k.overlap = T(0.9) * peak;
    const ContactForce<T> f = model.evaluate(k, pair, history);
    const T set = peak * (T(1) - law.loading_stiffness / law.unloading_stiffness);
    INFO("unloading, h = " << k.overlap << ", h_set = " << set);
    // The closed form written as the loading point plus the unloading slope, k1 h_max + k2 (h - h_max):
    // the same line in another order of operations, so a few ulps apart (1e-12 relative is ~4500 ulps).
    const T closed = law.loading_stiffness * peak + law.unloading_stiffness * (k.overlap - peak);
    REQUIRE(f.normal.force == Approx(closed).epsilon(1e-12));
    REQUIRE(f.normal.force < law.loading_stiffness * k.overlap);  // below the loading line: energy was dissipated
    // Back to a gap shallower than the set: open, and the set is remembered (history stays active).
    k.overlap = T(0.5) * set;
    const ContactForce<T> open = model.evaluate(k, pair, history);
    REQUIRE(open.normal.force == T(0));
    REQUIRE_FALSE(in_contact(open.normal.state));
    REQUIRE(history_is_active(history));
    REQUIRE(pair_needs_evaluation(T(-1e-6), model.interaction_range(pair), history));  // the gate keeps it
    // Re-numbering the pair changes nothing (swap_symmetric), but reverses the spring.
    history.tangential.elongation = {T(1e-9), T(0), T(0)};
    auto swapped = history;
    swapped.swap_roles();
    REQUIRE(swapped.normal.max_overlap == history.normal.max_overlap);
    REQUIRE(swapped.tangential.elongation[0] == -history.tangential.elongation[0]);
}

TEST_CASE("user law: a hard-hard pair takes no plastic set", "[contact][concepts]") {
    const Good law{T(2e5), T(8e5)};
    PairProperties<T> pair = soft_pair();
    pair.yield_stress = std::numeric_limits<T>::infinity();
    Good::history_type history;
    (void)law.evaluate(T(1e-6), pair, history);
    const NormalResponse<T> back = law.evaluate(T(0.5e-6), pair, history);
    INFO("N = " << back.force);
    // Unloading along k1 (h_set = h_max (1 - k1 / k1) = 0): the loading line itself, k1 (h - 0) = k1 h exactly.
    REQUIRE(back.force == law.loading_stiffness * T(0.5e-6));
}
