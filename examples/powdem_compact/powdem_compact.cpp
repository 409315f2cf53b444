// powdem-compact: the numerical experiments of docs/theory.md section 8, one run per call.
//
//   powdem-compact                                   # isostatic, Fig. 3 material, D0 = 0.80, 400 particles
//   powdem-compact --experiment closed-die --unloading non-proportional --relative-density 0.9
//   powdem-compact --hard-fraction 0.2               # composite: 20 % hard elastic particles (10 x E)
//   powdem-compact --scene my_scene.toml --out run1  # every option from a file, the command line overriding it
//
// Writes <out>/summary.json, history.csv, scene.toml (the resolved options: rerun with --scene),
// pressure_density.png (Fig. 4) and, closed die, stress_strain.png (Fig. 9).
// The law is assembled from the scene: no adhesion term with w = 0, no tangential force with
// mu = 0, Hertz alone when every particle is elastic; the run prints which law it assembled.
// Exit codes: 0 done, 1 simulation failure or output error, 2 bad input, 4 stopped by --stop-after
// (continue with --resume).

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#if !defined(_WIN32)
#include <sys/wait.h>
#endif

#include <CLI/CLI.hpp>

#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/no_law.hpp"
#include "powdem/core/error.hpp"
#include "powdem/simulation/simulation_failure.hpp"

#include "experiment.hpp"
#include "scene.hpp"

#ifndef POWDEM_COMPACT_PLOT_SCRIPT
#define POWDEM_COMPACT_PLOT_SCRIPT ""
#endif

namespace {

namespace fs = std::filesystem;
using namespace powdem_compact;

constexpr int exit_ok = 0, exit_failure = 1, exit_usage = 2, exit_stopped = 4;

std::string shell_quote(const std::string& s) {
    std::string out = "'";
    for (const char ch : s) out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    return out + "'";
}

// plot_compact.py beside the executable, else in the source tree; exit code 3 means no matplotlib.
void make_plots(const Scene& s) {
    std::error_code ec;
    fs::path script = s.plot_script;
    if (script.empty()) {
        const fs::path self = fs::read_symlink("/proc/self/exe", ec);
        script = !ec && fs::is_regular_file(self.parent_path() / "plot_compact.py", ec) ? self.parent_path() / "plot_compact.py"
                                                                                      : fs::path(POWDEM_COMPACT_PLOT_SCRIPT);
    }
    if (script.empty() || !fs::is_regular_file(script, ec)) {
        std::fprintf(stderr, "powdem-compact: plots skipped: plot_compact.py not found (pass --plot-script)\n");
        return;
    }
    const std::string command = shell_quote(s.python) + " " + shell_quote(script.string()) + " " + shell_quote(s.out);
    std::fflush(stdout);
    const int status = std::system(command.c_str());
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
    if (code == 3) {
        std::fprintf(stderr, "powdem-compact: plots skipped: matplotlib is not available to '%s' (apt-get install "
                             "python3-matplotlib)\n", s.python.c_str());
    } else if (code != 0) {
        std::fprintf(stderr, "powdem-compact: plot script failed with exit code %d: %s\n", code, command.c_str());
    }
}

template <class Normal, class Tangential>
void run_with(const Scene& s, Normal normal, Tangential tangential, const std::string& law) {
    using Model = powdem::ContactModel<Normal, Tangential>;
    Experiment<Model> experiment(s, Model{std::move(normal), std::move(tangential)}, law);
    try {
        experiment.run();
    } catch (const powdem::SimulationFailure& e) {
        throw std::runtime_error(std::string("stage '") + experiment.current_stage() + "': " + e.what() +
                                 "\n(a smaller --strain-rate, a larger --mass-scaling or a smaller --time-step-safety keeps "
                                 "the packing nearer equilibrium)");
    }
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
    if (s.friction > 0) {
        char name[64];
        std::snprintf(name, sizeof name, "CoulombFriction (Eq. 14, mu = %g)", s.friction);
        dispatch_normal(s, powdem::CoulombFriction<double>{s.friction}, name);
    } else {
        dispatch_normal(s, powdem::NoTangentialForce<double>{}, "no tangential force (mu = 0)");
    }
}

}  // namespace

int main(int argc, char** argv) {
    Scene s;
    CLI::App app{"The numerical experiments of docs/theory.md section 8 (powdem): isostatic or closed-die compaction of a\n"
                 "random packing to D0, unloading to zero mean pressure and, isostatic, tension through the failure\n"
                 "pressure. Writes summary.json, history.csv, scene.toml and plots into --out.",
                 "powdem-compact"};
    app.get_formatter()->column_width(32);
    app.set_config("--scene", "", "scene file: TOML lines `option-name = value` (the long option names); the command "
                                  "line overrides it");
    app.allow_config_extras(CLI::config_extras_mode::error);
    add_scene_options(app, s);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? exit_ok : exit_usage;
    }
#ifndef _OPENMP
    if (s.threads > 1) std::fprintf(stderr, "powdem-compact: built without OpenMP: --threads %d runs on 1 thread\n", s.threads);
#endif
    try {
        validate_scene(s);
        fs::create_directories(s.out);
        {
            std::ofstream scene_file(fs::path(s.out) / "scene.toml");
            scene_file << "# powdem-compact scene, every option resolved (rerun: powdem-compact --scene scene.toml)\n"
                       << app.config_to_str(true, false);
        }
        dispatch(s);
    } catch (const StoppedForResume& stop) {
        std::printf("powdem-compact: stopped at step %llu with a checkpoint in %s (continue with --resume)\n",
                    static_cast<unsigned long long>(stop.step), s.out.c_str());
        return exit_stopped;
    } catch (const std::exception& e) {  // bad input (invalid_parameter) or a failed run
        std::cerr << "powdem-compact: error: " << e.what() << '\n';
        return dynamic_cast<const powdem::invalid_parameter*>(&e) ? exit_usage : exit_failure;
    }
    if (!s.no_plot) make_plots(s);
    return exit_ok;
}
