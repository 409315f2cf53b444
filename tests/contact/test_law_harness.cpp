// powdem::harness, the contact-law test harness users run on their own laws: that it drives a law
// faithfully, that its checks pass a sound law AND fail a broken one (an undocumented force step, a
// lying stiffness bound, an energy-creating law, a hysteretic "elastic" branch, friction without a
// Coulomb cap), and that it rejects bad arguments.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include "powdem/contact/concepts.hpp"
#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/law_test_harness.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/contact/pair_properties.hpp"

namespace {

using powdem::Hertz;
using powdem::NormalResponse;
using powdem::NormalState;
using powdem::PairProperties;
using powdem::Vector3;
namespace harness = powdem::harness;

template <class T>
constexpr T eps = std::numeric_limits<T>::epsilon();

template <class T>
PairProperties<T> fig3_pair() {
    return powdem::make_pair_properties(powdem::fig3_material<T>(), T(150e-6), T(150e-6));
}

// Broken on purpose: Hertz with an undocumented force step of `step` newtons beyond `at`.
template <class T>
struct SteppedHertz {
    using scalar_type = T;
    using history_type = powdem::NoHistory;
    T at;
    T step;
    NormalResponse<T> evaluate(T h, const PairProperties<T>& pair, history_type& none) const noexcept {
        auto r = Hertz<T>{}.evaluate(h, pair, none);
        if (h > at) r.force += step;
        return r;
    }
    T stiffness(T h, const PairProperties<T>& pair, const history_type& none) const noexcept {
        return Hertz<T>{}.stiffness(h, pair, none);
    }
    T interaction_range(const PairProperties<T>&) const noexcept { return T(0); }
};

// Broken on purpose: honest force, but a stiffness bound half the true slope (a time step twice too long).
template <class T>
struct UnderstatedHertz {
    using scalar_type = T;
    using history_type = powdem::NoHistory;
    NormalResponse<T> evaluate(T h, const PairProperties<T>& pair, history_type& none) const noexcept {
        return Hertz<T>{}.evaluate(h, pair, none);
    }
    T stiffness(T h, const PairProperties<T>& pair, const history_type& none) const noexcept {
        return Hertz<T>{}.stiffness(h, pair, none) / T(2);
    }
    T interaction_range(const PairProperties<T>&) const noexcept { return T(0); }
};

// A linear spring that loads with stiffness k_load and unloads with k_unload (it remembers the last
// overlap). k_unload < k_load dissipates; k_unload > k_load creates energy: broken on purpose.
template <class T>
struct BilinearSpring {
    using scalar_type = T;
    struct history_type {
        T previous{};
        static constexpr bool swap_symmetric = true;  // a scalar: nothing to reverse on re-numbering
        [[nodiscard]] bool active() const noexcept { return previous != T(0); }
    };
    T k_load;
    T k_unload;
    NormalResponse<T> evaluate(T h, const PairProperties<T>&, history_type& history) const noexcept {
        const bool loading = h >= history.previous;
        history.previous = h;
        if (!(h > T(0))) return {T(0), T(0), NormalState::separated};
        return {(loading ? k_load : k_unload) * h, T(1e-6), NormalState::elastic};
    }
    T stiffness(T, const PairProperties<T>&, const history_type&) const noexcept { return std::max(k_load, k_unload); }
    T interaction_range(const PairProperties<T>&) const noexcept { return T(0); }
};

// Broken on purpose: a sticking spring that never slides, though it publishes a Coulomb limit.
template <class T>
struct UncappedFriction {
    using scalar_type = T;
    using history_type = powdem::TangentialSpring<T>;
    T mu;
    T sliding_limit(T normal_force) const noexcept { return mu * std::abs(normal_force); }
    T stiffness(const NormalResponse<T>& normal, const PairProperties<T>& pair) const noexcept {
        return T(2) * pair.effective_modulus * normal.contact_radius;
    }
    Vector3<T> evaluate(const Vector3<T>& n, const Vector3<T>& increment, const NormalResponse<T>& normal,
                        const PairProperties<T>& pair, history_type& history) const noexcept {
        auto xi = history.vector();
        xi += increment - n.dot(increment) * n;
        return -stiffness(normal, pair) * xi;
    }
};

}  // namespace

