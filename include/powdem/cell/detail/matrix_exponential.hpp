#pragma once
// exp(A) - I for a 3x3 matrix, accurate when A is tiny (a velocity gradient times a time step,
// often 1e-10 or less): forming I + (...) first would round the increment away.

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "powdem/core/types.hpp"

namespace powdem::detail {

// ||a||_inf, NaN if an entry is NaN. Plain loops: the rowwise Eigen expression instantiated some
// fifty Eigen functions for this one line (benchmarks/compile_time/RESULTS.md).
template <Real T>
T max_abs_row_sum(const Matrix3<T>& a) noexcept {
    T largest = T(0);
    for (int r = 0; r < 3; ++r) {
        const T row = std::abs(a(r, 0)) + std::abs(a(r, 1)) + std::abs(a(r, 2));
        if (std::isnan(row)) return row;
        largest = std::max(largest, row);
    }
    return largest;
}

// Returns exp(a) - I. Diagonal input: exact per entry via expm1. Otherwise scaling and squaring:
// Taylor series of exp(a / 2^s) - I with ||a / 2^s||_inf <= 1/2, then s times
// E <- 2E + E^2, which is (I + E)^2 - I without ever adding the identity. A nilpotent a (simple
// shear, a^2 = 0) terminates the series after one term, giving exactly a.
template <Real T>
Matrix3<T> expm1(const Matrix3<T>& a) noexcept {
    const bool diagonal = a(0, 1) == T(0) && a(0, 2) == T(0) && a(1, 0) == T(0) && a(1, 2) == T(0) &&
                          a(2, 0) == T(0) && a(2, 1) == T(0);
    if (diagonal) {
        Matrix3<T> e = Matrix3<T>::Zero();
        for (int k = 0; k < 3; ++k) e(k, k) = std::expm1(a(k, k));
        return e;
    }
    const T norm = max_abs_row_sum(a);
    if (!std::isfinite(norm)) return Matrix3<T>::Constant(std::numeric_limits<T>::quiet_NaN());
    int squarings = 0;
    T scale = T(1);
    // 64 squarings cover norms up to 2^63; beyond that exp overflows anyway.
    while (norm * scale > T(0.5) && squarings < 64) {
        scale /= T(2);
        ++squarings;
    }
    const Matrix3<T> scaled = a * scale;
    Matrix3<T> term = scaled;
    Matrix3<T> sum = scaled;
    // ||scaled|| <= 1/2, so term k is below 2^-k / k!: 30 terms reach any precision.
    for (int k = 2; k <= 30; ++k) {
        term = term * scaled;  // products evaluate into a temporary first: no aliasing
        term /= T(k);
        const T term_norm = max_abs_row_sum(term);
        sum += term;
        if (term_norm <= std::numeric_limits<T>::epsilon() * max_abs_row_sum(sum)) break;
    }
    for (int i = 0; i < squarings; ++i) {  // E <- 2E + E^2, in the simplest Eigen operations
        const Matrix3<T> square = sum * sum;
        sum *= T(2);
        sum += square;
    }
    return sum;
}

}  // namespace powdem::detail
