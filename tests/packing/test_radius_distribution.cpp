// Radius distributions (packing/radius_distribution.hpp): each law's draws against its closed
// forms, the per-species packings they make, the realised statistics, and the skin the engine
// takes from the smallest sphere.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/packing/radius_distribution.hpp"
#include "powdem/packing/random_packing.hpp"
#include "powdem/simulation/simulation.hpp"

using namespace powdem;

namespace {

double mean_of(const std::vector<double>& v, auto f) {
    double s = 0;
    for (const double x : v) s += f(x);
    return s / double(v.size());
}

}  // namespace

TEST_CASE("Uniform and monosize draws are the packing's historical draws, bit for bit", "[packing][radii]") {
    // random_loose_packing drew r = lo + (hi - lo) U before distributions existed: the same
    // stream must give the same radii, so that every seed's packing is unchanged.
    std::mt19937_64 a(11), b(11);
    std::uniform_real_distribution<double> unit(0, 1);
    const auto d = RadiusDistribution<double>::uniform(1e-4, 3e-4);
    const std::vector<double> drawn = d.draw(500, a);
    for (const double r : drawn) REQUIRE(r == 1e-4 + (3e-4 - 1e-4) * unit(b));
    const auto mono = RadiusDistribution<double>::monosize(1.5e-4).draw(10, a);
    CHECK(std::all_of(mono.begin(), mono.end(), [](double r) { return r == 1.5e-4; }));
}

TEST_CASE("Log-normal draws: ln r normal about the median, truncated, with the closed-form E[r^3]", "[packing][radii]") {
    const double median = 1e-4, sigma = 0.3;
    const auto d = RadiusDistribution<double>::log_normal(median, sigma);  // truncated at 3 sigma
    REQUIRE_NOTHROW(d.validate());
    std::mt19937_64 rng(5);
    const std::size_t n = 200000;
    const std::vector<double> r = d.draw(n, rng);
    CHECK(*std::min_element(r.begin(), r.end()) >= d.min_radius);
    CHECK(*std::max_element(r.begin(), r.end()) <= d.max_radius);
    // ln r: mean ln(median) and (truncated at 3 sigma) a standard deviation 0.9866 sigma. 5
    // standard errors: sigma / sqrt(n) = 6.7e-4 for the mean.
    const double mean_log = mean_of(r, [](double x) { return std::log(x); });
    const double var_log = mean_of(r, [&](double x) { return std::pow(std::log(x) - mean_log, 2); });
    CHECK(std::abs(mean_log - std::log(median)) < 5 * sigma / std::sqrt(double(n)));
    CHECK(std::sqrt(var_log) == Approx(0.98658 * sigma).epsilon(5e-3));  // 0.98658: 1 - 2*3*phi(3)/(1 - 2 Phi(-3)), square-rooted
    // E[r^3] from the truncated closed form against the sample mean, to 5 standard errors.
    const double m3 = mean_of(r, [](double x) { return x * x * x; });
    const double sd3 = std::sqrt(mean_of(r, [&](double x) { return std::pow(x * x * x - m3, 2); }));
    CHECK(std::abs(d.mean_cube() - m3) < 5 * sd3 / std::sqrt(double(n)));
    // Untruncated limit: median^3 exp(9 sigma^2 / 2).
    const auto wide = RadiusDistribution<double>::log_normal(median, sigma, 1e-9, 1.0);
    CHECK(wide.mean_cube() == Approx(std::pow(median, 3) * std::exp(4.5 * sigma * sigma)).epsilon(1e-12));
}

TEST_CASE("A list distribution repeats its radii in order; uniform E[r^3] is its closed form", "[packing][radii]") {
    const auto d = RadiusDistribution<double>::list({1e-4, 2e-4, 1.5e-4});
    CHECK(d.min_radius == 1e-4);
    CHECK(d.max_radius == 2e-4);
    std::mt19937_64 rng(1);
    CHECK(d.draw(5, rng) == std::vector<double>{1e-4, 2e-4, 1.5e-4, 1e-4, 2e-4});
    CHECK(d.mean_cube() == Approx((1e-12 + 8e-12 + 3.375e-12) / 3).epsilon(1e-14));
    // Uniform on [a, b]: the integral of r^3 / (b - a), against the trapezoid rule on 10^5 intervals.
    const auto u = RadiusDistribution<double>::uniform(1e-4, 3e-4);
    double trapezoid = 0;
    const int k = 100000;
    for (int i = 0; i <= k; ++i) {
        const double x = 1e-4 + 2e-4 * i / k;
        trapezoid += (i == 0 || i == k ? 0.5 : 1.0) * x * x * x;
    }
    trapezoid /= k;
    CHECK(u.mean_cube() == Approx(trapezoid).epsilon(1e-9));  // trapezoid error ~ (h/L)^2 = 1e-10
}

