// Mass upscaling (docs/theory.md section 6): at a small enough inertial number the compaction result
// does not depend on the upscaling factor. Powder of the paper's Fig. 3 material, plastic contacts
// with adhesion, Coulomb friction 0.1, local damping 0.3, 125 spheres, isostatic compaction.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "powdem/analysis/packing_statistics.hpp"
#include "powdem/analysis/quasi_static_indicators.hpp"
#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/control/run.hpp"
#include "powdem/control/stop_criteria.hpp"
#include "powdem/control/strain_rate_control.hpp"
#include "simulation_scenes.hpp"

using namespace powdem_sim_test;

namespace {

constexpr double radius = 50e-6;

template <AdhesionModel Adhesion>
using PowderModel = ContactModel<ElasticPlasticAdhesive<double, Adhesion>, CoulombFriction<double>>;

template <AdhesionModel Adhesion>
PowderModel<Adhesion> powder_model() {
    return PowderModel<Adhesion>{ElasticPlasticAdhesive<double, Adhesion>{}, CoulombFriction<double>(0.1)};
}

// The common start: a loose packing (D = 0.35) compacted quickly (rate 20 /s, mass scaling 1e4)
// to D = 0.60, just below jamming, then taken at rest with fresh contact histories. Every run
// below starts from exactly these positions, so the runs differ only by what they are meant to.
const Packing<double>& start_at_060() {
    static const Packing<double> packing = [] {
        auto sim = make_simulation(powder_model<AdhesionModel::paper>(), fig3_material<double>(),
                                   monosize_packing(125, 0.35, radius, 3), LocalDamping<double>(0.3),
                                   SimulationSettings<double>{.mass_scaling = 1e4});
        run(sim, isostatic(-20.0), ReachRelativeDensity<double>(0.60), 1000000);
        return Packing<double>{sim.cell(), sim.particles().position, sim.particles().radius, sim.particles().species};
    }();
    return packing;
}

struct Compaction {
    double mass_scaling = 0.0;
    std::uint64_t steps = 0;
    double relative_density = 0.0;
    double pressure = 0.0;
    double coordination = 0.0;
    QuasiStaticIndicators<double> indicators{};
    double unloading_fraction = 0.0;  // share of touching contacts on the elastic unloading branch
    double asymmetry = 0.0;           // max |sigma - sigma^T| / max |sigma|: friction, no rotations
};

// From D = 0.60 to 0.70 at the strain rate `rate` (negative: compaction). jitter > 0 displaces
// every starting position by a seeded random 1e-6 R per component: a new realisation of the same
// compaction (the chaotic particle motion amplifies it), to measure the run-to-run scatter.
template <AdhesionModel Adhesion>
Compaction compact_to_070(double mass_scaling, double rate, std::uint64_t jitter = 0) {
    SimulationSettings<double> settings;
    settings.mass_scaling = mass_scaling;
    Packing<double> start = start_at_060();
    if (jitter > 0) {
        std::mt19937_64 rng(jitter);
        std::uniform_real_distribution<double> u(-1e-6 * radius, 1e-6 * radius);
        for (auto& x : start.positions) x += Vector3<double>(u(rng), u(rng), u(rng));
    }
    auto sim = make_simulation(powder_model<Adhesion>(), fig3_material<double>(), start, LocalDamping<double>(0.3), settings);
    const RunResult r = run(sim, isostatic(rate), ReachRelativeDensity<double>(0.70), 1000000);
    Compaction c{mass_scaling, r.steps, sim.relative_density(), sim.mean_pressure(), sim.coordination(),
                 quasi_static_indicators(sim, packing_statistics(sim)), 0.0};
    std::size_t unloading = 0, touching = 0;
    sim.for_each_contact([&](const auto& v) {
        ++touching;
        if (v.force.normal.state == NormalState::unloading) ++unloading;
    });
    c.unloading_fraction = double(unloading) / double(touching);
    const Matrix3<double> sigma = sim.stress();
    c.asymmetry = (sigma - sigma.transpose()).cwiseAbs().maxCoeff() / sigma.cwiseAbs().maxCoeff();
    return c;
}

std::string describe(const Compaction& c) {
    return "f = " + std::to_string(c.mass_scaling) + ": " + std::to_string(c.steps) + " steps, D = " +
           std::to_string(c.relative_density) + ", P = " + std::to_string(c.pressure / 1e6) + " MPa, Z = " +
           std::to_string(c.coordination) + ", I = " + std::to_string(c.indicators.inertial_number) +
           ", unbalanced force ratio = " + std::to_string(c.indicators.unbalanced_force_ratio) +
           ", kinetic/elastic = " + std::to_string(c.indicators.kinetic_elastic_ratio) +
           ", unloading contacts = " + std::to_string(c.unloading_fraction) +
           ", stress asymmetry = " + std::to_string(c.asymmetry);
}

double relative_difference(double a, double b) { return std::abs(a - b) / std::abs(b); }

// Three realisations at mass scaling 1e3 (I ~ 2.2e-4) against one at 1.6e4 (I ~ 8.8e-4), both at
// 10 /s: the mean of the three, its scatter (max - min over the mean) and the reference.
struct Comparison {
    Compaction reference;
    std::vector<Compaction> light;
    double mean = 0.0, scatter = 0.0;
    std::string text;
};

template <AdhesionModel Adhesion>
Comparison compare_deep_quasi_static() {
    Comparison c{compact_to_070<Adhesion>(1.6e4, -10.0), {}, 0.0, 0.0, {}};
    double lo = 1e300, hi = -1e300;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        c.light.push_back(compact_to_070<Adhesion>(1e3, -10.0, seed));
        c.mean += c.light.back().pressure / 3.0;
        lo = std::min(lo, c.light.back().pressure);
        hi = std::max(hi, c.light.back().pressure);
        c.text += describe(c.light.back()) + "\n";
    }
    c.scatter = (hi - lo) / c.mean;
    c.text += describe(c.reference) + "\nmean P at f = 1e3: " + std::to_string(c.mean / 1e6) + " MPa, scatter " +
              std::to_string(c.scatter) + ", difference to f = 1.6e4: " +
              std::to_string(relative_difference(c.mean, c.reference.pressure));
    return c;
}

}  // namespace

