#pragma once
// The experiments of model.md section 8 on powdem's public API: a random loose packing is
// compacted (isostatic or closed die) to D0, unloaded to zero mean pressure (isostatic, Eq. 22 or
// Eq. 23) and, isostatic only, strained in tension through the failure pressure pf.
//
// Stages: gas (the contact-free phase, compacted gas_rate_factor faster), compaction, unloading
// (full rate above 0.1 P0, then in proportion to P down to final_rate_factor x rate), settle (the
// cell held for 1000 steps while the snap cascade at P = 0 dies out), tension (at that slow rate,
// faster in proportion to |P| for strongly adhesive compacts). The reasons and the measured cost of the fast gas phase and of the taper are in
// examples/compaction/compaction_demo.cpp and docs/validation.md.
//
// Adhesion does not act during compaction (the premise, and the paper's: w enters only on
// unloading, Eq. 9-13). The compaction therefore runs with w = 0 in a simulation of the same law,
// and at D0 its state moves into a simulation with the scene's w. Contacts that unloaded locally
// during compaction (state `unloading` at D0: a few per cent isostatic, up to a third in the closed
// die) have their branch restarted with w (ElasticPlasticAdhesive::restart_unloading_branch), so
// every contact unloads with the scene's w. A compacted state saved at D0 (--save-compacted) is
// thus the same for every w, and a run started from it (--from-compacted) is bit for bit the run
// that compacted itself. --adhesion-during-compaction lets the contacts that unload locally during
// compaction feel w as well (then a compacted state serves only its own w); docs/validation.md
// measures what the premise changes.
//
// Checkpoints (--checkpoint-every) hold the simulation state and this driver's state (rows, marks,
// the stop criteria's trackers) as JSON, whose doubles round-trip exactly. Capturing a state forces
// a neighbour rebuild, so the checkpoint cadence is part of the trajectory: a resumed run equals an
// uninterrupted run with the same --checkpoint-every.

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "powdem/analysis/packing_statistics.hpp"
#include "powdem/analysis/springback.hpp"
#include "powdem/contact/species_table.hpp"
#include "powdem/control/stop_criteria.hpp"
#include "powdem/control/strain_rate_control.hpp"
#include "powdem/integrate/damping.hpp"
#include "powdem/io/checkpoint.hpp"
#include "powdem/packing/random_packing.hpp"
#include "powdem/simulation/simulation.hpp"

#include "observation.hpp"
#include "scene.hpp"
#include "vtk_output.hpp"

namespace powdem_compact {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

enum Stage : int { gas = 0, compaction = 1, unloading = 2, settle = 3, tension = 4, done = 5 };
inline const char* stage_name(int s) {
    static constexpr const char* names[] = {"gas", "compaction", "unloading", "settle", "tension", "done"};
    return names[std::clamp(s, 0, 5)];
}

struct StageReport {
    std::string name;
    double rate = 0, rate_end = 0;  // L_max at the start and the end of the stage, 1/s (< 0 compacts)
    std::uint64_t steps = 0;
    double d_start = 0, d_end = 0, p_end = 0, z_end = 0, wall = 0;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(StageReport, name, rate, rate_end, steps, d_start, d_end, p_end, z_end, wall)

struct Worst {
    std::size_t rows = 0;
    double unbalanced_force_ratio = 0, kinetic_energy_ratio = 0, inertial_number = 0;
    void add(const Row& r) {
        ++rows;
        // Finite by construction (JSON checkpoints hold no inf): a row at P = 0 has no inertial number.
        if (std::isfinite(r.unbalanced_force_ratio)) unbalanced_force_ratio = std::max(unbalanced_force_ratio, r.unbalanced_force_ratio);
        if (std::isfinite(r.kinetic_energy_ratio)) kinetic_energy_ratio = std::max(kinetic_energy_ratio, r.kinetic_energy_ratio);
        if (std::isfinite(r.inertial_number)) inertial_number = std::max(inertial_number, r.inertial_number);
    }
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(Worst, rows, unbalanced_force_ratio, kinetic_energy_ratio, inertial_number)

struct Tracker {  // the state of a powdem::PassPressureMinimum
    double minimum = 0, smoothed = 0;
    std::uint64_t minimum_step = 0;
    bool started = false;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(Tracker, minimum, smoothed, minimum_step, started)

// Everything the driver knows beyond the simulation state; saved in checkpoints.
struct Driver {
    int stage = gas;
    std::uint64_t stage_steps = 0;
    double stage_wall = 0, wall_before = 0;  // wall time of the stage so far, of earlier runs (resume)
    double stage_start_volume = 0;
    StageReport current;
    std::vector<StageReport> stages;
    std::vector<Row> rows;
    std::array<double, 9> initial_cell{};
    // compaction
    double first_plastic_density = -1, half_plastic_density = -1;
    long long jamming_row = -1, switch_row = -1;
    // at D0 (the start of unloading)
    double d0 = 0, volume_d0 = 0, pressure_d0 = 0, z0 = 0, cbar = 0, elastic_fraction_d0 = 0;
    std::size_t soft_contacts_d0 = 0, outside_model_d0 = 0, unloading_contacts_d0 = 0, restarted_branches_d0 = 0;
    std::array<double, 9> cell_d0{};
    std::array<double, 6> stress_d0{};
    bool axial_phase = true;  // Eq. 23
    // at zero mean pressure
    double volume_unloaded = 0, d_unloaded = 0, z_unloaded = 0, radius_ratio_unloaded = 0, pressure_unloaded = 0;
    std::size_t soft_contacts_unloaded = 0, detached_unloaded = 0;
    std::array<double, 9> cell_unloaded{};
    std::array<double, 6> stress_unloaded{};
    // tension
    Tracker raw_minimum, smoothed_minimum;
    double d_at_pf = -1, z_at_pf = -1, pressure_settled = 0, settle_min = 1e300, settle_max = -1e300;
    std::string tension_end;
    Worst worst_compaction, worst_unloading, worst_tapered;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(Driver, stage, stage_steps, stage_wall, wall_before, stage_start_volume, current, stages, rows, initial_cell,
                                   first_plastic_density, half_plastic_density, jamming_row, switch_row, d0, volume_d0,
                                   pressure_d0, z0, cbar, elastic_fraction_d0, soft_contacts_d0, outside_model_d0,
                                   unloading_contacts_d0, restarted_branches_d0, cell_d0, stress_d0, axial_phase, volume_unloaded, d_unloaded,
                                   z_unloaded, radius_ratio_unloaded, pressure_unloaded, soft_contacts_unloaded,
                                   detached_unloaded, cell_unloaded, stress_unloaded, raw_minimum, smoothed_minimum,
                                   d_at_pf, z_at_pf, pressure_settled, settle_min, settle_max, tension_end, worst_compaction, worst_unloading, worst_tapered)

template <class T>
std::array<double, 9> to_array(const powdem::Matrix3<T>& m) {
    std::array<double, 9> a{};
    for (int k = 0; k < 9; ++k) a[std::size_t(k)] = double(m(k / 3, k % 3));
    return a;
}
inline powdem::Matrix3<double> to_matrix(const std::array<double, 9>& a) {
    powdem::Matrix3<double> m;
    for (int k = 0; k < 9; ++k) m(k / 3, k % 3) = a[std::size_t(k)];
    return m;
}

template <class T>
powdem::Material<T> material_as(const powdem::Material<double>& m) {
    return {T(m.youngs_modulus), T(m.poisson_ratio), T(m.yield_stress), T(m.mass_density), T(m.work_of_adhesion)};
}

// Thrown when --stop-after ends a run at a checkpoint (exit code 4: not a failure).
struct StoppedForResume {
    std::uint64_t step;
};

// The simulation runs in Model::scalar_type (--precision: float or double); the scene, the
// packing, the driver's records, the observations and the summary stay double (observations
// cast). The packing is drawn in double and rounded, so a float run starts from the double run's
// packing to within float rounding.
template <class Model>
class Experiment {
public:
    using T = typename Model::scalar_type;
    using Sim = powdem::Simulation<Model, powdem::LocalDamping<T>>;
    using State = typename Sim::State;

