#pragma once
/// \file
/// The stop criterion of isostatic tension (docs/theory.md section 8): the tensile failure
/// pressure pf is the most negative raw mean pressure once a smoothed pressure has passed its
/// minimum, with caps on the contact loss and the volume strain for packings that never fail.

#include <cmath>
#include <cstdint>
#include <string_view>

#include "powdem/control/stop_criteria.hpp"
#include "powdem/core/error.hpp"

namespace powdem {

/// Why a tension stopped.
enum class TensileStop : int {
    running = 0,
    passed_minimum,     ///< the smoothed pressure passed its minimum and recovered to half of it
    contacts_lost,      ///< Z fell to contact_fraction x its reference
    volume_strain_cap,  ///< the volume strain reached its cap before a pressure minimum
};

/// The sentence a summary prints for a TensileStop.
[[nodiscard]] inline std::string_view to_string(TensileStop r) noexcept {
    switch (r) {
    case TensileStop::passed_minimum: return "the pressure passed its minimum";
    case TensileStop::contacts_lost: return "90 % of the contacts were lost";
    case TensileStop::volume_strain_cap: return "the volume strain cap was reached before a pressure minimum";
    default: return "";
    }
}

/// Parameters of TensileFailure.
struct TensileFailureParameters {
    double smoothing_steps = 100;    ///< of the smoothed pressure (the raw one fluctuates by ~10 Pa near 0)
    double contact_fraction = 0.1;   ///< stop when Z <= this x reference coordination
    double volume_strain_cap = 0.03; ///< stop when ln(V / V_ref) exceeds it
};

/// The plain-data state of a TensileFailure: its references, both trackers, the state at the
/// raw minimum and the stop reason.
struct TensileFailureState {
    double threshold = 0;               ///< Pa: a smoothed minimum counts once deeper than -threshold
    double reference_coordination = 0;  ///< Z when the tension began
    double reference_volume = 1;        ///< V when the tension began, m^3
    PressureMinimumState<double> raw, smoothed;
    double density_at_failure = -1, coordination_at_failure = -1;
    TensileStop reason = TensileStop::running;
};

/// Stops a tension once the pressure smoothed over smoothing_steps has passed its own minimum
/// (deeper than threshold) and recovered to half of it; pf is read from the raw pressure, tracked
/// from the first step the smoothed pressure is below -threshold. Caps: Z <= contact_fraction x
/// Z_ref, or ln(V / V_ref) > volume_strain_cap. Needs sim.cell().volume() besides a SimulationView.
class TensileFailure {
public:
    using state_type = TensileFailureState;

    explicit TensileFailure(TensileFailureParameters p = {}) : p_(p) {
        raw_.smoothing_steps = 1;
        smooth_.smoothing_steps = require_in_range("smoothing_steps", p.smoothing_steps, 1.0, Bound::closed, 1e9, Bound::closed);
        (void)require_in_range("contact_fraction", p.contact_fraction, 0.0, Bound::closed, 1.0, Bound::open);
        (void)require_positive("volume_strain_cap", p.volume_strain_cap);
    }

    /// Starts a tension from the current references (resets the trackers).
    void begin(double threshold, double reference_coordination, double reference_volume) {
        state_type s;
        s.threshold = require_non_negative("threshold", threshold);
        s.reference_coordination = require_non_negative("reference_coordination", reference_coordination);
        s.reference_volume = require_positive("reference_volume", reference_volume);
        restore(s);
    }

    /// Tracks this step's pressure; true once the tension is over (reason() says why).
    template <class Sim>
    bool operator()(const Sim& sim) {
        const bool passed = smooth_(sim);
        if (smooth_.smoothed < -smooth_.threshold) raw_(sim);
        if (raw_.minimum_step == sim.step_count()) {
            density_ = double(sim.relative_density());
            coordination_ = double(sim.coordination());
        }
        if (passed) reason_ = TensileStop::passed_minimum;
        else if (sim.coordination() <= p_.contact_fraction * reference_coordination_) reason_ = TensileStop::contacts_lost;
        else if (std::log(double(sim.cell().volume()) / reference_volume_) > p_.volume_strain_cap) reason_ = TensileStop::volume_strain_cap;
        return reason_ != TensileStop::running;
    }

    /// pf, Pa (>= 0): minus the most negative raw pressure accepted.
    [[nodiscard]] double failure_pressure() const noexcept { return raw_.minimum < 0 ? -raw_.minimum : 0.0; }
    [[nodiscard]] std::uint64_t failure_step() const noexcept { return raw_.minimum_step; }
    [[nodiscard]] double density_at_failure() const noexcept { return density_; }          ///< -1: none
    [[nodiscard]] double coordination_at_failure() const noexcept { return coordination_; }  ///< -1: none
    [[nodiscard]] TensileStop reason() const noexcept { return reason_; }
    [[nodiscard]] const TensileFailureParameters& parameters() const noexcept { return p_; }

    [[nodiscard]] state_type state() const noexcept {
        return {smooth_.threshold, reference_coordination_, reference_volume_, raw_.state(), smooth_.state(), density_, coordination_, reason_};
    }
    void restore(const state_type& s) {
        smooth_.threshold = s.threshold;
        reference_coordination_ = s.reference_coordination;
        reference_volume_ = s.reference_volume;
        raw_.restore(s.raw);
        smooth_.restore(s.smoothed);
        density_ = s.density_at_failure;
        coordination_ = s.coordination_at_failure;
        reason_ = s.reason;
    }

private:
    TensileFailureParameters p_;
    PassPressureMinimum<double> raw_, smooth_;
    double reference_coordination_ = 0, reference_volume_ = 1;
    double density_ = -1, coordination_ = -1;
    TensileStop reason_ = TensileStop::running;
};

}  // namespace powdem
