// CompactionProtocol on a real Simulation (60 particles of the paper's Fig. 3 material): its
// stages, the adhesion switch at D0 (replace_species) and a checkpoint in the middle of the
// unloading from which a rebuilt simulation and protocol continue to the same results.

#include <catch2/catch.hpp>

#include <cstdint>
#include <optional>
#include <vector>

#include "powdem/analysis/observation.hpp"
#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/control/compaction_protocol.hpp"
#include "powdem/control/run.hpp"
#include "powdem/packing/random_packing.hpp"
#include "powdem/simulation/simulation.hpp"

using namespace powdem;

namespace {

using Law = ElasticPlasticAdhesive<double, AdhesionModel::paper>;
using Model = ContactModel<Law, CoulombFriction<double>>;
using Sim = Simulation<Model>;

SpeciesTable<double> fig3(double w) { return SpeciesTable<double>({Material<double>{120e9, 0.34, 400e6, 7800, w}}); }

CompactionProtocolParameters small_run() {
    CompactionProtocolParameters p;
    p.strain_rate = 1000;  // fast: a unit test, not a quasi-static measurement
    p.relative_density = 0.68;
    p.settle_steps = 100;
    p.observe_every = 50;
    p.jamming_pressure = 1e5;
    return p;
}

Sim make_sim(const SpeciesTable<double>& species) {
    PackingRequest<double> request;
    request.particles = 60;
    request.relative_density = 0.35;
    request.radii = RadiusDistribution<double>::monosize(150e-6);
    const auto packing = random_loose_packing(request);
    return Sim(Model{Law{}, CoulombFriction<double>{0.1}}, species, packing.cell, packing.positions, packing.radii, packing.species,
               LocalDamping<double>(0.3));
}

// Asks for a checkpoint (and optionally a stop) at one step of the unloading; keeps what it saved.
struct CheckpointAt {
    std::uint64_t unloading_step;
    bool stop;
    const CompactionProtocol<Sim>* protocol;
    std::optional<Sim::State> state;
    std::optional<CompactionProtocolState> protocol_state;
    StagePosition position;
    HookReply operator()(const Sim&, const StageEvent& ev) {
        if (ev.kind != StageEventKind::stepped || ev.name != "unloading" || ev.stage_steps != unloading_step) return HookReply::proceed;
        return stop ? HookReply::checkpoint_and_stop : HookReply::checkpoint;
    }
    void checkpoint(Sim& sim, const StagePosition& at) {
        state = sim.capture_state();
        protocol_state = protocol->state();
        position = at;
    }
};

}  // namespace

TEST_CASE("CompactionProtocol: stages, the adhesion switch at D0, and a resume from its plain-data state", "[control]") {
    const auto dry = fig3(0), wet = fig3(0.5);
    CompactionProtocol<Sim> whole(small_run(), wet);
    REQUIRE(whole.stages().size() == 5);
    REQUIRE(whole.stages()[0].name == "gas");
    REQUIRE(whole.phase(4) == ProtocolPhase::tension);

    // The uninterrupted run (with the same checkpoint, which rebuilds the neighbour list).
    Sim a = make_sim(dry);
    std::vector<Observation> rows;
    auto observer = [&](const Sim& s, std::size_t k) {
        rows.push_back(observe(s, std::uint32_t(k), Matrix3<double>::Identity()));
        whole.record(rows.back(), k);
    };
    CheckpointAt same{200, false, &whole, {}, {}, {}};
    REQUIRE(run_stages(a, whole.stages(), observer, same).outcome == RunOutcome::stopped);
    const auto end = whole.state();

    // w acts from D0 on: no compaction row has c-bar > 0; at D0 (after the switch) c-bar > 0.
    bool dry_compaction = true;
    for (const auto& r : rows) dry_compaction = dry_compaction && (r.stage > 1 || r.mean_adhesion_parameter == 0);
    INFO("c-bar at D0 " << end.at_d0.statistics.mean_adhesion_parameter << ", P0 " << whole.p0() << " Pa, pf " << whole.tension().failure_pressure());
    REQUIRE(dry_compaction);
    REQUIRE(end.at_d0.statistics.mean_adhesion_parameter > 0);
    REQUIRE(end.at_d0.relative_density >= 0.68);
    REQUIRE(end.unloaded.relative_density < end.at_d0.relative_density);  // springback
    REQUIRE(whole.tension().reason() != TensileStop::running);

    // The jamming mark is the D and Z of the first compaction-side row (gas or compaction) at or
    // above the jamming pressure, read here from the rows themselves.
    const Observation* jammed = nullptr;
    for (const auto& r : rows) {
        if (r.stage <= 1 && r.mean_pressure >= 1e5) {
            jammed = &r;
            break;
        }
    }
    REQUIRE(jammed != nullptr);
    CHECK(end.marks.jamming_density == jammed->relative_density);
    CHECK(end.marks.jamming_coordination == jammed->coordination);

    // The interrupted run: stopped at the checkpoint, rebuilt from the state with the wet table
    // and a fresh protocol restored from the plain data, continued from the position.
    Sim b = make_sim(dry);
    CompactionProtocol<Sim> first(small_run(), wet);
    CheckpointAt cut{200, true, &first, {}, {}, {}};
    REQUIRE(run_stages(b, first.stages(), NoObserver{}, cut).outcome == RunOutcome::interrupted);
    REQUIRE(cut.state.has_value());
    REQUIRE(cut.position.stage == 2);
    // The table a restore needs (restore_state refuses another): wet once the unloading stage,
    // whose on_begin switches w, was entered; dry before it (a state saved at D0).
    REQUIRE(first.adhesive_at(cut.position));
    REQUIRE_FALSE(first.adhesive_at(StagePosition{2, 0, false}));
    REQUIRE_FALSE(first.adhesive_at(StagePosition{1, 10, true}));
    REQUIRE(first.adhesive_at(StagePosition{4, 0, false}));
    REQUIRE(first.adhesive_at(StagePosition{5, 0, false}));  // past the last stage: done, wet
    Sim c(Model{Law{}, CoulombFriction<double>{0.1}}, wet, PeriodicCell<double>(cut.state->cell_matrix), cut.state->particles.position,
          cut.state->particles.radius, cut.state->particles.species, LocalDamping<double>(0.3));
    c.restore_state(*cut.state);
    CompactionProtocol<Sim> second(small_run(), wet);
    second.restore(*cut.protocol_state);
    REQUIRE(run_stages(c, second.stages(), NoObserver{}, NoHook{}, cut.position).outcome == RunOutcome::stopped);
    const auto resumed = second.state();
    REQUIRE(c.step_count() == a.step_count());
    REQUIRE(resumed.unloaded.relative_density == end.unloaded.relative_density);
    REQUIRE(resumed.unloaded.stress == end.unloaded.stress);
    REQUIRE(second.tension().failure_pressure() == whole.tension().failure_pressure());
    REQUIRE(second.tension().failure_step() == whole.tension().failure_step());
    REQUIRE(second.settle().pressure_range() == whole.settle().pressure_range());
}
