#pragma once
// One powdem-compact run: the library's CompactionProtocol (include/powdem/control/
// compaction_protocol.hpp: gas, compaction, the adhesion switch at D0, unloading, settle,
// tension) driven by run_stages(), with this tool's observer (history rows), hook (progress,
// VTK, checkpoints, --stop-after) and summary.
//
// A compacted state saved at D0 (--save-compacted) is the same for every w (adhesion is switched
// on at D0), and a run started from it (--from-compacted) is bit for bit the run that compacted
// itself. Checkpoints (--checkpoint-every) hold the simulation state, the stage position, the
// protocol's plain-data state and the mark of the rows' journal (<out>/rows.journal: each row is
// appended once as it is recorded, so a checkpoint's size does not grow with the run); capturing a
// state forces a neighbour rebuild, so the cadence is part of the trajectory: a resumed run equals
// an uninterrupted one with the same --checkpoint-every.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "powdem/analysis/compaction_onset.hpp"
#include "powdem/analysis/hencky_strain.hpp"
#include "powdem/analysis/observation.hpp"
#include "powdem/analysis/springback.hpp"
#include "powdem/control/compaction_protocol.hpp"
#include "powdem/control/run.hpp"
#include "powdem/integrate/damping.hpp"
#include "powdem/io/checkpoint.hpp"
#include "powdem/io/history_csv.hpp"
#include "powdem/io/lammps_dump.hpp"
#include "powdem/io/record_journal.hpp"
#include "powdem/io/vtk_snapshot.hpp"
#include "powdem/packing/random_packing.hpp"
#include "powdem/simulation/simulation.hpp"

#include "scene.hpp"

namespace powdem_compact {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using nlohmann::ordered_json;

struct StoppedForResume { std::uint64_t step; };  // --stop-after ended the run at a checkpoint (exit code 4)

struct StageReport {  // one line of the summary's "stages"; rates are L_max with the sign of tr L
    std::uint32_t stage = 0;
    double rate = 0, rate_end = 0;
    std::uint64_t steps = 0;
    double d_start = 0, d_end = 0, p_end = 0, z_end = 0, wall = 0;
};

struct Clocks { double before = 0, stage = 0; };  // wall time of earlier runs (resume) and of the stage so far

// The pressure that marks jamming: 1e-6 E of the soft particles (120 kPa for the Fig. 3 material), where the
// mean Hertz overlap is ~4e-4 R whatever the material. The pressure rises by decades over a few thousandths of D
// at jamming, so the D is insensitive to the choice.
inline double jamming_pressure(const Scene& s) { return 1e-6 * s.youngs_modulus; }

inline powdem::CompactionProtocolParameters protocol_parameters(const Scene& s) {
    using namespace powdem;
    return {.path = s.closed_die() ? CompactionPath::closed_die : CompactionPath::isostatic,
            .die_unloading = s.unloading == "proportional" ? DieUnloading::proportional : DieUnloading::non_proportional,
            .strain_rate = s.strain_rate,
            .compaction_control = s.compaction_control == "inertial" ? CompactionControl::inertial_number : CompactionControl::constant_rate,
            .inertial_number = s.inertial_number, .approach_rate = resolved_approach_rate(s), .initial_density = s.initial_density, .gas_density = s.gas_density,
            .gas_rate_factor = s.gas_rate_factor, .relative_density = s.relative_density, .final_rate_factor = s.final_rate_factor,
            .eq23_slow_fraction = s.eq23_axial_fraction,
            .eq23_second_phase = s.eq23_second_phase == "capped" ? AxialSecondPhase::capped : AxialSecondPhase::slow,
            .jamming_pressure = jamming_pressure(s),
            .max_steps = s.max_steps, .observe_every = s.observe_every,
            .tension = {.volume_strain_cap = s.work_of_adhesion > 0 ? 0.03 : 0.003}};  // without adhesion there may be no minimum
}

// The species table as the compaction (compacting) or the unloading sees it: w or none, the
// per-pair friction, and during the compaction --compaction-friction on every pair if set.
template <class T>
powdem::SpeciesTable<T> species_of(const Scene& s, bool adhesion, bool compacting) {
    std::vector<powdem::Material<T>> out;
    for (const auto& m : s.hard_fraction > 0 ? std::vector{s.soft_material(), s.hard_material()} : std::vector{s.soft_material()}) {
        out.push_back({T(m.youngs_modulus), T(m.poisson_ratio), T(m.yield_stress), T(m.mass_density), T(adhesion ? m.work_of_adhesion : 0)});
    }
    powdem::SpeciesTable<T> table(out);
    if (s.hard_fraction > 0) {
        if (s.friction_soft_hard >= 0) table.set_friction(0, 1, T(s.friction_soft_hard));
        if (s.friction_hard_hard >= 0) table.set_friction(1, 1, T(s.friction_hard_hard));
    }
    if (compacting && s.compaction_friction >= 0) {
        for (std::size_t p = 0; p < table.size(); ++p)
            for (std::size_t q = p; q < table.size(); ++q) table.set_friction(p, q, T(s.compaction_friction));
    }
    return table;
}

// The simulation runs in Model::scalar_type (--precision); the records and the summary are double.
template <class Model>
class Experiment {
public:
    using T = typename Model::scalar_type;
    using Sim = powdem::Simulation<Model, powdem::LocalDamping<T>>;

