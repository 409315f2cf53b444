// The parallel engine (issue 5): a trajectory is the same to the last bit on 1 and 2 threads, and
// re-numbering particles in cell order at rebuilds changes only the summation order of each
// particle's contact forces. The scene has friction, adhesion, plastic contacts, unloading and
// rebuilds, with and without rotations.

#include <catch2/catch.hpp>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cmath>
#include <cstring>
#include <type_traits>
#include <vector>

#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/core/parallel.hpp"
#include "powdem/packing/random_packing.hpp"
#include "powdem/simulation/simulation.hpp"
#include "simulation_scenes.hpp"

using namespace powdem;

namespace {

using Model = ContactModel<ElasticPlasticAdhesive<double>, CoulombFriction<double>>;
using Sim = Simulation<Model, LocalDamping<double>>;
using RotatingSim = Simulation<Model, LocalDamping<double>, true>;

// 800 polydisperse Fig. 3 spheres: about 3500 listed pairs during compaction.
const Packing<double>& packing() {
    static const Packing<double> p = powdem_sim_test::loose_packing(800, 0.35, {0.8e-4, 1.2e-4}, 11);
    return p;
}

// 2400 of them: over 8000 listed pairs, so the pair loop has at least four grains of 2048
// entries and the particle loops four blocks of 512, enough that two threads really share the
// work (loop_threads, core/parallel.hpp: at least two per thread); the test checks it.
const Packing<double>& threaded_packing() {
    static const Packing<double> p = powdem_sim_test::loose_packing(2400, 0.35, {0.8e-4, 1.2e-4}, 11);
    return p;
}

template <class S>
S make(int threads, bool reorder, const Packing<double>& spheres = packing()) {
    SimulationSettings<double> settings;
    settings.mass_scaling = 100.0;  // a ten times longer step: compaction in a few hundred steps
    settings.threads = threads;
    settings.reorder_particles = reorder;
    return powdem_sim_test::make_simulation<S::rotations>(Model(ElasticPlasticAdhesive<double>{}, CoulombFriction<double>{0.3}),
                                                          fig3_material<double>(), spheres, LocalDamping<double>(0.7),
                                                          settings);
}

// Fast compaction to D = 0.60 (plastic contacts, sliding, rebuilds), then 150 steps of unloading
// at +300 /s (adhesive unloading branches, some snaps).
template <class S>
void run_scene(S& sim) {
    sim.set_velocity_gradient(-3000.0 * Matrix3<double>::Identity());
    while (sim.relative_density() < 0.60) sim.step();
    sim.set_velocity_gradient(300.0 * Matrix3<double>::Identity());
    sim.advance(150);
}

template <class V>
bool same_bits(const std::vector<V>& a, const std::vector<V>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(V)) == 0);
}

template <class S>
std::size_t count_state(const S& sim, NormalState state) {
    std::size_t n = 0;
    sim.for_each_listed_pair([&](std::size_t, std::size_t, const auto&, const auto& h) { n += h.normal.state == state; });
    return n;
}

// The scene reached what it is meant to exercise, or bit-identity would prove little.
template <class S>
void require_scene_exercised(const S& sim) {
    INFO("steps " << sim.step_count() << ", contacts " << sim.contacts_in_touch() << ", rebuilds "
                  << sim.neighbours().build_count() << ", unloading " << count_state(sim, NormalState::unloading)
                  << ", detached " << count_state(sim, NormalState::detached));
    REQUIRE(sim.step_count() > 200);
    REQUIRE(sim.neighbours().build_count() > 2);
    REQUIRE(count_state(sim, NormalState::unloading) > 100);
}

// Both loops of the step ran on all of the simulation's threads (with OpenMP), not on fewer for
// want of work.
template <class S>
void require_all_threads_used(const S& sim) {
    using Pass = PairForcePass<Model, S::rotations>;
    const std::size_t particle_blocks = block_count(sim.particles().size(), Pass::particle_block);
    INFO("pairs " << sim.neighbours().num_pairs() << ", particle blocks " << particle_blocks);
    REQUIRE(Pass::pair_loop_threads(sim.threads(), sim.neighbours().num_pairs()) == sim.threads());
    REQUIRE(loop_threads(sim.threads(), particle_blocks) == sim.threads());
}

