// Cost of one Simulation step on compacted random packings (issue 3's closing figures; the full
// scene benchmark against the peers is benchmarks/scene). A packing is compacted quickly (the
// timing does not need a quasi-static history) to D = 0.70 or 0.90 and then stepped at a slow
// isostatic rate; reported per particle-step and per contact-step.
//
//   powdem_engine_bench --benchmark_filter=4000

#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <memory>
#include <utility>

#include "powdem/powdem.hpp"

namespace {

using namespace powdem;
using T = double;
using Adhesive = ContactModel<ElasticPlasticAdhesive<T>, CoulombFriction<T>>;
using HertzCoulomb = ContactModel<Hertz<T>, CoulombFriction<T>>;

template <class Model>
Model make_model();
template <>
Adhesive make_model<Adhesive>() { return Adhesive{ElasticPlasticAdhesive<T>{}, CoulombFriction<T>{0.1}}; }
template <>
HertzCoulomb make_model<HertzCoulomb>() { return HertzCoulomb{Hertz<T>{}, CoulombFriction<T>{0.1}}; }

template <class Model>
Simulation<Model>& compacted(int particles, T density) {
    static std::map<std::pair<int, int>, std::unique_ptr<Simulation<Model>>> cache;
    auto& slot = cache[{particles, static_cast<int>(density * 100)}];
    if (!slot) {
        PackingRequest<T> request;
        request.particles = static_cast<std::size_t>(particles);
        request.relative_density = T(0.35);
        request.radii = RadiusDistribution<T>::monosize(T(150e-6));
        const Packing<T> p = random_loose_packing(request);
        slot = std::make_unique<Simulation<Model>>(make_model<Model>(), SpeciesTable<T>({fig3_material<T>()}), p.cell,
                                                   p.positions, p.radii, p.species, LocalDamping<T>(T(0.7)));
        run(*slot, isostatic(T(-1000)), ReachRelativeDensity<T>(density), 10'000'000);
        slot->set_velocity_gradient(T(-30) * Matrix3<T>::Identity());
    }
    return *slot;
}

template <class Model>
void step_cost(benchmark::State& state) {
    const int n = static_cast<int>(state.range(0));
    const T density = T(state.range(1)) / T(100);
    Simulation<Model>& sim = compacted<Model>(n, density);
    for (auto _ : state) sim.step();
    const double steps = static_cast<double>(state.iterations());
    state.counters["us_per_particle_step"] =
        benchmark::Counter(steps * n * 1e-6, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    state.counters["ns_per_contact_step"] = benchmark::Counter(
        steps * static_cast<double>(sim.contacts_in_touch()) * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    state.counters["coordination"] = sim.coordination();
    state.counters["pairs_listed_per_particle"] = static_cast<double>(sim.neighbours().num_pairs()) / n;
}

}  // namespace

BENCHMARK(step_cost<HertzCoulomb>)->ArgsProduct({{500, 4000}, {70, 90}})->Unit(benchmark::kMicrosecond);
BENCHMARK(step_cost<Adhesive>)->ArgsProduct({{500, 4000}, {70, 90}})->Unit(benchmark::kMicrosecond);