    Experiment(const Scene& scene, Model model, std::string law)
        : s_(scene), model_(std::move(model)), law_(std::move(law)), wet_(species_of<T>(s_, true, false)),
          dry_(species_of<T>(s_, s_.adhesion_during_compaction, true)), protocol_(protocol_parameters(s_), wet_) {
        settings_.mass_scaling = T(s_.mass_scaling);
        settings_.time_step_safety = T(s_.time_step_safety);
        settings_.skin_ratio = T(s_.skin);
        settings_.max_overlap_ratio = T(s_.max_overlap_ratio);
        settings_.threads = s_.threads;        // bit-identical results for any count
        settings_.reorder_particles = true;    // cache-friendly at large N (benchmarks/scene)
        names_ = {"start"};
        for (const auto& st : protocol_.stages()) names_.push_back(st.name);
    }

    /// The simulation, once prepare() has built it.
    [[nodiscard]] const Sim& simulation() const { return *sim_; }

    [[nodiscard]] const char* current_stage() const { return at_.stage + 1 < names_.size() ? names_[at_.stage + 1].c_str() : "done"; }

    // Builds the packing, or reads the state to resume or start from, and checks it against the
    // scene: every refusal comes from here or earlier, before the run writes anything.
    void prepare() {
        t_start_ = last_progress_ = Clock::now();
        out_ = fs::path(s_.out);
        if (s_.resume) {
            if (!fs::exists(out_ / "checkpoint.ckpt")) {
                throw powdem::invalid_parameter("--resume: no checkpoint in '" + s_.out + "' (run with --checkpoint-every first)");
            }
            restore(out_ / "checkpoint.ckpt", "resume", "powdem-compact.scene", physics_inputs(s_));
        } else if (!s_.from_compacted.empty()) {  // its position: unloading, not begun
            restore(s_.from_compacted, "from-compacted", "powdem-compact.compaction", compaction_inputs(s_));
            clocks_.before = 0;
        } else {
            start_fresh();
        }
    }

    // Runs from the prepared state to the end and writes history.csv, then summary.json.
    void run() {
        print_header();
        if (s_.resume && !s_.quiet) {
            std::fprintf(stderr, "powdem-compact: resumed at step %llu, stage %s\n", (unsigned long long)sim_->step_count(), current_stage());
        }
        stage_t0_ = Clock::now();
        open_journal();
        auto observer = [this](const Sim& sim, std::size_t k) {
            rows_.push_back(powdem::observe(sim, std::uint32_t(k + 1), initial_cell()));
            if (journal_.is_open()) journal_.append(rows_.back());
            protocol_.record(rows_.back(), k);
        };
        try {
            const auto r = powdem::run_stages(*sim_, protocol_.stages(), observer, *this, at_);
            if (r.outcome == powdem::RunOutcome::interrupted) throw StoppedForResume{sim_->step_count()};
        } catch (const powdem::UnresolvableStrainIncrement& e) {
            throw std::runtime_error(std::string(e.what()) + " (--precision " + s_.precision +
                                     "). Raise --final-rate-factor or --strain-rate, or run --precision double");
        }
        finish();
    }

private:
    std::unique_ptr<Sim> make_sim(bool wet, const powdem::PeriodicCell<T>& cell, std::span<const powdem::Vector3<T>> x,
                                  std::span<const T> r, std::span<const std::uint32_t> species) const {
        return std::make_unique<Sim>(model_, wet ? wet_ : dry_, cell, x, r, species, powdem::LocalDamping<T>(T(s_.damping)), settings_);
    }
    powdem::Matrix3<double> initial_cell() const { return powdem::from_row_major(initial_cell_); }

