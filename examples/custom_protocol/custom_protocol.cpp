// A user's own loading path from powdem's parts: compaction to D = 0.70, a hold, then unloading
// at the paper's tapered rate to zero pressure, run by run_stages(); prints the springback.
#include <cmath>
#include <cstdio>
#include <functional>
#include <span>
#include <vector>

#include "powdem/analysis/springback.hpp"
#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/control/run.hpp"
#include "powdem/control/settle_hold.hpp"
#include "powdem/control/stop_criteria.hpp"
#include "powdem/control/strain_rate_control.hpp"
#include "powdem/control/tapered_rate.hpp"
#include "powdem/packing/random_packing.hpp"
#include "powdem/simulation/simulation.hpp"

int main() {
    using namespace powdem;
    using Law = ElasticPlasticAdhesive<double, AdhesionModel::paper>;  // the paper's law, with friction
    using Model = ContactModel<Law, CoulombFriction<double>>;
    using Sim = Simulation<Model>;
    const double rate = 1000;  // 1/s
    const SpeciesTable<double> species({Material<double>{120e9, 0.34, 400e6, 7800, 0.5}});  // the paper's Fig. 3 material
    PackingRequest<double> request;
    request.particles = 100;
    request.relative_density = 0.35;
    request.radii = RadiusDistribution<double>::monosize(150e-6);
    const auto packing = random_loose_packing(request);
    Sim sim(Model{Law{}, CoulombFriction<double>{0.1}}, species, packing.cell, packing.positions, packing.radii, packing.species,
            LocalDamping<double>(0.3));

    SettleHold hold;  // 200 steps with the cell held; the hold and the taper keep state: wrapped by reference
    hold.steps = 200;
    TaperedRate<IsostaticRate<double>> unload(IsostaticRate<double>{}, rate, 1.0, 0.05);
    double v0 = 0;
    std::vector<Stage<Sim>> stages(3);
    stages[0] = {"compaction", isostatic(-rate), ReachRelativeDensity<double>(0.70), 500};
    stages[1] = {"hold", ConstantVelocityGradient<double>{}, std::ref(hold), 50};
    stages[2] = {"unloading", std::ref(unload), ReachZeroStress<double>{}, 100};
    stages[2].on_begin = [&](Sim& s) {
        unload.reference_load = s.mean_pressure();  // the taper below 0.1 P0 of this compact
        v0 = s.cell().volume();
    };
    auto print = [](const Sim& s, std::size_t k) {
        std::printf("stage %zu step %6llu  D = %.4f  P = %11.5g MPa  Z = %.2f\n", k, (unsigned long long)s.step_count(),
                    s.relative_density(), s.mean_pressure() / 1e6, s.coordination());
    };
    run_stages(sim, std::span(stages), print);
    const double springback = std::log(sim.cell().volume() / v0);
    std::printf("springback e_u = %.4g after unloading from P0 = %.4g MPa\n", springback, unload.reference_load / 1e6);
    return springback > 0 ? 0 : 1;
}
