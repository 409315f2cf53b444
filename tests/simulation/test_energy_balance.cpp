// The energy books of Simulation<EnergyTracking<Model>> (docs/theory.md section 10): the same
// trajectory as the untracked model, to the bit; the balance cell work = change of kinetic and
// stored energy + dissipation closing, and closing faster as the step shrinks (the particles' and
// the contacts' sides are measured apart); each dissipation where physics puts it. On gases of
// plastic, frictional spheres in a fixed and in a shrinking cell, on a Hertz gas, and over the
// paper's whole isostatic experiment (compaction, adhesion switch, unloading, tension).

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "powdem/analysis/observation.hpp"
#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/energy_tracking.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/control/compaction_protocol.hpp"
#include "powdem/control/run.hpp"
#include "powdem/packing/random_packing.hpp"
#include "powdem/simulation/simulation.hpp"
#include "simulation_scenes.hpp"

namespace {

using namespace powdem;

using Law = ElasticPlasticAdhesive<double, AdhesionModel::paper>;
using Frictional = ContactModel<Law, CoulombFriction<double>>;
using Tracked = EnergyTracking<Frictional>;

Material<double> fig3(double w) {
    Material<double> m = fig3_material<double>();
    m.work_of_adhesion = w;
    return m;
}

Packing<double> loose(std::size_t n, std::uint64_t seed) { return powdem_sim_test::monosize_packing(n, 0.35, 150e-6, seed); }

std::vector<Vector3<double>> random_velocities(std::size_t n, double s, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal(0.0, s);
    std::vector<Vector3<double>> v(n);
    for (auto& x : v) x = Vector3<double>(normal(rng), normal(rng), normal(rng));
    return v;
}

// A gas of 100 spheres at 2 m/s (yield speed of the pair: 0.03 m/s, so every impact is plastic)
// run for 5e-5 s at the fixed step dt, the cell shrinking at `rate` (1/s, each axis), no damping.
template <bool Rotations = false, class Model>
EnergyLedger<double> gas(const Model& model, double dt, double rate) {
    const auto p = loose(100, 7);
    SimulationSettings<double> settings;
    settings.time_step = dt;
    Simulation<Model, NoDamping<double>, Rotations> sim(model, SpeciesTable<double>({fig3(0)}), p.cell, p.positions, p.radii, p.species,
                                             NoDamping<double>{}, settings);
    sim.set_velocities(random_velocities(100, 2.0, 3));
    sim.set_velocity_gradient(-rate * Matrix3<double>::Identity());
    const auto steps = static_cast<std::uint64_t>(std::llround(5e-5 / dt));
    sim.advance(steps);
    return sim.energy_ledger();
}

Tracked frictional(double mu) { return Tracked(Frictional(Law{}, CoulombFriction<double>(mu))); }

}  // namespace

TEST_CASE("EnergyTracking: the same trajectory as the model it wraps, to the bit", "[simulation][energy]") {
    const auto p = loose(60, 5);
    const SpeciesTable<double> species({fig3(0.5)});
    Simulation<Frictional> plain(Frictional(Law{}, CoulombFriction<double>(0.1)), species, p.cell, p.positions, p.radii,
                                 p.species, LocalDamping<double>(0.3));
    Simulation<Tracked> tracked(frictional(0.1), species, p.cell, p.positions, p.radii, p.species, LocalDamping<double>(0.3));
    const Matrix3<double> l = -2000.0 * Matrix3<double>::Identity();
    plain.set_velocity_gradient(l);
    tracked.set_velocity_gradient(l);
    plain.advance(3000);
    tracked.advance(3000);
    REQUIRE(plain.contacts_in_touch() > 60);  // a compacted packing, not a gas
    REQUIRE(plain.stress() == tracked.stress());
    for (std::size_t i = 0; i < p.positions.size(); ++i) {
        REQUIRE(plain.particles().position[i] == tracked.particles().position[i]);
        REQUIRE(plain.particles().velocity[i] == tracked.particles().velocity[i]);
    }
    REQUIRE(tracked.energy_ledger().cell_work > 0);
}