TEMPLATE_TEST_CASE("harness: piecewise_linear_path has the documented endpoints and counts", "[contact][harness]",
                   float, double) {
    using T = TestType;
    const std::vector<T> waypoints{T(0), T(1e-6), T(-0.5e-6), T(2e-6)};
    for (const int n : {1, 2, 7, 100}) {
        const auto path = harness::piecewise_linear_path<T>(waypoints, n);
        INFO("points per segment " << n);
        REQUIRE(path.size() == 1 + 3 * std::size_t(n));  // the first waypoint once, then n per segment
        for (std::size_t s = 0; s < waypoints.size(); ++s) {
            // Every n-th point is the next waypoint (a + (b - a) rounds to within an ulp of b).
            const T expected = waypoints[s];
            REQUIRE(std::abs(path[s * n] - expected) <= eps<T> * T(2e-6));
        }
        for (std::size_t s = 0; s + 1 < waypoints.size(); ++s) {
            const T a = waypoints[s], b = waypoints[s + 1];
            for (int i = 1; i <= n; ++i) {
                const T h = path[s * n + i];
                // Equal steps along the segment, monotone from a to b.
                REQUIRE(std::abs(h - (a + (b - a) * T(i) / T(n))) <= 2 * eps<T> * T(2e-6));
                REQUIRE((h - path[s * n + i - 1]) * (b - a) > T(0));
            }
        }
    }
    // Two waypoints, one point per segment: just the waypoints.
    const auto two = harness::piecewise_linear_path<T>(std::vector<T>{T(3), T(5)}, 1);
    REQUIRE(two == std::vector<T>{T(3), T(5)});
}

TEMPLATE_TEST_CASE("harness: bad arguments throw invalid_parameter naming them", "[contact][harness]", float, double) {
    using T = TestType;
    const std::vector<T> none;
    const std::vector<T> one{T(1)};
    const std::vector<T> two{T(0), T(1)};
    REQUIRE_THROWS_AS(harness::piecewise_linear_path<T>(none, 10), powdem::invalid_parameter);
    REQUIRE_THROWS_WITH(harness::piecewise_linear_path<T>(one, 10), Catch::Contains("waypoints") && Catch::Contains("got 1"));
    for (const int n : {0, -3}) {
        INFO("points_per_segment = " << n);
        REQUIRE_THROWS_AS(harness::piecewise_linear_path<T>(two, n), powdem::invalid_parameter);
        REQUIRE_THROWS_WITH(harness::piecewise_linear_path<T>(two, n), Catch::Contains("points_per_segment") &&
                                                                            Catch::Contains(std::to_string(n)));
    }
}

// Gaps found while writing these tests (see the report): a NaN waypoint gives a NaN path, and a NaN
// tolerance makes force_discontinuities report nothing (every comparison with NaN is false), so a
// broken law passes silently. Both should be rejected like the other bad arguments.
TEMPLATE_TEST_CASE("harness: non-finite waypoints and tolerances are rejected", "[contact][harness]", float,
                   double) {
    using T = TestType;
    const T nan = std::numeric_limits<T>::quiet_NaN();
    CHECK_THROWS_AS(harness::piecewise_linear_path<T>(std::vector<T>{T(0), nan}, 10), powdem::invalid_parameter);
    CHECK_THROWS_AS(harness::piecewise_linear_path<T>(std::vector<T>{T(0), std::numeric_limits<T>::infinity()}, 10),
                    powdem::invalid_parameter);
    const auto pair = fig3_pair<T>();
    const SteppedHertz<T> broken{T(0.5e-6), T(0.1)};
    const auto samples = harness::drive(broken, pair, std::span<const T>(harness::piecewise_linear_path<T>(std::vector<T>{T(0), T(1e-6)}, 100)));
    CHECK_THROWS_AS(harness::force_discontinuities<T>(samples, nan, T(0)), powdem::invalid_parameter);
    CHECK_THROWS_AS(harness::force_discontinuities<T>(samples, T(0), nan), powdem::invalid_parameter);
    CHECK_THROWS_AS(harness::force_discontinuities<T>(samples, T(-1), T(0)), powdem::invalid_parameter);
    // Whatever the fix, a broken law must not pass silently: today a NaN tolerance reports nothing.
    bool caught = false;
    try {
        caught = !harness::force_discontinuities<T>(samples, nan, T(0)).empty();
    } catch (const powdem::invalid_parameter&) {
        caught = true;
    }
    CHECK(caught);
}

