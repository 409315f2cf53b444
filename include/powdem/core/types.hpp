#pragma once
// Scalar concept and the small fixed-size Eigen types used everywhere in powdem.

#include <concepts>

#include <Eigen/Core>

namespace powdem {

// Every template in powdem is generic over the floating-point type (float, double, long double).
template <class T>
concept Real = std::floating_point<T>;

template <Real T>
using Vector3 = Eigen::Matrix<T, 3, 1>;

template <Real T>
using Matrix3 = Eigen::Matrix<T, 3, 3>;

// a x b, with the arithmetic of Eigen's cross(). That one lives in <Eigen/Geometry>, and parsing
// it cost every unit that builds a Simulation 0.2 s (benchmarks/compile_time/RESULTS.md).
template <Real T>
[[nodiscard]] Vector3<T> cross(const Vector3<T>& a, const Vector3<T>& b) noexcept {
    return Vector3<T>(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]);
}

// A per-contact history that holds nothing. Laws that need no memory declare it, and
// [[no_unique_address]] members of this type cost no storage.
struct NoHistory {
    friend constexpr bool operator==(NoHistory, NoHistory) noexcept { return true; }
};

}  // namespace powdem
