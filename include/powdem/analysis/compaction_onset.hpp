#pragma once
/// \file
/// Readings of a compaction's history near jamming (docs/theory.md section 8, "quasi-static
/// compaction"): the fraction of contacts that never yielded at a given relative density.

#include <cstdint>
#include <optional>
#include <span>

#include "powdem/analysis/observation.hpp"

namespace powdem {

/// The never-yielded (elastic) contact fraction at relative density `density`, interpolated
/// linearly between the two observations of stage `stage` that bracket it (the compaction's D
/// grows monotonically). None if that stage's observations do not reach `density` or start above it.
[[nodiscard]] inline std::optional<double> elastic_fraction_at_density(std::span<const Observation> rows, std::uint32_t stage,
                                                                       double density) {
    const Observation* below = nullptr;
    for (const Observation& r : rows) {
        if (r.stage != stage) continue;
        if (r.relative_density >= density) {
            if (!below) return std::nullopt;
            const double span = r.relative_density - below->relative_density;
            const double t = span > 0 ? (density - below->relative_density) / span : 1.0;
            return below->elastic_contact_fraction + t * (r.elastic_contact_fraction - below->elastic_contact_fraction);
        }
        below = &r;
    }
    return std::nullopt;
}

}  // namespace powdem
