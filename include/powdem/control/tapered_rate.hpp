#pragma once
/// \file
/// The tapered rate of unloading and tension (docs/theory.md section 8): the full rate while the
/// load is large, then in proportion to the load near zero, so that the packing stays quasi-static
/// where every ratio to the load diverges.

#include <algorithm>
#include <type_traits>

#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// A Controller that sets its base controller's `rate` member each step to
///   full_rate x clamp(load / (taper_start x reference_load), final_fraction, 1),
/// load = sign x P (sign +1: unloading from a compressive P0; -1: tension, load -P), and returns
/// base(sim). With taper_start = 0.1 the rate is full above 0.1 P0 and falls in proportion to the
/// load down to final_fraction x full_rate. The arithmetic is in double; the base sees the rate
/// in its own scalar type. State: the base's (e.g. NonProportionalUnloading's phase).
/// \tparam Base a controller with a public `rate` member (IsostaticRate, ProportionalUnloading,
///              NonProportionalUnloading)
template <class Base>
struct TaperedRate {
    Base base;
    double full_rate = 0;       ///< 1/s, > 0
    double reference_load = 0;  ///< Pa, the load the taper is relative to (P0), > 0
    double final_fraction = 1;  ///< the slowest rate over the full one, in (0, 1]
    double taper_start = 0.1;   ///< the taper begins below this fraction of reference_load
    double sign = 1;            ///< +1: load = P (unloading); -1: load = -P (tension)

    TaperedRate(Base b, double rate, double reference, double final_rate_fraction, double load_sign = 1)
        : base(std::move(b)), full_rate(require_positive("full_rate", rate)),
          reference_load(require_positive("reference_load", reference)),
          final_fraction(require_in_range("final_fraction", final_rate_fraction, 0.0, Bound::open, 1.0, Bound::closed)),
          sign(load_sign) {
        if (sign != 1 && sign != -1) throw invalid_parameter("powdem: sign = " + std::to_string(sign) + " must be +1 or -1");
    }

    /// The rate fraction at a load (Pa): in [final_fraction, 1].
    [[nodiscard]] double fraction(double load) const noexcept {
        return std::clamp(load / (taper_start * reference_load), final_fraction, 1.0);
    }

    template <class Sim>
    Matrix3<typename Sim::scalar_type> operator()(const Sim& sim) {
        using R = std::remove_cvref_t<decltype(base.rate)>;
        base.rate = R(full_rate * fraction(sign * double(sim.mean_pressure())));
        return base(sim);
    }
};

}  // namespace powdem