// Runs the scene on `one` (1 thread) and on `many` (made alike, with `threads`), then requires
// that it exercised the law and that `many` used all its threads.
template <class S>
void run_both(S& one, S& many, int threads) {
    REQUIRE(many.threads() == (parallel_available ? threads : 1));
    run_scene(one);
    run_scene(many);
    require_scene_exercised(one);
    require_all_threads_used(many);
}

// The two runs are the same to the bit: particles, stress, contacts and histories.
template <class S>
void check_same_trajectory(const S& one, const S& other) {
    REQUIRE(other.step_count() == one.step_count());
    CHECK(same_bits(one.particles().position, other.particles().position));
    CHECK(same_bits(one.particles().velocity, other.particles().velocity));
    CHECK(same_bits(one.particles().force, other.particles().force));
    CHECK(same_bits(one.particles().angular_velocity, other.particles().angular_velocity));
    CHECK(std::memcmp(one.stress().data(), other.stress().data(), 9 * sizeof(double)) == 0);
    CHECK(one.contacts_in_touch() == other.contacts_in_touch());
    CHECK(std::memcmp(one.contacts().histories().data(), other.contacts().histories().data(),
                      one.contacts().histories().size_bytes()) == 0);
}

}  // namespace

TEMPLATE_TEST_CASE("One and two threads give bit-identical trajectories", "[simulation][parallel]", Sim, RotatingSim) {
    if (!parallel_available) WARN("built without OpenMP: both runs are serial, the test only checks the blocked reductions");
    // Re-numbered in cell order, most particles have all their entries in one thread's chunk and
    // get their forces straight; in the packing's own order most are shared and gathered.
    const bool reorder = GENERATE(false, true);
    TestType one = make<TestType>(1, reorder, threaded_packing());
    TestType two = make<TestType>(2, reorder, threaded_packing());
    run_both(one, two, 2);
    REQUIRE(one.contacts().count_active() > 300);
    // Both ways of adding a force ran: straight onto particles, and through the gather.
    const std::size_t shared = two.pair_forces().shared_particles();
    INFO("reorder " << reorder << ", shared particles " << shared << " of " << two.particles().size());
    if (parallel_available) {
        REQUIRE(two.pair_forces().chunks() == 2);
        REQUIRE(shared > 0);
        REQUIRE(shared < two.particles().size());
    }

    check_same_trajectory(one, two);
}

namespace {

// 4000 of them: over 12288 listed pairs (six grains of 2048 entries), so three threads each get
// at least two grains of the pair loop, and the particle loops eight blocks of 512.
const Packing<double>& three_chunk_packing() {
    static const Packing<double> p = powdem_sim_test::loose_packing(4000, 0.35, {0.8e-4, 1.2e-4}, 11);
    return p;
}

// The particles whose entries (as first or second particle) lie in `at_least` or more of the
// chunks the pair loop is cut into (PairForcePass::assign_chunks: contiguous runs of blocks).
template <class S>
std::size_t particles_spanning_chunks(const S& sim, std::size_t chunks, std::size_t at_least) {
    using Pass = PairForcePass<Model, S::rotations>;
    const auto& list = sim.neighbours();
    const std::size_t pairs = list.num_pairs();
    const std::size_t blocks = block_count(pairs, Pass::pair_block);
    std::vector<std::size_t> chunk_of(pairs);
    for (std::size_t c = 0; c < chunks; ++c) {
        const BlockRange r = chunk_blocks(blocks, chunks, c);
        for (std::size_t p = r.first * Pass::pair_block; p < std::min(pairs, r.last * Pass::pair_block); ++p) chunk_of[p] = c;
    }
    std::vector<std::uint32_t> seen(sim.particles().size(), 0u);  // a bit per chunk
    for (std::size_t i = 0; i + 1 < list.offsets().size(); ++i) {
        for (std::size_t p = list.offsets()[i]; p < list.offsets()[i + 1]; ++p) {
            seen[i] |= 1u << chunk_of[p];
            seen[list.neighbours()[p]] |= 1u << chunk_of[p];
        }
    }
    return static_cast<std::size_t>(std::count_if(seen.begin(), seen.end(), [&](std::uint32_t bits) {
        return static_cast<std::size_t>(std::popcount(bits)) >= at_least;
    }));
}

}  // namespace

