// A contact curve holding a number that is not finite (examples/contact_curve/curve_output.hpp):
// contact_curve refuses to write such a curve and says where the first bad number is. No input
// within the documented ranges produces one (tests/examples/check_contact_curve.py range-ends),
// so the fault is injected here, into the rows the law would have returned.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "../../examples/contact_curve/curve_output.hpp"

namespace {

using contact_curve::Row;

std::vector<Row> finite_rows() {
    std::vector<Row> rows;
    for (int i = 0; i < 5; ++i) {
        Row r{};
        r.sample.overlap = (i + 1) / 1e6;  // correctly rounded: prints as 1e-06 ... 5e-06
        r.sample.force = 0.5 * (i + 1);
        r.sample.contact_radius = 2 * (i + 1) / 1e6;
        r.segment = i < 2 ? 1 : 2;
        rows.push_back(r);
    }
    return rows;
}

}  // namespace

TEST_CASE("a finite contact curve has no non-finite number", "[faults]") {
    const auto rows = finite_rows();
    const std::string where = contact_curve::first_non_finite(rows, 1e-6, 1.0, 1e-6);
    INFO(where);
    REQUIRE(where.empty());
}

TEST_CASE("the first non-finite number of a contact curve is named by path point, segment and quantity", "[faults]") {
    auto rows = finite_rows();
    rows[3].sample.force = std::numeric_limits<double>::infinity();
    rows[4].sample.contact_radius = std::numeric_limits<double>::quiet_NaN();  // later: not the one reported
    const std::string where = contact_curve::first_non_finite(rows, 1e-6, 1.0, 1e-6);
    INFO(where);
    REQUIRE(where == "path point 4 (segment 2, h = 4e-06 m): N = +inf");

    rows[3].sample.force = 1.0;
    const std::string next = contact_curve::first_non_finite(rows, 1e-6, 1.0, 1e-6);
    INFO(next);
    REQUIRE(next == "path point 5 (segment 2, h = 5e-06 m): a = nan");
}

TEST_CASE("a reference that makes a normalised column non-finite is found too", "[faults]") {
    const auto rows = finite_rows();
    // N0 = 0 (a reference with no load): N/N0 is +inf at the first point with a load.
    const std::string where = contact_curve::first_non_finite(rows, 1e-6, 0.0, 1e-6);
    INFO(where);
    REQUIRE(where == "path point 1 (segment 1, h = 1e-06 m): N/N0 = +inf");
}
