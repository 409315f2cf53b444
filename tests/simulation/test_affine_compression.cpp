// Isostatic compaction of a simple cubic lattice: the motion stays affine by symmetry, so every
// overlap is the mean indentation of Eq. 16 with D_i = pi/6 (the density of the touching lattice).

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "powdem/analysis/springback.hpp"
#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/contact/plastic_similarity.hpp"
#include "powdem/control/run.hpp"
#include "powdem/control/stop_criteria.hpp"
#include "powdem/control/strain_rate_control.hpp"
#include "simulation_scenes.hpp"

using namespace powdem_sim_test;

TEST_CASE("Isostatic compaction of a simple cubic lattice gives the overlaps of Eq. 16", "[simulation][affine]") {
    // Proves: under L = rate I the cell and the particles deform by the same exp(L dt), the
    // velocity fluctuations stay zero (every sphere is pulled equally by its six neighbours), and
    // the overlaps follow h = 2R (1 - (D_i / D)^(1/3)) with D_i = pi/6 (Eq. 16: d = 2R (D_i/D)^(1/3)
    // for the lattice) at the density D the Simulation reports, from touching to D0 = 0.60
    // (h0 = 0.089 R). With the paper's powder law (fig. 3 material, plastic + adhesion, Coulomb
    // 0.1, local damping 0.3) the stress is also the closed form N(h)/d^2 of the loading curve
    // (Hertz up to h_y, then 6 pi c2 Sigma r h).
    // Tolerances: h is 2R minus a distance carrying a few ulps of the cell size (4 d ~ 8R), so
    // |h - h_Eq16| <= 1e-12 R (about 40 ulps of the cell) at every sample; the stress inherits the
    // relative error of h, at most ~1e-9 at the first, tiny overlaps: 1e-8 relative.
    const double radius = 50e-6;
    const int n = 4;
    const Material<double> material = fig3_material<double>();
    const PairProperties<double> pair = make_pair_properties(material, radius, radius);
    const double touching = std::numbers::pi / 6.0;
    using Model = ContactModel<ElasticPlasticAdhesive<double>, CoulombFriction<double>>;
    auto sim = make_simulation(Model{ElasticPlasticAdhesive<double>{}, CoulombFriction<double>(0.1)}, material,
                               simple_cubic(n, 2 * radius, radius), LocalDamping<double>(0.3));
    REQUIRE(sim.relative_density() == Approx(touching).epsilon(1e-14));

    int samples = 0;
    double worst_overlap_error = 0.0, worst_stress_error = 0.0, worst_velocity = 0.0;
    auto observe = [&](const auto& s) {
        const double density = s.relative_density();
        if (density <= touching) return;
        const double expected = mean_indentation(radius, density, touching);
        std::size_t contacts = 0;
        s.for_each_contact([&](const auto& c) {
            ++contacts;
            worst_overlap_error = std::max(worst_overlap_error, std::abs(c.overlap - expected) / radius);
        });
        for (const auto& v : s.particles().velocity) worst_velocity = std::max(worst_velocity, v.norm());
        if (expected > 1e-6 * radius) {
            const double spacing = std::cbrt(s.cell().volume()) / n;
            const double stress = PlasticSimilarity<double>{}.loading_force(expected, pair) / (spacing * spacing);
            for (int i = 0; i < 3; ++i)
                worst_stress_error = std::max(worst_stress_error, std::abs(s.stress()(i, i) / stress - 1.0));
        }
        INFO("step " << s.step_count() << ", D = " << density << ": " << contacts << " contacts");
        CHECK(contacts == std::size_t(3 * n * n * n));
        ++samples;
    };
    // ~3000 steps from D = pi/6 to 0.60 (strain ln(0.6/0.5236)/3 = 0.045).
    const RunResult result = run(sim, isostatic(-2000.0), ReachRelativeDensity<double>(0.60), 20000, observe, 100);
    const double h0 = mean_indentation(radius, sim.relative_density(), touching);
    INFO("steps = " << result.steps << ", samples = " << samples << ", final h0/R = " << h0 / radius
                    << ", worst |h - h_Eq16|/R = " << worst_overlap_error << ", worst stress error = " << worst_stress_error
                    << ", worst |v| = " << worst_velocity << " m/s");
    REQUIRE(result.outcome == RunOutcome::stopped);
    REQUIRE(samples > 10);
    REQUIRE(h0 / radius == Approx(0.089).margin(0.001));
    REQUIRE(worst_overlap_error < 1e-12);
    REQUIRE(worst_stress_error < 1e-8);
    // Affine: the fluctuating velocities stay at rounding level (forces cancel to ~ulps of N), far
    // below the affine speed rate x side ~ 0.4 m/s.
    REQUIRE(worst_velocity < 1e-9);
}
