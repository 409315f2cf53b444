// contact_curve: one contact between two spheres driven through a prescribed path of overlaps by
// powdem's chained normal law ElasticPlasticAdhesive (model.md sections 2-3): Hertz loading, plastic
// similarity loading (Eq. 4-5), Mesarovic-Johnson elastic unloading with adhesion (Eq. 9-12), snap
// (Eq. 13), separation, re-contact and plastic reloading past h0.
//
// With no arguments it runs the paper's Fig. 3 contact (model.md section 8: E = 120 GPa, nu = 0.34,
// Sigma = 400 MPa, R = 150 um for both spheres, w = 0.5 J/m^2, h0/R = 0.15): load to h0, then unload
// until the surfaces have separated. It writes into --out-dir (default: the current directory)
//   contact_curve.csv       one row per path point: h, N, a, state (SI units), h_over_h0, N_over_N0,
//                           x = a/a0 and the path segment. h0, N0 = pi p0 a0^2 and a0 are those of the
//                           reference indentation h0 = (--max-indentation) * (--radius-1).
//   contact_curve_fig2.csv  the paper's Fig. 2: N/N0 (Eq. 12) against the normalised recovered
//                           indentation h_u/h_u(0) = sqrt(1 - x^2) (Eq. 10), for each c of --fig2-c
//                           down to its snap (Eq. 13), plus the cohesionless curve c = 0.
//   contact_curve.png, contact_curve_fig2.png
//                           made by plot_contact_curve.py (python3 + matplotlib), unless --no-plot.
// and prints a summary: N0, a0, c (Eq. 6) and its regime, h_y, the snap (exact and Eq. 13
// approximation), the pull-off load, the residual overlap and the zero-load ratio (Eq. 20).
//
// Sampling: every path segment gets --points steps uniform in h; segments on an adhesive unloading
// branch get --points more uniform in x = a/a0 over the branch, and --points more uniform in x
// between the zero-load point (Eq. 20) and the snap, so that the tensile part (a few 1e-4 of h0 wide
// for the Fig. 3 contact) is resolved whatever its width. A loading segment through the Hertz range
// gets --points/4 extra points there.
//
// Exit codes: 0 success (also when only the plot could not be made, unless --plot was given);
// 1 a run-time failure (cannot write the output, the required plot failed); 2 bad arguments.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#if !defined(_WIN32)
#include <sys/wait.h>
#endif

#include <CLI/CLI.hpp>

#include "powdem/contact/adhesion_regime.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/contact/mesarovic_johnson.hpp"
#include "powdem/contact/normal_response.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/contact/plastic_similarity.hpp"
#include "powdem/core/error.hpp"

// Set by CMakeLists.txt; the fallbacks keep a hand build (g++ contact_curve.cpp) working.
#ifndef CONTACT_CURVE_PLOT_SCRIPT
#define CONTACT_CURVE_PLOT_SCRIPT ""
#endif
#ifndef CONTACT_CURVE_PYTHON
#define CONTACT_CURVE_PYTHON "/usr/bin/python3"
#endif

