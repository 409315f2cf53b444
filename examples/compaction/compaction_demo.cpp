// compaction_demo: the paper's first numerical experiment (model.md section 8.1) with powdem's
// ready-made Simulation. A random loose packing of the Fig. 3 material (E = 120 GPa, nu = 0.34,
// Sigma = 400 MPa, w = 0.5 J/m^2, R = 150 um, mu = 0.1) is
//   1. compacted isostatically from D = 0.35 to D0 = 0.80,
//   2. unloaded isostatically until the mean pressure is zero,
//   3. strained isostatically in tension through the tensile failure pressure pf,
// and the result is set beside the closed forms of model.md section 7: the springback
// e_u = ln(V_unloaded / V_D0) against Eq. 18 (cohesionless) and Eq. 21 (adhesive, with the c-bar
// measured over the soft-soft contacts at D0), a/a0 at the end of unloading against Eq. 20, the loss
// of contacts, and pf/p0. The quasi-static indicators (model.md section 6) show how near equilibrium
// the run stayed.
//
// The gas phase. Below D ~ 0.55 a monosize random packing is a gas: it carries no static load, and
// the only pressure is that of the collisions the compaction itself drives (at D = 0.55: 5 MPa at
// 3000 1/s, 0.24 MPa at 300 1/s, against 64 MPa at D = 0.637), which dies out once the rate drops.
// Little of it is remembered by the compact beyond the random arrangement (the small plastic flats
// of the collisions are overwritten by the compaction), so the demo compacts the gas
// --gas-rate-factor (10) times faster, up to --gas-density (0.55), and switches to --strain-rate
// well before random close packing (D = 0.637, where the load-bearing plastic contacts form). That
// saves 40 % of the steps. The inertial number printed at the switch, at D = 0.637 and at D0 shows
// where the slow phase starts and that it is quasi-static; --gas-rate-factor 1 switches it off.
// Over seeds 1-4 the fast gas phase changes e_u by -0.6 % and pf by -4 % on average, against a
// seed-to-seed scatter of 1 % and 3-6 % (400 particles).
//
// The final approach. Near zero pressure the adhesive contacts snap in a cascade, each snap
// releasing the energy it stored, and the loss of contacts and pf come out rate-dependent unless the
// packing settles between snaps: at the full 300 1/s, Z after unloading is 3.0-3.4 against 5.0 at
// 30 1/s, and pf half as large. So the unloading slows below P = 0.1 P(D0), in proportion to P, down
// to --final-rate-factor (0.01) x --strain-rate, and the tension runs at that slow rate. That costs
// about 13k steps (a quarter of the run) and leaves the springback unchanged; the factors 0.03, 0.01
// and 0.003 give pf = 52.1, 50.3 and 48.0 kPa and Z = 5.005, 5.000 and 4.985 after unloading (seed 1).
//
// Outputs, in --out-dir: history.csv (one row per observation), summary.json and
// pressure_density.png (plot_compaction.py, python3 + matplotlib; skipped with a message without them).
// Progress goes to stderr (--quiet silences it). Exit codes: 0 success, 1 a simulation failure
// (its message names step, particle or contact, and cause) or an output error, 2 bad arguments.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#if !defined(_WIN32)
#include <sys/wait.h>
#endif

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "powdem/analysis/packing_statistics.hpp"
#include "powdem/analysis/quasi_static_indicators.hpp"
#include "powdem/analysis/springback.hpp"
#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/contact/mesarovic_johnson.hpp"
#include "powdem/contact/species_table.hpp"
#include "powdem/control/run.hpp"
#include "powdem/control/stop_criteria.hpp"
#include "powdem/control/strain_rate_control.hpp"
#include "powdem/core/error.hpp"
#include "powdem/integrate/damping.hpp"
#include "powdem/packing/random_packing.hpp"
#include "powdem/simulation/simulation.hpp"

// Set by CMakeLists.txt; the fallbacks keep a hand build working.
#ifndef COMPACTION_PLOT_SCRIPT
#define COMPACTION_PLOT_SCRIPT ""
#endif
#ifndef COMPACTION_PYTHON
#define COMPACTION_PYTHON "/usr/bin/python3"
#endif

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using Model = powdem::ContactModel<powdem::ElasticPlasticAdhesive<double>, powdem::CoulombFriction<double>>;
using Sim = powdem::Simulation<Model, powdem::LocalDamping<double>>;
using Stats = powdem::PackingStatistics<double>;
using Indicators = powdem::QuasiStaticIndicators<double>;

constexpr int exit_ok = 0;
constexpr int exit_failure = 1;
constexpr int exit_usage = 2;

