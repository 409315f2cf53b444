// collision: the head-on collision of two equal spheres under one of powdem's laws, at each of a
// list of impact speeds (docs/theory.md section 9) -- the classic unit-level DEM validation.
//
//   collision --law hertz|elastic-plastic [--restitution E] [--work-of-adhesion W]
//             [--youngs-modulus --poisson-ratio --yield-stress --mass-density --radius]
//             --velocities v1,v2,... --out DIR
//
// --law hertz is Hertz; elastic-plastic the paper's chained law (Hertz, Storåkers' plastic loading,
// Mesarovic-Johnson adhesive unloading and snap) with the work of adhesion W. --restitution adds
// Tsuji's dashpot set to E (contact/normal_dashpot.hpp). The material is the paper's Fig. 3 one
// unless given (the same options as powdem-compact). Written into DIR (created if missing; a
// folder holding a collision.csv is refused unless --force):
//   collision.csv  per speed: velocity, restitution, contact_time, max_overlap, max_force,
//                  separation_overlap, captured, and the references: Hertz's contact time and
//                  overlap (closed forms), v / v_y and Thornton's restitution (elastic-plastic)
//   collision.png  e against the impact speed, and the contact time (plot_collision.py), unless --no-plot
// The library does the work (analysis/head_on_collision.hpp); this file reads options and writes.
// Exit codes: 0 success (also when only the plot failed); 1 run-time failure (nothing written,
// the message names the speed); 2 bad arguments (nothing written, the option named).

#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "powdem/analysis/head_on_collision.hpp"
#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/lanes/normal_dashpot_lanes.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/contact/normal_dashpot.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/contact/plastic_similarity.hpp"
#include "powdem/core/error.hpp"
#include "powdem/io/output_folder.hpp"
#include "powdem/tools/command_line.hpp"
#include "powdem/tools/parameter_table.hpp"
#include "powdem/tools/plot_script.hpp"
#include "powdem/tools/strict_number.hpp"

// Set by CMakeLists.txt; the fallbacks keep a hand build (g++ collision.cpp) working.
#ifndef COLLISION_PLOT_SCRIPT
#define COLLISION_PLOT_SCRIPT ""
#endif
#ifndef COLLISION_PYTHON
#define COLLISION_PYTHON "/usr/bin/python3"
#endif