    Experiment(const Scene& scene, Model model, std::string law) : s_(scene), model_(std::move(model)), law_(std::move(law)) {
        validate_scene(s_);
        std::vector<powdem::Material<T>> materials{material_as<T>(s_.soft_material())};
        if (s_.hard_fraction > 0) materials.push_back(material_as<T>(s_.hard_material()));
        species_ = std::make_unique<powdem::SpeciesTable<T>>(materials);
        for (auto& m : materials) m.work_of_adhesion = 0;
        species_no_adhesion_ = std::make_unique<powdem::SpeciesTable<T>>(materials);
        settings_.mass_scaling = T(s_.mass_scaling);
        settings_.time_step_safety = T(s_.time_step_safety);
        settings_.skin_ratio = T(s_.skin);
        settings_.max_overlap_ratio = T(s_.max_overlap_ratio);
        settings_.threads = s_.threads;  // bit-identical results for any count (the engine's fixed-order gather)
        // Particles re-numbered in cell order at rebuilds: cache-friendly at large N (benchmarks/scene).
        settings_.reorder_particles = true;
        pair_ = species_->checked_pair(0, 0, T(s_.radius), T(s_.radius));
    }

    [[nodiscard]] const char* current_stage() const { return stage_name(d_.stage); }

    // Runs (or resumes) to the end and writes the output folder. Throws StoppedForResume at
    // --stop-after, powdem::SimulationFailure on a numerical failure.
    void run() {
        t_start_ = Clock::now();
        out_ = fs::path(s_.out);
        std::error_code ec;
        fs::create_directories(out_, ec);
        if (ec) throw std::runtime_error("cannot create --out '" + s_.out + "': " + ec.message());
        checkpoint_file_ = out_ / "checkpoint.ckpt";
        print_header();
        if (s_.resume) {
            resume();
        } else if (!s_.from_compacted.empty()) {
            auto ck = load(s_.from_compacted, "from-compacted");
            const auto saved = nlohmann::ordered_json::parse(ck.sections.get("powdem-compact.compaction"));
            if (const std::string diff = first_difference(compaction_inputs(s_), saved); !diff.empty()) {
                throw powdem::invalid_parameter("powdem-compact: --from-compacted '" + s_.from_compacted +
                                                "' was compacted with another scene: " + diff);
            }
            d_ = nlohmann::json::parse(ck.sections.get("powdem-compact.driver")).template get<Driver>();
            d_.wall_before = 0;
            begin_unloading(ck.state);
        } else {
            start_fresh();
        }
        while (d_.stage != done) run_stage();
        finish();
    }

private:
    // ---- construction ------------------------------------------------------------------------
    std::unique_ptr<Sim> make_sim(bool adhesion, const powdem::PeriodicCell<T>& cell,
                                  std::span<const powdem::Vector3<T>> x, std::span<const T> r,
                                  std::span<const std::uint32_t> species) const {
        return std::make_unique<Sim>(model_, adhesion ? *species_ : *species_no_adhesion_, cell, x, r, species,
                                     powdem::LocalDamping<T>(T(s_.damping)), settings_);
    }
    std::unique_ptr<Sim> sim_from_state(bool adhesion, const State& st) const {
        auto sim = make_sim(adhesion, powdem::PeriodicCell<T>(st.cell_matrix), st.particles.position,
                            st.particles.radius, st.particles.species);
        sim->restore_state(st);
        return sim;
    }