struct Options {
    std::size_t particles = 400;
    double radius = 150e-6;
    double initial_density = 0.35;
    double relative_density = 0.80;
    double strain_rate = 300;
    double gas_rate_factor = 10;
    double gas_density = 0.55;
    double final_rate_factor = 0.01;
    double mass_scaling = 1;
    double damping = 0.3;
    std::uint64_t seed = 1;
    double work_of_adhesion = powdem::fig3_material<double>().work_of_adhesion;
    double friction = 0.1;
    std::string out_dir = ".";
    bool quiet = false;
    bool no_plot = false;
    std::string python = COMPACTION_PYTHON;
    std::string plot_script;
};

// One observation of the packing (a row of history.csv).
struct Row {
    std::uint64_t step;
    double time;
    const char* stage;
    double relative_density, mean_pressure;
    double sxx, syy, szz, sxy, sxz, syz;
    double coordination, elastic_contact_fraction;
    std::size_t detached_pairs;
    double radius_ratio;
    Indicators indicators;
};

Row observe(const Sim& sim, const char* stage, Stats* stats_out = nullptr) {
    const Stats st = powdem::packing_statistics(sim);
    const auto s = sim.stress();
    Row r{sim.step_count(), sim.time(), stage, sim.relative_density(), sim.mean_pressure(),
          s(0, 0), s(1, 1), s(2, 2), (s(0, 1) + s(1, 0)) / 2, (s(0, 2) + s(2, 0)) / 2, (s(1, 2) + s(2, 1)) / 2,
          st.coordination, st.elastic_contact_fraction, st.detached_pairs, st.mean_radius_ratio,
          powdem::quasi_static_indicators(sim, st)};
    if (stats_out) *stats_out = st;
    return r;
}

// The inertial number I = rate d sqrt(rho / |P|) of the current state at another rate.
double inertial_number_at(const Row& r, double rate_now, double rate) {
    return rate_now > 0 ? r.indicators.inertial_number * rate / rate_now : std::numeric_limits<double>::quiet_NaN();
}

void write_history(const fs::path& file, const std::vector<Row>& rows) {
    std::ofstream out(file);
    if (!out) throw std::runtime_error("cannot write '" + file.string() + "'");
    out << "step,time,stage,relative_density,mean_pressure,sigma_xx,sigma_yy,sigma_zz,sigma_xy,sigma_xz,sigma_yz,"
           "coordination,elastic_contact_fraction,detached_pairs,mean_radius_ratio,unbalanced_force_ratio,"
           "kinetic_elastic_ratio,inertial_number\n";
    char line[512];
    for (const Row& r : rows) {
        std::snprintf(line, sizeof line,
                      "%llu,%.9g,%s,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.6g,%.6g,%zu,%.6g,%.6g,%.6g,%.6g\n",
                      static_cast<unsigned long long>(r.step), r.time, r.stage, r.relative_density, r.mean_pressure,
                      r.sxx, r.syy, r.szz, r.sxy, r.sxz, r.syz, r.coordination, r.elastic_contact_fraction,
                      r.detached_pairs, r.radius_ratio, r.indicators.unbalanced_force_ratio,
                      r.indicators.kinetic_elastic_ratio, r.indicators.inertial_number);
        out << line;
    }
    if (!out) throw std::runtime_error("error writing '" + file.string() + "'");
}

// JSON has no inf/NaN: they become null.
nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// ---------------------------------------------------------------------------------------------
// Plot (same conventions as examples/contact_curve: script beside the executable, else the source
// tree; exit code 3 of the script means matplotlib is missing)

std::string shell_quote(const std::string& s) {
    std::string out = "'";
    for (const char ch : s) {
        if (ch == '\'') out += "'\\''";
        else out += ch;
    }
    return out + "'";
}

std::optional<fs::path> find_plot_script(const Options& o) {
    if (!o.plot_script.empty()) return fs::path(o.plot_script);
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (!ec && fs::is_regular_file(self.parent_path() / "plot_compaction.py", ec)) return self.parent_path() / "plot_compaction.py";
    const fs::path configured(COMPACTION_PLOT_SCRIPT);
    if (!configured.empty() && fs::is_regular_file(configured, ec)) return configured;
    return std::nullopt;
}

bool make_plot(const Options& o, const fs::path& history, const fs::path& summary, const fs::path& png) {
    const auto script = find_plot_script(o);
    std::error_code ec;
    if (!script || !fs::is_regular_file(*script, ec)) {
        std::fprintf(stderr, "compaction_demo: plot skipped: plot_compaction.py not found (beside the executable or at '%s'); "
                             "pass --plot-script\n", COMPACTION_PLOT_SCRIPT);
        return false;
    }
    if (fs::path(o.python).is_absolute() && !fs::exists(o.python, ec)) {
        std::fprintf(stderr, "compaction_demo: plot skipped: python interpreter '%s' not found (pass --python)\n", o.python.c_str());
        return false;
    }
    const std::string command = shell_quote(o.python) + " " + shell_quote(script->string()) + " --history " +
                                shell_quote(history.string()) + " --summary " + shell_quote(summary.string()) +
                                " --out " + shell_quote(png.string());
    std::fflush(stdout);
    const int status = std::system(command.c_str());
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
    if (code == 0) return true;
    if (code == 3) {
        std::fprintf(stderr, "compaction_demo: plot skipped: matplotlib is not available to '%s' "
                             "(Debian: apt-get install python3-matplotlib); history.csv and summary.json are written\n",
                     o.python.c_str());
    } else {
        std::fprintf(stderr, "compaction_demo: plot failed: '%s' exited with %d\n", command.c_str(), code);
    }
    return false;
}

