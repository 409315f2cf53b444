// powdem-compact: the numerical experiments of docs/theory.md section 8, one run per call.
//
//   powdem-compact                                   # isostatic, Fig. 3 material, D0 = 0.80, 400 particles
//   powdem-compact --experiment closed-die --unloading non-proportional --relative-density 0.9
//   powdem-compact --hard-fraction 0.2               # composite: 20 % hard elastic particles (10 x E)
//   powdem-compact --scene my_scene.toml --out run1  # every option from a file, the command line overriding it
//
// Writes <out>/summary.json, history.csv, scene.toml (the resolved options: rerun with --scene),
// pressure_density.png (Fig. 4) and, closed die, stress_strain.png (Fig. 9); with
// --checkpoint-every, checkpoint.ckpt and rows.journal (the observation rows, appended as they are
// recorded; each checkpoint marks how many of them it covers).
// The law is assembled from the scene: no adhesion term with w = 0, no tangential force with
// mu = 0, Hertz alone when every particle is elastic; the run prints which law it assembled.
// Exit codes: 0 done, 1 simulation failure or output error, 2 bad input, 4 stopped by --stop-after
// (continue with --resume).

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/no_law.hpp"
#include "powdem/core/error.hpp"
#include "powdem/io/atomic_file.hpp"
#include "powdem/io/lammps_data.hpp"
#include "powdem/io/output_folder.hpp"
#include "powdem/simulation/simulation_failure.hpp"
#include "powdem/tools/plot_script.hpp"

#include "command_line.hpp"
#include "experiment.hpp"
#include "scene.hpp"

#ifndef POWDEM_COMPACT_PLOT_SCRIPT
#define POWDEM_COMPACT_PLOT_SCRIPT ""
#endif

