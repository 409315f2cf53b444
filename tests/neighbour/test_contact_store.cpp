// ContactStore: histories carried over rebuilds exactly like a std::map keyed by pair, new pairs
// default, dropped pairs removed (and counted when active), re-indexing with role swaps, and no
// per-pair storage for NoHistory.

#include <catch2/catch.hpp>

#include <array>
#include <cstdint>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "powdem/neighbour/contact_store.hpp"
#include "powdem/neighbour/for_each_pair.hpp"
#include "powdem/neighbour/verlet_list.hpp"
#include "scenes.hpp"

using powdem::ContactStore;
using powdem::ContactSyncStatus;
using powdem::IndexPair;
using powdem::NoHistory;
using powdem::Vector3;
using powdem::VerletList;

namespace {

// Like a friction law's history: a scalar memory and a vector in the i -> j orientation.
struct SpringHistory {
    double max_overlap = 0.0;
    std::array<double, 3> spring{};
    std::uint64_t tag = 0;
    void swap_roles() {
        for (double& s : spring) s = -s;
    }
    friend bool operator==(const SpringHistory&, const SpringHistory&) = default;
};

// Activity declared by the law rather than by comparison with the default.
struct BondHistory {
    float strength = 0.0f;
    bool bonded = false;
    bool active() const { return bonded; }
    static constexpr bool swap_symmetric = true;
};

template <class T>
void jiggle(powdem_test::Scene<T>& scene, std::mt19937& rng, double amplitude) {
    std::uniform_real_distribution<double> d(-amplitude, amplitude);
    for (auto& x : scene.positions) x += Vector3<T>(T(d(rng)), T(d(rng)), T(d(rng)));
}

}  // namespace

TEST_CASE("ContactStore carries histories over random rebuilds exactly like a std::map of pairs",
          "[neighbour][contact_store]") {
    auto scene =
        powdem_test::random_scene<double>("dense", 61, 300, 0.8, 0.8, 1.2, powdem_test::sheared_shape(0.3));
    VerletList<double> list(0.15);
    ContactStore<SpringHistory> store;
    std::map<IndexPair, SpringHistory> reference;
    std::mt19937 rng(62);
    std::uniform_real_distribution<double> value(0.0, 1.0);
    std::bernoulli_distribution touch(0.5);
    int rebuilds = 0;
    std::size_t carried = 0, created = 0, dropped = 0;

    for (int step = 0; step < 60; ++step) {
        jiggle(scene, rng, 0.03);
        const auto update = list.update(scene.cell, scene.x(), scene.r());
        REQUIRE(update.status == powdem::NeighbourStatus::ok);
        const auto report = store.sync(list);
        INFO("step " << step);
        REQUIRE(report.status == ContactSyncStatus::ok);
        REQUIRE(report.merged == update.rebuilt);
        REQUIRE(store.size() == list.num_pairs());

        if (update.rebuilt) {
            ++rebuilds;
            std::map<IndexPair, SpringHistory> next;
            std::size_t kept = 0;
            for (const IndexPair& pair : powdem::collect_pairs(list)) {
                const auto it = reference.find(pair);
                if (it != reference.end()) ++kept;
                next[pair] = it != reference.end() ? it->second : SpringHistory{};  // new pairs: default
            }
            REQUIRE(report.carried == kept);
            REQUIRE(report.created == list.num_pairs() - kept);
            REQUIRE(report.dropped == reference.size() - kept);
            carried += report.carried;
            created += report.created;
            dropped += report.dropped;
            reference = std::move(next);
        }
        bool all_equal = true;
        powdem::for_each_pair_entry(list, [&](std::size_t i, std::size_t j, std::size_t p) {
            all_equal = all_equal && store[p] == reference.at({std::uint32_t(i), std::uint32_t(j)});
        });
        REQUIRE(all_equal);

        // The "law" updates half the contacts.
        powdem::for_each_pair_entry(list, [&](std::size_t i, std::size_t j, std::size_t p) {
            if (!touch(rng)) return;
            SpringHistory h{value(rng), {value(rng), value(rng), value(rng)}, rng()};
            store[p] = h;
            reference[{std::uint32_t(i), std::uint32_t(j)}] = h;
        });
    }
    INFO(rebuilds << " rebuilds: carried " << carried << ", created " << created << ", dropped " << dropped);
    REQUIRE(rebuilds >= 4);  // enough cycles to exercise the merge
    REQUIRE(carried > 0);
    REQUIRE(created > 0);
    REQUIRE(dropped > 0);
}