TEMPLATE_TEST_CASE("harness: drive evaluates the law along the path from the given history", "[contact][harness]",
                   float, double) {
    using T = TestType;
    const auto pair = fig3_pair<T>();
    const BilinearSpring<T> law{T(1e6), T(2e6)};
    const auto path = harness::piecewise_linear_path<T>(std::vector<T>{T(0), T(1e-6), T(0.5e-6)}, 10);
    const auto samples = harness::drive(law, pair, std::span<const T>(path));
    REQUIRE(samples.size() == path.size());
    typename BilinearSpring<T>::history_type history;  // a fresh contact, as drive's default
    for (std::size_t i = 0; i < path.size(); ++i) {
        const auto r = law.evaluate(path[i], pair, history);
        INFO("sample " << i);
        REQUIRE(samples[i].overlap == path[i]);
        REQUIRE(samples[i].force == r.force);
        REQUIRE(samples[i].contact_radius == r.contact_radius);
        REQUIRE(samples[i].state == r.state);
        REQUIRE(samples[i].stiffness == law.stiffness(path[i], pair, history));
    }
    // From a given history: a spring that "was" at 2 um starts by unloading.
    const std::vector<T> at{T(1e-6)};
    const auto resumed = harness::drive(law, pair, std::span<const T>(at), typename BilinearSpring<T>::history_type{T(2e-6)});
    REQUIRE(resumed.front().force == T(2e6) * T(1e-6));
}

TEMPLATE_TEST_CASE("harness: force_discontinuities passes a continuous law and catches an undocumented step",
                   "[contact][harness]", float, double) {
    using T = TestType;
    const auto pair = fig3_pair<T>();
    const auto path = harness::piecewise_linear_path<T>(std::vector<T>{T(0), T(1e-6), T(0)}, 1000);
    const T rounding = 64 * eps<T> * Hertz<T>::force(T(1e-6), pair);  // rounding of forces of this size

    // Hertz, with its honest stiffness 2 E a: nothing to report.
    const auto sound = harness::drive(Hertz<T>{}, pair, std::span<const T>(path));
    REQUIRE(harness::force_discontinuities<T>(sound, T(0), rounding).empty());

    // A step of 1% of the largest force at 0.6 um: caught on the way up and on the way down.
    const T step = T(0.01) * Hertz<T>::force(T(1e-6), pair);
    const SteppedHertz<T> broken{T(0.6e-6), step};
    const auto samples = harness::drive(broken, pair, std::span<const T>(path));
    const auto jumps = harness::force_discontinuities<T>(samples, T(0), rounding);
    REQUIRE(jumps.size() == 2);
    for (const auto& j : jumps) {
        const auto& p = samples[j.index - 1];
        const auto& q = samples[j.index];
        INFO("jump at h = " << j.overlap << " of " << j.jump << " N beyond the bound");
        REQUIRE(std::min(p.overlap, q.overlap) <= broken.at);  // the step lies inside the reported interval
        REQUIRE(std::max(p.overlap, q.overlap) > broken.at);
        REQUIRE(j.overlap == q.overlap);
        // jump = |dN| - bound, with |dN| the step plus the Hertz change over one path step.
        const T bound = std::max(p.stiffness, q.stiffness) * std::abs(q.overlap - p.overlap) + rounding;
        REQUIRE(std::abs(j.jump - (std::abs(q.force - p.force) - bound)) <= 4 * eps<T> * step);
        REQUIRE(j.jump > T(0.5) * step);
        REQUIRE(j.from == NormalState::elastic);
        REQUIRE(j.to == NormalState::elastic);
    }
    // A law that documents the jump passes it through the filter; a filter for other states does not.
    REQUIRE(harness::force_discontinuities<T>(samples, T(0), rounding, [](NormalState a, NormalState b) {
                return a == NormalState::elastic && b == NormalState::elastic;
            }).empty());
    REQUIRE(harness::force_discontinuities<T>(samples, T(0), rounding, [](NormalState a, NormalState) {
                return a == NormalState::plastic;
            }).size() == 2);
    // A tolerance larger than the step hides it (the user's choice of tolerance matters).
    REQUIRE(harness::force_discontinuities<T>(samples, T(0), T(2) * step).empty());
}