namespace {

using powdem::RealRange;
enum ExitCode { exit_ok = 0, exit_failure = 1, exit_usage = 2 };

// A bad combination of options: exit 2 with the message.
struct usage_error : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct Options {
    std::string law;
    double restitution = 1.0;  // 1: no dashpot
    powdem::Material<double> material = powdem::fig3_material<double>();
    double radius = 150e-6;
    std::string velocities;
    std::string out;
    int steps_per_contact = 4000;
    bool force = false, no_plot = false;
    std::string python = COLLISION_PYTHON, plot_script;
};

constexpr RealRange speed_range{0, 1e4, powdem::Bound::open, powdem::Bound::closed};  // m/s
// The largest overlap over the radius the laws are used at: the engine stops at h = 0.5 r too.
constexpr double max_overlap_ratio = 0.5;

void add_options(powdem::ParameterTable& t, Options& o) {
    auto& m = o.material;
    t.choice("law", o.law, {"hertz", "elastic-plastic"}, "the normal law: Hertz, or the paper's elastic-plastic adhesive law")
        .real("restitution", o.restitution, RealRange::closed(powdem::tsuji_smallest_restitution, 1),
              "adds Tsuji's dashpot set to this restitution (1: none)")
        .real("work-of-adhesion", m.work_of_adhesion, RealRange::closed(0, 1e4), "w, J/m^2 (elastic-plastic)")
        .real("youngs-modulus", m.youngs_modulus, RealRange::closed(1e3, 1e15), "E, Pa")
        .real("poisson-ratio", m.poisson_ratio, RealRange{-1, 0.5, powdem::Bound::open, powdem::Bound::open}, "nu")
        .real("yield-stress", m.yield_stress, RealRange::closed(1, 1e15), "Sigma, Pa (elastic-plastic)")
        .real("mass-density", m.mass_density, RealRange::closed(1, 1e5), "rho, kg/m^3")
        .real("radius", o.radius, RealRange::closed(1e-9, 1), "radius of both spheres, m")
        .text("velocities", o.velocities, "impact speeds (relative, m/s), comma-separated, each in " + speed_range.describe())
        .text("out", o.out, "output folder")
        .integer("steps-per-contact", o.steps_per_contact, 10, 10000000, "time steps per Hertz contact time at each speed")
        .flag("force", o.force, "replace the collision.csv of an earlier run in --out")
        .flag("no-plot", o.no_plot, "write collision.csv only")
        .text("python", o.python, "python interpreter with matplotlib for the plot")
        .text("plot-script", o.plot_script, "plot_collision.py to use (default: beside the executable, else the source tree)");
}

std::vector<double> parse_velocities(const std::string& text) {
    const std::vector<std::string> items = powdem::split_list(text);
    std::vector<double> v;
    for (const std::string& item : items) {
        if (item.empty()) throw usage_error("--velocities = '" + text + "': give one or more speeds, comma-separated");
        v.push_back(powdem::parse_real(item, "--velocities", speed_range));
    }
    if (v.empty()) throw usage_error("--velocities = '" + text + "': give one or more speeds, comma-separated");
    return v;
}

template <class Model>
std::string run_speeds(const Model& model, const Options& o, const powdem::PairProperties<double>& pair, double m,
                       const std::vector<double>& speeds, bool plastic) {
    const double vy = plastic ? powdem::PlasticSimilarity<double>{}.yield_impact_speed(pair, m) : 0.0;
    powdem::CollisionSettings<double> settings;
    settings.steps_per_contact = o.steps_per_contact;
    std::ostringstream csv;
    csv.precision(10);
    csv << "velocity,restitution,contact_time,max_overlap,max_force,separation_overlap,captured,"
           "hertz_contact_time,hertz_max_overlap,velocity_over_yield_speed,thornton_restitution,set_restitution\n";
    std::printf("%12s %12s %14s %14s %9s%s\n", "v (m/s)", "e", "t_c (s)", "h_max (m)", "h_max/R", plastic ? "     v/v_y  e_Thornton" : "");
    for (const double v : speeds) {
        const powdem::CollisionResult<double> r = powdem::head_on_collision(model, pair, m, v, settings);
        if (!(r.max_overlap < max_overlap_ratio * o.radius)) {
            throw std::runtime_error("at --velocities " + powdem::format_readable(v) + " m/s the overlap reaches " +
                                     powdem::format_readable(r.max_overlap / o.radius) + " R, beyond the laws' range (" +
                                     powdem::format_readable(max_overlap_ratio) + " R); nothing written");
        }
        const double q = plastic ? v / vy : std::nan("");
        const double thornton = plastic ? powdem::thornton_restitution(q) : std::nan("");
        csv << v << ',' << r.restitution << ',' << r.contact_time << ',' << r.max_overlap << ',' << r.max_force << ','
            << r.separation_overlap << ',' << (r.captured ? 1 : 0) << ',' << powdem::hertz_impact_duration(pair, m, v) << ','
            << powdem::hertz_impact_max_overlap(pair, m, v) << ',' << q << ',' << thornton << ',' << o.restitution << '\n';
        std::printf("%12.5g %12.6f %14.6g %14.6g %9.4f", v, r.restitution, r.contact_time, r.max_overlap, r.max_overlap / o.radius);
        if (plastic) std::printf(" %9.4g %11.6f", q, thornton);
        std::printf("%s\n", r.captured ? "  captured" : "");
    }
    if (plastic) std::printf("yield impact speed v_y = %.6g m/s (PlasticSimilarity::yield_impact_speed)\n", vy);
    return csv.str();
}

int run(const Options& o, const powdem::ParameterOptions& given) {
    const bool plastic = o.law == "elastic-plastic";
    if (!plastic) {
        for (const char* name : {"work-of-adhesion", "yield-stress"}) {
            if (given.given(name)) throw usage_error(std::string("--") + name + " applies to --law elastic-plastic only (Hertz is elastic)");
        }
    }
    if (o.out.empty()) throw usage_error("--out is required: the folder to write collision.csv into");
    if (o.velocities.empty()) throw usage_error("--velocities is required: impact speeds in m/s, e.g. 0.1,1,10");
    const std::vector<double> speeds = parse_velocities(o.velocities);
    powdem::Material<double> material = o.material;
    if (!plastic) {
        material.yield_stress = std::numeric_limits<double>::infinity();
        material.work_of_adhesion = 0.0;
    }
    const powdem::PairProperties<double> pair = powdem::make_pair_properties(material, o.radius, o.radius);
    const double m = material.mass_density * 4.0 / 3.0 * std::numbers::pi * std::pow(o.radius, 3) / 2.0;  // m_pq of equal spheres
    // The folder before the compute: refused, with nothing written, if unusable or holding a run.
    powdem::OutputFolderOptions folder{.option = "--out",
                                       .claim = o.force ? powdem::FolderClaim::replace : powdem::FolderClaim::fresh,
                                       .run_files = {"collision.csv", "collision.png"},
                                       .run_folders = {}};
    const powdem::OutputFolder out = powdem::OutputFolder::claim(o.out, folder);

    std::printf("collision: --law %s%s, R = %.6g m, E = %.6g Pa, nu = %.4g, rho = %.6g kg/m^3%s, m_pq = %.6g kg\n", o.law.c_str(),
                o.restitution < 1 ? (" + Tsuji dashpot (e = " + powdem::format_readable(o.restitution) + ")").c_str() : "",
                o.radius, material.youngs_modulus, material.poisson_ratio, material.mass_density,
                plastic ? (", Sigma = " + powdem::format_readable(material.yield_stress) + " Pa, w = " +
                           powdem::format_readable(material.work_of_adhesion) + " J/m^2").c_str()
                        : "",
                m);
    using Hertz = powdem::Hertz<double>;
    using EPA = powdem::ElasticPlasticAdhesive<double>;
    std::string csv;
    if (o.restitution < 1) {
        csv = plastic ? run_speeds(powdem::ContactModel<powdem::NormalDashpot<EPA>>({EPA{}, o.restitution}), o, pair, m, speeds, true)
                      : run_speeds(powdem::ContactModel<powdem::NormalDashpot<Hertz>>({Hertz{}, o.restitution}), o, pair, m, speeds, false);
    } else {
        csv = plastic ? run_speeds(powdem::ContactModel<EPA>{}, o, pair, m, speeds, true)
                      : run_speeds(powdem::ContactModel<Hertz>{}, o, pair, m, speeds, false);
    }
    out.write("collision.csv", csv);
    const auto file = std::filesystem::path(out.path()) / "collision.csv";
    std::printf("wrote %s (%zu speeds)\n", file.string().c_str(), speeds.size());
    if (o.no_plot) return exit_ok;
    const auto script = powdem::find_plot_script(o.plot_script, "plot_collision.py", COLLISION_PLOT_SCRIPT);
    if (powdem::run_plot_script("collision", o.python, script, {file.string(), (std::filesystem::path(out.path()) / "collision.png").string()})) {
        std::printf("wrote %s\n", (std::filesystem::path(out.path()) / "collision.png").string().c_str());
    }
    return exit_ok;
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    CLI::App app{"The head-on collision of two equal spheres under one of powdem's laws, at each impact speed\n"
                 "(docs/theory.md section 9): restitution, contact time, largest overlap.",
                 "collision"};
    app.get_formatter()->column_width(30);
    powdem::ParameterTable table;
    add_options(table, o);
    const powdem::ParameterOptions options(app, table);
    try {
        app.parse(argc, argv);
        options.apply();
        if (o.law.empty()) throw usage_error("--law is required: hertz or elastic-plastic");
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? exit_ok : exit_usage;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "collision: error: %s\nRun with --help for more information.\n", e.what());
        return exit_usage;
    }
    try {
        return run(o, options);
    } catch (const std::exception& e) {
        const bool usage = dynamic_cast<const usage_error*>(&e) || dynamic_cast<const powdem::invalid_parameter*>(&e);
        std::fprintf(stderr, "collision: error: %s\n%s", e.what(), usage ? "Run with --help for more information.\n" : "");
        return usage ? exit_usage : exit_failure;
    }
}
