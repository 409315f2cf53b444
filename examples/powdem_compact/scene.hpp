#pragma once
// The scene of one powdem-compact run: every input of the experiment, with the defaults
// (the paper's Fig. 3 material, mu = 0.1, isostatic, D0 = 0.80, 400 particles).
//
// One source of truth: scene_parameters() lists every field with its name, range and help, and
// the command line, the scene file (--scene: TOML `name = value`, read by toml++) and the
// resolved scene.toml a run writes all go through it (include/powdem/tools/). Combinations that
// cannot work are refused by validate_scene(); the packing-dependent ones (a hard fraction that
// leaves no particle of a species) by the experiment before anything is written.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "powdem/contact/material.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/contact/plastic_similarity.hpp"
#include "powdem/core/error.hpp"
#include "powdem/packing/radius_distribution.hpp"
#include "powdem/tools/parameter_table.hpp"
#include "powdem/tools/strict_number.hpp"

namespace powdem_compact {

struct Scene {
    // ---- experiment --------------------------------------------------------------------------
    std::string experiment = "isostatic";       // isostatic | closed-die
    std::string unloading = "proportional";     // closed die: proportional (Eq. 22) | non-proportional (Eq. 23)
    std::string adhesion_model = "paper";       // paper | displacement-consistent (docs/theory.md section 3 (i))
    // Off: the compaction runs without adhesion (the premise that lets one compaction serve every
    // w; see experiment.hpp). On: contacts unloading locally during compaction feel w too.
    bool adhesion_during_compaction = false;
    std::size_t particles = 400;
    double initial_density = 0.35;              // random loose packing
    double relative_density = 0.80;             // D0
    std::uint64_t seed = 1;
    // ---- soft (plastic) particles: the Fig. 3 material ------------------------------------------
    double youngs_modulus = 120e9;
    double poisson_ratio = 0.34;
    double yield_stress = 400e6;                // +inf (inf): elastic soft particles, Hertz alone
    double mass_density = 7800;
    double radius = 150e-6;
    std::string radius_distribution = "monosize";  // radii as multiples of radius (radius_distribution_of)
    double work_of_adhesion = 0.5;
    // ---- hard (elastic) particles (composites) -------------------------------------------------
    double hard_fraction = 0;                   // f2, of the solid volume
    double hard_youngs_modulus = 0;             // 0: 10 x youngs_modulus
    double friction = 0.1;
    // Per-pair friction (SpeciesTable::set_friction) of the composites' unlike and hard pairs; -1: --friction.
    double friction_soft_hard = -1;
    double friction_hard_hard = -1;
    // mu of every pair during the compaction (-1: the pairs' own): 0 compacts frictionless and the
    // pairs' friction acts from D0 on, as the work of adhesion does (docs/validation.md, the onset study).
    double compaction_friction = -1;
    // ---- loading and numerics ----------------------------------------------------------------
    double strain_rate = 300;                   // |L| of the slow compaction, unloading (1/s)
    // The compaction's rate: inertial (default) keeps the inertial number at or below inertial_number,
    // between approach_rate (a gas and near jamming) and strain_rate (far above jamming): the onset
    // of jamming and yield converged in the rate (docs/validation.md, the onset study); constant runs
    // at strain_rate throughout (the protocol before issue 15, faster, used by the tool's tests).
    std::string compaction_control = "inertial";  // inertial | constant
    double inertial_number = 1e-3;
    // 0: auto, the smaller of strain_rate / 10 and the impact bound (approach_rate_bound); 30 1/s for
    // the Fig. 3 material, 3.1 1/s with E = 1200 GPa, whose yield impact speed is 100 x smaller.
    double approach_rate = 0;                   // 1/s
    // A gas phase at gas_rate_factor x strain_rate up to gas_density (1: none). At 10 x 300 1/s the
    // impacts heat the gas until contacts yield at D = 0.42 (issue 15), so the default has none.
    double gas_rate_factor = 1;
    double gas_density = 0.55;                  // ... up to this relative density
    double final_rate_factor = 0.01;            // the unloading tapers to this x strain_rate near P = 0
    double eq23_axial_fraction = 0.05;          // Eq. 23: x3's rate in the second phase over e0 ("very slowly")
    // Eq. 23 once x1, x2 unload: capped (default) moves x3 at e0 whenever |s33| is back above 0.7 min(|s11|, |s22|),
    // so the pressing direction stays the less loaded one, as the path intends; slow holds x3 at
    // eq23_axial_fraction e0 throughout, and s33 climbs back to twice s11 (docs/validation.md, closed die).
    std::string eq23_second_phase = "capped";   // capped | slow
    double mass_scaling = 1;
    double damping = 0.3;                       // Cundall local damping
    double time_step_safety = 0.2;              // dt / critical step
    double skin = 0.2;                          // Verlet skin / radius
    // The library's default stop is h / r = 0.5. The paper's compacts go to D0 = 0.95, where the
    // mean overlap of Eq. 16 is 0.25 R and the axial contacts of a closed die reach twice the mean
    // (D0 = 0.85 closed die stopped at 0.5): the tool allows 0.8 (the model is doubtful there
    // anyway, docs/theory.md section 8, and the summary says so through D0).
    double max_overlap_ratio = 0.8;
    std::uint64_t max_steps = 50'000'000;       // per stage
    // Scalar type of the simulation (laws, particles, cell): float is instantiated for the full law
    // only (ElasticPlasticAdhesive<paper> + CoulombFriction), the scene's default law.
    std::string precision = "double";           // double | float
    // ---- run control and output (not part of the physics) ---------------------------------------
    int threads = 1;
    std::string out = "powdem-compact-out";
    std::uint64_t checkpoint_every = 0;         // steps; 0: no periodic checkpoint
    bool resume = false;
    std::uint64_t stop_after = 0;               // stop at the first checkpoint at or after this step
    std::string save_compacted;                 // write the state at D0 here (sweeps reuse it)
    std::string from_compacted;                 // start from such a state: unloading with this scene's w
    std::uint64_t vtk_every = 0;
    std::uint64_t dump_every = 0;               // LAMMPS-style dump (OVITO) every N steps; 0: off
    std::string write_lammps_data;              // write the starting packing here as a LAMMPS data file
    std::uint64_t observe_every = 0;            // steps between history rows; 0: per stage defaults
    bool force = false;                         // replace the run in --out
    bool dry_run = false;                       // check and print the resolved scene only
    bool quiet = false;
    bool no_plot = false;
    std::string python = "/usr/bin/python3";
    std::string plot_script;

