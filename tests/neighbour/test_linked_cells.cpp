// LinkedCells: bin counts from perpendicular widths, every particle binned once, distinct
// adjacent bins when there are fewer than 3 per direction, and every close pair in adjacent bins.

#include <catch2/catch.hpp>

#include <algorithm>
#include <set>
#include <vector>

#include "powdem/neighbour/brute_force_pairs.hpp"
#include "powdem/neighbour/linked_cells.hpp"
#include "scenes.hpp"

using powdem::LinkedCells;
using powdem::Matrix3;
using powdem::PeriodicCell;
using powdem::Vector3;

TEMPLATE_TEST_CASE("LinkedCells puts every close pair in the same or adjacent bins", "[neighbour]", float,
                   double) {
    using T = TestType;
    for (const auto& scene : powdem_test::standard_scenes<T>(0.5)) {
        // Bins of 2 r_max + 0.3, the size VerletList uses for its cutoff.
        const T r_max = *std::max_element(scene.radii.begin(), scene.radii.end());
        const T bin_size = T(2) * r_max + T(0.3);
        LinkedCells<T> bins;
        bins.build(scene.cell, scene.x(), bin_size);
        INFO(scene.name << ", bins " << bins.bin_counts().transpose());

        // Each slab at least bin_size wide, as few bins as allowed by that.
        for (int k = 0; k < 3; ++k) {
            const T width = scene.cell.perpendicular_widths()[k];
            REQUIRE(width / T(bins.bin_counts()[k]) >= bin_size);
        }

        std::vector<int> seen(scene.positions.size(), 0);
        for (std::size_t b = 0; b < bins.num_bins(); ++b) {
            for (const auto i : bins.particles_in(b)) {
                ++seen[i];
                REQUIRE(bins.bin_of(i) == b);
            }
            const auto members = bins.particles_in(b);
            REQUIRE(std::is_sorted(members.begin(), members.end()));
        }
        REQUIRE(std::all_of(seen.begin(), seen.end(), [](int c) { return c == 1; }));

        for (const auto& pair :
             powdem::brute_force_pairs(scene.cell, scene.x(), scene.r(), bin_size - T(2) * r_max)) {
            std::set<std::size_t> adjacent;
            bins.for_each_adjacent_bin(bins.bin_of(pair.first), [&](std::size_t b) { adjacent.insert(b); });
            INFO("pair " << pair.first << "," << pair.second);
            REQUIRE(adjacent.count(bins.bin_of(pair.second)) == 1);
        }
    }
}

TEST_CASE("LinkedCells visits each distinct adjacent bin once when a direction has 1 or 2 bins",
          "[neighbour]") {
    // Widths 10, 5, 2.5 with bin size 2.5: 4, 2 and 1 bins.
    const auto cell = PeriodicCell<double>::cuboid(10.0, 5.0, 2.5);
    const std::vector<Vector3<double>> x{Vector3<double>(1, 1, 1), Vector3<double>(9, 4, 2)};
    LinkedCells<double> bins;
    bins.build(cell, x, 2.5);
    REQUIRE(bins.bin_counts() == Eigen::Vector3i(4, 2, 1));
    for (std::size_t b = 0; b < bins.num_bins(); ++b) {
        std::vector<std::size_t> visited;
        bins.for_each_adjacent_bin(b, [&](std::size_t a) { visited.push_back(a); });
        std::sort(visited.begin(), visited.end());
        INFO("bin " << b);
        REQUIRE(std::adjacent_find(visited.begin(), visited.end()) == visited.end());  // no bin twice
        REQUIRE(visited.size() == 3u * 2u * 1u);  // min(n, 3) per direction
        REQUIRE(std::binary_search(visited.begin(), visited.end(), b));
    }
}

TEST_CASE("LinkedCells caps the bin count for a large cell with few particles", "[neighbour]") {
    const auto cell = PeriodicCell<double>::cube(1000.0);
    const std::vector<Vector3<double>> x{Vector3<double>(1, 1, 1), Vector3<double>(500, 500, 500)};
    LinkedCells<double> bins;
    bins.build(cell, x, 1.0);
    INFO("bins " << bins.bin_counts().transpose());
    REQUIRE(bins.num_bins() <= 27);  // max(27, 2 N): never a billion empty bins
}