TEST_CASE("Mass upscaling by 4x leaves the compaction pressure unchanged at I ~ 1e-3", "[simulation][mass-scaling]") {
    // Proves: at the same strain rate (10 /s), two mass scalings (1.6e4 and 6.4e4: time steps and
    // inertial numbers differing by 2x) give the same mean pressure and coordination at D = 0.70,
    // both runs being quasi-static by the indicators (I ~ 1e-3, unbalanced force ratio < 2e-2,
    // kinetic/elastic < 1e-3).
    // Tolerance on P: 0.25 %. The run-to-run scatter of this compaction at these mass scalings,
    // measured over realisations (start positions jittered by 1e-6 R, or the time step changed by
    // 5-15 %), is 0.01-0.05 % of P (0.25 % at f = 1e3, whose 4x more steps amplify more); other
    // packings (seeds) differ by percent. 0.25 % is 5x the scatter and 10x below the 2.4 % that
    // the paper's law loses at I ~ 2e-4 (see the [validation] tests). Measured: 0.03 %.
    // Z: within 2 % (a few of ~465 contacts).
    const Compaction light = compact_to_070<AdhesionModel::paper>(1.6e4, -10.0);
    const Compaction heavy = compact_to_070<AdhesionModel::paper>(6.4e4, -10.0);
    INFO(describe(light) << "\n" << describe(heavy));
    for (const Compaction* c : {&light, &heavy}) {
        REQUIRE(c->relative_density == Approx(0.70).margin(1e-4));
        REQUIRE(c->indicators.inertial_number < 2.5e-3);
        REQUIRE(c->indicators.unbalanced_force_ratio < 2e-2);
        REQUIRE(c->indicators.kinetic_elastic_ratio < 1e-3);
    }
    REQUIRE(heavy.indicators.inertial_number == Approx(2 * light.indicators.inertial_number).epsilon(0.05));
    REQUIRE(relative_difference(heavy.pressure, light.pressure) < 2.5e-3);
    REQUIRE(relative_difference(heavy.coordination, light.coordination) < 2e-2);
}

TEST_CASE("Below I ~ 5e-4 the paper's onset drop chatters, and the unbalanced-force ratio exposes it",
          "[simulation][mass-scaling][validation]") {
    // A property of the paper's law (docs/theory.md section 3: loading neglects adhesion, so Eq. 11
    // drops the load by 2 sqrt(2 pi w E) a0^(3/2), ~6 % of N0 here, at the onset of unloading),
    // not of the engine: the displacement-consistent test below passes the same comparison.
    // When the overlap grows by less per step than the particles jitter, a plastic contact at
    // h ~ h0 flips plastic/unloading every step (a period-2 chatter the time-step criterion cannot
    // see: a force step is an infinitely stiff spring) and carries a lower mean force. The
    // per-step overlap increment is locked to I (both scale as rate x sqrt(mass scaling)), so the
    // chatter sets in below I ~ 5e-4 whatever rate and mass scaling are chosen.
    // Measured when written: P = 157.0-157.2 MPa at f = 1e3 (I ~ 2.2e-4, scatter 0.1 %) against
    // 161.1 MPa at f = 1.6e4 (I ~ 8.8e-4), unbalanced force ratio 0.11 against 0.006.
    // What must hold: the run does not silently pass for quasi-static. Either the pressures agree
    // (the chatter is gone: then this test should become the plain invariance test), or the slow
    // runs show an unbalanced-force ratio at least 5x the reference's, so that a user who checks
    // the indicators (as the experiments tool does) sees the run is not in equilibrium.
    const Comparison c = compare_deep_quasi_static<AdhesionModel::paper>();
    INFO(c.text);
    REQUIRE(c.light.front().indicators.inertial_number < 5e-4);
    const bool invariant = relative_difference(c.mean, c.reference.pressure) < std::max(3 * c.scatter, 1e-3);
    if (!invariant) {
        for (const Compaction& light : c.light) {
            REQUIRE(light.indicators.unbalanced_force_ratio > 5 * c.reference.indicators.unbalanced_force_ratio);
        }
    }
}

TEST_CASE("Mass upscaling leaves the pressure unchanged at I ~ 2e-4 (displacement-consistent adhesion)",
          "[simulation][mass-scaling][validation]") {
    // Proves: the engine's mass scaling is sound in the deep quasi-static regime when the contact
    // force is continuous at the onset of unloading (AdhesionModel::displacement_consistent, whose
    // punch band removes the load drop of Eq. 11): same comparison and tolerance as the paper's
    // law above, and the slow runs are now the more quasi-static ones (unbalanced force ratio
    // ~1e-4 against 6e-4). Measured: P = 159.5-159.9 MPa at f = 1e3 (scatter 0.25 %) against
    // 160.0 MPa at f = 1.6e4 (difference of the mean 0.2 %).
    const Comparison c = compare_deep_quasi_static<AdhesionModel::displacement_consistent>();
    INFO(c.text);
    REQUIRE(c.light.front().indicators.inertial_number < 5e-4);
    for (const Compaction& light : c.light) REQUIRE(light.indicators.unbalanced_force_ratio < 2e-3);
    REQUIRE(relative_difference(c.mean, c.reference.pressure) < std::max(3 * c.scatter, 1e-3));
}