TEST_CASE("ContactStore<NoHistory> stores nothing per pair", "[neighbour][contact_store]") {
    const auto scene =
        powdem_test::random_scene<double>("dense", 71, 1000, 0.9, 1.0, 1.0, powdem_test::cube_shape());
    VerletList<double> list(0.2);
    REQUIRE(list.update(scene.cell, scene.x(), scene.r()).status == powdem::NeighbourStatus::ok);
    ContactStore<NoHistory> empty;
    ContactStore<double> scalar;
    REQUIRE(empty.sync(list).status == ContactSyncStatus::ok);
    REQUIRE(scalar.sync(list).status == ContactSyncStatus::ok);
    INFO(list.num_pairs() << " pairs; sizeof(ContactStore<NoHistory>) = " << sizeof(ContactStore<NoHistory>)
                          << ", sizeof(ContactStore<double>) = " << sizeof(ContactStore<double>));
    STATIC_REQUIRE_FALSE(ContactStore<NoHistory>::stores_histories);
    REQUIRE(list.num_pairs() > 1000);
    REQUIRE(empty.size() == list.num_pairs());
    REQUIRE(empty.storage_bytes() == 0);
    REQUIRE(scalar.storage_bytes() >= list.num_pairs() * sizeof(double));
    // No history buffers at all in the object: it is smaller than a store that has them.
    STATIC_REQUIRE(sizeof(ContactStore<NoHistory>) + 2 * sizeof(std::vector<double>) <=
                   sizeof(ContactStore<double>));
    REQUIRE_FALSE(empty.is_active(0));
    REQUIRE(empty.count_active() == 0);
}

TEST_CASE("ContactStore follows a re-indexing of the particles and swaps roles where needed",
          "[neighbour][contact_store]") {
    auto scene =
        powdem_test::random_scene<double>("dense", 81, 400, 0.85, 1.0, 1.0, powdem_test::cube_shape());
    std::vector<std::uint32_t> identity(scene.positions.size());  // stable identity of each slot
    std::iota(identity.begin(), identity.end(), 0u);
    VerletList<double> list(0.2);
    ContactStore<SpringHistory> store;
    REQUIRE(list.update(scene.cell, scene.x(), scene.r()).rebuilt);
    REQUIRE(store.sync(list).status == ContactSyncStatus::ok);

    // Every history records its pair by identity, and a vector pointing from first to second.
    auto key = [](std::uint32_t a, std::uint32_t b) {
        return std::uint64_t(std::min(a, b)) << 32 | std::max(a, b);
    };
    std::map<std::uint64_t, SpringHistory> written;
    std::set<std::uint64_t> old_pairs;
    std::mt19937 rng(82);
    powdem::for_each_pair_entry(list, [&](std::size_t i, std::size_t j, std::size_t p) {
        old_pairs.insert(key(identity[i], identity[j]));
        if (p % 3 == 0) return;  // some contacts stay default
        store[p] = SpringHistory{
            1.0, {double(identity[j]) - double(identity[i]), 0.0, 0.0}, key(identity[i], identity[j])};
        written[key(identity[i], identity[j])] = store[p];
    });

    // Shuffle the particles and delete every 10th one.
    std::vector<std::uint32_t> order(scene.positions.size());
    std::iota(order.begin(), order.end(), 0u);
    std::shuffle(order.begin(), order.end(), rng);
    std::vector<std::uint32_t> old_to_new(order.size(), ContactStore<SpringHistory>::removed);
    powdem_test::Scene<double> shuffled{scene.name, scene.cell, {}, {}};
    std::vector<std::uint32_t> new_identity;
    for (const std::uint32_t old : order) {
        if (old % 10 == 0) continue;
        old_to_new[old] = static_cast<std::uint32_t>(shuffled.positions.size());
        shuffled.positions.push_back(scene.positions[old]);
        shuffled.radii.push_back(scene.radii[old]);
        new_identity.push_back(identity[old]);
    }
    REQUIRE(list.build(shuffled.cell, shuffled.x(), shuffled.r()).rebuilt);
    const auto report = store.sync(list, old_to_new);
    REQUIRE(report.status == ContactSyncStatus::ok);
    REQUIRE(report.dropped > 0);  // the pairs of deleted particles

    std::size_t carried = 0, swapped = 0;
    bool all_correct = true;
    powdem::for_each_pair_entry(list, [&](std::size_t i, std::size_t j, std::size_t p) {
        const auto a = new_identity[i], b = new_identity[j];
        carried += old_pairs.count(key(a, b));
        const auto it = written.find(key(a, b));
        if (it == written.end()) {
            all_correct = all_correct && store[p] == SpringHistory{};
            return;
        }
        if (a > b) ++swapped;
        // The tag names the same pair, and the spring still points from first to second.
        all_correct = all_correct && store[p].tag == key(a, b) && store[p].spring[0] == double(b) - double(a);
    });
    INFO(carried << " carried, " << swapped << " written ones with first and second exchanged");
    REQUIRE(all_correct);
    REQUIRE(carried == report.carried);
    REQUIRE(swapped > 0);
}

