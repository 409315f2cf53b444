// contact_curve: one contact between two spheres driven through a path of overlaps by powdem's
// normal law ElasticPlasticAdhesive (docs/theory.md sections 2-3): Hertz loading, plastic
// similarity loading (Eq. 4-5), elastic unloading with adhesion (Eq. 9-12), snap (Eq. 13),
// separation, re-contact and plastic reloading past h0. With no arguments, the paper's Fig. 3
// contact (docs/theory.md section 8) is loaded to h0 = 0.15 R and unloaded until it separates.
// Written into --out-dir:
//   contact_curve.csv       per path point h, N, a, state (SI), h_over_h0, N_over_N0, x = a/a0 and
//                           the segment; h0, a0, N0 of the reference h0 = (--max-indentation) R1
//   contact_curve_fig2.csv  the paper's Fig. 2: Eq. 12 against h_u/h_u(0) (Eq. 10), c = 0 and --fig2-c
//   contact_curve.png, contact_curve_fig2.png  by plot_contact_curve.py (matplotlib), unless --no-plot
// and a summary of the last unloading branch as the law reports it (unloading_branch): a0, N0,
// c (Eq. 6), the snap, the pull-off load, zero load (Eq. 20), the loss of contact and re-touch.
// powdem::harness drives the law: --points steps per segment, plus the branch's sample_overlaps
// going down an adhesive branch (its tensile part is a few 1e-4 of h0 wide), a point either side
// of the re-touch from a detached state, and --points/4 over the Hertz range when loading.
// Every option is parsed strictly, in a documented range (options.hpp). The CSV files are written
// once the whole curve is computed and finite, each through a temporary and a rename.
// Exit codes: 0 success (also when only the plot failed, unless --plot); 1 run-time failure (also a
// curve with a non-finite number: nothing is written, the message says where); 2 bad arguments.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <ranges>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "powdem/contact/adhesion_regime.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/law_test_harness.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/contact/mesarovic_johnson.hpp"
#include "powdem/contact/normal_response.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/contact/plastic_similarity.hpp"
#include "powdem/core/error.hpp"
#include "powdem/io/atomic_file.hpp"
#include "powdem/tools/command_line.hpp"
#include "powdem/tools/plot_script.hpp"
#include "powdem/tools/strict_number.hpp"

#include "curve_output.hpp"
#include "options.hpp"

// Set by CMakeLists.txt; the fallback keeps a hand build (g++ contact_curve.cpp) working.
#ifndef CONTACT_CURVE_PLOT_SCRIPT
#define CONTACT_CURVE_PLOT_SCRIPT ""
#endif