    void start_fresh() {
        powdem::PackingRequest<double> request;
        request.particles = s_.particles;
        request.relative_density = s_.initial_density;
        request.radii = radius_distribution_of(s_);
        request.seed = s_.seed;
        if (s_.hard_fraction > 0) request.species_volume_fractions = {1 - s_.hard_fraction, s_.hard_fraction};
        request.attempts_per_particle = 10'000'000;  // near the RSA limit; 1e7 never failed in 20 seeds at D = 0.35
        const auto packing = powdem::random_loose_packing(request);
        const auto hard = std::size_t(std::count(packing.species.begin(), packing.species.end(), 1u));
        if (s_.hard_fraction > 0 && (hard == 0 || (hard == s_.particles && !s_.soft_is_elastic()))) {
            throw powdem::invalid_parameter("--hard-fraction = " + powdem::format_readable(s_.hard_fraction) + " with --particles " +
                                            std::to_string(s_.particles) + " gives " + std::to_string(hard) +
                                            " hard particles: the composite needs both species (more particles or another fraction)");
        }
        std::vector<powdem::Vector3<T>> x;  // the packing is drawn in double and rounded to T (a copy in double)
        std::vector<T> r;
        for (const auto& p : packing.positions) x.push_back(p.template cast<T>());
        for (const double v : packing.radii) r.push_back(T(v));
        sim_ = make_sim(s_.adhesion_during_compaction, powdem::PeriodicCell<T>(packing.cell.matrix().template cast<T>()), x, r,
                        packing.species);
        initial_cell_ = powdem::to_row_major<T>(sim_->cell().matrix());
        rows_.push_back(powdem::observe(*sim_, 0, initial_cell()));
    }

    fs::path journal_file() const { return out_ / "rows.journal"; }

    // The rows go to rows.journal as they are recorded, when checkpoints will mark it. Resumed, it
    // is cut to the rows of the checkpoint (those recorded after it are recorded again); else it
    // starts with the rows so far (the first one, or those of --from-compacted's file).
    void open_journal() {
        if (resumed_mark_) {
            rows_ = journal_.resume(journal_file(), *resumed_mark_);
        } else if (s_.checkpoint_every > 0) {
            journal_.create(journal_file());
            journal_.append(rows_);
        }
    }

    // Where a checkpoint keeps the rows: the run's own checkpoints, only the journal's mark (the
    // journal synced first, so the mark never names a row that is not on disk); the
    // --save-compacted file, read by runs in other folders, the rows themselves (written once).
    enum class RowsIn { journal, checkpoint };

    // Checkpoint files: the state plus the tool's records and the protocol's state, as bytes.
    void save(const fs::path& file, const powdem::StagePosition& at, const char* inputs_name, const ordered_json& inputs,
              RowsIn rows) {
        const auto st = sim_->capture_state();
        clocks_.stage += seconds_since(stage_t0_);
        stage_t0_ = Clock::now();
        powdem::CheckpointSections c;
        c.put(inputs_name, inputs.dump());
        c.put_value("powdem.stage_position", at);
        c.put_value("powdem.compaction_protocol", protocol_.state());
        c.put_value("powdem-compact.initial_cell", initial_cell_);
        c.put_value("powdem-compact.clocks", Clocks{clocks_.before + seconds_since(t_start_), clocks_.stage});
        if (rows == RowsIn::journal) {
            c.put_value("powdem-compact.rows_journal", journal_.sync());
        } else {
            c.put_values("powdem-compact.rows", rows_);
        }
        c.put_values("powdem-compact.stages", reports_);
        powdem::save_checkpoint(file, st, c);
    }

