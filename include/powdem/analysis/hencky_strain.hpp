#pragma once
/// \file
/// The Lagrangian Hencky strain of a periodic cell relative to a reference cell.

#include <array>

#include <Eigen/Eigenvalues>

#include "powdem/core/types.hpp"

namespace powdem {

/// Lagrangian Hencky strain E = log(U) = (1/2) log(F^T F) of F = H H0^-1, extension positive,
/// as {xx, yy, zz, xy, xz, yz}. Exact for any path; for a diagonal path E_ii = ln(L_i / L_i0).
/// \param h  the cell matrix now (columns: the cell vectors)
/// \param h0 the reference cell matrix
[[nodiscard]] inline std::array<double, 6> hencky_strain(const Matrix3<double>& h, const Matrix3<double>& h0) {
    const Matrix3<double> f = h * h0.inverse();
    const Eigen::SelfAdjointEigenSolver<Matrix3<double>> eig(f.transpose() * f);
    const Matrix3<double> e =
        eig.eigenvectors() * eig.eigenvalues().array().log().matrix().asDiagonal() * eig.eigenvectors().transpose() / 2;
    return {e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(0, 2), e(1, 2)};
}

}  // namespace powdem
