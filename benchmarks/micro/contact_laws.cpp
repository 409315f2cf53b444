// Micro-benchmarks of powdem's contact laws: the cost of one force evaluation, per law and, for the
// chained law ElasticPlasticAdhesive, per regime (docs/theory.md sections 2-4).
//
// Built by benchmarks/CMakeLists.txt (folder convention) as powdem_micro_bench. Run e.g.
//   <build>/bin/powdem_micro_bench --benchmark_min_time=0.05
// The time column is nanoseconds per evaluation; the label of each row says what is measured.
//
// How the measurement is kept honest:
//   - the overlap varies over 64 precomputed values (a runtime-filled array visited in a scrambled
//     order), so nothing can be hoisted out of the loop or constant-folded;
//   - every result goes through benchmark::DoNotOptimize;
//   - the contact history is copied from a prepared template at every iteration and then made
//     opaque (DoNotOptimize), so that each evaluation starts on the intended branch and the state
//     dispatch is not compiled away. BM_loop_overhead measures exactly this bookkeeping alone;
//   - before timing, every benchmark checks that each of its 64 overlaps lands on the intended
//     branch (SkipWithError otherwise).
// All contacts are the paper's Fig. 3 pair (docs/theory.md section 8): R = 150 um, E = 120 GPa,
// nu = 0.34, Sigma = 400 MPa, w = 0.5 J/m^2, h0/R = 0.15 (c = 4.7e-4).

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include <benchmark/benchmark.h>

#include "powdem/contact/lanes/contact_lanes.hpp"
#include "powdem/contact/lanes/lane_math.hpp"
#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/contact/mesarovic_johnson.hpp"
#include "powdem/contact/normal_response.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/contact/plastic_similarity.hpp"