    void start_fresh() {
        powdem::PackingRequest<double> request;
        request.particles = s_.particles;
        request.relative_density = s_.initial_density;
        request.radii = powdem::RadiusDistribution<double>::monosize(s_.radius);
        request.seed = s_.seed;
        if (s_.hard_fraction > 0) request.species_volume_fractions = {1 - s_.hard_fraction, s_.hard_fraction};
        // Near the random sequential addition limit the last particles need many tries (1e7 never
        // failed in 20 seeds at D = 0.35, examples/compaction).
        request.attempts_per_particle = 10'000'000;
        const auto packing = powdem::random_loose_packing(request);
        if constexpr (std::is_same_v<T, double>) {
            sim_ = make_sim(s_.adhesion_during_compaction, packing.cell, packing.positions, packing.radii, packing.species);
        } else {
            std::vector<powdem::Vector3<T>> x;
            std::vector<T> r;
            x.reserve(packing.positions.size());
            for (const auto& p : packing.positions) x.push_back(p.template cast<T>());
            for (const double v : packing.radii) r.push_back(T(v));
            sim_ = make_sim(s_.adhesion_during_compaction, powdem::PeriodicCell<T>(packing.cell.matrix().template cast<T>()), x,
                            r, packing.species);
        }
        d_ = Driver{};
        d_.initial_cell = to_array(sim_->cell().matrix());
        d_.stage = (s_.gas_rate_factor != 1 && s_.gas_density > s_.initial_density) ? gas : compaction;
        d_.rows.push_back(observe(*sim_, "start", to_matrix(d_.initial_cell)));
        begin_stage();
    }

    auto load(const std::string& file, const char* option) const {
        try {
            return powdem::load_checkpoint<State>(file);
        } catch (const std::exception& e) {
            throw powdem::invalid_parameter(std::string("powdem-compact: --") + option + " '" + file + "': " + e.what());
        }
    }

    void resume() {
        if (!fs::exists(checkpoint_file_)) {
            throw powdem::invalid_parameter("powdem-compact: --resume: no checkpoint '" + checkpoint_file_.string() +
                                            "' (run with --checkpoint-every first)");
        }
        auto ck = load(checkpoint_file_.string(), "resume");
        const auto saved = nlohmann::ordered_json::parse(ck.sections.get("powdem-compact.scene"));
        if (const std::string diff = first_difference(physics_inputs(s_), saved); !diff.empty()) {
            throw powdem::invalid_parameter("powdem-compact: --resume: the checkpoint in '" + s_.out +
                                            "' belongs to another scene: " + diff);
        }
        d_ = nlohmann::json::parse(ck.sections.get("powdem-compact.driver")).template get<Driver>();
        sim_ = sim_from_state(d_.stage >= unloading || s_.adhesion_during_compaction, ck.state);
        stage_t0_ = Clock::now();
        if (!s_.quiet) {
            std::fprintf(stderr, "powdem-compact: resumed at step %llu, stage %s\n",
                         static_cast<unsigned long long>(sim_->step_count()), stage_name(d_.stage));
        }
    }

    void save_checkpoint_now() {
        const State st = sim_->capture_state();
        d_.stage_wall += seconds_since(stage_t0_);
        stage_t0_ = Clock::now();
        const double wall_before = d_.wall_before;
        d_.wall_before += seconds_since(t_start_);
        powdem::CheckpointSections sections;
        sections.put("powdem-compact.scene", physics_inputs(s_).dump());
        sections.put("powdem-compact.driver", nlohmann::json(d_).dump());
        powdem::save_checkpoint(checkpoint_file_, st, sections);
        d_.wall_before = wall_before;
    }

    // ---- stages ------------------------------------------------------------------------------
    void begin_stage() {
        d_.stage_steps = 0;
        d_.stage_wall = 0;
        stage_t0_ = Clock::now();
        d_.current = StageReport{stage_name(d_.stage), rate_now(), 0, 0, double(sim_->relative_density()), 0, 0, 0, 0};
        d_.stage_start_volume = double(sim_->cell().volume());
    }

    double rate_now() {
        const bool phase = d_.axial_phase;  // reading the rate must not advance Eq. 23's phase
        const powdem::Matrix3<T> l = controller();
        d_.axial_phase = phase;
        const double big = double(l.diagonal().cwiseAbs().maxCoeff());
        return l.diagonal().sum() < 0 ? -big : big;
    }