namespace {

namespace fs = std::filesystem;
namespace harness = powdem::harness;
using powdem::AdhesionModel;
using powdem::NormalState;
using Pair = powdem::PairProperties<double>;
using Loading = powdem::PlasticSimilarity<double>;
using History = powdem::ElasticPlasticHistory<double>;
using Branch = powdem::UnloadingBranch<double>;
using namespace contact_curve;  // Options, usage_error, Waypoint, parse_path, split_list, ranges

enum ExitCode { exit_ok = 0, exit_failure = 1, exit_usage = 2 };

const std::map<std::string, AdhesionModel> laws{
    {"paper", AdhesionModel::paper}, {"consistent", AdhesionModel::displacement_consistent}, {"none", AdhesionModel::none}};

// ---------------------------------------------------------------------------------------------
// Driving the law along the path

// Overlaps after h_begin up to h_end along the segment, with the points the law's branch of the
// contact (as it stands at h_begin) needs to be resolved.
template <class Law>
std::vector<double> sample_segment(double h_begin, double h_end, const Options& o, const Law& law, const Pair& pair,
                                   const History& history, double h_unit) {
    std::vector<double> extra;
    if (history.max_indentation > 0) {
        const Branch b = law.unloading_branch(pair, history);
        if (h_end < h_begin && (history.state == NormalState::plastic || history.state == NormalState::unloading)) {
            extra = b.sample_overlaps(o.points);
        }
        if (history.state == NormalState::detached || history.state == NormalState::reformed) {
            // Re-contact and its loss: a point on either side of the touch overlap shows the force step.
            for (const double side : {-1.0, 1.0}) extra.push_back(b.touch_overlap + side * 1e-9 * b.unloading.full_recovery());
        }
    } else if (h_end > h_begin) {  // loading through the Hertz range
        const double top = std::min(h_end, law.loading().yield_indentation(pair));
        const double bottom = std::max(h_begin, 0.0);
        const int n = std::max(o.points / 4, 1);
        for (int i = 1; i <= n && top > bottom; ++i) extra.push_back(std::lerp(bottom, top, double(i) / n));
    }
    return harness::segment_overlaps<double>(h_begin, h_end, o.points, extra, 1e-12 * h_unit);  // 1e-12 h0 apart: one point
}

struct Driven {
    std::vector<Row> rows;
    std::optional<Branch> last_branch;  // the unloading branch of the final h0 (none if never plastic)
};

template <AdhesionModel Adhesion>
Driven drive_path(const std::vector<Waypoint>& waypoints, const Options& o, const Loading& loading, const Pair& pair,
                  double h_unit) {
    const powdem::ElasticPlasticAdhesive<double, Adhesion> law(loading);
    History history;
    Driven out;
    auto drive = [&](const std::vector<double>& overlaps, int segment) {
        for (const auto& s : harness::drive_from(law, pair, std::span<const double>(overlaps), history)) out.rows.push_back({s, segment});
    };
    double h = *waypoints.front() * h_unit;
    drive({h}, 0);
    for (std::size_t s = 1; s < waypoints.size(); ++s) {
        // "sep": 1 % of h0 below where the current branch loses contact (h = 0 on Hertz)
        const double loss = history.max_indentation > 0 ? law.unloading_branch(pair, history).detach_overlap : 0.0;
        const double target = waypoints[s] ? *waypoints[s] * h_unit : loss - 0.01 * h_unit;
        drive(sample_segment(h, target, o, law, pair, history, h_unit), static_cast<int>(s));
        h = target;
    }
    if (history.max_indentation > 0) out.last_branch = law.unloading_branch(pair, history);
    return out;
}

// ---------------------------------------------------------------------------------------------
// Output

// ---------------------------------------------------------------------------------------------
// Summary of the last unloading branch, as the law reports it, and what the path resolved of it.

void print_branch_summary(const Branch& b, const Pair& pair, const std::vector<Row>& rows, double h_unit) {
    const auto& u = b.unloading;
    const double h0 = b.max_indentation;
    const double a0 = u.plastic_contact_radius();
    const double n0 = u.initial_load();
    std::printf("end of plastic loading (the last unloading branch of the path):\n"
                "  h0                = %.6g m   (h0/h0_ref = %.6g)\n"
                "  a0                = %.6g m   (Eq. 5: a0^2 = 2 c2 r_pq h0)\n"
                "  N0                = %.6g N   (pi p0 a0^2)\n"
                "  h_u(0)            = %.6g m   (Eq. 10: 2 p0 a0 / E_pq; h_u(0)/h0 = %.6g)\n"
                "  residual overlap  = %.6g m   (h0 - h_u(0); h/h0 = %.6g)\n",
                h0, h0 / h_unit, a0, n0, u.full_recovery(), u.full_recovery() / h0, b.residual_overlap(), b.residual_overlap() / h0);

    // The pair's c, also under --law none (whose branch has none).
    const double c = powdem::adhesion_parameter(pair.work_of_adhesion, pair.effective_modulus, pair.contact_pressure(), a0);
    const std::string regime(powdem::to_string(powdem::classify_adhesion(c)));
    const bool none = b.adhesion == AdhesionModel::none;
    std::printf("  c (Eq. 6)         = %.6g   regime: %s%s\n", c, regime.c_str(), none ? "   [not used: --law none]" : "");
    if (!none && powdem::outside_model(powdem::classify_adhesion(c))) {
        std::fprintf(stderr,
                     "\n*** WARNING: c = %.4g is OUTSIDE the model's range (c <= 0.1, docs/theory.md section 3): %s.\n"
                     "*** The Mesarovic-Johnson elastic unloading does not describe this contact: the curve\n"
                     "*** written is the formula's, not the physics'.\n\n",
                     c, regime.c_str());
        std::fflush(stderr);
    }
    if (!b.adhesive()) {
        std::printf("  no adhesion on unloading: the contact unloads to zero load at the residual overlap\n");
        return;
    }
    // The paper's snap (Eq. 13), also for the consistent variant, which fails before it.
    const double x_snap = u.snap_radius_ratio();
    const double x_approx = powdem::snap_radius_ratio_approx(b.adhesion_parameter);
    const double n_snap = u.snap_load();
    std::printf("  snap (Eq. 13)     exact:  x = a/a0 = %.8g, h = %.8g m (h/h0 = %.8g)\n"
                "                    approx: x = (9(pi-2)c/4)^(1/3) = %.8g  (%+.3g %% from exact)\n"
                "  pull-off load     = %.6g N   (N_u(x_snap), Eq. 11; N/N0 = %.6g)\n"
                "                      small-c limit -(3/pi)(pi-2)c N0 = %.6g N\n",
                x_snap, b.overlap_at(x_snap), b.overlap_at(x_snap) / h0, x_approx, 100 * (x_approx / x_snap - 1), n_snap,
                n_snap / n0, powdem::pull_off_load_ratio_asymptote(b.adhesion_parameter) * n0);
    if (b.zero_load_overlap) {
        std::printf("  zero load (Eq. 20) x0 = (a/a0)_0 = %.8g, at h = %.8g m (h/h0 = %.8g)\n", *b.zero_load_radius_ratio,
                    *b.zero_load_overlap, *b.zero_load_overlap / h0);
    } else {
        std::printf("  zero load (Eq. 20): no root (c > 0.540): the contact is tensile already at a = a0\n");
    }
    if (b.adhesion == AdhesionModel::displacement_consistent) {
        std::printf("  consistent variant fails (dh/da = 0) at x = %.8g, h = %.8g m, N = %.6g N\n", b.detach_radius_ratio,
                    b.detach_overlap, b.pull_off_load);
    }
    std::printf("  contact lost at h = %.8g m (h/h0 = %.8g); touches again above h/h0 = %.8g\n", b.detach_overlap,
                b.detach_overlap / h0, b.touch_overlap / h0);

    // The rows of the last branch: after the last plastic row, while unloading.
    const auto is = [](NormalState state) { return [state](const Row& r) { return r.sample.state == state; }; };
    const auto branch = std::ranges::subrange(std::find_if(rows.rbegin(), rows.rend(), is(NormalState::plastic)).base(), rows.end()) |
                        std::views::take_while(is(NormalState::unloading));
    const auto tensile = std::ranges::count_if(branch, [](const Row& r) { return r.sample.force < 0; });
    if (tensile > 0) {
        const auto lowest = std::ranges::min(branch, {}, [](const Row& r) { return r.sample.force; }).sample;
        std::printf("  driven path: %d rows with N < 0 before the contact is lost; min N = %.8g N at h/h0 = %.8g"
                    " (%+.2e relative to the pull-off load)\n",
                    int(tensile), lowest.force, lowest.overlap / h0, lowest.force / n_snap - 1);
    } else {
        std::printf("  driven path: the last branch was not unloaded into its tensile part\n");
    }
}

// ---------------------------------------------------------------------------------------------

int run(const Options& o, bool paper_contact) {
    // Every option is in its range (main); what remains is what combines several of them.
    powdem::validate(o.material_1);
    powdem::validate(o.material_2);
    const Pair pair = powdem::make_pair_properties(o.material_1, o.radius_1, o.material_2, o.radius_2, o.work_of_adhesion);
    const Loading loading(o.similarity_constant);
    std::vector<double> fig2_c;
    for (const auto& item : split_list(o.fig2_c)) fig2_c.push_back(powdem::parse_real(item, "--fig2-c", fig2_c_range));
    const auto waypoints = parse_path(o.path);
    const double h_unit = o.max_indentation * o.radius_1;  // the reference indentation h0
    for (const auto& w : waypoints) {
        if (w && !(*w * h_unit < o.radius_1 + o.radius_2)) {
            throw usage_error("--path = \"" + o.path + "\": waypoint " + powdem::format_readable(*w) +
                              " h0 is an overlap beyond the sum of the radii");
        }
    }
    // The folder, before the compute: an unwritable --out-dir is bad input (exit 2).
    const fs::path dir(o.out_dir), fig3_csv = dir / "contact_curve.csv", fig2_csv_file = dir / "contact_curve_fig2.csv";
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw usage_error("--out-dir '" + o.out_dir + "': cannot create the folder (" + ec.message() + ")");
    powdem::remove_stale_partials(dir);  // temporaries of a killed earlier run
    for (const auto& file : {fig3_csv, fig2_csv_file}) powdem::require_writable_destination(file, "--out-dir");

    // The reference state used to normalise the CSV (the loading curve at h0; plastic if h0 > h_y).
    const double h_y = loading.yield_indentation(pair);
    const double n0_ref = loading.loading_force(h_unit, pair);
    const double a0_ref = loading.loading_contact_radius(h_unit, pair);
    const AdhesionModel law = laws.at(o.law);

    if (paper_contact) std::printf("contact_curve: the paper's Fig. 3 contact (docs/theory.md section 8), loaded to h0 and unloaded to separation\n");
    std::printf("pair (Eq. 1-3): R1 = %.6g m, R2 = %.6g m, r_pq = %.6g m, E_pq = %.6g Pa, Sigma_pq = %.6g Pa,"
                " p0 = 3 Sigma_pq = %.6g Pa, w = %.6g J/m^2, c2 = %.6g\n",
                o.radius_1, o.radius_2, pair.effective_radius, pair.effective_modulus, pair.yield_stress,
                pair.contact_pressure(), pair.work_of_adhesion, loading.similarity_constant());
    if (pair.is_elastic()) std::printf("  both particles are elastic: Hertz, no adhesion, always (section 1)\n");
    std::printf("law: ElasticPlasticAdhesive<double, AdhesionModel::%s>  (--law %s)\n",
                std::string(powdem::to_string(law)).c_str(), o.law.c_str());
    std::printf("path: %s  (waypoints in units of h0 = %.6g m = %.6g R1)\n", o.path.c_str(), h_unit, o.max_indentation);
    if (std::isfinite(h_y)) std::printf("h_y = %.6g m  (h_y/h0 = %.6g): Hertz below, plastic similarity above\n", h_y, h_y / h_unit);
    if (!(h_unit > h_y)) std::printf("note: h0 <= h_y, the reference indentation is elastic: N0 and a0 below are Hertz values\n");
    std::printf("reference: h0 = %.6g m, a0 = %.6g m, N0 = %.6g N\n", h_unit, a0_ref, n0_ref);

    const auto drive = law == AdhesionModel::none    ? drive_path<AdhesionModel::none>
                       : law == AdhesionModel::paper ? drive_path<AdhesionModel::paper>
                                                     : drive_path<AdhesionModel::displacement_consistent>;
    const Driven driven = drive(waypoints, o, loading, pair, h_unit);
    if (const std::string where = first_non_finite(driven.rows, h_unit, n0_ref, a0_ref); !where.empty()) {
        throw std::runtime_error("the computed curve is not finite at " + where + " (reference h0 = " + powdem::format_readable(h_unit) +
                                 " m, N0 = " + powdem::format_readable(n0_ref) + " N, a0 = " + powdem::format_readable(a0_ref) +
                                 " m); nothing written");
    }
    const std::string fig3_text = contact_csv(driven.rows, h_unit, n0_ref, a0_ref), fig2_text = fig2_csv(fig2_c, o.points);
    if (driven.last_branch) {
        print_branch_summary(*driven.last_branch, pair, driven.rows, h_unit);
    } else {
        std::printf("the contact never went plastic on this path: Hertz, reversible, no adhesion (section 2)\n");
    }

    powdem::write_file_atomically(fig3_csv, fig3_text);
    powdem::write_file_atomically(fig2_csv_file, fig2_text);
    std::printf("wrote %s (%zu rows) and %s (c = 0 and %s)\n", fig3_csv.string().c_str(), driven.rows.size(),
                fig2_csv_file.string().c_str(), o.fig2_c.c_str());

    if (o.no_plot) return exit_ok;
    const auto script = powdem::find_plot_script(o.plot_script, "plot_contact_curve.py", CONTACT_CURVE_PLOT_SCRIPT);
    if (powdem::run_plot_script("contact_curve", o.python, script,
                                {"--fig3", fig3_csv.string(), "--fig2", fig2_csv_file.string(), "--out-dir", dir.string()})) {
        std::printf("wrote %s and %s\n", (dir / "contact_curve.png").string().c_str(), (dir / "contact_curve_fig2.png").string().c_str());
        return exit_ok;
    }
    if (!o.require_plot) return exit_ok;
    std::fprintf(stderr, "contact_curve: error: --plot was given but the plot could not be made\n");
    return exit_failure;
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    CLI::App app{"One powdem contact driven through a path of overlaps (docs/theory.md sections 2-3). With no arguments:\n"
                 "the paper's Fig. 3 contact, loaded to h0 = 0.15 R and unloaded until the surfaces separate.",
                 "contact_curve"};
    app.get_formatter()->column_width(36);
    powdem::ParameterTable table;
    const std::size_t physics = add_options(table, o);  // the first `physics` define the contact
    const powdem::ParameterOptions options(app, table);

    bool paper_contact = true;
    try {
        app.parse(argc, argv);
        options.apply();
        for (std::size_t i = 0; i < physics; ++i) paper_contact = paper_contact && !options.given(table.parameters()[i].name);
        check_options(o);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);  // prints the message (or the help)
        return code == 0 ? exit_ok : exit_usage;
    } catch (const std::exception& e) {  // invalid_parameter from the strict parsing, or usage_error
        std::fprintf(stderr, "contact_curve: error: %s\nRun with --help for more information.\n", e.what());
        return exit_usage;
    }
    try {
        return run(o, paper_contact);
    } catch (const std::exception& e) {
        const bool usage = dynamic_cast<const usage_error*>(&e) || dynamic_cast<const powdem::invalid_parameter*>(&e);
        std::fprintf(stderr, "contact_curve: error: %s\n%s", e.what(), usage ? "Run with --help for more information.\n" : "");
        return usage ? exit_usage : exit_failure;
    }
}
