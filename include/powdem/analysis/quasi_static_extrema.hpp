#pragma once
/// \file
/// The worst quasi-static indicators over a phase of a run (docs/theory.md section 6).

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "powdem/analysis/quasi_static_indicators.hpp"

namespace powdem {

/// The largest unbalanced-force ratio, kinetic/elastic ratio and inertial number seen over the
/// observations added, and how many there were. Non-finite values (the inertial number at
/// P = 0 is infinite) are counted but do not enter the maxima: a ratio to a vanishing load says
/// nothing about the rate. Plain data: checkpoints store it as it is.
struct QuasiStaticExtrema {
    std::size_t observations = 0;
    double unbalanced_force_ratio = 0;
    double kinetic_energy_ratio = 0;
    double inertial_number = 0;

    /// Adds one observation's indicators.
    void add(const QuasiStaticIndicators<double>& q) noexcept {
        ++observations;
        if (std::isfinite(q.unbalanced_force_ratio)) unbalanced_force_ratio = std::max(unbalanced_force_ratio, q.unbalanced_force_ratio);
        if (std::isfinite(q.kinetic_elastic_ratio)) kinetic_energy_ratio = std::max(kinetic_energy_ratio, q.kinetic_elastic_ratio);
        if (std::isfinite(q.inertial_number)) inertial_number = std::max(inertial_number, q.inertial_number);
    }
};

}  // namespace powdem
