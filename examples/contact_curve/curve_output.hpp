#pragma once
// contact_curve's output files as text: contact_curve.csv (the driven path) and
// contact_curve_fig2.csv (Eq. 12 against Eq. 10), built in memory so that they are written only
// once whole and finite (contact_curve.cpp writes them with powdem::write_file_atomically), and
// the check that finds the first number of a curve that is not finite.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "powdem/contact/law_test_harness.hpp"
#include "powdem/contact/mesarovic_johnson.hpp"
#include "powdem/contact/normal_response.hpp"
#include "powdem/tools/strict_number.hpp"

namespace contact_curve {

// One point of the driven path: the law's answer and the --path segment it belongs to.
struct Row {
    powdem::harness::LawSample<double> sample;
    int segment;
};

// A CSV is built in memory and written only once it is whole and finite, by
// powdem::write_file_atomically: a failed or killed run leaves the previous file or none.
inline std::ostringstream begin_csv(const char* header) {
    std::ostringstream out;
    out.precision(std::numeric_limits<double>::max_digits10);
    out << header << '\n';
    return out;
}

// Where the curve holds a number that is not finite, e.g. "path point 12 (segment 2, h = 1e-05 m):
// N/N0 = +inf"; empty if every number is finite.
inline std::string first_non_finite(const std::vector<Row>& rows, double h0, double n0, double a0) {
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const auto& r = rows[i].sample;
        const std::pair<const char*, double> values[] = {{"h", r.overlap},          {"N", r.force},
                                                         {"a", r.contact_radius},   {"h/h0", r.overlap / h0},
                                                         {"N/N0", r.force / n0},    {"x = a/a0", r.contact_radius / a0}};
        for (const auto& [name, v] : values) {
            if (std::isfinite(v)) continue;
            return "path point " + std::to_string(i + 1) + " (segment " + std::to_string(rows[i].segment) + ", h = " +
                   powdem::format_readable(r.overlap) + " m): " + name + " = " + powdem::format_readable(v);
        }
    }
    return {};
}

inline std::string contact_csv(const std::vector<Row>& rows, double h0, double n0, double a0) {
    auto out = begin_csv("h,N,a,state,h_over_h0,N_over_N0,x,segment");
    for (const auto& [r, segment] : rows) {
        out << r.overlap << ',' << r.force << ',' << r.contact_radius << ',' << powdem::to_string(r.state) << ','
            << r.overlap / h0 << ',' << r.force / n0 << ',' << r.contact_radius / a0 << ',' << segment << '\n';
    }
    return out.str();
}

// Fig. 2 (Eq. 12 against Eq. 10) for c = 0 and each c of --fig2-c, each curve down to its snap.
inline std::string fig2_csv(std::vector<double> cs, int points) {
    auto out = begin_csv("c,x,hu_over_hu0,N_over_N0,snap");
    if (std::find(cs.begin(), cs.end(), 0.0) == cs.end()) cs.insert(cs.begin(), 0.0);  // cohesionless reference
    for (const double c : cs) {
        const auto curve = powdem::normalised_unloading_curve(c, points);
        for (const auto& p : curve) {
            if (!std::isfinite(p.radius_ratio + p.recovered_ratio + p.load_ratio)) {
                throw std::runtime_error("the Fig. 2 curve of c = " + powdem::format_readable(c) + " is not finite at x = " +
                                         powdem::format_readable(p.radius_ratio) + "; nothing written");
            }
            out << c << ',' << p.radius_ratio << ',' << p.recovered_ratio << ',' << p.load_ratio << ','
                << (c > 0 && &p == &curve.back() ? 1 : 0) << '\n';  // the last point is the snap
        }
    }
    return out.str();
}

}  // namespace contact_curve