// ---------------------------------------------------------------------------------------------

class Progress {
public:
    explicit Progress(bool quiet) : quiet_(quiet), last_(Clock::now()) {}
    void operator()(const Sim& sim, const char* stage, bool force) {
        if (quiet_) return;
        const auto now = Clock::now();
        const double dt = std::chrono::duration<double>(now - last_).count();
        if (!force && dt < 2.0) return;
        const double rate = dt > 0 ? double(sim.step_count() - last_step_) / dt : 0.0;
        std::fprintf(stderr, "[%-10s] step %9llu  D %.4f  P %10.4g MPa  Z %5.2f  rate %8.4g 1/s  %7.0f steps/s\n", stage,
                     static_cast<unsigned long long>(sim.step_count()), sim.relative_density(),
                     sim.mean_pressure() / 1e6, sim.coordination(), sim.velocity_gradient()(0, 0), rate);
        last_ = now;
        last_step_ = sim.step_count();
    }

private:
    bool quiet_;
    Clock::time_point last_;
    std::uint64_t last_step_ = 0;
};

struct StageReport {
    std::string name;
    double rate = 0;       // 1/s, signed: < 0 compacts
    double rate_end = 0;   // at the end of the stage (the tapered unloading slows down)
    std::uint64_t steps = 0;
    double d_start = 0, d_end = 0, p_end = 0, z_end = 0, wall = 0;
};