    /// Some contact has friction at some point: the model needs its tangential law.
    [[nodiscard]] bool any_friction() const {
        return friction > 0 || friction_soft_hard > 0 || friction_hard_hard > 0 || compaction_friction > 0;
    }
    [[nodiscard]] double hard_modulus() const { return hard_youngs_modulus > 0 ? hard_youngs_modulus : 10 * youngs_modulus; }
    [[nodiscard]] bool closed_die() const { return experiment == "closed-die"; }
    [[nodiscard]] bool soft_is_elastic() const { return yield_stress == std::numeric_limits<double>::infinity(); }

    [[nodiscard]] powdem::Material<double> soft_material() const {
        return {youngs_modulus, poisson_ratio, yield_stress, mass_density, work_of_adhesion};
    }
    // Hard particles: elastic (no yield), same nu and density, no adhesion of their own (the
    // species table gives soft-hard pairs the soft w and hard-hard pairs none, docs/theory.md section 8.3).
    [[nodiscard]] powdem::Material<double> hard_material() const {
        return {hard_modulus(), poisson_ratio, std::numeric_limits<double>::infinity(), mass_density, 0.0};
    }
};

// Every input, its name on the command line and in a scene file, its range and its help.
// The table holds references into s: it must not outlive it.
inline powdem::ParameterTable scene_parameters(Scene& s) {
    using powdem::RealRange;
    constexpr double inf = std::numeric_limits<double>::infinity();
    constexpr std::uint64_t steps_cap = 1'000'000'000'000'000;  // 1e15 steps: centuries of compute, no wrap
    powdem::ParameterTable t;
    t.choice("experiment", s.experiment, {"isostatic", "closed-die"}, "isostatic | closed-die (compaction along x3, x1 and x2 held)")
        .choice("unloading", s.unloading, {"proportional", "non-proportional"},
                "closed die: proportional (Eq. 22) | non-proportional (Eq. 23); isostatic unloading is always isostatic")
        .choice("adhesion-model", s.adhesion_model, {"paper", "displacement-consistent"},
                "paper (Eq. 9-13 as published) | displacement-consistent (docs/theory.md section 3 (i))")
        .flag("adhesion-during-compaction", s.adhesion_during_compaction,
              "contacts that unload locally during compaction feel w too (default: adhesion acts from D0 on, so one compacted state serves every w)")
        .integer("particles", s.particles, std::size_t{20}, std::size_t{2'000'000}, "number of particles")
        .real("initial-density", s.initial_density, RealRange::closed(0.05, 0.38), "relative density of the random loose packing")
        .real("relative-density", s.relative_density, RealRange::closed(0.64, 0.97), "D0 reached by compaction (the paper: 0.70-0.95)")
        .integer("seed", s.seed, std::uint64_t{0}, std::uint64_t(std::numeric_limits<std::int64_t>::max()), "seed of the random packing")
        .real("youngs-modulus", s.youngs_modulus, RealRange::closed(1e3, 1e15), "E of the soft particles, Pa")
        .real("poisson-ratio", s.poisson_ratio, RealRange::closed(0, 0.4999), "nu of all particles")
        .real("yield-stress", s.yield_stress, RealRange::closed(1, inf), "Sigma of the soft particles, Pa (inf: elastic, Hertz alone)")
        .real("mass-density", s.mass_density, RealRange::closed(1e-3, 1e6), "rho of all particles, kg/m^3")
        .real("radius", s.radius, RealRange::closed(1e-9, 1), "particle radius R, m (polydisperse: the reference, median radius)")
        .text("radius-distribution", s.radius_distribution,
              "radii in multiples of --radius: monosize | uniform:LO,HI | lognormal:SIGMA (median R, ln r of standard deviation "
              "SIGMA in (0, 1], truncated at 3 SIGMA) | list:F1,F2,... (repeated in order)")
        .real("work-of-adhesion", s.work_of_adhesion, RealRange::closed(0, 1e4), "w of soft-soft and soft-hard contacts, J/m^2 (0: no adhesion)")
        .real("hard-fraction", s.hard_fraction, {0, 1, powdem::Bound::closed, powdem::Bound::open},
              "f2: solid volume fraction of hard elastic particles")
        .real("hard-youngs-modulus", s.hard_youngs_modulus, RealRange::closed(0, 1e15), "E of the hard particles, Pa (0: 10 x --youngs-modulus)")
        .real("friction", s.friction, RealRange::closed(0, 10), "Coulomb coefficient mu of every contact (0: no tangential force)")
        .real("friction-soft-hard", s.friction_soft_hard, RealRange::closed(-1, 10), "mu of soft-hard contacts (-1: --friction)")
        .real("friction-hard-hard", s.friction_hard_hard, RealRange::closed(-1, 10), "mu of hard-hard contacts (-1: --friction)")
        .real("compaction-friction", s.compaction_friction, RealRange::closed(-1, 10),
              "mu of every contact during the compaction, the pairs' own from D0 on (-1: the pairs' own throughout)")
        .real("strain-rate", s.strain_rate, RealRange::closed(1e-6, 1e9),
              "|L_ii| of compaction above --gas-density, unloading and tension, 1/s; the inertial number scales with rate x sqrt(mass scaling)")
        .choice("compaction-control", s.compaction_control, {"inertial", "constant"},
                "inertial: the compaction runs at the rate that keeps the inertial number at --inertial-number, between --approach-rate "
                "(a gas, jamming) and --strain-rate | constant: at --strain-rate throughout")
        .real("inertial-number", s.inertial_number, {0, 1, powdem::Bound::open, powdem::Bound::closed},
              "--compaction-control inertial: the target inertial number of the compaction")
        .real("approach-rate", s.approach_rate, RealRange::closed(0, 1e9),
              "--compaction-control inertial: the slowest compaction rate (a gas and near jamming, where the target cannot be met), 1/s; "
              "0: the smaller of --strain-rate / 10 and the impact bound (impacts at rate x 2R below 0.025 x the yield impact speed)")
        .real("gas-rate-factor", s.gas_rate_factor, RealRange::closed(1, 1000),
              "a gas phase below --gas-density at this x --strain-rate (1: none)")
        .real("gas-density", s.gas_density, RealRange::closed(0.36, 0.62), "relative density where the slow compaction starts")
        .real("final-rate-factor", s.final_rate_factor, RealRange::closed(1e-4, 1),
              "below P = 0.1 P0 the unloading slows in proportion to P down to this x --strain-rate, the rate of the tension (1: no slow-down)")
        .real("eq23-axial-fraction", s.eq23_axial_fraction, RealRange::closed(0, 1),
              "closed die, non-proportional: x3's rate over --strain-rate once x1 and x2 unload (Eq. 23's 'very slowly')")
        .choice("eq23-second-phase", s.eq23_second_phase, {"capped", "slow"},
                "closed die, non-proportional, once x1 and x2 unload: capped (x3 at the full rate whenever |s33| is back above "
                "0.7 min(|s11|, |s22|), else at --eq23-axial-fraction) | slow (x3 always at --eq23-axial-fraction)")
        .real("mass-scaling", s.mass_scaling, RealRange::closed(1, 1e12), "factor on every mass: dt grows as its square root")
        .real("damping", s.damping, RealRange::closed(0, 0.99), "Cundall local damping coefficient")
        .real("time-step-safety", s.time_step_safety, RealRange::closed(0.001, 1), "time step over the critical step (Gershgorin bound)")
        // Open at 0: with no skin a contact that forms between two rebuilds is never listed.
        .real("skin", s.skin, {0, 2, powdem::Bound::open, powdem::Bound::closed}, "Verlet skin over the radius")
        .real("max-overlap-ratio", s.max_overlap_ratio, RealRange::closed(0.01, 1), "h / min(r) at which the run stops as a runaway overlap")
        .integer("max-steps", s.max_steps, std::uint64_t{1}, steps_cap, "steps allowed per stage before the run stops with an error")
        .choice("precision", s.precision, {"double", "float"},
                "scalar type of the simulation (float: only the full law, ElasticPlasticAdhesive<paper> + CoulombFriction); the summary is double either way")
        .integer("threads", s.threads, 1, 1024, "threads of the force loop (OpenMP builds)")
        .text("out", s.out, "output folder (created; refused if it holds another run, see --resume and --force)")
        .integer("checkpoint-every", s.checkpoint_every, std::uint64_t{0}, steps_cap, "steps between checkpoints (<out>/checkpoint.ckpt; 0: none)")
        .integer("stop-after", s.stop_after, std::uint64_t{0}, steps_cap,
                 "stop with a checkpoint at the first checkpoint step at or after this one (needs --checkpoint-every); continue with --resume")
        .text("save-compacted", s.save_compacted, "write the compacted state at D0 to this file (sweeps)")
        .text("from-compacted", s.from_compacted, "skip the compaction: start unloading from a --save-compacted file of the same scene (any w)")
        .integer("vtk-every", s.vtk_every, std::uint64_t{0}, steps_cap, "write <out>/vtk/particles_*.vtk and contacts_*.vtk every N steps (0: off)")
        .integer("dump-every", s.dump_every, std::uint64_t{0}, steps_cap,
                 "write <out>/dump/dump_*.lammpstrj (LAMMPS text dump with image counters, for OVITO) every N steps (0: off)")
        .text("write-lammps-data", s.write_lammps_data,
              "write the starting packing to this file as a LAMMPS data file (read_data, atom_style sphere, units si) before the run; not with --resume or --from-compacted")
        .integer("observe-every", s.observe_every, std::uint64_t{0}, steps_cap, "steps between history rows (0: 500 gas, 200 compaction, 20 after)")
        .flag("quiet", s.quiet, "no progress lines on stderr")
        .flag("no-plot", s.no_plot, "do not run the plot script")
        .text("python", s.python, "python3 with matplotlib for the plots")
        .text("plot-script", s.plot_script, "plot_compact.py (default: beside the executable, else the source tree)")
        .flag("resume", s.resume, "continue the run in --out from its checkpoint (same scene required)").not_in_scene()
        .flag("force", s.force, "replace the run that --out holds (its files are removed first)").not_in_scene()
        .flag("dry-run", s.dry_run, "check every input and print the resolved scene; write nothing").not_in_scene();
    return t;
}

// The head-on impact speed that yields a soft-soft contact (PlasticSimilarity::yield_impact_speed),
// m/s, with the masses as computed (mass scaling included); +inf for elastic soft particles.
inline double yield_impact_speed(const Scene& s) {
    const auto pair = powdem::make_pair_properties(s.soft_material(), s.radius, s.radius);
    const double mass = s.mass_scaling * s.mass_density * 4.0 / 3.0 * std::numbers::pi * std::pow(s.radius, 3);
    return powdem::PlasticSimilarity<double>{}.yield_impact_speed(pair, mass / 2);
}

// The fastest approach rate: impacts at rate x 2R stay below 0.025 x the yield impact speed. The
// compaction heats the gas above the affine speed: impacts at 0.24 of it (the earlier gas phase at
// 3000 1/s for the Fig. 3 material, or 30 1/s with E = 1200 GPa) yield contacts at D = 0.41-0.42,
// while 0.025 (300 1/s, Fig. 3) leaves the onset within 0.007 of its slow limit (docs/validation.md).
inline double approach_rate_bound(const Scene& s) { return 0.025 * yield_impact_speed(s) / (2 * s.radius); }

// The approach rate the run uses: the scene's, or with 0 the smaller of strain_rate / 10 and the bound.
inline double resolved_approach_rate(const Scene& s) {
    return s.approach_rate > 0 ? s.approach_rate : std::min(s.strain_rate / 10, approach_rate_bound(s));
}

// The radius distribution --radius-distribution names, scaled by --radius. Throws
// powdem::invalid_parameter naming the option, the text and the allowed forms.
inline powdem::RadiusDistribution<double> radius_distribution_of(const Scene& s) {
    const std::string& text = s.radius_distribution;
    const auto bad = [&](const std::string& why) {
        return powdem::invalid_parameter("--radius-distribution = '" + text + "': " + why +
                                         "; allowed: monosize, uniform:LO,HI, lognormal:SIGMA, list:F1,F2,... (multiples of --radius)");
    };
    const auto colon = text.find(':');
    const std::string kind = text.substr(0, colon);
    std::vector<double> args;
    if (colon != std::string::npos) {
        const std::vector<std::string> items = powdem::split_list(std::string_view(text).substr(colon + 1));
        if (items.empty()) throw bad("no numbers after ':'");
        for (const std::string& item : items) {
            if (item.empty()) throw bad("an empty number in the list");
            args.push_back(powdem::parse_real(item, "--radius-distribution", powdem::RealRange::closed(1e-3, 1e3)));
        }
    }
    const double r = s.radius;
    if (kind == "monosize" && args.empty()) return powdem::RadiusDistribution<double>::monosize(r);
    if (kind == "uniform" && args.size() == 2) {
        if (!(args[0] <= args[1])) throw bad("LO must not be above HI");
        return powdem::RadiusDistribution<double>::uniform(args[0] * r, args[1] * r);
    }
    if (kind == "lognormal" && args.size() == 1) {
        if (!(args[0] > 0 && args[0] <= 1)) throw bad("SIGMA must be in (0, 1]");
        return powdem::RadiusDistribution<double>::log_normal(r, args[0]);
    }
    if (kind == "list" && !args.empty()) {
        for (double& f : args) f *= r;
        return powdem::RadiusDistribution<double>::list(args);
    }
    throw bad(kind == "monosize" || kind == "uniform" || kind == "lognormal" || kind == "list" ? "wrong count of numbers"
                                                                                             : "unknown distribution '" + kind + "'");
}

// Checks what single-option ranges cannot: combinations. Throws powdem::invalid_parameter.
inline void validate_scene(const Scene& s) {
    auto fail = [](const std::string& what) { throw powdem::invalid_parameter(what); };
    auto above = [&](const char* a, double va, const char* b, double vb) {
        if (va <= vb) fail(std::string("--") + a + " = " + powdem::format_readable(va) + " must be above --" + b + " = " + powdem::format_readable(vb));
    };
    if (s.gas_rate_factor != 1) above("gas-density", s.gas_density, "initial-density", s.initial_density);
    above("relative-density", s.relative_density, "gas-density", s.gas_density);
    if (s.compaction_control == "inertial" && s.approach_rate > approach_rate_bound(s)) {
        auto g3 = [](double v) {  // three digits: a measure, not a value to retype
            char b[32];
            std::snprintf(b, sizeof b, "%.3g", v);
            return std::string(b);
        };
        fail("--approach-rate = " + powdem::format_readable(s.approach_rate) + ": impacts at rate x 2R = " + g3(s.approach_rate * 2 * s.radius) +
             " m/s exceed 0.025 x the yield impact speed " + g3(yield_impact_speed(s)) +
             " m/s of the soft pair, and yield contacts in the gas; allowed: [0, " + g3(approach_rate_bound(s)) + "] (0: auto)");
    }
    if (s.compaction_control == "inertial" && s.approach_rate > s.strain_rate) {
        fail("--approach-rate = " + powdem::format_readable(s.approach_rate) + " must not be above --strain-rate = " +
             powdem::format_readable(s.strain_rate) + " (the cap of the inertial control)");
    }
    for (const auto& [name, mu] : {std::pair{"--friction-soft-hard", s.friction_soft_hard}, std::pair{"--friction-hard-hard", s.friction_hard_hard},
                                   std::pair{"--compaction-friction", s.compaction_friction}}) {
        if (mu < 0 && mu != -1) {
            fail(std::string(name) + " = " + powdem::format_readable(mu) + " is outside the allowed range; allowed: -1 (unset) or [0, 10]");
        }
    }
    if (s.hard_fraction == 0 && (s.friction_soft_hard >= 0 || s.friction_hard_hard >= 0)) {
        fail(std::string("--friction-") + (s.friction_soft_hard >= 0 ? "soft-hard" : "hard-hard") +
             " sets the friction of pairs with hard particles: it needs --hard-fraction > 0");
    }
    (void)radius_distribution_of(s);
    if (s.stop_after > 0 && s.checkpoint_every == 0) fail("--stop-after needs --checkpoint-every > 0");
    if (s.resume && !s.from_compacted.empty()) fail("--resume and --from-compacted exclude each other");
    if (!s.write_lammps_data.empty() && (s.resume || !s.from_compacted.empty())) {
        fail("--write-lammps-data writes the starting packing: not with --resume or --from-compacted");
    }
    if (s.resume && s.force) fail("--resume continues the run in --out and --force replaces it: pass one");
    if (!s.save_compacted.empty() && !s.from_compacted.empty()) {
        fail("--save-compacted with --from-compacted: the run starts after the compaction, there is no compacted state to save");
    }
    if (s.precision == "float") {
        // Compile time: float is instantiated for one law of the eight (powdem_compact.cpp).
        const char* why = s.soft_is_elastic()              ? "yield-stress = inf (Hertz alone)"
                          : s.work_of_adhesion == 0        ? "work-of-adhesion = 0 (no adhesion term)"
                          : !s.any_friction()              ? "friction = 0 (no tangential force)"
                          : s.adhesion_model != "paper"    ? "adhesion-model = displacement-consistent"
                                                           : nullptr;
        if (why) fail(std::string("--precision float is built only for the full law (ElasticPlasticAdhesive<paper> + CoulombFriction); "
                                  "this scene has --") + why + ": use --precision double");
    }
    (void)powdem::validate(s.soft_material());
}

// scene.toml: every parameter resolved, a scene file that reruns this run.
inline std::string scene_toml(Scene s) {
    return "# powdem-compact scene, every option resolved (rerun: powdem-compact --scene scene.toml)\n" + scene_parameters(s).to_toml();
}

// The fields that define the compacted state: a --from-compacted file must match them all.
// (w is absent: adhesion does not act during compaction, see experiment.hpp.)
inline nlohmann::ordered_json compaction_inputs(const Scene& s) {
    return {{"experiment", s.experiment},         {"particles", s.particles},
            {"initial_density", s.initial_density}, {"relative_density", s.relative_density},
            {"seed", s.seed},                     {"youngs_modulus", s.youngs_modulus},
            {"poisson_ratio", s.poisson_ratio},   {"yield_stress", s.yield_stress},
            {"mass_density", s.mass_density},     {"radius", s.radius}, {"radius_distribution", s.radius_distribution},
            {"hard_fraction", s.hard_fraction},   {"hard_youngs_modulus", s.hard_modulus()},
            {"friction", s.friction},             {"friction_soft_hard", s.friction_soft_hard},
            {"friction_hard_hard", s.friction_hard_hard}, {"compaction_friction", s.compaction_friction},
            {"strain_rate", s.strain_rate},
            {"gas_rate_factor", s.gas_rate_factor}, {"gas_density", s.gas_density},
            {"compaction_control", s.compaction_control}, {"inertial_number", s.inertial_number},
            {"approach_rate", s.compaction_control == "inertial" ? resolved_approach_rate(s) : 0.0},
            {"mass_scaling", s.mass_scaling},     {"damping", s.damping},
            {"time_step_safety", s.time_step_safety}, {"skin", s.skin}, {"max_overlap_ratio", s.max_overlap_ratio},
            {"observe_every", s.observe_every},   {"adhesion_model", s.adhesion_model}, {"precision", s.precision},
            {"work_of_adhesion_is_zero", s.work_of_adhesion == 0},
            {"adhesion_during_compaction", s.adhesion_during_compaction},
            // With adhesion during compaction the compacted state depends on w itself.
            {"compaction_work_of_adhesion", s.adhesion_during_compaction ? s.work_of_adhesion : 0.0}};
}

// Every physical input (a resumed run must match all of them).
inline nlohmann::ordered_json physics_inputs(const Scene& s) {
    nlohmann::ordered_json j = compaction_inputs(s);
    j["unloading"] = s.unloading;
    j["work_of_adhesion"] = s.work_of_adhesion;
    j["final_rate_factor"] = s.final_rate_factor;
    j["eq23_axial_fraction"] = s.eq23_axial_fraction;
    j["eq23_second_phase"] = s.eq23_second_phase;
    j["max_steps"] = s.max_steps;
    j["checkpoint_every"] = s.checkpoint_every;  // a checkpoint rebuilds the neighbour list: part of the trajectory
    return j;
}

// Names the first field where two input records differ.
inline std::string first_difference(const nlohmann::ordered_json& expected, const nlohmann::ordered_json& found) {
    // Inputs added after files were written: a file without one was made with its default.
    static const nlohmann::ordered_json added_later = {{"friction_soft_hard", -1.0}, {"friction_hard_hard", -1.0},
                                                       {"compaction_friction", -1.0}, {"radius_distribution", "monosize"}};
    for (const auto& [key, value] : expected.items()) {
        if (!found.contains(key) && added_later.contains(key) && added_later[key] == value) continue;
        if (!found.contains(key)) return key + " (missing in the file)";
        if (found[key] != value) return key + " (file: " + found[key].dump() + ", this run: " + value.dump() + ")";
    }
    return {};
}

}  // namespace powdem_compact