namespace {

using namespace powdem;
using T = double;

constexpr std::size_t n_samples = 64;  // a power of two: the index wraps with a mask
using Samples = std::array<T, n_samples>;

const PairProperties<T>& fig3_pair() {
    static const PairProperties<T> pair = make_pair_properties(fig3_material<T>(), T(150e-6), T(150e-6));
    return pair;
}
const PlasticSimilarity<T> loading{};
const T h0 = T(0.15) * T(150e-6);

// The Fig. 3 unloading branch from h0 (Eq. 6, 10, 13).
struct Fig3Branch {
    ElasticUnloading<T> u{fig3_pair().contact_pressure(), loading.plastic_contact_radius(h0, fig3_pair()),
                          fig3_pair().effective_modulus, fig3_pair().work_of_adhesion};
    T c = u.adhesion_parameter();
    T x_snap = snap_radius_ratio(c);
    T x_zero = *zero_load_radius_ratio(c);
    T x_fail = consistent_failure_radius_ratio(c);
    T overlap(T x) const { return h0 - u.recovered_indentation(x); }
    T consistent_overlap(T x) const { return h0 - u.consistent_recovered_indentation(x); }
};
const Fig3Branch& branch() {
    static const Fig3Branch b;
    return b;
}

// 64 values spread over [lo, hi], visited in a scrambled order (37 is odd, hence coprime to 64).
Samples spread(T lo, T hi) {
    Samples s{};
    for (std::size_t i = 0; i < n_samples; ++i) {
        const std::size_t k = (i * 37) % n_samples;
        s[i] = lo + (hi - lo) * (T(k) + T(0.5)) / T(n_samples);
    }
    return s;
}

// Runs f(sample) per iteration; f returns what must not be optimised away.
template <class F>
void time_samples(benchmark::State& state, const Samples& samples, F&& f) {
    std::size_t i = 0;
    for (auto _ : state) {
        auto result = f(samples[i++ & (n_samples - 1)]);
        benchmark::DoNotOptimize(result);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

// A chained-law benchmark: every iteration starts from a copy of `start` and must end in `expected`.
template <class Law>
void time_chained(benchmark::State& state, const Law& law, const typename Law::history_type& start,
                  const Samples& overlaps, NormalState expected, const std::string& label) {
    const auto& pair = fig3_pair();
    for (const T h : overlaps) {
        auto history = start;
        const auto r = law.evaluate(h, pair, history);
        if (r.state != expected) {
            state.SkipWithError(("h = " + std::to_string(h) + " lands in state " + std::string(to_string(r.state)) +
                                 ", not " + std::string(to_string(expected)))
                                    .c_str());
            return;
        }
    }
    state.SetLabel(label);
    time_samples(state, overlaps, [&](T h) {
        auto history = start;
        benchmark::DoNotOptimize(history);
        return law.evaluate(h, pair, history);
    });
}

// A history after driving the law through the given overlaps.
template <class Law, class... H>
typename Law::history_type history_after(const Law& law, H... overlaps) {
    typename Law::history_type history{};
    (static_cast<void>(law.evaluate(T(overlaps), fig3_pair(), history)), ...);
    return history;
}

// ---------------------------------------------------------------------------------------------
// Bookkeeping alone: load an overlap, copy and clobber a history.

void BM_loop_overhead(benchmark::State& state) {
    const auto samples = spread(T(0), h0);
    const ElasticPlasticHistory<T> start{};
    state.SetLabel("no law: sample load + history copy + DoNotOptimize (subtract from the rows below)");
    time_samples(state, samples, [&](T h) {
        auto history = start;
        benchmark::DoNotOptimize(history);
        return h + history.max_indentation;
    });
}
BENCHMARK(BM_loop_overhead);

// ---------------------------------------------------------------------------------------------
// The single laws.

void BM_Hertz(benchmark::State& state) {
    const auto samples = spread(T(0), loading.yield_indentation(fig3_pair()));
    const Hertz<T> law;
    state.SetLabel("Hertz::evaluate, 0 < h < h_y");
    time_samples(state, samples, [&](T h) {
        NoHistory none;
        return law.evaluate(h, fig3_pair(), none);
    });
}
BENCHMARK(BM_Hertz);

void BM_PlasticSimilarity(benchmark::State& state) {
    const auto samples = spread(loading.yield_indentation(fig3_pair()), h0);
    state.SetLabel("PlasticSimilarity loading_force + loading_contact_radius (Eq. 4-5), h_y < h < h0");
    time_samples(state, samples, [&](T h) {
        return std::array<T, 2>{loading.loading_force(h, fig3_pair()), loading.loading_contact_radius(h, fig3_pair())};
    });
}
BENCHMARK(BM_PlasticSimilarity);

void BM_ElasticUnloading(benchmark::State& state) {
    const auto& b = branch();
    const auto samples = spread(b.overlap(b.x_snap), h0);
    state.SetLabel("ElasticUnloading: inverse of Eq. 10 + Eq. 11, h_snap < h < h0");
    time_samples(state, samples, [&](T h) { return b.u.load(b.u.radius_ratio(h0 - h)); });
}
BENCHMARK(BM_ElasticUnloading);

void BM_ElasticUnloading_near_snap(benchmark::State& state) {
    const auto& b = branch();
    const auto samples = spread(b.overlap(b.x_snap), b.overlap(b.x_zero));
    state.SetLabel("ElasticUnloading, tensile part (x < 0.5: series of asin x - x sqrt(1-x^2))");
    time_samples(state, samples, [&](T h) { return b.u.load(b.u.radius_ratio(h0 - h)); });
}
BENCHMARK(BM_ElasticUnloading_near_snap);

void BM_SnapRadiusRatio(benchmark::State& state) {
    const auto samples = spread(T(1e-4), T(0.1));
    state.SetLabel("snap_radius_ratio(c): toms748 root of Eq. 13, 1e-4 < c < 0.1");
    time_samples(state, samples, [](T c) { return snap_radius_ratio(c); });
}
BENCHMARK(BM_SnapRadiusRatio);

void BM_CoulombFriction_stick(benchmark::State& state) {
    const CoulombFriction<T> friction(T(0.1));
    const auto& pair = fig3_pair();
    const NormalResponse<T> normal{T(10), loading.plastic_contact_radius(h0, pair), NormalState::unloading};
    // Unit normals slightly off the x axis and small increments, precomputed like the overlaps.
    std::array<Vector3<T>, n_samples> normals;
    std::array<Vector3<T>, n_samples> increments;
    const auto offsets = spread(T(-0.5), T(0.5));
    for (std::size_t i = 0; i < n_samples; ++i) {
        const T s = offsets[i];
        normals[i] = Vector3<T>(T(1), T(1e-3) * s, T(-2e-3) * s).normalized();
        increments[i] = Vector3<T>(T(0.1) * s, s, T(0.5) - s) * T(1e-13);
    }
    TangentialSpring<T> start;
    start.elongation = {T(0), T(1e-12), T(0)};
    for (std::size_t i = 0; i < n_samples; ++i) {
        auto spring = start;
        const Vector3<T> force = friction.evaluate(normals[i], increments[i], normal, pair, spring);
        if (!(force.norm() < friction.sliding_limit(normal.force))) {
            state.SkipWithError("a sample slides");
            return;
        }
    }
    state.SetLabel("CoulombFriction::evaluate, sticking (rotate spring + add increment + Coulomb test)");
    std::size_t i = 0;
    for (auto _ : state) {
        const std::size_t k = i++ & (n_samples - 1);
        auto spring = start;
        benchmark::DoNotOptimize(spring);
        Vector3<T> force = friction.evaluate(normals[k], increments[k], normal, pair, spring);
        benchmark::DoNotOptimize(force);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_CoulombFriction_stick);

// ---------------------------------------------------------------------------------------------
// The chained law, regime by regime.

void BM_Chained_elastic(benchmark::State& state) {
    const ElasticPlasticAdhesive<T, AdhesionModel::paper> law;
    const auto h_y = loading.yield_indentation(fig3_pair());
    const auto start = history_after(law, 0.5 * h_y);
    time_chained(state, law, start, spread(T(0), h_y), NormalState::elastic,
                 "ElasticPlasticAdhesive<paper>, elastic (Hertz) loading, h < h_y");
}
BENCHMARK(BM_Chained_elastic);

void BM_Chained_plastic(benchmark::State& state) {
    const ElasticPlasticAdhesive<T, AdhesionModel::paper> law;
    const auto start = history_after(law, 0.9 * h0);
    time_chained(state, law, start, spread(T(0.9) * h0, h0), NormalState::plastic,
                 "ElasticPlasticAdhesive<paper>, plastic loading, h > h0 (h0 tracks the maximum)");
}
BENCHMARK(BM_Chained_plastic);

template <AdhesionModel A>
void chained_unloading(benchmark::State& state, T lo, T hi, const char* label) {
    const ElasticPlasticAdhesive<T, A> law;
    const auto start = history_after(law, h0, h0 * (1 - 1e-6));  // on the branch: c and the snap are known
    time_chained(state, law, start, spread(lo, hi), NormalState::unloading, label);
}

void BM_Chained_unloading_paper(benchmark::State& state) {
    chained_unloading<AdhesionModel::paper>(state, branch().overlap(branch().x_snap), h0 * (1 - 1e-6),
                                            "ElasticPlasticAdhesive<paper>, adhesive unloading (Eq. 10-11), h_snap < h < h0");
}
BENCHMARK(BM_Chained_unloading_paper);

void BM_Chained_unloading_paper_tensile(benchmark::State& state) {
    chained_unloading<AdhesionModel::paper>(state, branch().overlap(branch().x_snap), branch().overlap(branch().x_zero),
                                            "ElasticPlasticAdhesive<paper>, unloading in the tensile part (N < 0)");
}
BENCHMARK(BM_Chained_unloading_paper_tensile);

void BM_Chained_unloading_none(benchmark::State& state) {
    chained_unloading<AdhesionModel::none>(state, h0 - branch().u.full_recovery() * (1 - 1e-9), h0 * (1 - 1e-6),
                                           "ElasticPlasticAdhesive<none>, unloading without adhesion, h0 - h_u(0) < h < h0");
}
BENCHMARK(BM_Chained_unloading_none);

void BM_Chained_unloading_consistent(benchmark::State& state) {
    chained_unloading<AdhesionModel::displacement_consistent>(
        state, branch().consistent_overlap(branch().x_fail) * (1 + 1e-9), branch().consistent_overlap(1.0) * (1 - 1e-9),
        "ElasticPlasticAdhesive<consistent>, unloading: toms748 on h(x) per evaluation");
}
BENCHMARK(BM_Chained_unloading_consistent);

void BM_Chained_detached(benchmark::State& state) {
    const ElasticPlasticAdhesive<T, AdhesionModel::paper> law;
    const auto& b = branch();
    const auto start = history_after(law, h0, h0 * (1 - 1e-6), T(0.5) * h0);
    time_chained(state, law, start, spread(T(0.5) * h0, b.overlap(b.x_snap) * (1 - 1e-9)), NormalState::detached,
                 "ElasticPlasticAdhesive<paper>, detached after the snap, h < touch overlap");
}
BENCHMARK(BM_Chained_detached);

void BM_Chained_reformed(benchmark::State& state) {
    const ElasticPlasticAdhesive<T, AdhesionModel::paper> law;
    const auto& b = branch();
    const auto start = history_after(law, h0, h0 * (1 - 1e-6), T(0.5) * h0);
    time_chained(state, law, start, spread(b.overlap(b.x_snap) * (1 + 1e-9), h0 * (1 - 1e-6)), NormalState::reformed,
                 "ElasticPlasticAdhesive<paper>, re-formed contact (Eq. 11 without adhesion), touch < h < h0");
}
BENCHMARK(BM_Chained_reformed);

template <AdhesionModel A>
void first_unloading_step(benchmark::State& state, const char* label) {
    const ElasticPlasticAdhesive<T, A> law;
    const auto start = history_after(law, h0);  // plastic, h0 reached: the next step begins unloading
    time_chained(state, law, start, spread(h0 - T(0.01) * branch().u.full_recovery(), h0 * (1 - 1e-9)),
                 NormalState::unloading, label);
}

void BM_Chained_first_unloading_step_paper(benchmark::State& state) {
    first_unloading_step<AdhesionModel::paper>(
        state, "ElasticPlasticAdhesive<paper>, first unloading step: c (Eq. 6) + cube-root bound of the snap "
               "(the toms748 root waits until x nears it)");
}
BENCHMARK(BM_Chained_first_unloading_step_paper);

void BM_Chained_first_unloading_step_consistent(benchmark::State& state) {
    first_unloading_step<AdhesionModel::displacement_consistent>(
        state, "ElasticPlasticAdhesive<consistent>, first unloading step: c + failure root (toms748)");
}
BENCHMARK(BM_Chained_first_unloading_step_consistent);

void BM_Chained_first_unloading_step_none(benchmark::State& state) {
    first_unloading_step<AdhesionModel::none>(state, "ElasticPlasticAdhesive<none>, first unloading step (no root to find)");
}
BENCHMARK(BM_Chained_first_unloading_step_none);

// ---------------------------------------------------------------------------------------------
// A whole contact model: normal law + tangential law.

template <class Model>
void time_model(benchmark::State& state, const Model& model, const typename Model::history_type& start, T increment,
                const char* label) {
    const auto& b = branch();
    const auto overlaps = spread(b.overlap(b.x_snap), h0 * (1 - 1e-6));
    std::array<ContactKinematics<T>, n_samples> kinematics{};
    for (std::size_t i = 0; i < n_samples; ++i) {
        const T s = T(i) / T(n_samples) - T(0.5);
        kinematics[i].overlap = overlaps[i];
        kinematics[i].normal = Vector3<T>(T(1), T(1e-3) * s, T(-2e-3) * s).normalized();
        kinematics[i].tangential_increment = Vector3<T>(T(0.1) * s, s, T(0.5) - s) * increment;
    }
    int sliding = 0;
    for (const auto& k : kinematics) {
        auto history = start;
        const auto force = model.evaluate(k, fig3_pair(), history);
        if (force.normal.state != NormalState::unloading) {
            state.SkipWithError("a sample left the unloading branch");
            return;
        }
        if constexpr (Model::has_tangential) {
            const T limit = model.tangential().sliding_limit(force.normal.force);
            if (force.tangential.norm() >= limit * (1 - 1e-12)) ++sliding;
        }
    }
    if (Model::has_tangential && sliding != (increment > T(1e-9) ? int(n_samples) : 0)) {
        state.SkipWithError(("unexpected number of sliding samples: " + std::to_string(sliding)).c_str());
        return;
    }
    state.SetLabel(label);
    std::size_t i = 0;
    for (auto _ : state) {
        auto history = start;
        benchmark::DoNotOptimize(history);
        auto force = model.evaluate(kinematics[i++ & (n_samples - 1)], fig3_pair(), history);
        benchmark::DoNotOptimize(force);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

void BM_ContactModel_normal_only(benchmark::State& state) {
    const ContactModel<ElasticPlasticAdhesive<T, AdhesionModel::paper>> model;
    decltype(model)::history_type start{};
    start.normal = history_after(model.normal(), h0, h0 * (1 - 1e-6));
    time_model(state, model, start, T(0),
               "ContactModel<paper> without friction (NoTangentialForce), adhesive unloading");
}
BENCHMARK(BM_ContactModel_normal_only);

void BM_ContactModel_friction(benchmark::State& state, T increment, const char* label) {
    const ContactModel<ElasticPlasticAdhesive<T, AdhesionModel::paper>, CoulombFriction<T>> model(
        ElasticPlasticAdhesive<T, AdhesionModel::paper>{}, CoulombFriction<T>(T(0.1)));
    decltype(model)::history_type start{};
    start.normal = history_after(model.normal(), h0, h0 * (1 - 1e-6));
    start.tangential.elongation = {T(0), T(1e-12), T(0)};
    time_model(state, model, start, increment, label);
}
BENCHMARK_CAPTURE(BM_ContactModel_friction, stick, T(1e-13),
                  "ContactModel<paper, CoulombFriction mu=0.1>, adhesive unloading, sticking spring");
BENCHMARK_CAPTURE(BM_ContactModel_friction, slide, T(1e-4),
                  "ContactModel<paper, CoulombFriction mu=0.1>, adhesive unloading, gross sliding");


// ---------------------------------------------------------------------------------------------
// Hertz + Coulomb for 64 contacts: one evaluate() per contact against one evaluate_lanes() for
// all (lanes/lane_kernel.hpp: the laws' lane kernels). Time per contact. The contacts are the Fig. 3 pair at overlaps
// spread over 1e-4-1e-2 R, unit normals and increments scattered so that a quarter slide; each
// iteration starts from the same 64 springs (copied, as the history bookkeeping above).
struct LaneScene {
    using Model = ContactModel<Hertz<T>, CoulombFriction<T>>;
    Model model{Hertz<T>{}, CoulombFriction<T>(T(0.3))};
    ContactLanes<T> lanes;
    std::array<ContactKinematics<T>, n_samples> kinematics;
    std::array<Model::history_type, n_samples> springs{};
    LaneScene() {
        const auto spread_h = spread(T(-4), T(-2));
        const auto spread_s = spread(T(-1), T(1));
        lanes.size = static_cast<int>(n_samples);
        for (std::size_t i = 0; i < n_samples; ++i) {
            const T s = spread_s[i];
            ContactKinematics<T>& k = kinematics[i];
            k.overlap = std::pow(T(10), spread_h[i]) * fig3_pair().effective_radius;
            k.normal = Vector3<T>(T(1), T(0.3) * s, T(-0.2) * s * s).normalized();
            k.tangential_increment = Vector3<T>(s, T(1) - s, T(0.5)) * (i % 4 == 0 ? T(1e-6) : T(1e-11));
            springs[i].tangential.elongation = {T(1e-9) * s, T(0), T(2e-9)};
            lanes.overlap[i] = k.overlap;
            lanes.normal_x[i] = k.normal[0];
            lanes.normal_y[i] = k.normal[1];
            lanes.normal_z[i] = k.normal[2];
            lanes.increment_x[i] = k.tangential_increment[0];
            lanes.increment_y[i] = k.tangential_increment[1];
            lanes.increment_z[i] = k.tangential_increment[2];
            lanes.set_pair(static_cast<int>(i), fig3_pair());
        }
    }
};

void BM_HertzCoulomb_per_contact(benchmark::State& state) {
    LaneScene scene;
    state.SetLabel("ContactModel<Hertz, CoulombFriction>::evaluate, one contact at a time");
    for (auto _ : state) {
        auto springs = scene.springs;
        benchmark::DoNotOptimize(springs);
        for (std::size_t i = 0; i < n_samples; ++i) {
            auto force = scene.model.evaluate(scene.kinematics[i], fig3_pair(), springs[i]);
            benchmark::DoNotOptimize(force);
        }
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n_samples));
}
BENCHMARK(BM_HertzCoulomb_per_contact);

void BM_HertzCoulomb_lanes(benchmark::State& state) {
    LaneScene scene;
    state.SetLabel(std::string("ContactModel<Hertz, CoulombFriction>::evaluate_lanes, 64 at a time") +
                   (lanes_vectorise ? "" : " (this build has no SIMD selects: the engine would not use lanes)"));
    for (auto _ : state) {
        auto springs = scene.springs;
        benchmark::DoNotOptimize(springs);
        scene.model.evaluate_lanes(
            scene.lanes, [&](int k) -> LaneScene::Model::history_type& { return springs[static_cast<std::size_t>(k)]; },
            [&](int) { return fig3_pair(); });
        benchmark::DoNotOptimize(scene.lanes.tangential_x.data());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n_samples));
}
BENCHMARK(BM_HertzCoulomb_lanes);

// The lane kernels' square root (lanes/lane_math.hpp) over one block, against a loop of std::sqrt,
// which g++ does not vectorise without -fno-math-errno. Time per lane: the root's throughput,
// what a kernel pays for each of its square-root passes.
const LaneColumn<T>& root_inputs() {
    static_assert(n_samples == std::size_t(lane_width), "one block of samples");
    static const LaneColumn<T> column = [] {
        LaneColumn<T> c{};
        const auto values = spread(T(1e-9), T(1e-3));
        for (std::size_t k = 0; k < n_samples; ++k) c[k] = values[k];
        return c;
    }();
    return column;
}

void BM_sqrt_lanes(benchmark::State& state) {
    state.SetLabel("sqrt_lanes, one block of 64 lanes, per lane");
    for (auto _ : state) {
        auto column = root_inputs();
        benchmark::DoNotOptimize(column);
        sqrt_lanes<T>(column);
        benchmark::DoNotOptimize(column);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * lane_width));
}
BENCHMARK(BM_sqrt_lanes);

void BM_sqrt_loop(benchmark::State& state) {
    state.SetLabel("std::sqrt lane by lane over one block, per lane");
    for (auto _ : state) {
        auto column = root_inputs();
        benchmark::DoNotOptimize(column);
        for (auto& value : column) value = std::sqrt(value);
        benchmark::DoNotOptimize(column);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * lane_width));
}
BENCHMARK(BM_sqrt_loop);

}  // namespace
