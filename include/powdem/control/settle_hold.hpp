#pragma once
/// \file
/// A stop criterion for a hold: a fixed number of steps, recording the range of the mean
/// pressure over its second half.

#include <algorithm>
#include <cstdint>

namespace powdem {

/// The plain-data state of a SettleHold.
struct SettleHoldState {
    std::uint64_t steps = 0;        ///< steps of the hold so far
    double pressure_min = 1e300;    ///< over the second half, Pa
    double pressure_max = -1e300;
};

/// Holds for `steps` steps (stop after the last), recording min and max of P over the steps
/// after the first half. Used with a zero velocity gradient after unloading: with strong
/// adhesion the snap cascade at P = 0 overshoots to a tension of kPa that relaxes over a few
/// hundred steps, and the range over the hold's second half measures how much the settled
/// packing still rings (what a tensile minimum must exceed to count).
struct SettleHold {
    using state_type = SettleHoldState;
    std::uint64_t steps = 1000;
    state_type s;

    /// Counts this step; true on the last step of the hold.
    template <class Sim>
    bool operator()(const Sim& sim) {
        ++s.steps;
        if (s.steps > steps / 2) {
            const double p = double(sim.mean_pressure());
            s.pressure_min = std::min(s.pressure_min, p);
            s.pressure_max = std::max(s.pressure_max, p);
        }
        return s.steps >= steps;
    }
    /// max - min of P over the second half (negative before any such step).
    [[nodiscard]] double pressure_range() const noexcept { return s.pressure_max - s.pressure_min; }
    [[nodiscard]] state_type state() const noexcept { return s; }
    void restore(const state_type& st) noexcept { s = st; }
};

}  // namespace powdem