TEMPLATE_TEST_CASE("harness: force_discontinuities catches a stiffness bound that understates the slope",
                   "[contact][harness]", float, double) {
    using T = TestType;
    const auto pair = fig3_pair<T>();
    const auto path = harness::piecewise_linear_path<T>(std::vector<T>{T(0), T(1e-6)}, 500);
    const T rounding = 64 * eps<T> * Hertz<T>::force(T(1e-6), pair);
    const auto samples = harness::drive(UnderstatedHertz<T>{}, pair, std::span<const T>(path));
    const auto jumps = harness::force_discontinuities<T>(samples, T(0), rounding);
    // dN/dh = 2 E a but the law says E a: once the slope dominates rounding, every step is flagged.
    INFO(jumps.size() << " of " << samples.size() - 1 << " steps flagged");
    REQUIRE(jumps.size() > (samples.size() - 1) * 9 / 10);
}

TEMPLATE_TEST_CASE("harness: work_done_on_contact measures stored, dissipated and created work",
                   "[contact][harness]", float, double) {
    using T = TestType;
    const auto pair = fig3_pair<T>();
    const T top = T(1e-6);
    const int n = 1000;
    std::vector<T> path = harness::piecewise_linear_path<T>(std::vector<T>{T(0), top}, n);
    // Loading alone: trapezoids are exact for a linear spring, W = k h^2 / 2.
    const BilinearSpring<T> linear{T(1e6), T(1e6)};
    {
        const auto samples = harness::drive(linear, pair, std::span<const T>(path));
        const T work = harness::work_done_on_contact<T>(samples);
        REQUIRE(std::abs(work - T(1e6) * top * top / T(2)) <= 4 * T(n) * eps<T> * work);  // summation rounding
    }
    const auto down = harness::piecewise_linear_path<T>(std::vector<T>{top, T(0)}, n);
    path.insert(path.end(), down.begin() + 1, down.end());
    for (const T k_unload : {T(0.5e6), T(1e6), T(2e6)}) {
        const BilinearSpring<T> law{T(1e6), k_unload};
        const auto samples = harness::drive(law, pair, std::span<const T>(path));
        const T work = harness::work_done_on_contact<T>(samples);
        const T bound = harness::work_quadrature_bound<T>(samples);
        // Exactly (k_load - k_unload) top^2 / 2, but for the turn at the top, where the force jumps
        // within one step (the quadrature bound covers it), and summation rounding.
        const T expected = (T(1e6) - k_unload) * top * top / T(2);
        const T tolerance = bound + 8 * T(n) * eps<T> * T(1e6) * top * top;
        INFO("k_unload = " << k_unload << ": W = " << work << " J, expected " << expected << " J, bound " << bound);
        REQUIRE(std::abs(work - expected) <= tolerance);
        if (k_unload > T(1e6)) {
            REQUIRE(work < -tolerance);  // energy created: the passivity check fails, as it must
        } else if (k_unload < T(1e6)) {
            REQUIRE(work > tolerance);  // dissipative
        } else {
            REQUIRE(std::abs(work) <= tolerance);  // conservative
        }
    }
}

