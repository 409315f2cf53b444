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

// A per-contact history that holds nothing. Laws that need no memory declare it, and
// [[no_unique_address]] members of this type cost no storage.
struct NoHistory {
    friend constexpr bool operator==(NoHistory, NoHistory) noexcept { return true; }
};

}  // namespace powdem