    // The rate fraction of unloading (load = P) and tension (load = -P): in proportion to the load
    // below 0.1 P0, between final_rate_factor and 1.
    double taper(double load) const { return std::clamp(load / (0.1 * d_.pressure_d0), s_.final_rate_factor, 1.0); }

    // The velocity gradient of the current stage (model.md section 8).
    powdem::Matrix3<T> controller() {
        const double rate = s_.strain_rate;
        switch (d_.stage) {
        case gas:
            return (s_.closed_die() ? powdem::closed_die(T(-rate * s_.gas_rate_factor))
                                    : powdem::isostatic(T(-rate * s_.gas_rate_factor)))(*sim_);
        case compaction: return (s_.closed_die() ? powdem::closed_die(T(-rate)) : powdem::isostatic(T(-rate)))(*sim_);
        case unloading: {
            const T e0 = T(rate * taper(double(sim_->mean_pressure())));
            if (!s_.closed_die()) return powdem::isostatic(e0)(*sim_);
            if (s_.unloading == "proportional") return powdem::ProportionalUnloading<T>(e0)(*sim_);  // Eq. 22
            powdem::NonProportionalUnloading<T> eq23(e0);                                       // Eq. 23
            eq23.axial_phase = d_.axial_phase;
            const powdem::Matrix3<T> l = eq23(*sim_);
            d_.axial_phase = eq23.axial_phase;
            return l;
        }
        case settle: return powdem::Matrix3<T>::Zero();
        default: {
            // The tension runs at the slow rate while |P| is small and, like the unloading, in
            // proportion to |P| above 0.1 final_rate_factor P0: strongly adhesive compacts (w = 5-50,
            // pf up to 50 MPa) fail only after a few per cent of strain, at the same inertial number.
            return powdem::isostatic(T(rate * taper(-double(sim_->mean_pressure()))))(*sim_);
        }
        }
    }

    static powdem::PassPressureMinimum<double> tracker(const Tracker& t, double smoothing) {
        powdem::PassPressureMinimum<double> p;
        p.smoothing_steps = smoothing;
        p.minimum = t.minimum;
        p.smoothed = t.smoothed;
        p.minimum_step = t.minimum_step;
        p.started = t.started;
        return p;
    }
    static Tracker state_of(const powdem::PassPressureMinimum<double>& p) { return {p.minimum, p.smoothed, p.minimum_step, p.started}; }

    bool stop_now() {
        const Sim& sim = *sim_;
        switch (d_.stage) {
        case gas: return powdem::ReachRelativeDensity<double>(s_.gas_density)(sim);
        case compaction: return powdem::ReachRelativeDensity<double>(s_.relative_density)(sim);
        case unloading: return powdem::ReachZeroStress<T>{}(sim);
        // The unloading stops on the step that crosses P = 0; with strong adhesion the snap
        // cascade there overshoots to a tension of kPa that relaxes over a few hundred steps (the
        // 400-particle sweep's tension stopped inside it 3 times in 146 without this hold). The
        // cell is held for settle_steps before the tension, so that the tension starts settled.
        // The range of P over the second half of the hold measures what the tension's minimum must
        // exceed: a contact that snaps and re-touches over and over keeps a strongly adhesive
        // packing ringing by +-20 kPa (w = 50 J/m^2, D0 = 0.85), against ~10 Pa in weak ones.
        case settle:
            if (d_.stage_steps > settle_steps / 2) {
                const double p = double(sim.mean_pressure());
                d_.settle_min = std::min(d_.settle_min, p);
                d_.settle_max = std::max(d_.settle_max, p);
            }
            return d_.stage_steps >= settle_steps;
        default: {
            // pf is the most negative raw mean pressure; the stage ends once a pressure smoothed over
            // ~100 steps has passed its own minimum and recovered to half of it (the raw pressure
            // fluctuates by ~10 Pa near P = 0, which must not pass for the failure). A minimum counts
            // once deeper than 1e-6 P0 (~370 Pa at the default D0, 1e-2 of its pf) and than twice
            // the range of P over the settling hold, and pf is read from there on.
            // Without adhesion there may be no minimum: 90 % of the contacts lost or a volume strain
            // of 3 % (0.3 % with w = 0) also end it.
            auto raw = tracker(d_.raw_minimum, 1);
            auto smooth = tracker(d_.smoothed_minimum, 100);
            smooth.threshold = std::max(2 * (d_.settle_max - d_.settle_min), 1e-6 * d_.pressure_d0);
            const bool passed = smooth(sim);
            if (smooth.smoothed < -smooth.threshold) raw(sim);
            d_.raw_minimum = state_of(raw);
            d_.smoothed_minimum = state_of(smooth);
            if (raw.minimum_step == sim.step_count()) {
                d_.d_at_pf = double(sim.relative_density());
                d_.z_at_pf = double(sim.coordination());
            }
            if (passed) d_.tension_end = "the pressure passed its minimum";
            else if (sim.coordination() <= 0.1 * d_.z_unloaded) d_.tension_end = "90 % of the contacts were lost";
            else if (std::log(double(sim.cell().volume()) / d_.volume_unloaded) > (s_.work_of_adhesion > 0 ? 0.03 : 0.003)) {
                d_.tension_end = "the volume strain cap was reached before a pressure minimum";
            }
            return !d_.tension_end.empty();
        }
        }
    }

