// elastic_fraction_at_density: the never-yielded contact fraction read off a compaction's history.

#include <catch2/catch.hpp>

#include <vector>

#include "powdem/analysis/compaction_onset.hpp"

using namespace powdem;

namespace {
Observation row(std::uint32_t stage, double d, double elastic) {
    Observation r;
    r.stage = stage;
    r.relative_density = d;
    r.elastic_contact_fraction = elastic;
    return r;
}
}  // namespace

TEST_CASE("elastic_fraction_at_density interpolates within one stage and says when it cannot", "[analysis]") {
    // Proves: linear interpolation between the bracketing rows of the given stage (exact for these
    // binary fractions up to one rounding); rows of other stages are ignored even when they bracket
    // the density; a density below the stage's first row or above its last gives none; a row exactly
    // at the density gives its own value.
    const std::vector<Observation> rows = {row(1, 0.50, 1.0), row(2, 0.55, 1.0), row(2, 0.60, 0.5), row(2, 0.70, 0.25),
                                           row(3, 0.65, 0.9), row(3, 0.80, 0.0)};
    CHECK(elastic_fraction_at_density(rows, 2, 0.575).value() == Approx(0.75).epsilon(1e-14));
    CHECK(elastic_fraction_at_density(rows, 2, 0.65).value() == Approx(0.375).epsilon(1e-14));
    CHECK(elastic_fraction_at_density(rows, 2, 0.60).value() == 0.5);
    CHECK_FALSE(elastic_fraction_at_density(rows, 2, 0.75).has_value());  // stage 2 ends at 0.70 (stage 3 goes on)
    CHECK_FALSE(elastic_fraction_at_density(rows, 2, 0.52).has_value());  // below stage 2's first row (stage 1 has it)
    CHECK_FALSE(elastic_fraction_at_density(rows, 4, 0.60).has_value());  // no such stage
}