TEMPLATE_TEST_CASE("harness: work_quadrature_bound is J dh / 2 per step", "[contact][harness]", float, double) {
    using T = TestType;
    using Sample = harness::LawSample<T>;
    const std::vector<Sample> jump{Sample{T(0), T(0)}, Sample{T(1e-6), T(2)}};
    REQUIRE(harness::work_quadrature_bound<T>(jump) == T(2) * T(1e-6) / T(2));
    REQUIRE(harness::work_done_on_contact<T>(jump) == T(1) * T(1e-6));
    // On a smooth branch it is O(dh): halving the step halves it.
    const auto pair = fig3_pair<T>();
    T previous = 0;
    for (const int n : {100, 200, 400}) {
        const auto path = harness::piecewise_linear_path<T>(std::vector<T>{T(0), T(1e-6)}, n);
        const T bound = harness::work_quadrature_bound<T>(harness::drive(Hertz<T>{}, pair, std::span<const T>(path)));
        if (previous > 0) REQUIRE(previous / bound == Approx(2).epsilon(1e-3));  // exactly N(top) dh / 2
        previous = bound;
    }
}

TEMPLATE_TEST_CASE("harness: retrace_mismatch is zero on a reversible branch and catches hysteresis",
                   "[contact][harness]", float, double) {
    using T = TestType;
    const auto pair = fig3_pair<T>();
    const auto path = harness::piecewise_linear_path<T>(std::vector<T>{T(0.1e-6), T(1e-6)}, 200);
    REQUIRE(harness::retrace_mismatch(Hertz<T>{}, pair, std::span<const T>(path)) == T(0));
    REQUIRE(harness::retrace_mismatch(BilinearSpring<T>{T(1e6), T(1e6)}, pair, std::span<const T>(path)) == T(0));
    // Unloading stiffer than loading: backwards the force differs by (k_unload - k_load) h, largest at
    // the last point before the turn (the turning point itself is evaluated twice at the same h).
    const T mismatch = harness::retrace_mismatch(BilinearSpring<T>{T(1e6), T(3e6)}, pair, std::span<const T>(path));
    const T expected = T(2e6) * path[path.size() - 2];
    INFO("mismatch " << mismatch << " N, expected " << expected << " N");
    REQUIRE(std::abs(mismatch - expected) <= 4 * eps<T> * expected);
}

TEMPLATE_TEST_CASE("harness: coulomb_ratios passes CoulombFriction and catches a spring without a cap",
                   "[contact][harness]", float, double) {
    using T = TestType;
    const auto pair = fig3_pair<T>();
    const Vector3<T> n = Vector3<T>::UnitZ();
    std::vector<harness::TangentialStep<T>> steps;
    for (int i = 0; i < 200; ++i) {  // keep pushing the same way: a sound law must slide
        steps.push_back({NormalResponse<T>{T(5), T(50e-6), NormalState::plastic}, Vector3<T>(T(1e-8), 0, 0)});
    }
    const auto sound = harness::coulomb_ratios(powdem::CoulombFriction<T>(T(0.1)), pair, n, std::span<const harness::TangentialStep<T>>(steps));
    REQUIRE(*std::max_element(sound.begin(), sound.end()) <= T(1) + 4 * eps<T>);
    const auto broken = harness::coulomb_ratios(UncappedFriction<T>{T(0.1)}, pair, n, std::span<const harness::TangentialStep<T>>(steps));
    REQUIRE(*std::max_element(broken.begin(), broken.end()) > T(10));  // 200 steps of 0.07 N against 0.5 N
    // A force where the limit is zero is an infinite breach, no force there is none.
    const std::vector<harness::TangentialStep<T>> zero_load{{NormalResponse<T>{T(0), T(50e-6), NormalState::unloading}, Vector3<T>(T(1e-9), 0, 0)}};
    REQUIRE(std::isinf(harness::coulomb_ratios(UncappedFriction<T>{T(0.1)}, pair, n, std::span<const harness::TangentialStep<T>>(zero_load)).front()));
    REQUIRE(harness::coulomb_ratios(powdem::CoulombFriction<T>(T(0.1)), pair, n, std::span<const harness::TangentialStep<T>>(zero_load)).front() == T(0));
}