    static constexpr std::uint64_t settle_steps = 1000;

    std::uint64_t observe_every() const {
        if (s_.observe_every > 0) return s_.observe_every;
        return d_.stage == gas ? 500 : d_.stage == compaction ? 200 : 20;
    }

    void record(const Row& r) {
        d_.rows.push_back(r);
        const double p0 = d_.pressure_d0;
        switch (d_.stage) {
        case gas:
        case compaction:
            if (r.contacts > r.elastic_contacts && d_.first_plastic_density < 0) d_.first_plastic_density = r.relative_density;
            if (d_.stage == compaction && r.contacts > 0 && r.elastic_contact_fraction < 0.5 && d_.half_plastic_density < 0) {
                d_.half_plastic_density = r.relative_density;
            }
            if (d_.stage == compaction && r.relative_density >= powdem::initial_relative_density<double>) {
                if (d_.jamming_row < 0) d_.jamming_row = static_cast<long long>(d_.rows.size() - 1);
                d_.worst_compaction.add(r);
            }
            break;
        case unloading:
            // At P -> 0 every ratio to the load diverges whatever the rate: the last per cent is left out.
            if (r.mean_pressure >= 0.1 * p0) d_.worst_unloading.add(r);
            else if (r.mean_pressure >= 0.01 * p0) d_.worst_tapered.add(r);
            break;
        default: break;
        }
    }

    void run_stage() {
        const std::uint64_t every = observe_every();
        while (true) {
            if (d_.stage_steps >= s_.max_steps) {
                throw std::runtime_error(std::string("stage '") + stage_name(d_.stage) + "' did not finish within --max-steps = " +
                                         std::to_string(s_.max_steps) + " steps");
            }
            const powdem::Matrix3<T> l = controller();
            require_resolvable_increment(l);
            sim_->set_velocity_gradient(l);
            sim_->step();
            ++d_.stage_steps;
            const bool stop = stop_now();
            const std::uint64_t step = sim_->step_count();
            if (stop || step % every == 0) record(observe(*sim_, stage_name(d_.stage), to_matrix(d_.initial_cell)));
            if (s_.vtk_every > 0 && step % s_.vtk_every == 0) write_vtk(out_ / "vtk", *sim_);
            progress(false);
            if (stop) break;
            if (s_.checkpoint_every > 0 && step % s_.checkpoint_every == 0) {
                save_checkpoint_now();
                if (s_.stop_after > 0 && step >= s_.stop_after) throw StoppedForResume{step};
            }
        }
        end_stage();
    }

    // The cell moves by H += (L dt) H in T (PeriodicCell::apply_displacement_gradient): an
    // increment below half an ulp of H is rounded away and the cell stops, so a float run at the
    // default taper (|L| dt ~ 4e-8 < eps/2 = 6e-8) would never reach zero pressure. Each step's
    // increment is rounded by up to eps/2 relative to H, i.e. eps / (2 |L| dt) relative to itself,
    // and this rounding has a systematic part (the same fraction of an ulp step after step): below
    // 10 eps per step it exceeds 5 % of the imposed rate, and the run stops with an error instead.
    void require_resolvable_increment(const powdem::Matrix3<T>& l) const {
        const double increment = double(l.cwiseAbs().maxCoeff()) * double(sim_->time_step());
        const double floor = 10 * double(std::numeric_limits<T>::epsilon());
        if (increment > 0 && increment < floor) {
            char message[400];
            std::snprintf(message, sizeof message,
                          "stage '%s': the strain increment per step |L| dt = %.3g is below 10 x the epsilon of --precision "
                          "%s (%.3g): the cell would deform at the wrong rate or not at all. Raise --final-rate-factor or "
                          "--strain-rate, or run --precision double",
                          stage_name(d_.stage), increment, s_.precision.c_str(), floor);
            throw std::runtime_error(message);
        }
    }

    void end_stage() {
        progress(true);
        StageReport& rep = d_.current;
        rep.steps = d_.stage_steps;
        rep.rate_end = double(sim_->velocity_gradient().diagonal().cwiseAbs().maxCoeff()) *
                       (sim_->velocity_gradient().trace() < 0 ? -1 : 1);
        rep.d_end = double(sim_->relative_density());
        rep.p_end = double(sim_->mean_pressure());
        rep.z_end = double(sim_->coordination());
        rep.wall = d_.stage_wall + seconds_since(stage_t0_);
        d_.stages.push_back(rep);
        switch (d_.stage) {
        case gas:
            d_.switch_row = static_cast<long long>(d_.rows.size() - 1);
            d_.stage = compaction;
            begin_stage();
            break;
        case compaction: {
            d_.stage = unloading;
            const State st = sim_->capture_state();
            if (!s_.save_compacted.empty()) {
                powdem::CheckpointSections sections;
                sections.put("powdem-compact.compaction", compaction_inputs(s_).dump());
                sections.put("powdem-compact.driver", nlohmann::json(d_).dump());
                powdem::save_checkpoint(s_.save_compacted, st, sections);
            }
            begin_unloading(st);
            break;
        }
        case unloading: {
            const auto st = powdem::packing_statistics(*sim_);
            d_.volume_unloaded = double(sim_->cell().volume());
            d_.d_unloaded = double(sim_->relative_density());
            d_.z_unloaded = double(st.coordination);
            d_.radius_ratio_unloaded = double(st.mean_radius_ratio);
            d_.soft_contacts_unloaded = st.soft_contacts;
            d_.detached_unloaded = st.detached_pairs;
            d_.pressure_unloaded = double(sim_->mean_pressure());
            d_.cell_unloaded = to_array(sim_->cell().matrix());
            d_.stress_unloaded = d_.rows.back().stress;
            d_.stage = s_.closed_die() ? done : settle;
            if (d_.stage == settle) begin_stage();
            break;
        }
        case settle: {
            d_.pressure_settled = double(sim_->mean_pressure());
            d_.stage = tension;
            begin_stage();
            break;
        }
        default: d_.stage = done; break;
        }
    }