int run(const Options& o) {
    const auto t_start = Clock::now();

    // ---- the packing and the material (model.md sections 1, 8) --------------------------------
    powdem::Material<double> material = powdem::fig3_material<double>();
    material.work_of_adhesion = o.work_of_adhesion;
    powdem::PackingRequest<double> request;
    request.particles = o.particles;
    request.relative_density = o.initial_density;
    request.radii = powdem::RadiusDistribution<double>::monosize(o.radius);
    request.seed = o.seed;
    // At D = 0.35 (0.91 of the random sequential addition limit) the last particles need many tries:
    // the default 1e5 per particle fails for about 1 seed in 10; 1e7 never did in 20 seeds (< 0.5 s).
    request.attempts_per_particle = 10'000'000;
    const auto packing = powdem::random_loose_packing(request);
    powdem::SpeciesTable<double> species({material});
    const powdem::PairProperties<double> pair = species.checked_pair(0, 0, o.radius, o.radius);
    const double p0 = pair.contact_pressure();  // 3 Sigma (section 1)

    powdem::SimulationSettings<double> settings;
    settings.mass_scaling = o.mass_scaling;
    Model model{powdem::ElasticPlasticAdhesive<double>{}, powdem::CoulombFriction<double>{o.friction}};
    Sim sim(model, species, packing.cell, packing.positions, packing.radii, packing.species,
            powdem::LocalDamping<double>(o.damping), settings);

    std::printf("powdem compaction demo (model.md section 8.1): isostatic compaction, unloading, tension\n");
    std::printf("  %zu particles, R = %.4g um, Fig. 3 material: E = %.4g GPa, nu = %.3g, Sigma = %.4g MPa, w = %.4g J/m^2, "
                "mu = %.3g\n",
                o.particles, o.radius * 1e6, material.youngs_modulus / 1e9, material.poisson_ratio,
                material.yield_stress / 1e6, material.work_of_adhesion, o.friction);
    std::printf("  random loose packing D = %.3g (seed %llu), cell side %.4g mm; E_pq = %.4g GPa, p0 = 3 Sigma = %.4g GPa\n",
                o.initial_density, static_cast<unsigned long long>(o.seed), std::cbrt(packing.cell.volume()) * 1e3,
                pair.effective_modulus / 1e9, p0 / 1e9);
    std::printf("  |strain rate| %.4g 1/s: gas phase below D = %.3g at %.4g 1/s; unloading slowed below P = 0.1 P(D0) "
                "in proportion to P down to %.4g 1/s, the rate of the tension\n",
                o.strain_rate, o.gas_density, o.strain_rate * o.gas_rate_factor, o.strain_rate * o.final_rate_factor);
    std::printf("  mass scaling %.4g, Cundall local damping %.3g, adaptive time step (0.2 x critical)\n", o.mass_scaling,
                o.damping);
    std::fflush(stdout);

    std::vector<Row> rows;
    rows.push_back(observe(sim, "start"));
    Progress progress(o.quiet);
    std::vector<StageReport> stages;
    constexpr std::uint64_t max_steps = 50'000'000;

    // Runs one stage; rows every `every` steps. extra(row) sees every row of the stage.
    auto stage = [&](const char* name, auto&& controller, auto&& stop, std::uint64_t every, auto&& extra) {
        StageReport rep{name, controller(sim)(0, 0), 0, 0, sim.relative_density(), 0, 0, 0, 0};
        const auto t0 = Clock::now();
        auto observer = [&](const Sim& s) {
            if (rows.back().step != s.step_count()) {
                rows.push_back(observe(s, name));
                extra(rows.back());
            }
            progress(s, name, false);
        };
        const powdem::RunResult result = powdem::run(sim, controller, stop, max_steps, observer, every);
        if (result.outcome == powdem::RunOutcome::step_limit) {
            throw std::runtime_error(std::string("stage '") + name + "' did not finish within " + std::to_string(max_steps) +
                                     " steps");
        }
        progress(sim, name, true);
        rep.steps = result.steps;
        rep.rate_end = sim.velocity_gradient()(0, 0);
        rep.d_end = sim.relative_density();
        rep.p_end = sim.mean_pressure();
        rep.z_end = sim.coordination();
        rep.wall = std::chrono::duration<double>(Clock::now() - t0).count();
        stages.push_back(rep);
    };
    auto nothing = [](const Row&) {};

    // ---- 1. compaction: the gas phase fast, then the slow rate up to D0 -------------------------
    const double gas_rate = o.strain_rate * o.gas_rate_factor;
    std::optional<Row> at_switch, at_jamming;
    if (o.gas_rate_factor != 1 && o.gas_density > o.initial_density) {
        stage("gas", powdem::isostatic(-gas_rate), powdem::ReachRelativeDensity<double>(o.gas_density), 500, nothing);
        at_switch = rows.back();
    }
    // The first row at or past random close packing (D = 0.637, Eq. 16's D_i).
    auto watch_jamming = [&](const Row& r) {
        if (!at_jamming && r.relative_density >= powdem::initial_relative_density<double>) at_jamming = r;
    };
    stage("compaction", powdem::isostatic(-o.strain_rate), powdem::ReachRelativeDensity<double>(o.relative_density), 200, watch_jamming);
    Stats at_d0;
    const Row row_d0 = observe(sim, "compaction", &at_d0);
    const double volume_d0 = sim.cell().volume();
    const double d0 = sim.relative_density();
    const double pressure_d0 = sim.mean_pressure();
    constexpr double taper_start = 0.1;  // of P(D0)

    // ---- 2. unloading to zero mean pressure ---------------------------------------------------
    // Tapered rate: full --strain-rate while P > 10 % of P(D0), then in proportion to P, down to
    // --final-rate-factor x --strain-rate. Near P = 0 the adhesive contacts snap one after another
    // and each snap releases its stored energy: the cascade is only quasi-static if the packing has
    // time to settle between snaps, and at the full rate it has not (the loss of contacts and pf then
    // depend on the rate). Proportional to P, the inertial number rate d sqrt(rho/P) falls as sqrt(P).
    const double slow_rate = o.strain_rate * o.final_rate_factor;
    const auto tapered = [&](const Sim& s) -> powdem::Matrix3<double> {
        const double fraction = std::clamp(s.mean_pressure() / (taper_start * pressure_d0), o.final_rate_factor, 1.0);
        return o.strain_rate * fraction * powdem::Matrix3<double>::Identity();
    };
    // Worst indicators at full rate (P >= 0.1 P(D0)) and along the taper down to P = 0.01 P(D0):
    // at P -> 0 every ratio to the load (unbalanced force over mean contact force, I ~ 1/sqrt(P))
    // diverges whatever the rate, so the last per cent is shown apart, by its value at P = 0.
    Indicators worst{}, worst_taper{};
    std::size_t worst_rows = 0, taper_rows = 0;
    auto watch_unloading = [&](const Row& r) {
        if (r.mean_pressure < 0.01 * pressure_d0) return;
        const bool full = r.mean_pressure >= taper_start * pressure_d0;
        Indicators& w = full ? worst : worst_taper;
        ++(full ? worst_rows : taper_rows);
        w.unbalanced_force_ratio = std::max(w.unbalanced_force_ratio, r.indicators.unbalanced_force_ratio);
        w.kinetic_elastic_ratio = std::max(w.kinetic_elastic_ratio, r.indicators.kinetic_elastic_ratio);
        w.inertial_number = std::max(w.inertial_number, r.indicators.inertial_number);
    };
    stage("unloading", tapered, powdem::ReachZeroStress<double>{}, 20, watch_unloading);
    Stats unloaded;
    const Row row_unloaded = observe(sim, "unloading", &unloaded);
    const double volume_unloaded = sim.cell().volume();

    // ---- 3. isostatic tension through the failure pressure, at the final slow rate ---------------
    // pf is the most negative mean pressure (PassPressureMinimum). The stage stops once a smoothed
    // pressure (exponential average over ~100 steps) has passed its own minimum and come back to half
    // of it: near P = 0 the raw pressure fluctuates by a few hundred Pa, and such a fluctuation must
    // not pass for the failure. Without adhesion there may be no minimum at all, so the stage also
    // stops when 90 % of the contacts are lost or after a 0.3 % volume strain.
    struct Smoothed {  // what PassPressureMinimum reads of a simulation
        double pressure = 0;
        std::uint64_t step = 0;
        double mean_pressure() const { return pressure; }
        std::uint64_t step_count() const { return step; }
    };
    powdem::PassPressureMinimum<double> minimum, smoothed_minimum;
    Smoothed smoothed{sim.mean_pressure(), sim.step_count()};
    double d_at_pf = std::numeric_limits<double>::quiet_NaN();
    double z_at_pf = std::numeric_limits<double>::quiet_NaN();
    const double z_unloaded = sim.coordination();
    const char* tension_end = nullptr;
    auto through_failure = [&](const Sim& s) {
        minimum(s);
        if (minimum.minimum_step == s.step_count()) {
            d_at_pf = s.relative_density();
            z_at_pf = s.coordination();
        }
        smoothed.pressure += (s.mean_pressure() - smoothed.pressure) / 100.0;
        smoothed.step = s.step_count();
        if (smoothed_minimum(smoothed)) tension_end = "the pressure passed its minimum";
        else if (s.coordination() <= 0.1 * z_unloaded) tension_end = "90 % of the contacts were lost";
        else if (std::log(s.cell().volume() / volume_unloaded) > 0.003) tension_end = "0.3 % volume strain reached";
        return tension_end != nullptr;
    };
    stage("tension", powdem::isostatic(slow_rate), through_failure, 20, nothing);
    const double pf = std::max(0.0, minimum.failure_pressure());  // 0 (not -0) without a minimum
    const Row row_end = observe(sim, "tension");
    const double wall = std::chrono::duration<double>(Clock::now() - t_start).count();

    // ---- analysis (model.md section 7) ------------------------------------------------------
    const double springback = std::log(volume_unloaded / volume_d0);
    const double d_unloaded = sim.particles().solid_volume() / volume_unloaded;
    const double e0u = powdem::cohesionless_springback(p0, pair.effective_modulus, o.radius, d0);  // Eq. 18
    const double e0u_small = powdem::cohesionless_springback_small_strain(p0, pair.effective_modulus, d0);  // Eq. 19
    const double c_bar = at_d0.mean_adhesion_parameter;
    const double c_bar_eq = powdem::mean_adhesion_parameter(pair.work_of_adhesion, pair.effective_modulus, p0, o.radius, d0);
    const std::optional<double> eu_adhesive = powdem::adhesive_springback(e0u, c_bar);  // Eq. 21
    const std::optional<double> x0 = powdem::zero_load_radius_ratio(c_bar);            // Eq. 20
    std::uint64_t total_steps = 0;
    for (const auto& s : stages) total_steps += s.steps;
    const double us_per_particle_step = wall * 1e6 / (double(total_steps) * double(o.particles));

    // ---- report ------------------------------------------------------------------------------
    std::printf("\n%-11s %17s %9s %8s -> %-8s %12s %7s %9s\n", "stage", "rate 1/s", "steps", "D start", "D end",
                "P end MPa", "Z end", "wall s");
    for (const auto& s : stages) {
        char rate[40];
        if (s.rate_end != s.rate) std::snprintf(rate, sizeof rate, "%.4g -> %.4g", s.rate, s.rate_end);
        else std::snprintf(rate, sizeof rate, "%.4g", s.rate);
        std::printf("%-11s %17s %9llu %8.4f -> %-8.4f %12.5g %7.3f %9.2f\n", s.name.c_str(), rate,
                    static_cast<unsigned long long>(s.steps), s.d_start, s.d_end, s.p_end / 1e6, s.z_end, s.wall);
    }
    std::printf("\nInertial number I = rate d sqrt(rho/|P|) (quasi-static below 1e-3):\n");
    if (at_switch) {
        std::printf("  at the switch to the slow rate, D = %.4f: P = %.4g MPa (collisions driven by the fast rate), "
                    "Z = %.3f: I = %.3g at %.4g 1/s, %.3g at %.4g 1/s\n",
                    at_switch->relative_density, at_switch->mean_pressure / 1e6, at_switch->coordination,
                    at_switch->indicators.inertial_number, gas_rate, inertial_number_at(*at_switch, gas_rate, o.strain_rate),
                    o.strain_rate);
    }
    if (at_jamming) {
        std::printf("  at random close packing, D = %.4f: P = %.4g MPa, Z = %.3f, I = %.3g\n", at_jamming->relative_density,
                    at_jamming->mean_pressure / 1e6, at_jamming->coordination, at_jamming->indicators.inertial_number);
    }
    std::printf("  at D0 = %.4f: P0 = %.4g MPa, Z = %.3f, I = %.3g, unbalanced force ratio %.3g, kinetic/elastic %.3g\n", d0,
                pressure_d0 / 1e6, row_d0.coordination, row_d0.indicators.inertial_number,
                row_d0.indicators.unbalanced_force_ratio, row_d0.indicators.kinetic_elastic_ratio);

    std::printf("\nAt D0: %zu soft-soft contacts, c-bar = %.4g (Eq. 6 over the contacts; Eq. 6 with the mean a0 of "
                "Eq. 16: %.4g), %zu with c > 0.1, %.1f %% elastic (never past h_y)\n",
                at_d0.soft_contacts, c_bar, c_bar_eq, at_d0.outside_model, 100 * at_d0.elastic_contact_fraction);
    std::printf("Springback e_u = ln(V_unloaded / V_D0) = %.5g   (D %.4f -> %.4f)\n", springback, d0, d_unloaded);
    std::printf("  Eq. 18, cohesionless:        e0u = %.5g   e_u / e0u = %.4g   (Eq. 19 small strain: %.5g)\n", e0u,
                springback / e0u, e0u_small);
    if (eu_adhesive) {
        std::printf("  Eq. 21, adhesive (c-bar):    e_u = %.5g   simulation / Eq. 21 = %.4g   (Eq. 21 / Eq. 18 = %.4g)\n",
                    *eu_adhesive, springback / *eu_adhesive, *eu_adhesive / e0u);
    } else {
        std::printf("  Eq. 21: no root of Eq. 20 for c-bar = %.4g > 0.540 (model.md section 3 (ii))\n", c_bar);
    }
    std::printf("Coordination Z: %.3f at D0 -> %.3f unloaded (Delta Z = %.3f); %zu detached pairs after unloading\n",
                at_d0.coordination, unloaded.coordination, unloaded.coordination - at_d0.coordination,
                unloaded.detached_pairs);
    if (unloaded.soft_contacts == 0) {
        std::printf("a/a0 at the end of unloading: no contact left   (Eq. 20 with c-bar: %.4f)\n", x0 ? *x0 : 0.0);
    } else if (x0) {
        std::printf("a/a0 at the end of unloading: %.4f over %zu soft-soft contacts   (Eq. 20 with c-bar: %.4f)\n",
                    unloaded.mean_radius_ratio, unloaded.soft_contacts, *x0);
    } else {
        std::printf("a/a0 at the end of unloading: %.4f   (Eq. 20: no root for c-bar = %.4g)\n", unloaded.mean_radius_ratio,
                    c_bar);
    }
    if (!(pf > 0)) {
        std::printf("Tensile failure pressure pf = 0: the mean pressure never went negative (no tensile strength); ");
        std::printf("the tension stopped at D = %.4f, Z = %.3f: %s\n", row_end.relative_density, row_end.coordination,
                    tension_end);
    } else {
        std::printf("Tensile failure pressure pf = %.5g MPa at D = %.4f (Z = %.3f), pf/p0 = %.4g, pf/P0 = %.4g; "
                    "the tension stopped at D = %.4f, Z = %.3f: %s\n",
                    pf / 1e6, d_at_pf, z_at_pf, pf / p0, pf / pressure_d0, row_end.relative_density, row_end.coordination,
                    tension_end);
    }
    std::printf("Worst quasi-static indicators during unloading (unbalanced force ratio, kinetic/elastic energy, inertial "
                "number):\n");
    std::printf("  full rate, P >= 0.1 P0 (%zu observations):      %.3g, %.3g, %.3g\n", worst_rows,
                worst.unbalanced_force_ratio, worst.kinetic_elastic_ratio, worst.inertial_number);
    std::printf("  tapered rate, 0.01 P0 <= P < 0.1 P0 (%zu obs.): %.3g, %.3g, %.3g\n", taper_rows,
                worst_taper.unbalanced_force_ratio, worst_taper.kinetic_elastic_ratio, worst_taper.inertial_number);
    std::printf("  at P = 0, end of unloading:                      %.3g, %.3g, (undefined)\n",
                row_unloaded.indicators.unbalanced_force_ratio, row_unloaded.indicators.kinetic_elastic_ratio);
    std::printf("Wall time %.1f s: %llu steps, %.3g us per particle-step, final time step %.3g s (critical %.3g s)\n", wall,
                static_cast<unsigned long long>(total_steps), us_per_particle_step, sim.time_step(),
                sim.critical_time_step());

    // ---- files -------------------------------------------------------------------------------
    const fs::path dir(o.out_dir);
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw std::runtime_error("cannot create --out-dir '" + o.out_dir + "': " + ec.message());
    const fs::path history_csv = dir / "history.csv";
    const fs::path summary_json = dir / "summary.json";
    const fs::path png = dir / "pressure_density.png";
    write_history(history_csv, rows);

    nlohmann::ordered_json j;
    j["options"] = {{"particles", o.particles},       {"radius", o.radius},
                    {"initial_density", o.initial_density}, {"relative_density", o.relative_density},
                    {"strain_rate", o.strain_rate},   {"gas_rate_factor", o.gas_rate_factor},
                    {"gas_density", o.gas_density},   {"final_rate_factor", o.final_rate_factor},   {"mass_scaling", o.mass_scaling},
                    {"local_damping", o.damping},     {"seed", o.seed},
                    {"work_of_adhesion", o.work_of_adhesion}, {"friction", o.friction}};
    j["material"] = {{"youngs_modulus", material.youngs_modulus}, {"poisson_ratio", material.poisson_ratio},
                     {"yield_stress", material.yield_stress},     {"mass_density", material.mass_density},
                     {"effective_modulus", pair.effective_modulus}, {"contact_pressure", p0}};
    for (const auto& s : stages) {
        j["stages"].push_back({{"name", s.name}, {"strain_rate", s.rate}, {"strain_rate_end", s.rate_end}, {"steps", s.steps}, {"relative_density_start", s.d_start},
                               {"relative_density_end", s.d_end}, {"mean_pressure_end", s.p_end},
                               {"coordination_end", s.z_end}, {"wall_time", s.wall}});
    }
    auto indicators_json = [](const Indicators& q) {
        return nlohmann::ordered_json{{"unbalanced_force_ratio", number(q.unbalanced_force_ratio)},
                                      {"kinetic_elastic_ratio", number(q.kinetic_elastic_ratio)},
                                      {"inertial_number", number(q.inertial_number)}};
    };
    if (at_switch) {
        j["gas_switch"] = {{"relative_density", at_switch->relative_density}, {"mean_pressure", at_switch->mean_pressure},
                           {"coordination", at_switch->coordination},
                           {"inertial_number_at_slow_rate", number(inertial_number_at(*at_switch, gas_rate, o.strain_rate))}};
    }
    if (at_jamming) {
        j["random_close_packing"] = {{"relative_density", at_jamming->relative_density},
                                     {"mean_pressure", at_jamming->mean_pressure},
                                     {"coordination", at_jamming->coordination},
                                     {"inertial_number", number(at_jamming->indicators.inertial_number)}};
    }
    j["compacted"] = {{"relative_density", d0},
                      {"mean_pressure", pressure_d0},
                      {"coordination", at_d0.coordination},
                      {"soft_contacts", at_d0.soft_contacts},
                      {"elastic_contact_fraction", at_d0.elastic_contact_fraction},
                      {"mean_adhesion_parameter", c_bar},
                      {"mean_adhesion_parameter_eq6_eq16", c_bar_eq},
                      {"contacts_outside_model", at_d0.outside_model},
                      {"indicators", indicators_json(row_d0.indicators)}};
    j["unloaded"] = {{"relative_density", d_unloaded},
                     {"mean_pressure", row_unloaded.mean_pressure},
                     {"coordination", unloaded.coordination},
                     {"coordination_change", unloaded.coordination - at_d0.coordination},
                     {"detached_pairs", unloaded.detached_pairs},
                     {"mean_radius_ratio", unloaded.mean_radius_ratio},
                     {"worst_indicators", indicators_json(worst)},
                     {"worst_indicators_tapered", indicators_json(worst_taper)},
                     {"indicators_at_zero_pressure", indicators_json(row_unloaded.indicators)}};
    j["springback"] = {{"simulation", springback},
                       {"eq18_cohesionless", e0u},
                       {"eq19_small_strain", e0u_small},
                       {"eq21_adhesive", eu_adhesive ? nlohmann::json(*eu_adhesive) : nlohmann::json(nullptr)},
                       {"eq20_radius_ratio", x0 ? nlohmann::json(*x0) : nlohmann::json(nullptr)}};
    j["tension"] = {{"failure_pressure", pf},
                    {"failure_pressure_over_p0", pf / p0},
                    {"failure_pressure_over_compaction_pressure", pf / pressure_d0},
                    {"relative_density_at_failure", number(d_at_pf)},
                    {"coordination_at_failure", number(z_at_pf)},
                    {"failure_step", minimum.minimum_step},
                    {"relative_density_end", row_end.relative_density},
                    {"stopped_because", tension_end},
                    {"coordination_end", row_end.coordination}};
    j["performance"] = {{"wall_time", wall}, {"steps", total_steps}, {"us_per_particle_step", us_per_particle_step}};
    {
        std::ofstream out(summary_json);
        out << j.dump(2) << '\n';
        if (!out) throw std::runtime_error("cannot write '" + summary_json.string() + "'");
    }
    std::printf("Wrote %s (%zu rows) and %s\n", history_csv.string().c_str(), rows.size(), summary_json.string().c_str());
    if (!o.no_plot && make_plot(o, history_csv, summary_json, png)) std::printf("Wrote %s\n", png.string().c_str());
    return exit_ok;
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    CLI::App app{"Isostatic compaction of a random packing of the paper's Fig. 3 material to D0, unloading to zero mean\n"
                 "pressure and isostatic tension to failure (powdem, model.md section 8.1). Prints the springback beside\n"
                 "Eq. 18 and 21, a/a0 beside Eq. 20, the loss of contacts and the tensile failure pressure.",
                 "compaction_demo"};
    app.get_formatter()->column_width(30);
    app.add_option("--particles", o.particles, "number of particles (monosize, R = 150 um)")
        ->check(CLI::Range(std::size_t{20}, std::size_t{1000000}))
        ->capture_default_str();
    app.add_option("--relative-density", o.relative_density, "D0 reached by compaction (the paper: 0.70-0.95)")
        ->check(CLI::Range(0.65, 0.95))
        ->capture_default_str();
    app.add_option("--strain-rate", o.strain_rate,
                   "magnitude |L_ii| of the isostatic strain rate, 1/s, of compaction (above --gas-density), unloading "
                   "and tension; the inertial number scales with rate x sqrt(mass scaling)")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    app.add_option("--gas-rate-factor", o.gas_rate_factor,
                   "the contact-free gas phase below --gas-density is compacted this many times faster (1: off)")
        ->check(CLI::Range(1.0, 1000.0))
        ->capture_default_str();
    app.add_option("--gas-density", o.gas_density, "relative density where the slow rate starts")
        ->check(CLI::Range(0.36, 0.62))
        ->capture_default_str();
    app.add_option("--final-rate-factor", o.final_rate_factor,
                   "below P = 0.1 P(D0) the unloading slows in proportion to P down to this fraction of --strain-rate, "
                   "the rate of the tension (1: no slow-down)")
        ->check(CLI::Range(1e-4, 1.0))
        ->capture_default_str();
    app.add_option("--mass-scaling", o.mass_scaling,
                   "uniform factor (>= 1) multiplying every particle's mass, i.e. its inertia: the time step grows as "
                   "its square root and the run is as dynamic as an unscaled one at strain-rate x sqrt(factor)")
        ->check(CLI::Range(1.0, 1e12))
        ->capture_default_str();
    app.add_option("--damping", o.damping, "Cundall local damping coefficient, [0, 1)")->check(CLI::Range(0.0, 0.99))->capture_default_str();
    app.add_option("--seed", o.seed, "seed of the random packing")->capture_default_str();
    app.add_option("--work-of-adhesion", o.work_of_adhesion, "work of adhesion w, J/m^2 (Fig. 3: 0.5)")
        ->check(CLI::Range(0.0, 1000.0))
        ->capture_default_str();
    app.add_option("--friction", o.friction, "Coulomb friction coefficient mu (Eq. 14)")->check(CLI::Range(0.0, 10.0))->capture_default_str();
    app.add_option("--out-dir", o.out_dir, "folder for history.csv, summary.json, pressure_density.png (created)")
        ->capture_default_str();
    app.add_flag("--quiet", o.quiet, "no progress on stderr");
    app.add_flag("--no-plot", o.no_plot, "do not run the plot script");
    app.add_option("--python", o.python, "python interpreter with matplotlib for the plot")->capture_default_str();
    app.add_option("--plot-script", o.plot_script, "plot_compaction.py to use (default: beside the executable, else the source tree)");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? exit_ok : exit_usage;
    }
    try {
        return run(o);
    } catch (const powdem::SimulationFailure& e) {
        std::cerr << "compaction_demo: " << e.what()
                  << "\n(a smaller --strain-rate or a larger --mass-scaling keeps the packing nearer equilibrium)\n";
        return exit_failure;
    } catch (const powdem::invalid_parameter& e) {
        std::cerr << "compaction_demo: error: " << e.what() << '\n';
        return exit_usage;
    } catch (const std::exception& e) {
        std::cerr << "compaction_demo: error: " << e.what() << '\n';
        return exit_failure;
    }
}