TEMPLATE_TEST_CASE("Three threads give the bits of one, with particles whose entries lie in all three chunks",
                   "[simulation][parallel]", Sim, RotatingSim) {
    if (!parallel_available) WARN("built without OpenMP: both runs are serial, the test only checks the blocked reductions");
    // In the packing's own order a particle's entries spread over the list: many lie in all three
    // chunks, so their forces come from their first chunk straight and from two later ones
    // through the buffer. In cell order few are shared at all.
    const bool reorder = GENERATE(false, true);
    TestType one = make<TestType>(1, reorder, three_chunk_packing());
    TestType three = make<TestType>(3, reorder, three_chunk_packing());
    run_both(one, three, 3);
    if (parallel_available) {
        REQUIRE(three.pair_forces().chunks() == 3);
        const std::size_t in_all = particles_spanning_chunks(three, 3, 3);
        INFO("reorder " << reorder << ", shared " << three.pair_forces().shared_particles() << ", in all three chunks " << in_all);
        REQUIRE(three.pair_forces().shared_particles() > 0);
        if (!reorder) REQUIRE(in_all > 0);
    }

    check_same_trajectory(one, three);
}

TEST_CASE("Re-numbering particles in cell order leaves the trajectory unchanged but for rounding", "[simulation][parallel]") {
    Sim plain = make<Sim>(1, false);
    Sim sorted = make<Sim>(2, true);
    run_scene(plain);
    run_scene(sorted);
    REQUIRE(sorted.step_count() == plain.step_count());

    // The particles really moved: some index is no longer its original one.
    const auto ids = sorted.original_index();
    std::size_t moved = 0;
    for (std::size_t i = 0; i < ids.size(); ++i) moved += ids[i] != i;
    INFO("re-numbered particles: " << moved);
    REQUIRE(moved > ids.size() / 2);
    std::vector<std::uint32_t> seen(ids.begin(), ids.end());
    std::sort(seen.begin(), seen.end());
    for (std::size_t i = 0; i < seen.size(); ++i) REQUIRE(seen[i] == i);

    // Each pair force is the same to the bit (a swapped pair gives exactly the negated force), so
    // the runs differ only by the order in which a particle's contact forces are added: relative
    // rounding of 1e-16 per step, which the chaos of a dense packing amplifies. Over these ~1000
    // steps it must stay below 1e-9 of the mean radius (1e-13 m); measured: 2.4e-17 m, so the
    // bound leaves four decades for other compilers and flags.
    double worst = 0.0;
    for (std::size_t k = 0; k < ids.size(); ++k) {
        const Vector3<double> d = sorted.particles().position[k] - plain.particles().position[ids[k]];
        worst = std::max(worst, sorted.cell().minimum_image(d).norm());
    }
    INFO("largest position difference " << worst << " m");
    CHECK(worst < 1e-9 * 1e-4);
    // Macroscopic state: the same contacts and the same pressure to rounding.
    CHECK(sorted.contacts_in_touch() == plain.contacts_in_touch());
    CHECK(sorted.mean_pressure() == Approx(plain.mean_pressure()).epsilon(1e-9));
}