    // D0: the compacted state moves into the simulation with the scene's w (see the top).
    void begin_unloading(const State& compacted) {
        State state = compacted;
        // Contacts that unloaded locally during compaction began their branch with w = 0: restart
        // it with the pair's w (c, snap, re-touch), so that every contact unloads with the scene's w.
        std::size_t restarted = 0;
        if constexpr (requires(const typename Model::normal_law& law, const powdem::PairProperties<T>& pair,
                               typename Model::history_type& h) { law.restart_unloading_branch(pair, h.normal); }) {
            for (std::size_t p = 0; p < state.pairs.size(); ++p) {
                const auto [i, j] = state.pairs[p];
                auto& h = state.histories[p];
                if (h.normal.state != powdem::NormalState::unloading) continue;
                const auto pair = species_->pair(state.particles.species[i], state.particles.species[j], state.particles.radius[i],
                                                 state.particles.radius[j]);
                model_.normal().restart_unloading_branch(pair, h.normal);
                ++restarted;
            }
        }
        sim_ = sim_from_state(true, state);
        const auto st = powdem::packing_statistics(*sim_);
        d_.d0 = double(sim_->relative_density());
        d_.volume_d0 = double(sim_->cell().volume());
        d_.pressure_d0 = double(sim_->mean_pressure());
        d_.z0 = double(st.coordination);
        d_.cbar = double(st.mean_adhesion_parameter);
        d_.soft_contacts_d0 = st.soft_contacts;
        d_.outside_model_d0 = st.outside_model;
        d_.elastic_fraction_d0 = double(st.elastic_contact_fraction);
        d_.cell_d0 = to_array(sim_->cell().matrix());
        d_.stress_d0 = d_.rows.back().stress;
        std::size_t unloading_contacts = 0;
        sim_->for_each_contact([&](const auto& c) {
            if (c.force.normal.state == powdem::NormalState::unloading) ++unloading_contacts;
        });
        d_.unloading_contacts_d0 = unloading_contacts;
        d_.restarted_branches_d0 = restarted;
        if (!(d_.pressure_d0 > 0)) {
            throw std::runtime_error("the compact carries no load at D0 = " + std::to_string(d_.d0) +
                                     " (mean pressure " + std::to_string(d_.pressure_d0) + " Pa): nothing to unload");
        }
        d_.stage = unloading;
        begin_stage();
    }

    // ---- progress ----------------------------------------------------------------------------
    static double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

    void progress(bool force) {
        if (s_.quiet) return;
        const auto now = Clock::now();
        const double since = std::chrono::duration<double>(now - last_progress_).count();
        if (!force && since < 2.0) return;
        const double elapsed = d_.stage_wall + seconds_since(stage_t0_);
        // Fraction of the stage done: of the log-volume change (compaction), of the pressure (unloading).
        double fraction = -1;
        if (d_.stage == gas || d_.stage == compaction) {
            const double target = d_.stage == gas ? s_.gas_density : s_.relative_density;
            const double v_target = double(sim_->particles().solid_volume()) / target;
            fraction = std::log(d_.stage_start_volume / double(sim_->cell().volume())) / std::log(d_.stage_start_volume / v_target);
        } else if (d_.stage == unloading && d_.pressure_d0 > 0) {
            fraction = 1 - double(sim_->mean_pressure()) / d_.pressure_d0;
        }
        char eta[32] = "?";
        if (fraction > 0.01 && fraction < 1) std::snprintf(eta, sizeof eta, "%.0f s", elapsed * (1 - fraction) / fraction);
        if (force) std::snprintf(eta, sizeof eta, "done");
        const double steps_per_s = since > 0 ? double(sim_->step_count() - last_step_) / since : 0.0;
        std::fprintf(stderr, "[%-10s] step %9llu  D %.4f  P %11.5g MPa  Z %5.2f  %7.0f steps/s  stage ETA %s\n",
                     stage_name(d_.stage), static_cast<unsigned long long>(sim_->step_count()), double(sim_->relative_density()),
                     double(sim_->mean_pressure()) / 1e6, double(sim_->coordination()), steps_per_s, eta);
        last_progress_ = now;
        last_step_ = sim_->step_count();
    }

