#pragma once
// Stop criteria of the loading paths (docs/theory.md section 8): callables `bool (const Sim&)`,
// evaluated after every step. Stateful ones track an extremum.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

// Compaction reaches the target relative density.
template <Real T>
struct ReachRelativeDensity {
    T target;
    explicit ReachRelativeDensity(T d) : target(require_in_range("relative_density", d, T(0), Bound::open, T(1), Bound::open)) {}
    template <class Sim>
    bool operator()(const Sim& sim) const { return sim.relative_density() >= target; }
};

// Unloading ends at zero mean pressure (or the chosen component, 0..2; -1 the mean).
template <Real T>
struct ReachZeroStress {
    int component = -1;
    template <class Sim>
    bool operator()(const Sim& sim) const {
        const T s = component < 0 ? sim.mean_pressure() : sim.stress()(component, component);
        return s <= T(0);
    }
};

// Tension: the mean pressure passes through its (most negative) extremum, the tensile failure
// pressure pf. Stops once the pressure has recovered to recovered_fraction x the extremum after it
// (the contacts have collapsed and the packing no longer carries tension).
// Tracks the extremum of an exponentially smoothed pressure (smoothing_steps, 1: raw) and only
// accepts one deeper than threshold (Pa): at the start of a slow tension the raw pressure
// fluctuates around zero by far more than it has yet gone negative.
/// The plain-data state of a PassPressureMinimum (what a checkpoint stores).
template <Real T>
struct PressureMinimumState {
    T minimum = T(0);             ///< the most negative (smoothed) pressure accepted so far, Pa
    T smoothed = T(0);            ///< the exponentially smoothed pressure, Pa
    std::uint64_t minimum_step = 0;
    std::uint8_t started = 0;     ///< 1 once the pressure went negative (a byte: see require_flag)
};

template <Real T>
struct PassPressureMinimum {
    using state_type = PressureMinimumState<T>;
    T recovered_fraction = T(0.5);
    T threshold = T(0);
    T smoothing_steps = T(1);
    T minimum = T(0);
    T smoothed = T(0);
    std::uint64_t minimum_step = 0;
    bool started = false;
    template <class Sim>
    bool operator()(const Sim& sim) {
        const T p = sim.mean_pressure();
        smoothed = started ? smoothed + (p - smoothed) / std::max(smoothing_steps, T(1)) : p;
        started = true;
        if (smoothed < minimum) {
            minimum = smoothed;
            minimum_step = sim.step_count();
        }
        return minimum < -threshold && smoothed > recovered_fraction * minimum;
    }
    [[nodiscard]] T failure_pressure() const noexcept { return -minimum; }
    /// The tracked state as plain data.
    [[nodiscard]] state_type state() const noexcept { return {minimum, smoothed, minimum_step, started}; }
    /// Continues from a state() of an earlier run: the same decisions follow.
    void restore(const state_type& s) {
        minimum = s.minimum;
        smoothed = s.smoothed;
        minimum_step = s.minimum_step;
        started = require_flag("PressureMinimumState::started", s.started);
    }
};

// Loss of contacts: coordination below fraction x its reference value.
template <Real T>
struct LoseContacts {
    T reference_coordination;
    T fraction;
    LoseContacts(T reference, T f)
        : reference_coordination(require_non_negative("reference_coordination", reference)),
          fraction(require_in_range("fraction", f, T(0), Bound::open, T(1), Bound::open)) {}
    template <class Sim>
    bool operator()(const Sim& sim) const { return sim.coordination() <= fraction * reference_coordination; }
};

}  // namespace powdem
