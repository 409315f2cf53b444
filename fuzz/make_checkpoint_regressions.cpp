// Writes the crafted regressions of fuzz/regressions/fuzz_checkpoint/ (fuzz/README.md) from a real
// checkpoint, each with a correct checksum: three with one yes/no byte of a section set to 2, so
// that only the flag check on restore (require_flag, core/error.hpp) can refuse them, and one with
// particle 1 moved onto particle 0 (the Simulation constructor's runaway-overlap failure). Rewrite
// them with this program when the layout of a section changes (they must reach their check, not a
// size check):
//
//   g++ -std=c++20 -O1 -Iinclude -Iexamples/powdem_compact -I/usr/include/eigen3 fuzz/make_checkpoint_regressions.cpp \
//       -o /tmp/make_checkpoint_regressions
//   /tmp/make_checkpoint_regressions fuzz/corpus/fuzz_checkpoint/step343000.ckpt fuzz/regressions/fuzz_checkpoint

#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/control/compaction_protocol.hpp"
#include "powdem/control/stage.hpp"
#include "powdem/integrate/damping.hpp"
#include "powdem/io/checkpoint.hpp"
#include "powdem/simulation/simulation.hpp"

using Model = powdem::ContactModel<powdem::ElasticPlasticAdhesive<double, powdem::AdhesionModel::paper>, powdem::CoulombFriction<double>>;
// Spelled as powdem-compact instantiates it: the checkpoint names the state type as the compiler prints it.
using Sim = powdem::Simulation<Model, powdem::LocalDamping<double>, false>;

int main(int argc, char** argv) try {
    if (argc != 3) {
        std::fprintf(stderr, "usage: make_checkpoint_regressions SEED.ckpt OUT_DIR\n");
        return 2;
    }
    const std::filesystem::path seed = argv[1], out = argv[2];
    auto write = [&](const char* name, auto&& change) {
        auto ck = powdem::load_checkpoint<Sim::State>(seed);
        change(ck.sections);
        powdem::save_checkpoint(out / name, ck.state, ck.sections);
        std::printf("wrote %s\n", (out / name).c_str());
    };
    write("protocol_axial_phase_2.ckpt", [](powdem::CheckpointSections& c) {
        auto p = c.get_value<powdem::CompactionProtocolState>("powdem.compaction_protocol");
        p.eq23.axial_phase = 2;
        c.put_value("powdem.compaction_protocol", p);
    });
    write("protocol_tension_started_2.ckpt", [](powdem::CheckpointSections& c) {
        auto p = c.get_value<powdem::CompactionProtocolState>("powdem.compaction_protocol");
        p.tension.raw.started = 2;
        c.put_value("powdem.compaction_protocol", p);
    });
    write("stage_position_entered_2.ckpt", [](powdem::CheckpointSections& c) {
        auto at = c.get_value<powdem::StagePosition>("powdem.stage_position");
        at.entered = 2;
        c.put_value("powdem.stage_position", at);
    });
    {
        auto ck = powdem::load_checkpoint<Sim::State>(seed);
        ck.state.particles.position.at(1) = ck.state.particles.position.at(0);
        powdem::save_checkpoint(out / "simulation_failure_overlap.ckpt", ck.state, ck.sections);
        std::printf("wrote %s\n", (out / "simulation_failure_overlap.ckpt").c_str());
    }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "make_checkpoint_regressions: %s\n", e.what());
    return 1;
}