namespace {

namespace fs = std::filesystem;
using powdem::AdhesionModel;
using powdem::ElasticUnloading;
using powdem::NormalState;
using Pair = powdem::PairProperties<double>;
using Loading = powdem::PlasticSimilarity<double>;
using History = powdem::ElasticPlasticHistory<double>;

constexpr int exit_ok = 0;
constexpr int exit_failure = 1;
constexpr int exit_usage = 2;

// A bad command-line argument: reported with the option it came from, exit code 2.
class usage_error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// ---------------------------------------------------------------------------------------------
// Options

struct Options {
    double radius_1 = 150e-6;
    double radius_2 = 150e-6;
    powdem::Material<double> material_1 = powdem::fig3_material<double>();
    powdem::Material<double> material_2 = powdem::fig3_material<double>();
    double work_of_adhesion = powdem::fig3_material<double>().work_of_adhesion;
    double similarity_constant = Loading::default_similarity_constant;
    AdhesionModel law = AdhesionModel::paper;
    double max_indentation = 0.15;  // h0 / R_1
    std::string path = "0,1,sep";
    int points = 200;
    std::string fig2_c = "0.01,0.1";
    std::string out_dir = ".";
    bool no_plot = false;
    bool require_plot = false;
    std::string python = CONTACT_CURVE_PYTHON;
    std::string plot_script;
};

std::string_view law_name(AdhesionModel law) {
    switch (law) {
        case AdhesionModel::none: return "none";
        case AdhesionModel::paper: return "paper";
        case AdhesionModel::displacement_consistent: return "consistent";
    }
    return "unknown";
}

// A waypoint of --path, in units of the reference indentation h0; "sep" resolves when the path
// reaches it to an overlap just past the separation of the branch the contact is then on.
struct Waypoint {
    bool separation = false;
    double value = 0;  // h / h0 unless separation
};

std::string trim(std::string_view s) {
    const auto first = s.find_first_not_of(" \t");
    if (first == std::string_view::npos) return {};
    const auto last = s.find_last_not_of(" \t");
    return std::string(s.substr(first, last - first + 1));
}

std::vector<std::string> split_commas(std::string_view text) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (true) {
        const auto comma = text.find(',', start);
        out.push_back(trim(text.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
        if (comma == std::string_view::npos) break;
        start = comma + 1;
    }
    return out;
}

std::optional<double> parse_number(const std::string& token) {
    if (token.empty()) return std::nullopt;
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (end != token.c_str() + token.size()) return std::nullopt;
    return v;
}

std::vector<Waypoint> parse_path(const std::string& text) {
    const auto tokens = split_commas(text);
    if (tokens.size() < 2) {
        throw usage_error("--path = \"" + text + "\": needs at least 2 comma-separated waypoints (in units of h0)");
    }
    std::vector<Waypoint> path;
    for (std::size_t i = 0; i < tokens.size(); ++i) {
        const std::string& t = tokens[i];
        if (t == "sep" || t == "separation") {
            if (i == 0) throw usage_error("--path = \"" + text + "\": the first waypoint must be a number, not '" + t + "'");
            path.push_back({true, 0});
            continue;
        }
        const auto v = parse_number(t);
        if (!v || !std::isfinite(*v)) {
            throw usage_error("--path = \"" + text + "\": waypoint " + std::to_string(i + 1) + " ('" + t +
                              "') is neither a finite number (h/h0) nor 'sep'");
        }
        path.push_back({false, *v});
    }
    return path;
}

std::vector<double> parse_fig2_c(const std::string& text) {
    std::vector<double> out;
    for (const auto& t : split_commas(text)) {
        const auto v = parse_number(t);
        if (!v) throw usage_error("--fig2-c = \"" + text + "\": '" + t + "' is not a number");
        // Eq. 12 is defined for any c >= 0; beyond c = 2 separation is by bulk plastic flow (section 3).
        powdem::require_in_range("fig2_c", *v, 0.0, powdem::Bound::closed, powdem::plastic_separation_adhesion_limit<double>,
                                 powdem::Bound::closed);
        out.push_back(*v);
    }
    return out;
}

// Rethrows a powdem parameter error as a usage error that also names the command-line option.
[[noreturn]] void rethrow_as_option_error(const powdem::invalid_parameter& e, int particle) {
    const std::string what = e.what();
    const std::string n = std::to_string(particle);
    const std::pair<const char*, std::string> fields[] = {
        {"youngs_modulus", "--youngs-modulus-" + n}, {"poisson_ratio", "--poisson-ratio-" + n},
        {"yield_stress", "--yield-stress-" + n},     {"work_of_adhesion", "--work-of-adhesion"},
        {"radius_p", "--radius-1"},                  {"radius_q", "--radius-2"},
        {"similarity_constant", "--similarity-constant"}, {"max_indentation", "--max-indentation"},
        {"fig2_c", "--fig2-c"},
    };
    for (const auto& [field, option] : fields) {
        if (what.find(std::string("powdem: ") + field + " =") != std::string::npos) {
            throw usage_error("invalid value for " + option + ": " + what);
        }
    }
    throw usage_error(what);
}

// ---------------------------------------------------------------------------------------------
// The unloading branch of a contact plastically loaded to h0, as the law will follow it.

struct Branch {
    double h0 = 0;
    ElasticUnloading<double> unloading{1, 1, 1, 0};  // w = 0 for --law none
    double c = 0;                                    // Eq. 6 (0 for --law none)
    double x_detach = 0;                             // where this law's branch detaches
    std::optional<double> x_zero;                    // Eq. 20: N = 0 (nullopt: no root, c > 0.540)
    AdhesionModel law = AdhesionModel::paper;

    // The overlap at which the branch has contact radius ratio x: Eq. 9-10, plus the adhesive
    // punch's displacement in the displacement-consistent variant (section 3 (i)).
    [[nodiscard]] double overlap_at(double x) const {
        if (law == AdhesionModel::displacement_consistent) return h0 - unloading.consistent_recovered_indentation(x);
        return h0 - unloading.recovered_indentation(x);
    }
    // h0 - h_u(0): where the fully recovered surfaces just touch.
    [[nodiscard]] double residual_overlap() const { return h0 - unloading.full_recovery(); }
    // Where the unloading contact is lost: the snap (paper), dh/da = 0 (consistent variant), or
    // zero load at the residual overlap (no adhesion).
    [[nodiscard]] double loss_overlap() const {
        return law == AdhesionModel::none ? residual_overlap() : overlap_at(x_detach);
    }
    // Above this overlap a detached pair is in contact again (the law's touch_indentation).
    [[nodiscard]] double touch_overlap() const { return std::max(residual_overlap(), loss_overlap()); }
    [[nodiscard]] bool adhesive() const { return law != AdhesionModel::none && c > 0; }
};

Branch branch_of(const Loading& loading, const Pair& pair, double h0, AdhesionModel law) {
    Branch b;
    b.h0 = h0;
    b.law = law;
    b.unloading = ElasticUnloading<double>(pair.contact_pressure(), loading.plastic_contact_radius(h0, pair),
                                           pair.effective_modulus,
                                           law == AdhesionModel::none ? 0.0 : pair.work_of_adhesion);
    b.c = b.unloading.adhesion_parameter();
    if (law == AdhesionModel::paper && b.c > 0) b.x_detach = powdem::snap_radius_ratio(b.c);
    if (law == AdhesionModel::displacement_consistent && b.c > 0) b.x_detach = powdem::consistent_failure_radius_ratio(b.c);
    b.x_zero = powdem::zero_load_radius_ratio(b.c);
    return b;
}

// ---------------------------------------------------------------------------------------------
// Path sampling

// Points strictly after h_begin up to and including h_end, ordered along the segment.
std::vector<double> sample_segment(double h_begin, double h_end, int points, const Loading& loading, const Pair& pair,
                                   const History& history, AdhesionModel law, double h_unit) {
    std::vector<double> h;
    if (h_begin == h_end) return h;
    const double lo = std::min(h_begin, h_end);
    const double hi = std::max(h_begin, h_end);
    for (int i = 1; i <= points; ++i) h.push_back(std::lerp(h_begin, h_end, double(i) / points));

    const bool unloading_branch =
        h_end < h_begin && (history.state == NormalState::plastic || history.state == NormalState::unloading);
    if (unloading_branch) {
        const Branch b = branch_of(loading, pair, history.max_indentation, law);
        auto add_x = [&](double x) {
            const double v = b.overlap_at(x);
            if (v >= lo && v < hi) h.push_back(v);
        };
        // Uniform in x over the branch, from a = a0 down to where it detaches.
        for (int i = 0; i <= points; ++i) add_x(std::lerp(b.x_detach, 1.0, double(i) / points));
        if (b.adhesive()) {
            // The tensile part: uniform in x from N = 0 (Eq. 20) to the snap. The last point sits a
            // relative 1e-9 above x_detach (far above the ~1e-13 round-off of the inverse of Eq. 10), so
            // the path ends its unloading at the pull-off load itself.
            const double x_top = b.x_zero ? std::min(1.0, *b.x_zero * 1.05) : 1.0;
            const double x_bottom = b.x_detach * (1 + 1e-9);
            for (int i = 0; i <= points; ++i) add_x(std::lerp(x_bottom, x_top, double(i) / points));
            // And one point just past the snap, so that the force drop shows at the snap overlap.
            const double past = b.overlap_at(b.x_detach) - 1e-9 * b.unloading.full_recovery();
            if (past >= lo && past < hi) h.push_back(past);
        }
    }
    if (history.state == NormalState::detached || history.state == NormalState::reformed) {
        // Re-contact and its loss: a point on either side of the touch overlap shows the force step.
        const Branch b = branch_of(loading, pair, history.max_indentation, law);
        for (const double side : {-1.0, 1.0}) {
            const double v = b.touch_overlap() + side * 1e-9 * b.unloading.full_recovery();
            if (v > lo && v < hi) h.push_back(v);
        }
    }
    const bool through_hertz = history.max_indentation == 0 && h_end > h_begin;
    if (through_hertz) {
        const double h_y = loading.yield_indentation(pair);
        const double top = std::min(hi, h_y);
        const double bottom = std::max(lo, 0.0);
        if (top > bottom) {
            const int n = std::max(points / 4, 1);
            for (int i = 1; i <= n; ++i) h.push_back(std::lerp(bottom, top, double(i) / n));
        }
    }

    // Order along the segment; drop the start and near-duplicates.
    if (h_end > h_begin) {
        std::sort(h.begin(), h.end());
    } else {
        std::sort(h.begin(), h.end(), std::greater<>());
    }
    const double tiny = 1e-12 * h_unit;
    std::vector<double> out;
    for (const double v : h) {
        if (std::abs(v - h_begin) <= tiny) continue;
        if (!out.empty() && std::abs(v - out.back()) <= tiny) continue;
        out.push_back(v);
    }
    if (out.empty() || out.back() != h_end) {
        if (!out.empty() && std::abs(out.back() - h_end) <= tiny) out.back() = h_end;
        else out.push_back(h_end);
    }
    return out;
}

// "sep": 1 % of h0 below the overlap at which the contact's current branch is lost.
double separation_waypoint(const Loading& loading, const Pair& pair, const History& history, AdhesionModel law,
                           double h_unit) {
    const double margin = 0.01 * h_unit;
    if (history.max_indentation == 0) return -margin;  // Hertz: separates at h = 0
    return branch_of(loading, pair, history.max_indentation, law).loss_overlap() - margin;
}

struct Row {
    double h, force, radius;
    NormalState state;
    int segment;
};

template <AdhesionModel Law>
std::vector<Row> drive_path(const std::vector<Waypoint>& waypoints, const Options& o, const Loading& loading,
                            const Pair& pair, double h_unit, History& history) {
    const powdem::ElasticPlasticAdhesive<double, Law> law(loading);
    std::vector<Row> rows;
    auto evaluate = [&](double h, int segment) {
        const auto r = law.evaluate(h, pair, history);
        rows.push_back({h, r.force, r.contact_radius, r.state, segment});
    };
    double h = waypoints.front().value * h_unit;
    evaluate(h, 0);
    for (std::size_t s = 1; s < waypoints.size(); ++s) {
        const double target = waypoints[s].separation ? separation_waypoint(loading, pair, history, Law, h_unit)
                                                      : waypoints[s].value * h_unit;
        for (const double v : sample_segment(h, target, o.points, loading, pair, history, Law, h_unit)) {
            evaluate(v, static_cast<int>(s));
        }
        h = target;
    }
    return rows;
}

// ---------------------------------------------------------------------------------------------
// Output

void write_contact_csv(const fs::path& file, const std::vector<Row>& rows, double h0, double n0, double a0) {
    std::ofstream out(file);
    if (!out) throw std::runtime_error("cannot open '" + file.string() + "' for writing");
    out.precision(std::numeric_limits<double>::max_digits10);
    out << "h,N,a,state,h_over_h0,N_over_N0,x,segment\n";
    for (const auto& r : rows) {
        out << r.h << ',' << r.force << ',' << r.radius << ',' << powdem::to_string(r.state) << ',' << r.h / h0 << ','
            << r.force / n0 << ',' << r.radius / a0 << ',' << r.segment << '\n';
    }
    if (!out) throw std::runtime_error("error while writing '" + file.string() + "'");
}

// Fig. 2: Eq. 12 against h_u/h_u(0) = sqrt(1 - x^2) (Eq. 10), from x = 1 down to the snap (Eq. 13).
void write_fig2_csv(const fs::path& file, std::vector<double> cs, int points) {
    std::ofstream out(file);
    if (!out) throw std::runtime_error("cannot open '" + file.string() + "' for writing");
    out.precision(std::numeric_limits<double>::max_digits10);
    out << "c,x,hu_over_hu0,N_over_N0,snap\n";
    if (std::find(cs.begin(), cs.end(), 0.0) == cs.end()) cs.insert(cs.begin(), 0.0);  // cohesionless reference
    for (const double c : cs) {
        const double x_snap = c > 0 ? powdem::snap_radius_ratio(c) : 0.0;
        const auto x_zero = powdem::zero_load_radius_ratio(c);
        std::vector<double> xs;
        for (int i = 0; i <= points; ++i) xs.push_back(std::lerp(x_snap, 1.0, double(i) / points));
        if (c > 0) {
            const double top = x_zero ? std::min(1.0, *x_zero * 1.05) : 1.0;
            for (int i = 0; i <= points; ++i) xs.push_back(std::lerp(x_snap, top, double(i) / points));
        }
        std::sort(xs.begin(), xs.end(), std::greater<>());
        xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
        for (const double x : xs) {
            out << c << ',' << x << ',' << std::sqrt((1 - x) * (1 + x)) << ',' << powdem::normalised_unloading_load(x, c)
                << ',' << (c > 0 && x == x_snap ? 1 : 0) << '\n';
        }
    }
    if (!out) throw std::runtime_error("error while writing '" + file.string() + "'");
}

// ---------------------------------------------------------------------------------------------
// Summary

void print_branch_summary(const Branch& b, const Pair& pair, const std::vector<Row>& rows, double h_unit,
                          AdhesionModel law) {
    const auto& u = b.unloading;
    const double a0 = u.plastic_contact_radius();
    const double n0 = u.initial_load();
    std::printf("end of plastic loading (the last unloading branch of the path):\n");
    std::printf("  h0                = %.6g m   (h0/h0_ref = %.6g)\n", b.h0, b.h0 / h_unit);
    std::printf("  a0                = %.6g m   (Eq. 5: a0^2 = 2 c2 r_pq h0)\n", a0);
    std::printf("  N0                = %.6g N   (pi p0 a0^2)\n", n0);
    std::printf("  h_u(0)            = %.6g m   (Eq. 10: 2 p0 a0 / E_pq; h_u(0)/h0 = %.6g)\n", u.full_recovery(),
                u.full_recovery() / b.h0);
    std::printf("  residual overlap  = %.6g m   (h0 - h_u(0); h/h0 = %.6g)\n", b.residual_overlap(), b.residual_overlap() / b.h0);

    const double c = powdem::adhesion_parameter(pair.work_of_adhesion, pair.effective_modulus, pair.contact_pressure(), a0);
    const auto regime = powdem::classify_adhesion(c);
    std::printf("  c (Eq. 6)         = %.6g   regime: %s%s\n", c, std::string(powdem::to_string(regime)).c_str(),
                law == AdhesionModel::none ? "   [not used: --law none]" : "");
    if (law != AdhesionModel::none && powdem::outside_model(regime)) {
        std::fprintf(stderr,
                     "\n*** WARNING: c = %.4g is OUTSIDE the model's range (c <= 0.1, model.md section 3): %s.\n"
                     "*** The Mesarovic-Johnson elastic unloading does not describe this contact: the curve\n"
                     "*** written is the formula's, not the physics'.\n\n",
                     c, std::string(powdem::to_string(regime)).c_str());
        std::fflush(stderr);
    }
    if (!b.adhesive()) {
        std::printf("  no adhesion on unloading: the contact unloads to zero load at the residual overlap\n");
    } else {
        const double x_snap = powdem::snap_radius_ratio(b.c);
        const double x_approx = powdem::snap_radius_ratio_approx(b.c);
        const double n_snap = u.load(x_snap);
        std::printf("  snap (Eq. 13)     exact:  x = a/a0 = %.8g, h = %.8g m (h/h0 = %.8g)\n", x_snap, b.overlap_at(x_snap),
                    b.overlap_at(x_snap) / b.h0);
        std::printf("                    approx: x = (9(pi-2)c/4)^(1/3) = %.8g  (%+.3g %% from exact)\n", x_approx,
                    100 * (x_approx / x_snap - 1));
        std::printf("  pull-off load     = %.6g N   (N_u(x_snap), Eq. 11; N/N0 = %.6g)\n", n_snap, n_snap / n0);
        std::printf("                      small-c limit -(3/pi)(pi-2)c N0 = %.6g N\n",
                    powdem::pull_off_load_ratio_asymptote(b.c) * n0);
        if (b.x_zero) {
            std::printf("  zero load (Eq. 20) x0 = (a/a0)_0 = %.8g, at h = %.8g m (h/h0 = %.8g)\n", *b.x_zero,
                        b.overlap_at(*b.x_zero), b.overlap_at(*b.x_zero) / b.h0);
        } else {
            std::printf("  zero load (Eq. 20): no root (c > 0.540): the contact is tensile already at a = a0\n");
        }
        if (law == AdhesionModel::displacement_consistent) {
            std::printf("  consistent variant fails (dh/da = 0) at x = %.8g, h = %.8g m, N = %.6g N\n", b.x_detach,
                        b.overlap_at(b.x_detach), u.load(b.x_detach));
        }
        std::printf("  contact lost at h = %.8g m (h/h0 = %.8g); touches again above h/h0 = %.8g\n", b.loss_overlap(),
                    b.loss_overlap() / b.h0, b.touch_overlap() / b.h0);

        // What the driven path resolved of the tensile part.
        const auto last_plastic = std::find_if(rows.rbegin(), rows.rend(),
                                               [](const Row& r) { return r.state == NormalState::plastic; });
        const auto branch_begin = last_plastic.base();
        int tensile = 0;
        double n_min = 0;
        double h_min = 0;
        for (auto it = branch_begin; it != rows.end() && it->state == NormalState::unloading; ++it) {
            if (it->force < 0) ++tensile;
            if (it->force < n_min) {
                n_min = it->force;
                h_min = it->h;
            }
        }
        if (tensile > 0) {
            std::printf("  driven path: %d rows with N < 0 before the contact is lost; min N = %.8g N at h/h0 = %.8g"
                        " (%+.2e relative to the pull-off load)\n",
                        tensile, n_min, h_min / b.h0, n_min / n_snap - 1);
        } else {
            std::printf("  driven path: the last branch was not unloaded into its tensile part\n");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Plot

std::string shell_quote(const std::string& s) {
#if defined(_WIN32)
    return "\"" + s + "\"";
#else
    std::string out = "'";
    for (const char ch : s) {
        if (ch == '\'') out += "'\\''";
        else out += ch;
    }
    return out + "'";
#endif
}

fs::path executable_directory(const char* argv0) {
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) return self.parent_path();
    const fs::path given(argv0 ? argv0 : "");
    if (given.has_parent_path()) return fs::absolute(given, ec).parent_path();
    return {};
}

// The plot script: --plot-script, else beside the executable (copied there at build time; keep
// them together when installing), else in the source tree this binary was configured from.
std::optional<fs::path> find_plot_script(const Options& o, const char* argv0) {
    if (!o.plot_script.empty()) return fs::path(o.plot_script);
    const fs::path beside = executable_directory(argv0) / "plot_contact_curve.py";
    std::error_code ec;
    if (fs::is_regular_file(beside, ec)) return beside;
    const fs::path configured(CONTACT_CURVE_PLOT_SCRIPT);
    if (!configured.empty() && fs::is_regular_file(configured, ec)) return configured;
    return std::nullopt;
}

// Returns true when the PNGs were written.
bool make_plots(const Options& o, const char* argv0, const fs::path& fig3_csv, const fs::path& fig2_csv) {
    const auto script = find_plot_script(o, argv0);
    if (!script) {
        std::fprintf(stderr, "contact_curve: plot skipped: plot_contact_curve.py not found (beside the executable or at '%s'); "
                             "pass --plot-script\n", CONTACT_CURVE_PLOT_SCRIPT);
        return false;
    }
    std::error_code ec;
    if (!fs::is_regular_file(*script, ec)) {
        std::fprintf(stderr, "contact_curve: plot skipped: plot script '%s' not found\n", script->string().c_str());
        return false;
    }
    if (fs::path(o.python).is_absolute() && !fs::exists(o.python, ec)) {
        std::fprintf(stderr, "contact_curve: plot skipped: python interpreter '%s' not found (pass --python)\n", o.python.c_str());
        return false;
    }
    const std::string command = shell_quote(o.python) + " " + shell_quote(script->string()) + " --fig3 " +
                                shell_quote(fig3_csv.string()) + " --fig2 " + shell_quote(fig2_csv.string()) +
                                " --out-dir " + shell_quote(fig3_csv.parent_path().string());
    std::fflush(stdout);
    const int status = std::system(command.c_str());
    int code = status;
#if !defined(_WIN32)
    code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
#endif
    if (code == 0) return true;
    if (code == 3) {
        std::fprintf(stderr, "contact_curve: plot skipped: matplotlib is not available to '%s' "
                             "(Debian: apt-get install python3-matplotlib); the CSV files are written\n", o.python.c_str());
    } else if (code == 127) {
        std::fprintf(stderr, "contact_curve: plot skipped: could not run '%s' (pass --python)\n", o.python.c_str());
    } else {
        std::fprintf(stderr, "contact_curve: plot failed: '%s' exited with %d\n", command.c_str(), code);
    }
    return false;
}

// ---------------------------------------------------------------------------------------------

int run(const Options& o, bool paper_contact, const char* argv0) {
    // Validate everything first, naming the option of every bad value.
    auto checked_material = [](const powdem::Material<double>& m, int particle) {
        try {
            powdem::validate(m);
        } catch (const powdem::invalid_parameter& e) {
            rethrow_as_option_error(e, particle);
        }
    };
    checked_material(o.material_1, 1);
    checked_material(o.material_2, 2);
    Pair pair;
    std::optional<Loading> loading_storage;
    std::vector<double> fig2_c;
    try {
        pair = powdem::make_pair_properties(o.material_1, o.radius_1, o.material_2, o.radius_2, o.work_of_adhesion);
        loading_storage.emplace(o.similarity_constant);
        // h0/R_1 in (0, 1): an overlap beyond the first radius is not a contact of two spheres.
        powdem::require_in_range("max_indentation", o.max_indentation, 0.0, powdem::Bound::open, 1.0, powdem::Bound::open);
        fig2_c = parse_fig2_c(o.fig2_c);
    } catch (const powdem::invalid_parameter& e) {
        rethrow_as_option_error(e, 0);
    }
    const Loading& loading = *loading_storage;
    const auto waypoints = parse_path(o.path);
    const double h_unit = o.max_indentation * o.radius_1;  // the reference indentation h0
    for (const auto& w : waypoints) {
        if (!w.separation && !(w.value * h_unit < o.radius_1 + o.radius_2)) {
            throw usage_error("--path = \"" + o.path + "\": waypoint " + std::to_string(w.value) +
                              " h0 is an overlap beyond the sum of the radii");
        }
    }

    // The reference state used to normalise the CSV (the loading curve at h0; plastic if h0 > h_y).
    const double h_y = loading.yield_indentation(pair);
    const double n0_ref = loading.loading_force(h_unit, pair);
    const double a0_ref = loading.loading_contact_radius(h_unit, pair);

    if (paper_contact) std::printf("contact_curve: the paper's Fig. 3 contact (model.md section 8), loaded to h0 and unloaded to separation\n");
    std::printf("pair (Eq. 1-3): R1 = %.6g m, R2 = %.6g m, r_pq = %.6g m, E_pq = %.6g Pa, Sigma_pq = %.6g Pa,"
                " p0 = 3 Sigma_pq = %.6g Pa, w = %.6g J/m^2, c2 = %.6g\n",
                o.radius_1, o.radius_2, pair.effective_radius, pair.effective_modulus, pair.yield_stress,
                pair.contact_pressure(), pair.work_of_adhesion, loading.similarity_constant());
    if (pair.is_elastic()) std::printf("  both particles are elastic: Hertz, no adhesion, always (section 1)\n");
    std::printf("law: ElasticPlasticAdhesive<double, AdhesionModel::%s>  (--law %s)\n",
                o.law == AdhesionModel::displacement_consistent ? "displacement_consistent" : std::string(law_name(o.law)).c_str(),
                std::string(law_name(o.law)).c_str());
    std::printf("path: %s  (waypoints in units of h0 = %.6g m = %.6g R1)\n", o.path.c_str(), h_unit, o.max_indentation);
    if (std::isfinite(h_y)) {
        std::printf("h_y = %.6g m  (h_y/h0 = %.6g): Hertz below, plastic similarity above\n", h_y, h_y / h_unit);
    }
    if (!(h_unit > h_y)) {
        std::printf("note: h0 <= h_y, the reference indentation is elastic: N0 and a0 below are Hertz values\n");
    }
    std::printf("reference: h0 = %.6g m, a0 = %.6g m, N0 = %.6g N\n", h_unit, a0_ref, n0_ref);

    History history;
    std::vector<Row> rows;
    switch (o.law) {
        case AdhesionModel::none: rows = drive_path<AdhesionModel::none>(waypoints, o, loading, pair, h_unit, history); break;
        case AdhesionModel::paper: rows = drive_path<AdhesionModel::paper>(waypoints, o, loading, pair, h_unit, history); break;
        case AdhesionModel::displacement_consistent:
            rows = drive_path<AdhesionModel::displacement_consistent>(waypoints, o, loading, pair, h_unit, history);
            break;
    }

    if (history.max_indentation > 0) {
        print_branch_summary(branch_of(loading, pair, history.max_indentation, o.law), pair, rows, h_unit, o.law);
    } else {
        std::printf("the contact never went plastic on this path: Hertz, reversible, no adhesion (section 2)\n");
    }

    const fs::path dir(o.out_dir);
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw std::runtime_error("cannot create --out-dir '" + o.out_dir + "': " + ec.message());
    const fs::path fig3_csv = dir / "contact_curve.csv";
    const fs::path fig2_csv = dir / "contact_curve_fig2.csv";
    write_contact_csv(fig3_csv, rows, h_unit, n0_ref, a0_ref);
    write_fig2_csv(fig2_csv, fig2_c, o.points);
    std::printf("wrote %s (%zu rows) and %s (c = 0 and %s)\n", fig3_csv.string().c_str(), rows.size(),
                fig2_csv.string().c_str(), o.fig2_c.c_str());

    if (o.no_plot) return exit_ok;
    if (make_plots(o, argv0, fig3_csv, fig2_csv)) {
        std::printf("wrote %s and %s\n", (dir / "contact_curve.png").string().c_str(),
                    (dir / "contact_curve_fig2.png").string().c_str());
        return exit_ok;
    }
    if (o.require_plot) {
        std::fprintf(stderr, "contact_curve: error: --plot was given but the plot could not be made\n");
        return exit_failure;
    }
    return exit_ok;
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    CLI::App app{"One powdem contact driven through a path of overlaps (model.md sections 2-3). With no arguments:\n"
                 "the paper's Fig. 3 contact, loaded to h0 = 0.15 R and unloaded until the surfaces separate.",
                 "contact_curve"};
    app.get_formatter()->column_width(36);

    app.add_option("--radius-1", o.radius_1, "radius of particle 1, m (h0 is relative to it)")->capture_default_str();
    app.add_option("--radius-2", o.radius_2, "radius of particle 2, m")->capture_default_str();
    app.add_option("--youngs-modulus-1", o.material_1.youngs_modulus, "Young's modulus of particle 1, Pa")->capture_default_str();
    app.add_option("--youngs-modulus-2", o.material_2.youngs_modulus, "Young's modulus of particle 2, Pa")->capture_default_str();
    app.add_option("--poisson-ratio-1", o.material_1.poisson_ratio, "Poisson ratio of particle 1")->capture_default_str();
    app.add_option("--poisson-ratio-2", o.material_2.poisson_ratio, "Poisson ratio of particle 2")->capture_default_str();
    app.add_option("--yield-stress-1", o.material_1.yield_stress, "yield stress of particle 1, Pa ('inf': elastic)")->capture_default_str();
    app.add_option("--yield-stress-2", o.material_2.yield_stress, "yield stress of particle 2, Pa ('inf': elastic)")->capture_default_str();
    app.add_option("--work-of-adhesion", o.work_of_adhesion, "work of adhesion w of the pair, J/m^2 (0 for a hard-hard pair)")
        ->capture_default_str();
    app.add_option("--similarity-constant", o.similarity_constant, "Storakers' constant c2 of Eq. 5")->capture_default_str();
    const std::map<std::string, AdhesionModel> laws{
        {"paper", AdhesionModel::paper}, {"consistent", AdhesionModel::displacement_consistent}, {"none", AdhesionModel::none}};
    std::string law = "paper";
    app.add_option("--law", law, "adhesion on unloading: paper (Eq. 9-13), consistent (section 3 (i)) or none")
        ->check(CLI::IsMember({"paper", "consistent", "none"}))
        ->capture_default_str();
    app.add_option("--max-indentation", o.max_indentation, "reference indentation h0 / R1, the unit of --path")->capture_default_str();
    app.add_option("--path", o.path,
                   "comma-separated waypoints of the overlap in units of h0; 'sep' = just past the separation of the "
                   "current branch, e.g. 0,1,0.95,1,1.1,sep")
        ->capture_default_str();
    app.add_option("--points", o.points, "points per path segment (more are added in the tensile part)")
        ->check(CLI::Range(2, 10000000))
        ->capture_default_str();
    app.add_option("--fig2-c", o.fig2_c, "comma-separated adhesion parameters c of the Fig. 2 curves")->capture_default_str();
    app.add_option("--out-dir", o.out_dir, "output folder (created if missing)")->capture_default_str();
    auto* no_plot = app.add_flag("--no-plot", o.no_plot, "write the CSV files only");
    app.add_flag("--plot", o.require_plot, "fail (exit 1) if the plot cannot be made")->excludes(no_plot);
    app.add_option("--python", o.python, "python interpreter with matplotlib for the plot")->capture_default_str();
    app.add_option("--plot-script", o.plot_script, "plot_contact_curve.py to use (default: beside the executable, else the source tree)");

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);  // prints the message (or the help)
        return code == 0 ? exit_ok : exit_usage;
    }
    o.law = laws.at(law);
    try {
        // The paper's contact unless a physics option was given (output options do not count).
        bool paper_contact = true;
        for (const char* name : {"--radius-1", "--radius-2", "--youngs-modulus-1", "--youngs-modulus-2", "--poisson-ratio-1",
                                 "--poisson-ratio-2", "--yield-stress-1", "--yield-stress-2", "--work-of-adhesion",
                                 "--similarity-constant", "--law", "--max-indentation", "--path"}) {
            if (app.count(name) > 0) paper_contact = false;
        }
        return run(o, paper_contact, argc > 0 ? argv[0] : nullptr);
    } catch (const usage_error& e) {
        std::cerr << "contact_curve: error: " << e.what() << "\nRun with --help for more information.\n";
        return exit_usage;
    } catch (const powdem::invalid_parameter& e) {
        std::cerr << "contact_curve: error: " << e.what() << "\nRun with --help for more information.\n";
        return exit_usage;
    } catch (const std::exception& e) {
        std::cerr << "contact_curve: error: " << e.what() << '\n';
        return exit_failure;
    }
}