    // A checkpoint that cannot be read, belongs to another scene or does not restore is bad input.
    void restore(const fs::path& file, const char* option, const char* inputs_name, const ordered_json& inputs) {
        try {
            restore_checked(file, inputs_name, inputs);
        } catch (const std::exception& e) {
            throw powdem::invalid_parameter(std::string("--") + option + " '" + file.string() + "': " + e.what());
        }
    }
    void restore_checked(const fs::path& file, const char* inputs_name, const ordered_json& inputs) {
        auto ck = powdem::load_checkpoint<typename Sim::State>(file);
        const std::string diff = first_difference(inputs, ordered_json::parse(ck.sections.get(inputs_name)));
        if (!diff.empty()) throw std::runtime_error("belongs to another scene: " + diff);
        protocol_.restore(ck.sections.template get_value<powdem::CompactionProtocolState>("powdem.compaction_protocol"));
        initial_cell_ = ck.sections.template get_value<std::array<double, 9>>("powdem-compact.initial_cell");
        clocks_ = ck.sections.template get_value<Clocks>("powdem-compact.clocks");
        if (s_.resume && ck.sections.contains("powdem-compact.rows_journal")) {
            // Checked here, before anything is written; cut to the mark when the run starts.
            resumed_mark_ = ck.sections.template get_value<powdem::JournalMark>("powdem-compact.rows_journal");
            rows_ = powdem::RecordJournal<powdem::Observation>::read(journal_file(), *resumed_mark_);
        } else {  // --from-compacted's file, or a checkpoint written before the journal: the rows inline
            rows_ = ck.sections.template get_values<powdem::Observation>("powdem-compact.rows");
        }
        reports_ = ck.sections.template get_values<StageReport>("powdem-compact.stages");
        at_ = ck.sections.template get_value<powdem::StagePosition>("powdem.stage_position");
        powdem::require_stage_position(at_, protocol_.stages().size());  // before the journal is cut
        // The species the state was captured with (restore_state compares them).
        const bool wet = s_.adhesion_during_compaction || protocol_.adhesive_at(at_);
        sim_ = make_sim(wet, powdem::PeriodicCell<T>(ck.state.cell_matrix), ck.state.particles.position, ck.state.particles.radius,
                        ck.state.particles.species);
        sim_->restore_state(ck.state);
    }

public:
    // The hook of run_stages(): reports, VTK, progress, checkpoints (--checkpoint-every, --stop-after).
    void checkpoint(Sim&, const powdem::StagePosition& at) {
        save(out_ / "checkpoint.ckpt", at, "powdem-compact.scene", physics_inputs(s_), RowsIn::journal);
    }
    powdem::HookReply operator()(const Sim& sim, const powdem::StageEvent& ev) {
        at_ = {ev.stage, ev.stage_steps, true};
        if (ev.kind == powdem::StageEventKind::begun) {
            const auto saved = protocol_.state();  // reading the rate must not advance Eq. 23's phase
            const powdem::Matrix3<T> l = protocol_.stages()[ev.stage].controller(sim);
            protocol_.restore(saved);
            reports_.push_back({std::uint32_t(ev.stage + 1), signed_rate(l), 0, 0, double(sim.relative_density())});
            clocks_.stage = 0;
            stage_t0_ = Clock::now();
        } else if (ev.kind == powdem::StageEventKind::stepped) {
            const std::uint64_t step = sim.step_count();
            if (s_.vtk_every > 0 && step % s_.vtk_every == 0) powdem::write_vtk_snapshot(out_ / "vtk", sim, "powdem-compact");
            if (s_.dump_every > 0 && step % s_.dump_every == 0) powdem::write_lammps_dump_snapshot(out_ / "dump", sim);
            progress(sim, false);
            if (!ev.criterion_met && s_.checkpoint_every > 0 && step % s_.checkpoint_every == 0) {
                return s_.stop_after > 0 && step >= s_.stop_after ? powdem::HookReply::checkpoint_and_stop : powdem::HookReply::checkpoint;
            }
        } else {
            progress(sim, true);
            StageReport& r = reports_.back();
            r = {r.stage, r.rate, signed_rate(sim.velocity_gradient()), ev.stage_steps, r.d_start, double(sim.relative_density()),
                 double(sim.mean_pressure()), double(sim.coordination()), clocks_.stage + seconds_since(stage_t0_)};
            const bool compacted = protocol_.phase(ev.stage) == powdem::ProtocolPhase::compaction;  // at D0: --save-compacted
            if (compacted && !s_.save_compacted.empty()) {
                save(s_.save_compacted, {ev.stage + 1, 0, false}, "powdem-compact.compaction", compaction_inputs(s_), RowsIn::checkpoint);
            }
        }
        return powdem::HookReply::proceed;
    }

private:
    static double signed_rate(const powdem::Matrix3<T>& l) {
        const double big = double(l.diagonal().cwiseAbs().maxCoeff());
        return l.diagonal().sum() < 0 ? -big : big;
    }
    static double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