namespace {

namespace fs = std::filesystem;
using namespace powdem_compact;

constexpr int exit_ok = 0, exit_failure = 1, exit_usage = 2, exit_stopped = 4;

void make_plots(const Scene& s) {
    const auto script = powdem::find_plot_script(s.plot_script, "plot_compact.py", POWDEM_COMPACT_PLOT_SCRIPT);
    (void)powdem::run_plot_script("powdem-compact", s.python, script, {s.out});
}

// The files of a run: a folder holding any of them holds a run (refused without --resume or --force).
const std::vector<std::string> run_files = {"summary.json", "history.csv", "scene.toml", "checkpoint.ckpt",
                                            "rows.journal", "pressure_density.png", "stress_strain.png"};

// Every check first (inputs, the packing or the checkpoint to resume, --out and --save-compacted
// writable), then the folder is claimed (locked), then the run writes scene.toml, checkpoints,
// history.csv and, last, summary.json, each through a temporary file renamed into place. Only
// rows.journal is appended to instead: each checkpoint marks how much of it counts, and --resume
// cuts off the rest.
template <class Normal, class Tangential>
void run_with(const Scene& s, Normal normal, Tangential tangential, const std::string& law) {
    using Model = powdem::ContactModel<Normal, Tangential>;
    Experiment<Model> experiment(s, Model{std::move(normal), std::move(tangential)}, law);
    const fs::path out(s.out);
    const auto claim_folder = [&] {
        return powdem::OutputFolder::claim(out, {.option = "--out",
                                                 .claim = s.resume  ? powdem::FolderClaim::resume
                                                          : s.force ? powdem::FolderClaim::replace
                                                                    : powdem::FolderClaim::fresh,
                                                 .run_files = run_files, .run_folders = {"vtk", "dump"}});
    };
    if (!s.save_compacted.empty()) powdem::require_writable_destination(s.save_compacted, "--save-compacted");
    if (!s.write_lammps_data.empty()) powdem::require_writable_destination(s.write_lammps_data, "--write-lammps-data");
    std::optional<powdem::OutputFolder> folder;
    if (s.resume && !s.dry_run) folder.emplace(claim_folder());  // locked before its checkpoint is read
    if (!s.resume) powdem::require_creatable_folder(out, "--out");
    experiment.prepare();
    if (s.dry_run) {
        std::printf("powdem-compact: --dry-run: every input checked; nothing written. The resolved scene:\n%s",
                    scene_toml(s).c_str());
        return;
    }
    if (!folder) folder.emplace(claim_folder());
    folder->remove("summary.json");  // its presence means a complete run: it comes back last
    folder->write("scene.toml", scene_toml(s));
    if (!s.write_lammps_data.empty()) {
        powdem::write_file_atomically_with(s.write_lammps_data, [&](std::ostream& file) {
            powdem::write_lammps_data(file, experiment.simulation(),
                                      "LAMMPS data file: powdem-compact's starting packing, seed " + std::to_string(s.seed));
        });
    }
    try {
        experiment.run();
    } catch (const powdem::SimulationFailure& e) {
        throw std::runtime_error(std::string("stage '") + experiment.current_stage() + "': " + e.what() +
                                 "\n(a smaller --strain-rate, a larger --mass-scaling or a smaller --time-step-safety keeps "
                                 "the packing nearer equilibrium)");
    }
    if (!s.no_plot) make_plots(s);
}

// The smallest law the scene needs (docs/theory.md sections 2-4).
template <class Tangential>
void dispatch_normal(const Scene& s, Tangential t, const std::string& tangential_name) {
    using namespace powdem;
    if (s.soft_is_elastic()) {
        run_with(s, Hertz<double>{}, t, "Hertz (every particle elastic) + " + tangential_name);
    } else if (s.work_of_adhesion == 0) {
        run_with(s, ElasticPlasticAdhesive<double, AdhesionModel::none>{}, t,
                 "ElasticPlasticAdhesive<none> (Hertz, Storakers loading Eq. 4-5, elastic unloading Eq. 11 without "
                 "adhesion: w = 0) + " + tangential_name);
    } else if (s.adhesion_model == "paper") {
        run_with(s, ElasticPlasticAdhesive<double, AdhesionModel::paper>{}, t,
                 "ElasticPlasticAdhesive<paper> (Hertz, Storakers loading Eq. 4-5, Mesarovic-Johnson adhesive unloading "
                 "Eq. 9-13) + " + tangential_name);
    } else {
        run_with(s, ElasticPlasticAdhesive<double, AdhesionModel::displacement_consistent>{}, t,
                 "ElasticPlasticAdhesive<displacement_consistent> (docs/theory.md section 3 (i)) + " + tangential_name);
    }
}

void dispatch(const Scene& s) {
    if (s.precision == "float") {
        // Only the full law in float (validate_scene rejects the other scenes): eight laws in two
        // precisions would double the compile time of this file for a benchmark knob.
        using namespace powdem;
        char name[160];
        std::snprintf(name, sizeof name,
                      "ElasticPlasticAdhesive<paper> + CoulombFriction (Eq. 14, mu = %g), in float", s.friction);
        run_with(s, ElasticPlasticAdhesive<float, AdhesionModel::paper>{}, CoulombFriction<float>{float(s.friction)}, name);
        return;
    }
    if (s.any_friction()) {
        char name[200];
        std::snprintf(name, sizeof name, "CoulombFriction (Eq. 14, mu = %g%s%s%s)", s.friction,
                      s.friction_soft_hard >= 0 ? (", soft-hard " + powdem::format_readable(s.friction_soft_hard)).c_str() : "",
                      s.friction_hard_hard >= 0 ? (", hard-hard " + powdem::format_readable(s.friction_hard_hard)).c_str() : "",
                      s.compaction_friction >= 0 ? (", " + powdem::format_readable(s.compaction_friction) + " during compaction").c_str() : "");
        dispatch_normal(s, powdem::CoulombFriction<double>{s.friction}, name);
    } else {
        dispatch_normal(s, powdem::NoTangentialForce<double>{}, "no tangential force (mu = 0)");
    }
}

}  // namespace

int main(int argc, char** argv) {
    Scene s;
    try {
        s = parse_command_line(argc, argv);
    } catch (const CLI::CallForHelp&) {
        Scene defaults;
        std::cout << CommandLine(defaults).app.help();
        return exit_ok;
    } catch (const CLI::ParseError& e) {
        std::cerr << "powdem-compact: error: " << e.what() << " (see --help)\n";
        return exit_usage;
    } catch (const powdem::invalid_parameter& e) {
        std::cerr << "powdem-compact: error: " << e.what() << '\n';
        return exit_usage;
    }
#ifndef _OPENMP
    if (s.threads > 1) std::fprintf(stderr, "powdem-compact: built without OpenMP: --threads %d runs on 1 thread\n", s.threads);
#endif
    try {
        dispatch(s);
    } catch (const StoppedForResume& stop) {
        std::printf("powdem-compact: stopped at step %llu with a checkpoint in %s (continue with --resume)\n",
                    static_cast<unsigned long long>(stop.step), s.out.c_str());
        return exit_stopped;
    } catch (const std::exception& e) {  // bad input (invalid_parameter), a failed run or an unwritable file
        std::cerr << "powdem-compact: error: " << e.what() << '\n';
        return dynamic_cast<const powdem::invalid_parameter*>(&e) ? exit_usage : exit_failure;
    }
    return exit_ok;
}
