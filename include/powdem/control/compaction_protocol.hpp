#pragma once
/// \file
/// The paper's experiment protocol (docs/theory.md section 8) as a sequence of Stage's for
/// run_stages(): a fast gas phase, compaction (isostatic or closed die) to D0, the switch of the
/// work of adhesion at D0, unloading to zero mean pressure (isostatic, Eq. 22 or Eq. 23, tapered
/// below 0.1 P0), and, isostatic only, a settle hold and tension through the failure pressure pf.
///
/// Adhesion does not act during compaction (the paper's premise: w enters only on unloading,
/// Eq. 9-13): the caller compacts with w = 0 and passes the table with w; at D0 the protocol calls
/// Simulation::replace_species, whose law hook restarts every unloading branch with w. A
/// compacted state is thus the same for every w. The protocol's records (the packing at D0 and
/// unloaded, the quasi-static extrema per phase, pf) and the state of its stateful parts are one
/// plain-data struct (state(), restore()) that checkpoints store.

#include <algorithm>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "powdem/analysis/observation.hpp"
#include "powdem/analysis/packing_snapshot.hpp"
#include "powdem/analysis/quasi_static_extrema.hpp"
#include "powdem/analysis/springback.hpp"
#include "powdem/contact/species_table.hpp"
#include "powdem/control/inertial_number_rate.hpp"
#include "powdem/control/settle_hold.hpp"
#include "powdem/control/stage.hpp"
#include "powdem/control/stop_criteria.hpp"
#include "powdem/control/strain_rate_control.hpp"
#include "powdem/control/tapered_rate.hpp"
#include "powdem/control/tensile_failure.hpp"
#include "powdem/core/error.hpp"

namespace powdem {

/// Compaction path.
enum class CompactionPath { isostatic, closed_die };
/// Unloading of a closed-die compact: Eq. 22 or Eq. 23 (an isostatic compact unloads isostatically).
enum class DieUnloading { proportional, non_proportional };
/// The kind of each stage of the protocol.
enum class ProtocolPhase { gas, compaction, unloading, settle, tension };
/// How the compaction above the gas phase sets its rate: one constant rate, or the inertial
/// number (InertialNumberRate: approach_rate through jamming, up to strain_rate far above it).
enum class CompactionControl { constant_rate, inertial_number };

/// The protocol's inputs. The defaults are the fast protocol the library's tests use (a constant
/// rate after a gas phase at 10 x, Eq. 23's second phase slow). docs/validation.md's record uses
/// the quasi-static one, powdem-compact's defaults: CompactionControl::inertial_number with
/// I* = 1e-3, an approach rate within the impact bound, gas_rate_factor = 1 and
/// AxialSecondPhase::capped (docs/theory.md section 8). At the defaults, contacts yield in the gas.
struct CompactionProtocolParameters {
    CompactionPath path = CompactionPath::isostatic;
    DieUnloading die_unloading = DieUnloading::proportional;
    double strain_rate = 300;        ///< |L_ii| of compaction (inertial_number: its cap), unloading and tension, 1/s
    CompactionControl compaction_control = CompactionControl::constant_rate;
    double inertial_number = 1e-3;   ///< inertial_number control: the target I* of the compaction
    double approach_rate = 30;       ///< inertial_number control: the slowest rate (where I* cannot be met), 1/s
    double initial_density = 0.35;   ///< of the packing: a gas phase runs only if gas_density is above it
    double gas_density = 0.55;       ///< the fast, contact-free phase ends here
    double gas_rate_factor = 10;     ///< how much faster the gas phase runs (1: no gas phase)
    double relative_density = 0.80;  ///< D0
    double final_rate_factor = 0.01; ///< the taper's slowest rate over strain_rate (also the tension's)
    double eq23_slow_fraction = 0.05;  ///< Eq. 23: x3's rate in the second phase over e0 ("very slowly")
    AxialSecondPhase eq23_second_phase = AxialSecondPhase::slow;
    double jamming_pressure = 0;     ///< Pa: CompactionMarks::jamming_density is the D where P first reaches it (0: not recorded)
    std::uint64_t settle_steps = 1000;
    std::uint64_t max_steps = 50'000'000;  ///< per stage; reaching it is an error
    std::uint64_t observe_every = 0;       ///< 0: 500 (gas), 200 (compaction), 20 after
    double tension_threshold_fraction = 1e-6;  ///< a tensile minimum counts once deeper than this x P0 ...
    double settle_range_factor = 2;            ///< ... and than this x the pressure range of the hold
    TensileFailureParameters tension;
};

/// Marks of the compaction and the quasi-static extrema per phase (from the observations).
struct CompactionMarks {
    double jamming_density = -1;        ///< D of the first observation with P >= jamming_pressure
    double jamming_coordination = -1;   ///< Z there
    double first_plastic_density = -1;  ///< D of the first observation with a plastic contact
    double half_plastic_density = -1;   ///< D where half the contacts are plastic
    QuasiStaticExtrema compaction_above_rcp;   ///< compaction rows above random close packing
    QuasiStaticExtrema unloading_above_tenth;  ///< unloading rows with P >= 0.1 P0
    QuasiStaticExtrema unloading_tapered;      ///< unloading rows with 0.01 P0 <= P < 0.1 P0
};

/// Everything the protocol knows beyond the simulation: plain data, for checkpoints.
struct CompactionProtocolState {
    PackingSnapshot at_d0;       ///< after the adhesion switch
    PackingSnapshot unloaded;    ///< at zero mean pressure
    double pressure_settled = 0; ///< P at the end of the settle hold
    NonProportionalUnloadingState eq23;
    SettleHoldState settle;
    TensileFailureState tension;
    CompactionMarks marks;
};

/// The protocol for one Simulation type. Builds its stages once; they refer to this object, so it
/// is neither copied nor moved.
template <class Sim>
class CompactionProtocol {
public:
    using T = typename Sim::scalar_type;