TEST_CASE("Bad radius distributions are refused with the member named", "[packing][radii]") {
    CHECK_THROWS_WITH(RadiusDistribution<double>::uniform(0.0, 1e-4).validate(), Catch::Contains("radii.min_radius"));
    CHECK_THROWS_WITH(RadiusDistribution<double>::uniform(2e-4, 1e-4).validate(), Catch::Contains("radii.max_radius"));
    CHECK_THROWS_WITH(RadiusDistribution<double>::log_normal(1e-4, 0.0).validate(), Catch::Contains("radii.log_sigma"));
    CHECK_THROWS_WITH(RadiusDistribution<double>::log_normal(1e-4, 2.5).validate(), Catch::Contains("radii.log_sigma"));
    // A truncation that keeps almost none of the mass would make the rejection sampler spin.
    CHECK_THROWS_WITH(RadiusDistribution<double>::log_normal(1e-4, 0.1, 2e-4, 3e-4).validate(),
                      Catch::Contains("keeps") && Catch::Contains("[0.01, 1]"));
    CHECK_THROWS_WITH(RadiusDistribution<double>::list({}).validate("species_radii[1]"), Catch::Contains("species_radii[1]"));
    CHECK_THROWS_WITH(RadiusDistribution<double>::list({1e-4, -1e-4}).validate(), Catch::Contains("radii.values[1]"));
}

TEST_CASE("Per-species distributions: each species draws its own radii, the volumes follow the fractions", "[packing][radii]") {
    PackingRequest<double> request;
    request.particles = 600;
    request.relative_density = 0.3;
    request.species_volume_fractions = {0.5, 0.5};
    request.species_radii = {RadiusDistribution<double>::log_normal(1e-4, 0.15), RadiusDistribution<double>::uniform(0.6e-4, 0.8e-4)};
    request.seed = 9;
    const Packing<double> p = random_loose_packing(request);
    REQUIRE(p.radii.size() == 600);
    double volume[2] = {0, 0};
    std::size_t count[2] = {0, 0};
    for (std::size_t i = 0; i < p.radii.size(); ++i) {
        const auto s = p.species[i];
        REQUIRE(s < 2);
        CHECK(p.radii[i] >= request.species_radii[s].min_radius);
        CHECK(p.radii[i] <= request.species_radii[s].max_radius);
        volume[s] += std::pow(p.radii[i], 3);
        ++count[s];
    }
    // The counts make the expected volumes follow the fractions, to one particle's share.
    const std::vector<std::size_t> counts = detail::species_counts(request);
    const double e0 = double(counts[0]) * request.species_radii[0].mean_cube();
    const double e1 = double(counts[1]) * request.species_radii[1].mean_cube();
    CHECK(std::abs(e1 / (e0 + e1) - 0.5) < request.species_radii[0].mean_cube() / (e0 + e1));
    CHECK(counts[0] == count[0]);
    // The realised volumes scatter by the draws: ~145 large spheres of ln-sigma 0.15 (r^3 of
    // relative standard deviation 0.47) give the fraction a standard error of about 0.01; 0.04 is 4.
    const double fraction = volume[1] / (volume[0] + volume[1]);
    INFO("small species: " << count[1] << " particles, volume fraction " << fraction);
    CHECK(std::abs(fraction - 0.5) < 0.04);
    CHECK(count[1] > count[0]);  // the small spheres are the many
    CHECK(p.relative_density() == Approx(0.3).epsilon(1e-12));
    CHECK(random_loose_packing(request).positions == p.positions);  // reproducible
    // The species_radii must match the species.
    request.species_radii.pop_back();
    CHECK_THROWS_WITH(random_loose_packing(request), Catch::Contains("species_radii has 1 distributions for 2"));
}

TEST_CASE("radius_statistics: nearest-rank quantiles and the volume median of a known list", "[packing][radii]") {
    const std::vector<double> r{5, 1, 4, 2, 3, 6, 7, 8, 9, 10};
    const RadiusStatistics<double> s = radius_statistics(r);
    CHECK(s.count == 10);
    CHECK(s.min == 1);
    CHECK(s.max == 10);
    CHECK(s.mean == 5.5);
    CHECK(s.standard_deviation == Approx(std::sqrt(8.25)).epsilon(1e-15));
    CHECK(s.r10 == 1);
    CHECK(s.r50 == 5);
    CHECK(s.r90 == 9);
    // sum r^3 = 3025; cumulative 1 + 8 + ... + 512 (to 8) = 1296, + 729 = 2025 >= 1512.5: 9.
    CHECK(s.r50_volume == 9);
    CHECK_THROWS_WITH(radius_statistics(std::vector<double>{}), Catch::Contains("at least one radius"));
}

TEST_CASE("The Verlet skin is skin_ratio times the smallest radius", "[packing][radii][simulation]") {
    PackingRequest<double> request;
    request.particles = 60;
    request.relative_density = 0.2;
    request.radii = RadiusDistribution<double>::uniform(0.5e-4, 2e-4);
    const Packing<double> p = random_loose_packing(request);
    using Model = ContactModel<Hertz<double>>;
    Simulation<Model> sim(Model{Hertz<double>{}}, SpeciesTable<double>({fig3_material<double>()}), p.cell, p.positions, p.radii,
                          p.species, LocalDamping<double>(0.3));
    CHECK(sim.neighbours().skin() == sim.settings().skin_ratio * *std::min_element(p.radii.begin(), p.radii.end()));
}
