#pragma once
// A long-double reference for asin(x) - x sqrt(1-x^2), shared by the contact tests.

#include <cmath>

namespace powdem_test {

// asin(x) - x sqrt(1-x^2) = (phi - sin phi) / 2 with phi = 2 asin(x) (the circular-segment area),
// summed from the alternating Taylor series of phi - sin phi in long double. Independent of the
// library's series in x; the largest term (phi^3/6 <= 5.2 at phi = pi) is within a factor 2 of the
// sum, so the result carries ~1e-18 relative error for every x in [0, 1].
inline long double segment_reference(long double x) {
    const long double phi = 2 * std::asin(x);
    long double term = phi, sum = 0;
    for (int k = 1; k <= 40; ++k) {
        term *= phi * phi / static_cast<long double>((2 * k) * (2 * k + 1));
        sum += (k % 2 == 1) ? term : -term;
    }
    return sum / 2;
}

}  // namespace powdem_test