    /// \param unloading_species the table switched in at D0 (the one with w); none: no switch
    explicit CompactionProtocol(const CompactionProtocolParameters& p, std::optional<SpeciesTable<T>> unloading_species = {})
        : p_(p), species_(std::move(unloading_species)), iso_(IsostaticRate<T>{}, p.strain_rate, 1, p.final_rate_factor),
          eq22_(ProportionalUnloading<T>(T(p.strain_rate)), p.strain_rate, 1, p.final_rate_factor),
          eq23_(NonProportionalUnloading<T>(T(p.strain_rate), T(p.eq23_slow_fraction), p.eq23_second_phase), p.strain_rate, 1, p.final_rate_factor),
          pull_(IsostaticRate<T>{}, p.strain_rate, 1, p.final_rate_factor, -1), tension_(p.tension) {
        (void)require_in_range("relative_density", p.relative_density, p.gas_density, Bound::open, 1.0, Bound::open);
        (void)require_in_range("gas_rate_factor", p.gas_rate_factor, 1.0, Bound::closed, 1e6, Bound::closed);
        settle_.steps = p.settle_steps;
        stages_.reserve(5);
        const bool die = p.path == CompactionPath::closed_die;
        auto load = [die](double rate) { return die ? closed_die(T(rate)) : isostatic(T(rate)); };
        if (p.gas_rate_factor != 1 && p.gas_density > p.initial_density) {
            add(ProtocolPhase::gas, "gas", load(-p.strain_rate * p.gas_rate_factor), ReachRelativeDensity<double>(p.gas_density));
        }
        if (p.compaction_control == CompactionControl::inertial_number) {
            (void)require_in_range("approach_rate", p.approach_rate, 0.0, Bound::open, p.strain_rate, Bound::closed);
            if (die) {
                add(ProtocolPhase::compaction, "compaction", InertialNumberRate(ClosedDieRate<T>{}, p.inertial_number, p.approach_rate, p.strain_rate),
                    ReachRelativeDensity<double>(p.relative_density));
            } else {
                add(ProtocolPhase::compaction, "compaction", InertialNumberRate(IsostaticRate<T>{}, p.inertial_number, p.approach_rate, p.strain_rate),
                    ReachRelativeDensity<double>(p.relative_density));
            }
        } else {
            add(ProtocolPhase::compaction, "compaction", load(-p.strain_rate), ReachRelativeDensity<double>(p.relative_density));
        }
        Stage<Sim>& unload = add(ProtocolPhase::unloading, "unloading", [this, die](const Sim& sim) -> Matrix3<T> {
            if (!die) return iso_(sim);
            return p_.die_unloading == DieUnloading::proportional ? eq22_(sim) : eq23_(sim);  // Eq. 22 / Eq. 23
        }, ReachZeroStress<T>{});
        unload.on_begin = [this](Sim& sim) { switch_at_d0(sim); };
        unload.on_end = [this](const Sim& sim) { s_.unloaded = take_snapshot(sim); };
        if (die) return;
        Stage<Sim>& hold = add(ProtocolPhase::settle, "settle", [](const Sim&) { return Matrix3<T>::Zero().eval(); },
                               [this](const Sim& sim) { return settle_(sim); });
        hold.on_begin = [this](Sim&) { settle_.restore({}); };
        hold.on_end = [this](const Sim& sim) {
            s_.pressure_settled = double(sim.mean_pressure());
            tension_.begin(std::max(p_.settle_range_factor * settle_.pressure_range(), p_.tension_threshold_fraction * p0()),
                           s_.unloaded.statistics.coordination, s_.unloaded.volume);
        };
        // At the slow rate while |P| is small, faster in proportion to |P| above 0.1 final_rate_factor P0:
        // strongly adhesive compacts (pf up to 50 MPa) fail only after a few per cent of strain.
        add(ProtocolPhase::tension, "tension", [this](const Sim& sim) { return pull_(sim); },
            [this](const Sim& sim) { return tension_(sim); });
    }
    // (The tapers are built with a reference load of 1 Pa; the switch at D0 sets it to P0.)
    CompactionProtocol(const CompactionProtocol&) = delete;
    CompactionProtocol& operator=(const CompactionProtocol&) = delete;

