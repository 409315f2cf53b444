// The reference itself: brute_force_pairs against an explicit search over lattice images, and
// its refusal of a cell too small for the cutoff.

#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "powdem/neighbour/brute_force_pairs.hpp"
#include "scenes.hpp"

using powdem::IndexPair;
using powdem::Vector3;

TEMPLATE_TEST_CASE("brute_force_pairs agrees with an explicit search over lattice images", "[neighbour]",
                   float, double) {
    using T = TestType;
    for (const auto& scene : powdem_test::standard_scenes<T>(0.15)) {
        const T extra = T(0.25);
        // Wrapped positions differ by fractional coordinates in (-1, 1), and an image within a
        // cutoff below w_min/2 has fractional components below 1/2, so |n_k| <= 1 always; the
        // search goes to 2 as a margin.
        std::vector<Vector3<T>> wrapped;
        for (const auto& x : scene.positions) wrapped.push_back(scene.cell.wrap(x));
        std::vector<IndexPair> reference;
        for (std::size_t i = 0; i < wrapped.size(); ++i) {
            for (std::size_t j = i + 1; j < wrapped.size(); ++j) {
                const T cutoff = scene.radii[i] + scene.radii[j] + extra;
                bool within = false;
                for (int a = -2; a <= 2; ++a)
                    for (int b = -2; b <= 2; ++b)
                        for (int c = -2; c <= 2; ++c) {
                            const Vector3<T> d =
                                wrapped[j] - wrapped[i] + scene.cell.lattice_vector({a, b, c});
                            within = within || d.norm() <= cutoff;
                        }
                if (within)
                    reference.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
            }
        }
        // Pairs within rounding of the cutoff could differ between the two computations; the
        // random scenes have none (checked by the equality itself being exact).
        INFO(scene.name);
        REQUIRE(powdem::brute_force_pairs(scene.cell, scene.x(), scene.r(), extra) == reference);
    }
}

TEST_CASE("brute_force_pairs refuses a cell too small for the cutoff, naming it", "[neighbour]") {
    const auto cell = powdem::PeriodicCell<double>::cube(4.0);
    const std::vector<Vector3<double>> x{Vector3<double>(0, 0, 0), Vector3<double>(1, 1, 1)};
    const std::vector<double> r{1.0, 1.0};
    REQUIRE_THROWS_WITH(powdem::brute_force_pairs(cell, x, r, 0.5),
                        Catch::Contains("2 max_radius + extra_range = 2.5") && Catch::Contains("[0, 2)"));
    const std::vector<double> short_radii{1.0};
    REQUIRE_THROWS_AS(powdem::brute_force_pairs(cell, x, short_radii, 0.0), powdem::invalid_parameter);
}
