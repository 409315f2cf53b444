#pragma once
/// \file
/// A compaction rate set by the inertial number (docs/theory.md section 8, "quasi-static
/// compaction"): slow where the packing jams and its static pressure is small, fast far above
/// jamming, so that the compacted state does not depend on one fixed rate.

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// A Controller that sets its base controller's `rate` member each step to
///   -clamp(I* sqrt(max(P, 0) / rho) / d, min_rate, max_rate)
/// (negative: it compacts), with P the mean pressure, rho the solid density of the packing as
/// computed (mass over solid volume: with mass upscaling, the scaled one) and d the mean diameter.
/// The inertial number I = eps_dot d sqrt(rho / P) then stays at or below I* wherever the rate is
/// above min_rate. In a granular gas the pressure is collisional, P ~ rho (eps_dot d)^2, so I is of
/// order 1 at any rate and the rate falls to min_rate: min_rate is the approach to jamming, and
/// I* sets how quasi-static the compaction is once the packing carries a static load.
/// rho and d are read from the simulation on the first call (they do not change during a run).
/// \tparam Base a controller with a public `rate` member (IsostaticRate, ClosedDieRate)
template <class Base>
struct InertialNumberRate {
    Base base;
    double inertial_number = 1e-3;  ///< I*, the target inertial number, > 0
    double min_rate = 1;            ///< 1/s, the rate where I* cannot be met (a gas, jamming), > 0
    double max_rate = 300;          ///< 1/s, the cap far above jamming, >= min_rate

    InertialNumberRate(Base b, double target_inertial_number, double slowest_rate, double fastest_rate)
        : base(std::move(b)), inertial_number(require_positive("inertial_number", target_inertial_number)),
          min_rate(require_positive("min_rate", slowest_rate)),
          max_rate(require_in_range("max_rate", fastest_rate, slowest_rate, Bound::closed,
                                    std::numeric_limits<double>::infinity(), Bound::open)) {}

    /// The rate (> 0, a magnitude) at a mean pressure P (Pa).
    [[nodiscard]] double rate_at(double pressure) const noexcept {
        const double free_rate = inertial_number * std::sqrt(std::max(pressure, 0.0) / density_) / diameter_;
        return std::clamp(free_rate, min_rate, max_rate);
    }

    template <class Sim>
    Matrix3<typename Sim::scalar_type> operator()(const Sim& sim) {
        if (!(diameter_ > 0)) measure(sim);
        using R = std::remove_cvref_t<decltype(base.rate)>;
        base.rate = R(-rate_at(double(sim.mean_pressure())));
        return base(sim);
    }

private:
    template <class Sim>
    void measure(const Sim& sim) {
        const auto& p = sim.particles();
        double mass = 0, diameter = 0;
        for (std::size_t i = 0; i < p.size(); ++i) {
            mass += double(p.mass[i]);
            diameter += 2 * double(p.radius[i]);
        }
        diameter_ = diameter / double(p.size());
        density_ = mass / double(p.solid_volume());
    }
    double diameter_ = 0;
    double density_ = 0;
};

}  // namespace powdem