    void progress(const Sim& sim, bool force) {  // a line on stderr every 2 s and at each stage's end
        const double since = seconds_since(last_progress_);
        if (s_.quiet || (!force && since < 2.0)) return;
        std::fprintf(stderr, "[%-10s] step %9llu  D %.4f  P %11.5g MPa  Z %5.2f  %7.0f steps/s%s\n", current_stage(),
                     (unsigned long long)sim.step_count(), double(sim.relative_density()), double(sim.mean_pressure()) / 1e6,
                     double(sim.coordination()), since > 0 ? double(sim.step_count() - last_step_) / since : 0.0, force ? "  done" : "");
        last_progress_ = Clock::now();
        last_step_ = sim.step_count();
    }

    void print_header() const {
        std::printf("powdem-compact: %s compaction%s to D0 = %.3f, %zu particles (seed %llu)\n", s_.experiment.c_str(),
                    s_.closed_die() ? (", " + s_.unloading + " unloading").c_str() : ", unloading and tension", s_.relative_density,
                    s_.particles, (unsigned long long)s_.seed);
        std::printf("  soft: E = %.4g GPa, nu = %.3g, Sigma = %.4g MPa, rho = %.4g, R = %.4g um, w = %.4g J/m^2\n", s_.youngs_modulus / 1e9,
                    s_.poisson_ratio, s_.yield_stress / 1e6, s_.mass_density, s_.radius * 1e6, s_.work_of_adhesion);
        if (s_.hard_fraction > 0) {
            std::printf("  hard (elastic): f2 = %.3g of the solid volume, E = %.4g GPa\n", s_.hard_fraction, s_.hard_modulus() / 1e9);
        }
        std::printf("  law: %s\n  strain rate %.4g 1/s (gas phase x%.3g below D = %.3g; unloading tapered to x%.3g), mass scaling %.4g, "
                    "local damping %.3g, dt = %.3g x critical\n", law_.c_str(), s_.strain_rate, s_.gas_rate_factor, s_.gas_density,
                    s_.final_rate_factor, s_.mass_scaling, s_.damping, s_.time_step_safety);
        std::fflush(stdout);
    }

    void finish();  // summary.json, history.csv and the printed summary (summary.hpp)

    Scene s_;
    Model model_;
    std::string law_;
    powdem::SpeciesTable<T> wet_, dry_;  // with the scene's w; as compaction sees it
    powdem::SimulationSettings<T> settings_;
    powdem::CompactionProtocol<Sim> protocol_;
    std::unique_ptr<Sim> sim_;
    std::vector<std::string> names_;
    std::vector<powdem::Observation> rows_;
    powdem::RecordJournal<powdem::Observation> journal_;  // rows_ on disk, with --checkpoint-every
    std::optional<powdem::JournalMark> resumed_mark_;      // the journal's mark in the checkpoint resumed
    std::vector<StageReport> reports_;
    std::array<double, 9> initial_cell_{};
    powdem::StagePosition at_;
    Clocks clocks_;
    fs::path out_;
    Clock::time_point t_start_{}, stage_t0_{}, last_progress_{};
    std::uint64_t last_step_ = 0;
};

}  // namespace powdem_compact

#include "summary.hpp"