TEST_CASE("ContactStore counts active histories whose pair left the list", "[neighbour][contact_store]") {
    const auto cell = powdem::PeriodicCell<double>::cube(20.0);
    std::vector<Vector3<double>> x{Vector3<double>(5, 5, 5), Vector3<double>(7.1, 5, 5),
                                   Vector3<double>(15, 15, 15), Vector3<double>(15, 17.1, 15)};
    const std::vector<double> r(4, 1.0);
    VerletList<double> list(0.2);
    ContactStore<BondHistory> store;
    REQUIRE(list.update(cell, x, r).rebuilt);
    REQUIRE(store.sync(list).created == 2);
    store[0] = BondHistory{2.0f, true};   // pair (0, 1): bonded
    store[1] = BondHistory{0.5f, false};  // pair (2, 3): remembered but not active
    REQUIRE(store.count_active() == 1);
    x[1][0] += 1.0;  // both pairs pull apart beyond cutoff + skin
    x[3][1] += 1.0;
    REQUIRE(list.update(cell, x, r).rebuilt);
    const auto report = store.sync(list);
    REQUIRE(list.num_pairs() == 0);
    REQUIRE(report.dropped == 2);
    REQUIRE(report.dropped_active == 1);  // the driver learns that a bonded pair was lost
}

TEST_CASE("ContactStore reports a missed rebuild or a bad particle map", "[neighbour][contact_store]") {
    auto scene =
        powdem_test::random_scene<double>("dilute", 91, 100, 0.5, 1.0, 1.0, powdem_test::cube_shape());
    VerletList<double> list(0.2);
    ContactStore<SpringHistory> store;
    list.update(scene.cell, scene.x(), scene.r());
    store.sync(list);
    for (std::size_t p = 0; p < store.size(); ++p) store[p].max_overlap = 1.0;

    SECTION("two rebuilds without a sync reset histories and say so") {
        list.build(scene.cell, scene.x(), scene.r());
        list.build(scene.cell, scene.x(), scene.r());
        const auto report = store.sync(list);
        REQUIRE(report.status == ContactSyncStatus::missed_rebuild);
        REQUIRE(report.dropped_active == report.dropped);
        REQUIRE(store.count_active() == 0);
    }
    SECTION("a map without a rebuild") {
        std::vector<std::uint32_t> same(scene.positions.size());
        std::iota(same.begin(), same.end(), 0u);
        REQUIRE(store.sync(list, same).status == ContactSyncStatus::not_rebuilt);
    }
    SECTION("a map with a duplicate target") {
        list.build(scene.cell, scene.x(), scene.r());
        std::vector<std::uint32_t> twice(scene.positions.size());
        std::iota(twice.begin(), twice.end(), 0u);
        twice[5] = 4;
        const auto report = store.sync(list, twice);
        REQUIRE(report.status == ContactSyncStatus::invalid_map);
        REQUIRE(std::string(powdem::to_string(report.status)).find("duplicate") != std::string::npos);
    }
}

TEST_CASE("history_is_active: by active(), by comparison with the default, never for NoHistory",
          "[neighbour][contact_store]") {
    STATIC_REQUIRE_FALSE(powdem::history_is_active(NoHistory{}));
    REQUIRE_FALSE(powdem::history_is_active(SpringHistory{}));
    SpringHistory touched;
    touched.spring[2] = 1e-30;
    REQUIRE(powdem::history_is_active(touched));
    REQUIRE_FALSE(powdem::history_is_active(BondHistory{3.0f, false}));
    REQUIRE(powdem::history_is_active(BondHistory{0.0f, true}));
}