TEST_CASE("Energy balance: a gas of plastic, frictional spheres closes, to second order in the step", "[simulation][energy]") {
    const double rate = GENERATE(0.0, 500.0);  // a fixed cell, then one shrinking by 2.5 % per axis
    const double mu = GENERATE(0.0, 0.1);
    const EnergyLedger<double> coarse = gas(frictional(mu), 4e-9, rate);
    const EnergyLedger<double> fine = gas(frictional(mu), 2e-9, rate);
    const double scale = fine.imposed_change;  // the kinetic energy the gas was given
    INFO("rate " << rate << ", mu " << mu << ": residual " << coarse.residual() << " -> " << fine.residual() << " J of " << scale
                 << " J; plasticity " << fine.dissipated.plasticity << ", friction " << fine.dissipated.friction
                 << ", cell work " << fine.cell_work);
    REQUIRE(scale > 0);
    // Tolerance: measured 7e-6 of the energy at dt = 4e-9 s (1/20 of the critical step), the
    // impacts' O(dt^2.5) at the contacts' start and end; 1e-5 keeps a margin.
    REQUIRE(std::abs(coarse.residual()) < 1e-5 * scale);
    // Second order or better: a factor 4 at least for half the step (measured 5-6).
    REQUIRE(std::abs(fine.residual()) < std::abs(coarse.residual()) / 4);
    // Without damping the particles' side equals the kinetic energy's change up to velocity
    // Verlet's bounded (F1^2 - F0^2) dt^2 / 8m term: 1e-6 of the energy (measured 1e-8).
    REQUIRE(std::abs(fine.dissipated.damping) < 1e-6 * scale);
    // Every impact yields: most of the energy goes to plasticity; friction only takes when mu > 0.
    REQUIRE(fine.dissipated.plasticity > 0.2 * scale);
    if (mu > 0) {
        REQUIRE(fine.dissipated.friction > 0.05 * scale);
    } else {
        REQUIRE(fine.dissipated.friction == 0);
        REQUIRE(fine.stored.tangential == 0);
    }
    if (rate > 0) {
        REQUIRE(fine.cell_work > 0);
    } else {
        REQUIRE(fine.cell_work == 0);
    }
}

TEST_CASE("Energy balance with rotations: the torques' work on the spins is booked too", "[simulation][energy]") {
    const EnergyLedger<double> coarse = gas<true>(frictional(0.3), 4e-9, 500.0);
    const EnergyLedger<double> fine = gas<true>(frictional(0.3), 2e-9, 500.0);
    const double scale = fine.imposed_change;
    INFO("residual " << coarse.residual() << " -> " << fine.residual() << " J of " << scale << " J; friction "
                     << fine.dissipated.friction << ", kinetic (with spins) " << fine.kinetic);
    // Tolerances and order as for the gas without rotations above (measured alike).
    REQUIRE(std::abs(coarse.residual()) < 1e-5 * scale);
    REQUIRE(std::abs(fine.residual()) < std::abs(coarse.residual()) / 4);
    REQUIRE(fine.dissipated.friction > 0.05 * scale);
}

