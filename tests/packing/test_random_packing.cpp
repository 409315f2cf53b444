// Random loose packings: density, no overlaps (brute force), species volume fractions, seeds.

#include <catch2/catch.hpp>

#include <cmath>

#include "powdem/packing/random_packing.hpp"

using namespace powdem;

namespace {

template <class T>
T smallest_gap(const Packing<T>& p) {
    // Brute force over all pairs with the exact minimum image: the independent overlap check.
    T worst = std::numeric_limits<T>::infinity();
    for (std::size_t i = 0; i < p.positions.size(); ++i) {
        for (std::size_t j = i + 1; j < p.positions.size(); ++j) {
            const T d = p.cell.minimum_image(p.positions[j] - p.positions[i]).norm();
            worst = std::min(worst, d - p.radii[i] - p.radii[j]);
        }
    }
    return worst;
}

}  // namespace

TEMPLATE_TEST_CASE("A random loose packing has the requested density and no overlap", "[packing]", float, double) {
    using T = TestType;
    PackingRequest<T> request;
    request.particles = 300;
    request.relative_density = T(0.30);
    request.radii = RadiusDistribution<T>::monosize(T(1.5e-4));
    const Packing<T> p = random_loose_packing(request);
    REQUIRE(p.positions.size() == 300);
    // The cell side is chosen from the solid volume: D is exact up to rounding of a cube root.
    REQUIRE(p.relative_density() == Approx(0.30).epsilon(100 * std::numeric_limits<T>::epsilon()));
    const T gap = smallest_gap(p);
    INFO("smallest surface gap / R = " << gap / T(1.5e-4));
    REQUIRE(gap >= T(0));
}

TEST_CASE("Polydisperse two-species packing tracks the solid-volume fractions and is reproducible", "[packing]") {
    PackingRequest<double> request;
    request.particles = 500;
    request.relative_density = 0.33;
    request.radii = {1e-4, 2e-4};
    request.species_volume_fractions = {0.7, 0.3};
    request.seed = 42;
    const Packing<double> a = random_loose_packing(request);
    REQUIRE(smallest_gap(a) >= 0.0);
    double v[2] = {0, 0};
    for (std::size_t i = 0; i < a.radii.size(); ++i) v[a.species[i]] += std::pow(a.radii[i], 3);
    const double hard_fraction = v[1] / (v[0] + v[1]);
    // The greedy assignment is never off by more than one particle's volume: (2e-4)^3 / total.
    const double one_particle = std::pow(2e-4, 3) / (v[0] + v[1]);
    INFO("species 1 volume fraction " << hard_fraction);
    REQUIRE(std::abs(hard_fraction - 0.3) <= one_particle);

    const Packing<double> b = random_loose_packing(request);
    REQUIRE(a.positions == b.positions);  // same seed, same packing, bit for bit
    request.seed = 43;
    const Packing<double> c = random_loose_packing(request);
    REQUIRE(!(a.positions == c.positions));
}

TEST_CASE("Bad packing requests are refused with the parameter named", "[packing]") {
    PackingRequest<double> r;
    r.radii = RadiusDistribution<double>::monosize(1e-4);
    auto with = [&](auto change) {
        PackingRequest<double> copy = r;
        change(copy);
        return copy;
    };
    REQUIRE_THROWS_WITH(random_loose_packing(with([](auto& q) { q.relative_density = 0.5; })),
                        Catch::Contains("relative_density") && Catch::Contains("(0, 0.38"));
    REQUIRE_THROWS_WITH(random_loose_packing(with([](auto& q) { q.particles = 1; })), Catch::Contains("particles"));
    REQUIRE_THROWS_WITH(random_loose_packing(with([](auto& q) { q.radii = RadiusDistribution<double>::uniform(2e-4, 1e-4); })), Catch::Contains("max_radius"));
    REQUIRE_THROWS_WITH(random_loose_packing(with([](auto& q) { q.radii = RadiusDistribution<double>::uniform(0.0, 1e-4); })), Catch::Contains("min_radius"));
    REQUIRE_THROWS_WITH(random_loose_packing(with([](auto& q) { q.species_volume_fractions = {0.5, 0.4}; })),
                        Catch::Contains("species_volume_fractions"));
    REQUIRE_THROWS_AS(random_loose_packing(with([](auto& q) { q.relative_density = 0.37; q.particles = 2000; q.attempts_per_particle = 20; })),
                      numerical_failure);
}