    /// The stages, for run_stages().
    [[nodiscard]] std::span<Stage<Sim>> stages() noexcept { return stages_; }
    /// The kind of stage k.
    [[nodiscard]] ProtocolPhase phase(std::size_t k) const { return phases_.at(k); }
    /// Whether a state captured at `at` ran with the adhesive species table: from the unloading
    /// stage on once it was entered (its on_begin switches w; a state saved at D0 before it, such
    /// as a compacted state, is still dry). A restore builds the simulation with that table.
    [[nodiscard]] bool adhesive_at(const StagePosition& at) const {
        const ProtocolPhase p = phase(std::min(at.stage, phases_.size() - 1));
        return p > ProtocolPhase::unloading || (p == ProtocolPhase::unloading && at.entered);
    }
    [[nodiscard]] const CompactionProtocolParameters& parameters() const noexcept { return p_; }

    /// Updates the marks from an observation taken in stage k (call it from the observer).
    void record(const Observation& r, std::size_t k) {
        CompactionMarks& m = s_.marks;
        const ProtocolPhase ph = phase(k);
        if (ph == ProtocolPhase::gas || ph == ProtocolPhase::compaction) {
            if (r.contacts > r.elastic_contacts && m.first_plastic_density < 0) m.first_plastic_density = r.relative_density;
            if (p_.jamming_pressure > 0 && r.mean_pressure >= p_.jamming_pressure && m.jamming_density < 0) {
                m.jamming_density = r.relative_density;
                m.jamming_coordination = r.coordination;
            }
        }
        if (ph == ProtocolPhase::compaction) {
            if (r.contacts > 0 && r.elastic_contact_fraction < 0.5 && m.half_plastic_density < 0) m.half_plastic_density = r.relative_density;
            if (r.relative_density >= initial_relative_density<double>) m.compaction_above_rcp.add(r.indicators());
        }
        if (ph == ProtocolPhase::unloading) {
            // At P -> 0 every ratio to the load diverges whatever the rate: the last per cent is left out.
            if (r.mean_pressure >= 0.1 * p0()) m.unloading_above_tenth.add(r.indicators());
            else if (r.mean_pressure >= 0.01 * p0()) m.unloading_tapered.add(r.indicators());
        }
    }

    /// The mean pressure at D0 (0 before it).
    [[nodiscard]] double p0() const noexcept { return s_.at_d0.mean_pressure; }
    [[nodiscard]] const TensileFailure& tension() const noexcept { return tension_; }
    [[nodiscard]] const SettleHold& settle() const noexcept { return settle_; }

    /// The whole state as plain data; restore() continues from it with the same decisions.
    [[nodiscard]] CompactionProtocolState state() const {
        CompactionProtocolState s = s_;
        s.eq23 = eq23_.base.state();
        s.settle = settle_.state();
        s.tension = tension_.state();
        return s;
    }
    void restore(const CompactionProtocolState& s) {
        s_ = s;
        eq23_.base.restore(s.eq23);
        settle_.restore(s.settle);
        tension_.restore(s.tension);
        set_reference(s.at_d0.mean_pressure);
    }

private:
    template <class C, class S>
    Stage<Sim>& add(ProtocolPhase ph, std::string name, C controller, S stop) {
        const std::uint64_t every = p_.observe_every > 0 ? p_.observe_every
                                    : ph == ProtocolPhase::gas       ? 500
                                    : ph == ProtocolPhase::compaction ? 200
                                                                      : 20;
        phases_.push_back(ph);
        Stage<Sim>& st = stages_.emplace_back(std::move(name), std::move(controller), std::move(stop), every, p_.max_steps);
        st.step_limit_is_error = true;
        return st;
    }

    void set_reference(double p0) {
        if (!(p0 > 0)) return;  // before D0
        iso_.reference_load = eq22_.reference_load = eq23_.reference_load = pull_.reference_load = p0;
    }

    void switch_at_d0(Sim& sim) {
        if (species_) sim.replace_species(*species_);
        s_.at_d0 = take_snapshot(sim);
        if (!(p0() > 0)) {
            throw std::runtime_error("the compact carries no load at D0 = " + std::to_string(s_.at_d0.relative_density) +
                                     " (mean pressure " + std::to_string(p0()) + " Pa): nothing to unload");
        }
        set_reference(p0());
    }

    CompactionProtocolParameters p_;
    std::optional<SpeciesTable<T>> species_;
    TaperedRate<IsostaticRate<T>> iso_;
    TaperedRate<ProportionalUnloading<T>> eq22_;
    TaperedRate<NonProportionalUnloading<T>> eq23_;
    TaperedRate<IsostaticRate<T>> pull_;
    SettleHold settle_;
    TensileFailure tension_;
    CompactionProtocolState s_;
    std::vector<Stage<Sim>> stages_;
    std::vector<ProtocolPhase> phases_;
};

}  // namespace powdem