TEST_CASE("A model without friction or adhesion stores and computes nothing for them", "[simulation][parallel]") {
    using Plain = ContactModel<Hertz<double>>;
    STATIC_REQUIRE(std::is_empty_v<Plain::history_type>);
    STATIC_REQUIRE_FALSE(Plain::has_tangential);
    STATIC_REQUIRE(sizeof(ContactModel<Hertz<double>, CoulombFriction<double>>::history_type) == 3 * sizeof(double));
    Material<double> hard = fig3_material<double>();
    hard.yield_stress = std::numeric_limits<double>::infinity();
    hard.work_of_adhesion = 0.0;
    const Packing<double>& p = packing();
    Simulation<Plain, LocalDamping<double>> sim(Plain{}, SpeciesTable<double>({hard}), p.cell, p.positions, p.radii,
                                                p.species, LocalDamping<double>(0.7));
    sim.set_velocity_gradient(-3000.0 * Matrix3<double>::Identity());
    sim.advance(100);
    INFO("listed pairs " << sim.neighbours().num_pairs());
    REQUIRE(sim.neighbours().num_pairs() > 0);
    CHECK(sim.contacts().storage_bytes() == 0);
}

TEST_CASE("A loop gets at most one thread per two blocks of work", "[simulation][parallel]") {
    // core/parallel.hpp: below two blocks per thread, starting the threads cost more than they
    // saved (docs/performance.md, "Threads").
    REQUIRE(loop_threads(2, 0) == 1);
    REQUIRE(loop_threads(2, 1) == 1);
    REQUIRE(loop_threads(2, 3) == 1);
    REQUIRE(loop_threads(2, 4) == 2);
    REQUIRE(loop_threads(2, 1000) == 2);
    REQUIRE(loop_threads(8, 9) == 4);
    REQUIRE(loop_threads(1, 1000) == 1);
    REQUIRE(loop_threads(0, 1000) == 1);  // an unresolved request never means "none"
}

TEST_CASE("Chunks of blocks cover the blocks in order, their sizes within one", "[simulation][parallel]") {
    for (const std::size_t blocks : {0u, 1u, 5u, 9u, 550u}) {
        for (const std::size_t chunks : {1u, 2u, 3u, 8u}) {
            std::size_t next = 0, smallest = blocks, largest = 0;
            for (std::size_t c = 0; c < chunks; ++c) {
                const BlockRange r = chunk_blocks(blocks, chunks, c);
                REQUIRE(r.first == next);  // contiguous, in order
                next = r.last;
                smallest = std::min(smallest, r.last - r.first);
                largest = std::max(largest, r.last - r.first);
            }
            INFO(blocks << " blocks in " << chunks << " chunks");
            CHECK(next == blocks);
            CHECK(largest - smallest <= 1);
        }
    }
}

TEST_CASE("parallel_chunks runs every prologue before any chunk, and each chunk once", "[simulation][parallel]") {
    for (const int chunks : {1, 2, 5}) {
        std::vector<int> prepared(static_cast<std::size_t>(chunks), 0);  // per thread
        std::vector<int> runs(static_cast<std::size_t>(chunks), 0);      // per chunk
        std::vector<int> saw_all_prepared(static_cast<std::size_t>(chunks), 0);
        int team_size = 0;
        parallel_chunks(
            chunks,
            [&](int t, int team) {
                prepared[static_cast<std::size_t>(t)] = 1;
                if (t == 0) team_size = team;
            },
            [&](int c) {
                ++runs[static_cast<std::size_t>(c)];
                int ready = 0;
                for (int t = 0; t < team_size; ++t) ready += prepared[static_cast<std::size_t>(t)];
                saw_all_prepared[static_cast<std::size_t>(c)] = ready == team_size;
            });
        INFO(chunks << " chunks, a team of " << team_size);
        CHECK(team_size >= 1);
        CHECK(team_size <= chunks);
        for (int c = 0; c < chunks; ++c) {
            CHECK(runs[static_cast<std::size_t>(c)] == 1);
            CHECK(saw_all_prepared[static_cast<std::size_t>(c)] == 1);
        }
    }
}