TEMPLATE_TEST_CASE("harness: drive_from continues from the caller's history and leaves the state reached in it",
                   "[contact][harness]", float, double) {
    using T = TestType;
    const auto pair = fig3_pair<T>();
    const BilinearSpring<T> law{T(1e6), T(2e6)};  // its force depends on the previous overlap
    const auto path = harness::piecewise_linear_path<T>(std::vector<T>{T(0), T(1e-6), T(0.5e-6), T(0.8e-6)}, 10);
    const auto whole = harness::drive(law, pair, std::span<const T>(path));
    // The same path in two pieces, the second starting where the first left the history.
    typename BilinearSpring<T>::history_type history;
    const std::size_t split = 15;  // on the unloading segment: the second piece must know it unloads
    auto pieces = harness::drive_from(law, pair, std::span<const T>(path).first(split), history);
    REQUIRE(history.previous == path[split - 1]);
    const auto rest = harness::drive_from(law, pair, std::span<const T>(path).subspan(split), history);
    pieces.insert(pieces.end(), rest.begin(), rest.end());
    REQUIRE(history.previous == path.back());
    REQUIRE(pieces.size() == whole.size());
    for (std::size_t i = 0; i < whole.size(); ++i) {
        INFO("sample " << i << " at h = " << path[i]);
        REQUIRE(pieces[i].force == whole[i].force);
        REQUIRE(pieces[i].state == whole[i].state);
        REQUIRE(pieces[i].stiffness == whole[i].stiffness);
    }
    // drive (by value) leaves the caller's history alone.
    typename BilinearSpring<T>::history_type kept{T(3e-6)};
    (void)harness::drive(law, pair, std::span<const T>(path), kept);
    REQUIRE(kept.previous == T(3e-6));
}

TEMPLATE_TEST_CASE("harness: segment_overlaps orders uniform steps and extra overlaps along the segment",
                   "[contact][harness]", float, double) {
    using T = TestType;
    const T resolution = T(1e-3);
    for (const bool descending : {false, true}) {
        const T begin = descending ? T(2) : T(1);
        const T end = descending ? T(1) : T(2);
        INFO((descending ? "descending" : "ascending") << " segment");
        // No extras: the uniform steps, h_begin excluded, h_end exactly last.
        const auto plain = harness::segment_overlaps<T>(begin, end, 4, {}, resolution);
        REQUIRE(plain.size() == 4);
        REQUIRE(plain.back() == end);
        REQUIRE(std::abs(plain.front() - (begin + (end - begin) / T(4))) <= 4 * eps<T>);
        // Extras: inside kept in order, outside dropped, within the resolution of a neighbour (or of
        // h_begin) dropped, and one within the resolution of h_end leaves h_end itself last.
        const T inward = end - begin;  // +1 or -1
        const std::vector<T> extra{T(1.1), T(0.5), T(2.5), T(1.8), T(1.25) + resolution / 2,
                                   begin + inward * resolution / 2, end - inward * resolution / 4};
        const auto h = harness::segment_overlaps<T>(begin, end, 4, extra, resolution);
        REQUIRE(h.back() == end);
        for (std::size_t i = 1; i < h.size(); ++i) {
            INFO("overlap " << i << " = " << h[i]);
            REQUIRE((descending ? h[i] < h[i - 1] : h[i] > h[i - 1]));
            REQUIRE(std::abs(h[i] - h[i - 1]) > resolution);
        }
        REQUIRE(std::abs(h.front() - begin) > resolution);
        const auto has = [&](T v) { return std::find(h.begin(), h.end(), v) != h.end(); };
        REQUIRE(has(T(1.1)));
        REQUIRE(has(T(1.8)));
        REQUIRE(!has(T(0.5)));
        REQUIRE(!has(T(2.5)));
        REQUIRE(has(T(1.25)) != has(T(1.25) + resolution / 2));  // near-duplicates: the first along the segment stays
        REQUIRE(h.size() == 6);                                   // 4 steps + 1.1 + 1.8
    }
    REQUIRE(harness::segment_overlaps<T>(T(1), T(1), 4, {}, resolution).empty());
    REQUIRE_THROWS_AS(harness::segment_overlaps<T>(T(0), T(1), 0, {}, resolution), powdem::invalid_parameter);
    REQUIRE_THROWS_AS(harness::segment_overlaps<T>(T(0), T(1), 4, {}, -resolution), powdem::invalid_parameter);
    REQUIRE_THROWS_AS(harness::segment_overlaps<T>(T(0), T(1), 4, {}, std::numeric_limits<T>::quiet_NaN()),
                      powdem::invalid_parameter);
}