TEST_CASE("Energy balance: a Hertz gas loses nothing but the trapezoid rule's error", "[simulation][energy]") {
    using HertzTracked = EnergyTracking<ContactModel<Hertz<double>>>;
    const HertzTracked hertz;
    const EnergyLedger<double> coarse = gas(hertz, 4e-9, 500.0);
    const EnergyLedger<double> fine = gas(hertz, 2e-9, 500.0);
    const double scale = fine.imposed_change + fine.cell_work;
    auto normal_losses = [](const EnergyLedger<double>& l) { return l.dissipated.plasticity + l.dissipated.snaps + l.dissipated.retouches; };
    INFO("residual " << coarse.residual() << " -> " << fine.residual() << "; normal losses " << normal_losses(coarse) << " -> "
                     << normal_losses(fine) << " (snaps " << fine.dissipated.snaps << ", re-touches " << fine.dissipated.retouches
                     << ") of " << scale << " J");
    // Elastic contacts: the normal books' losses are the integration error alone, O(dt^2.5) per
    // impact (a contact formed or opened within a step) and O(dt^2) per step otherwise. Measured
    // 5e-6 of the energy at dt = 4e-9 s; 2e-5 keeps a margin.
    REQUIRE(std::abs(normal_losses(coarse)) < 2e-5 * scale);
    REQUIRE(std::abs(normal_losses(fine)) < std::abs(normal_losses(coarse)) / 3);
    // The balance: measured 6e-6 of the energy at dt = 4e-9 s, 5.5 times less at half the step.
    REQUIRE(std::abs(coarse.residual()) < 2e-5 * scale);
    REQUIRE(std::abs(fine.residual()) < std::abs(coarse.residual()) / 4);
    // Energy is conserved: the kinetic and the stored energy hold all that came in.
    const double held = fine.kinetic - fine.kinetic_start + fine.stored_total() - fine.stored_start.normal;
    REQUIRE(held == Approx(scale).epsilon(2e-5));  // the losses and the residual above
}

TEST_CASE("Energy balance over the isostatic experiment: compaction, adhesion at D0, unloading, tension",
          "[simulation][energy][validation]") {
    auto run = [](double safety) {
        const auto p = loose(100, 1);
        SimulationSettings<double> settings;
        settings.time_step_safety = safety;
        using Sim = Simulation<Tracked>;
        Sim sim(frictional(0.1), SpeciesTable<double>({fig3(0)}), p.cell, p.positions, p.radii, p.species, LocalDamping<double>(0.3),
                settings);
        CompactionProtocolParameters protocol;
        protocol.strain_rate = 1000;  // a test, not a quasi-static measurement
        protocol.relative_density = 0.70;
        protocol.settle_steps = 100;
        protocol.observe_every = 50;
        CompactionProtocol<Sim> experiment(protocol, SpeciesTable<double>({fig3(0.5)}));
        auto observer = [&](const Sim& s, std::size_t k) { experiment.record(observe(s, std::uint32_t(k), Matrix3<double>::Identity()), k); };
        REQUIRE(run_stages(sim, experiment.stages(), observer, NoHook{}).outcome == RunOutcome::stopped);
        return sim.energy_ledger();
    };
    const EnergyLedger<double> coarse = run(0.2);  // the default step: 0.2 of the critical one
    const EnergyLedger<double> fine = run(0.1);
    const auto& d = coarse.dissipated;
    INFO("cell work " << coarse.cell_work << " J; residual " << coarse.residual() << " -> " << fine.residual() << "; damping " << d.damping
                      << ", friction " << d.friction << ", plasticity " << d.plasticity << ", snaps " << d.snaps << ", re-touches "
                      << d.retouches << "; stored " << coarse.stored_total() << ", kinetic " << coarse.kinetic << ", imposed "
                      << coarse.imposed_change);
    // Tolerance: measured 7e-6 of the cell work at the default step (the gas phase's impacts);
    // 3e-5 keeps a margin for other packings.
    REQUIRE(std::abs(coarse.residual()) < 3e-5 * coarse.cell_work);
    REQUIRE(std::abs(fine.residual()) < std::abs(coarse.residual()) / 3);  // measured 5.4: order 2.4
    // Where the work went: mostly plastic flow, then friction and the local damping; at the end
    // of tension (the compact broken, at rest) almost nothing is left stored or moving.
    REQUIRE(d.plasticity > 0.5 * coarse.cell_work);
    REQUIRE(d.friction > 0.05 * coarse.cell_work);
    REQUIRE(d.damping > 0.01 * coarse.cell_work);
    REQUIRE(coarse.stored_total() + coarse.kinetic < 1e-4 * coarse.cell_work);
    // Snaps release stored energy; what they book below zero is the integration error of the
    // contacts lost within a step, of the residual's order.
    REQUIRE(d.snaps > -10 * std::abs(coarse.residual()));
    // Switching the adhesion on at D0 lowers what the plastic contacts store (their branches get a
    // tensile part): energy imposed without work, and less than stored then.
    REQUIRE(coarse.imposed_change < 0);
}
