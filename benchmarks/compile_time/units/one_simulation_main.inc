// The body of the two one_simulation units (benchmarks/compile_time): the README's small
// simulation. Included after the headers each unit chooses.
int main() {
    using namespace powdem;
    using Model = ContactModel<ElasticPlasticAdhesive<double>, CoulombFriction<double>>;

    PackingRequest<double> request;           // a random loose packing in a periodic cube (seeded)
    request.particles = 100;
    request.relative_density = 0.35;
    request.radii = RadiusDistribution<double>::monosize(150e-6);
    const Packing<double> packing = random_loose_packing(request);

    Simulation<Model> sim(Model{ElasticPlasticAdhesive<double>{}, CoulombFriction<double>{0.1}},
                          SpeciesTable<double>({fig3_material<double>()}), packing.cell, packing.positions,
                          packing.radii, packing.species, LocalDamping<double>(0.3));
    run(sim, isostatic(-300.0), ReachRelativeDensity<double>(0.80), 10'000'000);  // compact at 300 1/s
    const double d0 = sim.relative_density();
    std::printf("compacted: D = %.3f  Z = %.1f  P = %.0f MPa\n", d0, sim.coordination(), 1e-6 * sim.mean_pressure());
    run(sim, isostatic(+300.0), ReachZeroStress<double>{}, 10'000'000);            // unload to P = 0
    std::printf("unloaded:  D = %.3f  Z = %.1f  springback ln(D0/D) = %.3f\n", sim.relative_density(),
                sim.coordination(), std::log(d0 / sim.relative_density()));
}