    void print_header() const {
        std::printf("powdem-compact: %s compaction%s to D0 = %.3f, %zu particles (seed %llu)\n", s_.experiment.c_str(),
                    s_.closed_die() ? (", " + s_.unloading + " unloading").c_str() : ", unloading and tension",
                    s_.relative_density, s_.particles, static_cast<unsigned long long>(s_.seed));
        std::printf("  soft: E = %.4g GPa, nu = %.3g, Sigma = %.4g MPa, rho = %.4g, R = %.4g um, w = %.4g J/m^2\n",
                    s_.youngs_modulus / 1e9, s_.poisson_ratio, s_.yield_stress / 1e6, s_.mass_density, s_.radius * 1e6,
                    s_.work_of_adhesion);
        if (s_.hard_fraction > 0) {
            std::printf("  hard (elastic): f2 = %.3g of the solid volume, E = %.4g GPa\n", s_.hard_fraction, s_.hard_modulus() / 1e9);
        }
        std::printf("  law: %s\n", law_.c_str());
        std::printf("  strain rate %.4g 1/s (gas phase x%.3g below D = %.3g; unloading tapered to x%.3g), mass scaling %.4g, "
                    "local damping %.3g, dt = %.3g x critical\n",
                    s_.strain_rate, s_.gas_rate_factor, s_.gas_density, s_.final_rate_factor, s_.mass_scaling, s_.damping,
                    s_.time_step_safety);
        std::fflush(stdout);
    }

    // ---- results -----------------------------------------------------------------------------
    static nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
    static nlohmann::json optional(const std::optional<double>& v) { return number(v.value_or(NAN)); }

    void finish() {
        const double wall = d_.wall_before + seconds_since(t_start_);
        const double p0 = double(pair_.contact_pressure());  // 3 Sigma of the soft-soft pair
        const double effective_modulus = double(pair_.effective_modulus);
        const double springback = std::log(d_.volume_unloaded / d_.volume_d0);
        const bool plastic = std::isfinite(p0);
        const double e0u = plastic ? powdem::cohesionless_springback(p0, effective_modulus, s_.radius, d_.d0) : NAN;
        const double e0u_small = plastic ? powdem::cohesionless_springback_small_strain(p0, effective_modulus, d_.d0) : NAN;
        // Eq. 21 (NaN: no root of Eq. 20, or no plasticity)
        const double eu_adhesive = plastic ? powdem::adhesive_springback(e0u, d_.cbar).value_or(NAN) : NAN;
        const std::optional<double> x0 = powdem::zero_load_radius_ratio(d_.cbar);                                    // Eq. 20
        const double pf = std::max(0.0, -d_.raw_minimum.minimum);
        const auto unload_strain = hencky_strain(to_matrix(d_.cell_unloaded), to_matrix(d_.cell_d0));
        const double axial = unload_strain[2];
        const double transverse = (unload_strain[0] + unload_strain[1]) / 2;
        std::uint64_t steps = 0;
        for (const auto& st : d_.stages) steps += st.steps;

        nlohmann::ordered_json j;
        j["experiment"] = s_.experiment;
        j["law"] = law_;
        j["relative_density_initial"] = d_.d0;
        j["relative_density_unloaded"] = d_.d_unloaded;
        j["springback"] = springback;
        j["springback_eq18"] = number(e0u);
        j["springback_eq19"] = number(e0u_small);
        j["springback_eq21"] = number(eu_adhesive);
        j["springback_over_eq18"] = number(springback / e0u);
        j["cbar"] = d_.cbar;
        j["coordination_before_unloading"] = d_.z0;
        j["coordination_unloaded"] = d_.z_unloaded;
        j["contact_loss"] = d_.z0 - d_.z_unloaded;
        j["contact_radius_ratio_unloaded"] = d_.soft_contacts_unloaded > 0 ? nlohmann::json(d_.radius_ratio_unloaded) : nlohmann::json(nullptr);
        j["contact_radius_ratio_eq20"] = optional(x0);
        const bool isostatic = !s_.closed_die();
        j["tensile_failure_pressure"] = isostatic ? nlohmann::json(pf) : nlohmann::json(nullptr);
        j["pf_over_p0"] = isostatic && plastic ? nlohmann::json(pf / p0) : nlohmann::json(nullptr);
        j["pf_over_compaction_pressure"] = isostatic ? nlohmann::json(pf / d_.pressure_d0) : nlohmann::json(nullptr);
        j["first_plastic_density"] = d_.first_plastic_density >= 0 ? nlohmann::json(d_.first_plastic_density) : nlohmann::json(nullptr);
        j["half_plastic_density"] = d_.half_plastic_density >= 0 ? nlohmann::json(d_.half_plastic_density) : nlohmann::json(nullptr);
        j["compaction_pressure"] = d_.pressure_d0;
        j["contact_pressure_p0"] = number(p0);
        j["effective_modulus"] = effective_modulus;
        j["hard_fraction"] = s_.hard_fraction;
        j["hard_volume_fraction_phi2"] = s_.hard_fraction * d_.d0;
        if (s_.closed_die()) {
            j["unloading"] = s_.unloading;
            j["springback_axial"] = axial;
            j["springback_transverse"] = transverse;
            j["springback_axial_over_transverse"] = transverse != 0 ? nlohmann::json(axial / transverse) : nlohmann::json(nullptr);
        }
        j["stress_at_d0"] = d_.stress_d0;
        j["stress_unloaded"] = d_.stress_unloaded;
        j["mean_pressure_unloaded"] = d_.pressure_unloaded;
        j["soft_contacts_at_d0"] = d_.soft_contacts_d0;
        j["contacts_outside_model_at_d0"] = d_.outside_model_d0;
        j["unloading_contacts_at_d0"] = d_.unloading_contacts_d0;
        j["unloading_branches_restarted_with_w"] = d_.restarted_branches_d0;
        j["elastic_contact_fraction_at_d0"] = d_.elastic_fraction_d0;
        j["snapped_contacts_unloaded"] = d_.detached_unloaded;
        if (isostatic) {
            j["tension"] = {{"pressure_after_settling", d_.pressure_settled},
                            {"pressure_range_while_settling", d_.settle_max - d_.settle_min},
                            {"settling_steps", settle_steps},
                            {"relative_density_at_failure", number(d_.d_at_pf)},
                            {"coordination_at_failure", number(d_.z_at_pf)},
                            {"failure_step", d_.raw_minimum.minimum_step},
                            {"stopped_because", d_.tension_end}};
        }
        auto worst = [](const Worst& w) {
            return nlohmann::ordered_json{{"observations", w.rows}, {"unbalanced_force_ratio", w.unbalanced_force_ratio},
                                          {"kinetic_energy_ratio", w.kinetic_energy_ratio}, {"inertial_number", w.inertial_number}};
        };
        j["quasi_static_worst"] = {{"compaction_above_random_close_packing", worst(d_.worst_compaction)},
                                   {"unloading_above_0.1_p0", worst(d_.worst_unloading)},
                                   {"unloading_0.01_to_0.1_p0", worst(d_.worst_tapered)}};
        j["stages"] = nlohmann::json(d_.stages);
        j["inputs"] = physics_inputs(s_);
        j["performance"] = {{"wall_time", wall},
                            {"steps", steps},
                            {"us_per_particle_step", wall * 1e6 / (double(std::max<std::uint64_t>(steps, 1)) * double(s_.particles))},
                            {"threads", s_.threads},
                            {"precision", s_.precision}};

        write_history(out_ / "history.csv", d_.rows);
        {
            std::ofstream f(out_ / "summary.json");
            f << j.dump(2) << '\n';
            if (!f) throw std::runtime_error("cannot write '" + (out_ / "summary.json").string() + "'");
        }
        print_summary(j, springback, e0u, eu_adhesive, x0, pf, p0, axial, transverse, wall, steps);
    }

