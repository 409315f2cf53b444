// custom_solver: a user's own solver, assembled from powdem's parts around a contact law the user
// writes (here: a linear spring with cohesion), without touching powdem.
//
//   1. the law: a plain struct meeting powdem::NormalLaw (contact/concepts.hpp): scalar_type,
//      history_type, evaluate, stiffness, interaction_range;
//   2. powdem::harness (contact/law_test_harness.hpp) checks it: force continuity along a path
//      through every branch, passivity over a closed cycle, reversibility;
//   3. powdem::ContactModel composes it with powdem's CoulombFriction; powdem::Simulation runs it on a
//      random loose packing, driven by powdem's strain-rate controller, stop criteria and run():
//      compaction, unloading to zero pressure, and tension through the tensile failure pressure.
//
// Exit code 0 when the harness accepts the law and the run ends as it should, 1 otherwise.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <span>
#include <vector>

#include "powdem/contact/concepts.hpp"
#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/law_test_harness.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/contact/species_table.hpp"
#include "powdem/control/run.hpp"
#include "powdem/control/stop_criteria.hpp"
#include "powdem/control/strain_rate_control.hpp"
#include "powdem/packing/random_packing.hpp"
#include "powdem/simulation/simulation.hpp"

// ---- 1. The user's contact law -------------------------------------------------------------
// A linear spring with cohesion, acting slightly beyond touching:
//   h >= 0:           N = k h - F_c              (spring, offset by the cohesive force)
//   -range < h < 0:   N = -F_c (1 + h / range)   (the cohesion fades linearly across a small gap)
//   h <= -range:      N = 0
// N is a continuous function of h alone: elastic, conservative, no memory (NoHistory). The contact
// radius it reports is that of the flat punch with the spring's stiffness, a = k / (2 E_pq), so that
// CoulombFriction's sticking stiffness 2 E_pq a is k (times its stiffness ratio).
template <powdem::Real T>
struct CohesiveLinearSpring {
    using scalar_type = T;
    using history_type = powdem::NoHistory;

    T stiffness_k;  // k, N/m
    T cohesion;     // F_c, N
    T range;        // m: the gap across which the cohesion acts (sets the neighbour cutoff)

    powdem::NormalResponse<T> evaluate(T h, const powdem::PairProperties<T>& pair, history_type&) const noexcept {
        if (h <= -range) return {};  // separated: no force
        const T a = stiffness_k / (T(2) * pair.effective_modulus);
        const T n = h >= T(0) ? stiffness_k * h - cohesion : -cohesion * (T(1) + h / range);
        return {n, a, powdem::NormalState::elastic};
    }
    T stiffness(T h, const powdem::PairProperties<T>&, const history_type&) const noexcept {
        return h <= -range ? T(0) : std::max(stiffness_k, cohesion / range);  // bound of |dN/dh|
    }
    T interaction_range(const powdem::PairProperties<T>&) const noexcept { return range; }
};
static_assert(powdem::NormalLaw<CohesiveLinearSpring<double>>);

int main() try {
    using Law = CohesiveLinearSpring<double>;
    const double radius = 150e-6;
    const Law law{2e5, 0.01, 0.05 * radius};  // k = 200 kN/m, F_c = 10 mN, range = 0.05 R
    // Elastic ("hard") spheres: E and nu give E_pq (friction), the density the masses.
    const powdem::Material<double> material{120e9, 0.34, std::numeric_limits<double>::infinity(), 7800, 0};
    const powdem::SpeciesTable<double> species({material});
    const auto pair = species.checked_pair(0, 0, radius, radius);

    // ---- 2. The harness validates the law ---------------------------------------------------
    // A closed cycle of overlaps through every branch: from beyond the range into compression and back.
    const std::vector<double> waypoints{-1.5 * law.range, 0.02 * radius, -1.5 * law.range};
    const auto path = powdem::harness::piecewise_linear_path<double>(waypoints, 400);
    const auto samples = powdem::harness::drive(law, pair, std::span<const double>(path));
    // Tolerance: rounding of k h at the largest overlap (~1e-15 relative of the peak force).
    const double peak = law.stiffness_k * 0.02 * radius;
    const auto jumps = powdem::harness::force_discontinuities<double>(samples, 1e-9, 1e-12 * peak);
    const double work = powdem::harness::work_done_on_contact<double>(samples);
    const double work_bound = powdem::harness::work_quadrature_bound<double>(samples);
    const double retrace = powdem::harness::retrace_mismatch(law, pair, std::span<const double>(path).first(401));
    const bool law_ok = jumps.empty() && std::abs(work) <= work_bound + 1e-12 * peak * 0.02 * radius && retrace == 0.0;
    std::printf("harness: %zu force jumps, work over the closed cycle %.3g J (quadrature bound %.3g J), "
                "retrace mismatch %.3g N -> %s\n",
                jumps.size(), work, work_bound, retrace, law_ok ? "continuous, passive, reversible" : "REJECTED");
    if (!law_ok) return 1;

    // ---- 3. The solver: powdem's contact model, simulation, packing, controller and run() -------
    using Model = powdem::ContactModel<Law, powdem::CoulombFriction<double>>;
    using Sim = powdem::Simulation<Model>;  // default damping: Cundall local damping
    powdem::PackingRequest<double> request;
    request.particles = 200;
    request.relative_density = 0.35;
    request.radii = powdem::RadiusDistribution<double>::monosize(radius);
    const auto packing = powdem::random_loose_packing(request);
    // The energy blow-up check assumes a passive packing that stores no energy to begin with; the
    // cohesion turns its own potential energy into motion (pairs within its range pull together and
    // the packing does work on the boundary), so the check is off for this law.
    powdem::SimulationSettings<double> settings;
    settings.energy_blow_up_factor = std::numeric_limits<double>::infinity();
    Sim sim(Model{law, powdem::CoulombFriction<double>{0.1}}, species, packing.cell, packing.positions, packing.radii,
            packing.species, powdem::LocalDamping<double>(0.3), settings);

    auto report = [](const char* stage, const Sim& s) {  // Z counts the pairs within the cohesive range
        std::printf("%-10s step %7llu  D = %.4f  P = %10.4g kPa  Z = %.2f\n", stage,
                    static_cast<unsigned long long>(s.step_count()), s.relative_density(), s.mean_pressure() / 1e3,
                    s.coordination());
    };
    const double rate = 200;  // 1/s
    powdem::run(sim, powdem::isostatic(-rate), powdem::ReachRelativeDensity<double>(0.62), 2'000'000);
    report("compacted", sim);
    const double pressure_compacted = sim.mean_pressure();
    powdem::run(sim, powdem::isostatic(rate), powdem::ReachZeroStress<double>{}, 2'000'000);
    report("unloaded", sim);
    powdem::PassPressureMinimum<double> failure;
    const auto tension = powdem::run(sim, powdem::isostatic(rate), failure, 2'000'000);
    report("pulled", sim);
    std::printf("tensile failure pressure pf = %.4g kPa (%.3g of the compaction pressure), from the cohesion F_c = %.3g N\n",
                failure.failure_pressure() / 1e3, failure.failure_pressure() / pressure_compacted, law.cohesion);
    return tension.outcome == powdem::RunOutcome::stopped && failure.failure_pressure() > 0 ? 0 : 1;
} catch (const std::exception& e) {  // SimulationFailure names the step, the contact and the cause
    std::fprintf(stderr, "custom_solver: %s\n", e.what());
    return 1;
}
