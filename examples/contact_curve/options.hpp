#pragma once
// contact_curve's options: their variables, their documented ranges and their registration in a
// powdem::ParameterTable, whose strict parsing (powdem/tools/strict_number.hpp) every value goes
// through: no NaN, no infinity except a yield stress's (elastic), decimal integers only, and a
// message naming the option typed. Every end of every range is a value the curve is computed at
// in double without overflow (tests/examples/check_contact_curve.py runs them).

#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "powdem/contact/adhesion_regime.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/contact/plastic_similarity.hpp"
#include "powdem/tools/parameter_table.hpp"
#include "powdem/tools/strict_number.hpp"

// Set by CMakeLists.txt; the fallback keeps a hand build (g++ contact_curve.cpp) working.
#ifndef CONTACT_CURVE_PYTHON
#define CONTACT_CURVE_PYTHON "/usr/bin/python3"
#endif

namespace contact_curve {

// A bad command-line argument: reported with the option it came from, exit code 2.
struct usage_error : std::runtime_error { using std::runtime_error::runtime_error; };

struct Options {
    double radius_1 = 150e-6;
    double radius_2 = 150e-6;
    powdem::Material<double> material_1 = powdem::fig3_material<double>();
    powdem::Material<double> material_2 = powdem::fig3_material<double>();
    double work_of_adhesion = powdem::fig3_material<double>().work_of_adhesion;
    double similarity_constant = powdem::PlasticSimilarity<double>::default_similarity_constant;
    std::string law = "paper";        // as on the command line
    double max_indentation = 0.15;    // h0 / R_1
    std::string path = "0,1,sep";     // comma-separated waypoints
    int points = 200;
    std::string fig2_c = "0.01,0.1";  // comma-separated c
    std::string out_dir = ".";
    bool no_plot = false;
    bool require_plot = false;
    std::string python = CONTACT_CURVE_PYTHON;
    std::string plot_script;
};

using powdem::Bound;
using powdem::RealRange;
inline constexpr RealRange radius_range = RealRange::closed(1e-9, 1);     // m
inline constexpr RealRange modulus_range = RealRange::closed(1e3, 1e15);  // Pa
inline constexpr RealRange poisson_range{-1, 0.5, Bound::open, Bound::open};
// A finite yield stress is at most max_yield_stress (p0 = 3 Sigma and the powers of Eq. 4-13 must
// stay finite); infinity means elastic, so the parsed range closes on it and check_options
// refuses what lies between.
inline constexpr double max_yield_stress = 1e15;  // Pa
inline constexpr RealRange yield_range = RealRange::closed(1, std::numeric_limits<double>::infinity());
inline constexpr RealRange adhesion_range = RealRange::closed(0, 1e4);                     // J/m^2
inline constexpr RealRange similarity_range = RealRange::closed(0.1, 10);                   // c2 (1.43 in the paper)
inline constexpr RealRange indentation_range{1e-6, 1, Bound::closed, Bound::open};         // h0 / R1
inline constexpr RealRange waypoint_range = RealRange::closed(-1000, 1000);                // h / h0
inline constexpr RealRange fig2_c_range = RealRange::closed(0, powdem::plastic_separation_adhesion_limit<double>);

/// Registers every option on table, bound to o; returns how many come first that define the
/// contact (given any of them, the run is no longer the paper's Fig. 3 contact).
inline std::size_t add_options(powdem::ParameterTable& table, Options& o) {
    auto& m1 = o.material_1;
    auto& m2 = o.material_2;
    table.real("radius-1", o.radius_1, radius_range, "radius of particle 1, m (h0 is relative to it)")
        .real("radius-2", o.radius_2, radius_range, "radius of particle 2, m")
        .real("youngs-modulus-1", m1.youngs_modulus, modulus_range, "Young's modulus of particle 1, Pa")
        .real("youngs-modulus-2", m2.youngs_modulus, modulus_range, "Young's modulus of particle 2, Pa")
        .real("poisson-ratio-1", m1.poisson_ratio, poisson_range, "Poisson ratio of particle 1")
        .real("poisson-ratio-2", m2.poisson_ratio, poisson_range, "Poisson ratio of particle 2")
        .real("yield-stress-1", m1.yield_stress, yield_range, "yield stress of particle 1, Pa: at most 1e15, or inf (elastic)")
        .real("yield-stress-2", m2.yield_stress, yield_range, "yield stress of particle 2, Pa: at most 1e15, or inf (elastic)")
        .real("work-of-adhesion", o.work_of_adhesion, adhesion_range, "work of adhesion w of the pair, J/m^2 (0 for a hard-hard pair)")
        .real("similarity-constant", o.similarity_constant, similarity_range, "Storakers' constant c2 of Eq. 5")
        .choice("law", o.law, {"paper", "consistent", "none"}, "adhesion on unloading: paper (Eq. 9-13), consistent (section 3 (i)) or none")
        .real("max-indentation", o.max_indentation, indentation_range, "reference indentation h0 / R1, the unit of --path")
        .text("path", o.path,
              "comma-separated waypoints of the overlap in units of h0, each in " + waypoint_range.describe() +
                  "; 'sep' = just past the separation of the current branch, e.g. 0,1,0.95,1,1.1,sep");
    const std::size_t physics = table.parameters().size();
    table.integer("points", o.points, 2, 10000000, "points per path segment (more are added in the tensile part)")
        .text("fig2-c", o.fig2_c, "comma-separated adhesion parameters c of the Fig. 2 curves, each in " + fig2_c_range.describe())
        .text("out-dir", o.out_dir, "output folder (created if missing)")
        .flag("no-plot", o.no_plot, "write the CSV files only")
        .flag("plot", o.require_plot, "fail (exit 1) if the plot cannot be made")
        .text("python", o.python, "python interpreter with matplotlib for the plot")
        .text("plot-script", o.plot_script, "plot_contact_curve.py to use (default: beside the executable, else the source tree)");
    return physics;
}

/// What the table's ranges cannot say: a finite yield stress above max_yield_stress, and --plot
/// with --no-plot. Throws usage_error.
inline void check_options(const Options& o) {
    for (const auto& [name, sigma] : {std::pair{"--yield-stress-1", o.material_1.yield_stress},
                                      std::pair{"--yield-stress-2", o.material_2.yield_stress}}) {
        if (std::isfinite(sigma) && sigma > max_yield_stress) {
            throw usage_error(std::string(name) + " = '" + powdem::format_readable(sigma) + "' is outside the allowed range; allowed: [1, " +
                              powdem::format_readable(max_yield_stress) + "] or inf (elastic)");
        }
    }
    if (o.no_plot && o.require_plot) throw usage_error("--plot and --no-plot exclude each other");
}

using powdem::split_list;  // the trimmed items of a comma list (powdem/tools/strict_number.hpp)

// --path's waypoints in units of the reference indentation h0; nullopt for "sep": an overlap just
// past the separation of the branch the contact is on when the path reaches it.
using Waypoint = std::optional<double>;

/// --path's text as waypoints; throws usage_error or powdem::invalid_parameter naming the waypoint.
inline std::vector<Waypoint> parse_path(const std::string& text) {
    const auto items = split_list(text);
    if (items.size() < 2) throw usage_error("--path = \"" + text + "\": needs at least 2 comma-separated waypoints (in units of h0)");
    std::vector<Waypoint> path;
    for (std::size_t i = 0; i < items.size(); ++i) {
        if (items[i] == "sep" || items[i] == "separation") {
            if (i == 0) throw usage_error("--path = \"" + text + "\": the first waypoint must be a number, not '" + items[i] + "'");
            path.push_back(std::nullopt);
        } else {
            path.push_back(powdem::parse_real(items[i], "--path waypoint " + std::to_string(i + 1), waypoint_range));
        }
    }
    return path;
}

}  // namespace contact_curve