    void print_summary(const nlohmann::ordered_json& j, double springback, double e0u, double eu21,
                       const std::optional<double>& x0, double pf, double p0, double axial, double transverse, double wall,
                       std::uint64_t steps) const {
        std::printf("\n%-11s %12s %9s %8s -> %-8s %12s %7s %8s\n", "stage", "rate 1/s", "steps", "D start", "D end", "P end MPa",
                    "Z end", "wall s");
        for (const auto& st : d_.stages) {
            std::printf("%-11s %12.4g %9llu %8.4f -> %-8.4f %12.5g %7.3f %8.2f\n", st.name.c_str(), st.rate,
                        static_cast<unsigned long long>(st.steps), st.d_start, st.d_end, st.p_end / 1e6, st.z_end, st.wall);
        }
        std::printf("\nAt D0 = %.4f: P0 = %.5g MPa, Z0 = %.3f, c-bar = %.4g over %zu soft-soft contacts (%zu with c > 0.1)\n",
                    d_.d0, d_.pressure_d0 / 1e6, d_.z0, d_.cbar, d_.soft_contacts_d0, d_.outside_model_d0);
        std::printf("Springback e_u = %.5g (D %.4f -> %.4f)", springback, d_.d0, d_.d_unloaded);
        if (std::isfinite(e0u)) std::printf("; Eq. 18: %.5g (e_u/e0u = %.4g)", e0u, springback / e0u);
        if (std::isfinite(eu21)) std::printf("; Eq. 21: %.5g", eu21);
        std::printf("\n");
        if (s_.closed_die()) {
            std::printf("Closed die, %s unloading: axial %.5g, transverse %.5g, ratio %.4g\n", s_.unloading.c_str(), axial,
                        transverse, transverse != 0 ? axial / transverse : NAN);
        }
        std::printf("Z: %.3f -> %.3f (contact loss %.3f); a/a0 unloaded %s (Eq. 20: %s)\n", d_.z0, d_.z_unloaded,
                    d_.z0 - d_.z_unloaded, j["contact_radius_ratio_unloaded"].dump().c_str(),
                    x0 ? std::to_string(*x0).c_str() : "no root");
        if (!s_.closed_die()) {
            std::printf("Tensile failure pressure pf = %.5g kPa, pf/p0 = %.4g (%s)\n", pf / 1e3, pf / p0, d_.tension_end.c_str());
        }
        std::printf("Wall time %.1f s, %llu steps, %.3g us per particle-step. Wrote %s/summary.json and history.csv\n", wall,
                    static_cast<unsigned long long>(steps), wall * 1e6 / (double(std::max<std::uint64_t>(steps, 1)) * double(s_.particles)),
                    s_.out.c_str());
        std::fflush(stdout);
    }

    Scene s_;
    Model model_;
    std::string law_;
    std::unique_ptr<powdem::SpeciesTable<T>> species_, species_no_adhesion_;
    powdem::SimulationSettings<T> settings_;
    powdem::PairProperties<T> pair_{};
    std::unique_ptr<Sim> sim_;
    Driver d_;
    fs::path out_, checkpoint_file_;
    Clock::time_point t_start_{}, stage_t0_{}, last_progress_{};
    std::uint64_t last_step_ = 0;
};

}  // namespace powdem_compact
