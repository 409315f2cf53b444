#pragma once
// The triply periodic parallelepiped of docs/theory.md section 6: cell matrix, fractional coordinates,
// wrapping, minimum image and the cutoff a cell can host.
//
// Notation. H is the 3x3 cell matrix whose columns a_0, a_1, a_2 are the edge vectors; the
// primary cell is { H s : s in [0,1)^3 } with its corner at the origin. A Cartesian point x has
// fractional coordinates s = H^-1 x. Lattice vectors are H n, n integer. The perpendicular width
// w_k is the distance between the two faces not containing a_k: w_k = V / |a_l x a_m| =
// 1 / |row k of H^-1|.
//
// Minimum-image guarantee. rounded_image(dx) = dx - H round(H^-1 dx) is cheap but, in a strongly
// skewed cell, not always the shortest image. It is exact whenever its result is shorter than
// w_min / 2:
//   * if the shortest image r* has |r*| < w_min/2, its fractional coordinates obey
//     |s*_k| <= |r*| / w_k < 1/2, so r* is the one image in the rounded box and rounding finds it;
//   * any non-zero lattice vector has length >= w_min (its projection on the normal of some face
//     pair is a non-zero multiple of that width), so an image shorter than w_min/2 is unique.
// Hence, for a cutoff below w_min/2 (what fits() checks), "the pair is within the cutoff" is
// decided exactly by rounded_image, each pair has at most one image within the cutoff, and no
// particle sees its own image. minimum_image() is exact for any dx: it falls back to a bounded
// search when the rounded image is not provably the shortest.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/LU>

#include "powdem/cell/detail/round_nearest.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

// Outcome of changing a cell in a loop that must not throw; the driver turns a failure into an
// error naming the step.
enum class CellStatus {
    ok,
    non_finite,           // an entry of the new cell matrix (or of the increment) is NaN or inf
    non_positive_volume,  // det H <= 0: the cell was inverted or collapsed
};

constexpr std::string_view to_string(CellStatus status) noexcept {
    switch (status) {
        case CellStatus::ok: return "ok";
        case CellStatus::non_finite: return "cell matrix is not finite";
        case CellStatus::non_positive_volume: return "cell matrix has a non-positive determinant";
    }
    return "unknown cell status";
}

template <Real T>
class PeriodicCell {
public:
    using scalar_type = T;
    using vector_type = Vector3<T>;
    using matrix_type = Matrix3<T>;

    // Throws invalid_parameter unless every entry is finite and det(cell_matrix) > 0 (a
    // right-handed, non-degenerate parallelepiped).
    explicit PeriodicCell(const Matrix3<T>& cell_matrix) {
        // The entry's name is built only for the message: a valid cell costs no strings.
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) {
                if (std::isfinite(cell_matrix(r, c))) continue;
                require_in_range("cell_matrix(" + std::to_string(r) + "," + std::to_string(c) + ")",
                                 cell_matrix(r, c), -std::numeric_limits<T>::infinity(), Bound::open,
                                 std::numeric_limits<T>::infinity(), Bound::open);
            }
        }
        require_positive("det(cell_matrix)", cell_matrix.determinant());
        if (set_matrix(cell_matrix) != CellStatus::ok) {
            // Finite with det > 0 but the inverse overflowed: numerically degenerate.
            throw invalid_parameter(
                "powdem: cell_matrix is numerically singular (its inverse is "
                "not finite)");
        }
    }

    static PeriodicCell cuboid(T length_x, T length_y, T length_z) {
        Matrix3<T> h = Matrix3<T>::Zero();
        h(0, 0) = require_positive("length_x", length_x);
        h(1, 1) = require_positive("length_y", length_y);
        h(2, 2) = require_positive("length_z", length_z);
        return PeriodicCell(h);
    }

    static PeriodicCell cube(T length) {
        require_positive("length", length);
        return cuboid(length, length, length);
    }

    const Matrix3<T>& matrix() const noexcept { return h_; }
    const Matrix3<T>& inverse_matrix() const noexcept { return h_inv_; }
    Vector3<T> edge(int k) const noexcept { return h_.col(k); }
    T volume() const noexcept { return volume_; }

    Vector3<T> to_fractional(const Vector3<T>& x) const noexcept { return h_inv_ * x; }
    Vector3<T> to_cartesian(const Vector3<T>& s) const noexcept { return h_ * s; }

    // The lattice vector H n, n integer, for an integer triple.
    Vector3<T> lattice_vector(const Eigen::Vector3i& n) const noexcept { return h_ * n.cast<T>(); }

    // Fractional coordinates of x reduced to [0,1)^3. The clamp matters: s - floor(s) rounds to
    // exactly 1 for s = -tiny.
    Vector3<T> wrapped_fractional(const Vector3<T>& x) const noexcept {
        Vector3<T> s = h_inv_ * x;
        for (int k = 0; k < 3; ++k) {
            s[k] -= std::floor(s[k]);
            if (!(s[k] < T(1))) s[k] = T(0);
        }
        return s;
    }

    // The image of x in the primary cell. Its fractional coordinates are in [0,1) before the
    // multiplication by H; a back-transform may land an ulp outside.
    Vector3<T> wrap(const Vector3<T>& x) const noexcept { return h_ * wrapped_fractional(x); }

    // -round(H^-1 dx), as floating-point integers: the shift that brings dx into the rounded box
    // |H^-1 (dx + H n)|_inf <= 1/2.
    Vector3<T> rounded_shift(const Vector3<T>& dx) const noexcept {
        const Vector3<T> s = h_inv_ * dx;
        return Vector3<T>(-detail::round_nearest(s[0]), -detail::round_nearest(s[1]),
                          -detail::round_nearest(s[2]));
    }

    // dx - H round(H^-1 dx). Exact minimum image when the result is shorter than
    // min_perpendicular_width() / 2 (see the header comment); the neighbour search relies on it.
    // Same arithmetic as the fast path of minimum_image, so the two agree to the last bit there.
    Vector3<T> rounded_image(const Vector3<T>& dx) const noexcept { return dx + h_ * rounded_shift(dx); }

    // The shortest vector dx + H n over all integer n (ties broken by search order).
    Vector3<T> minimum_image(const Vector3<T>& dx) const noexcept {
        const Vector3<T> n0 = rounded_shift(dx);
        const Vector3<T> r0 = dx + h_ * n0;
        const T r0_sq = r0.squaredNorm();
        if (r0_sq < half_min_width_sq_) return r0;  // provably the shortest image
        return dx + h_ * (n0 + shortest_offset(r0, r0_sq));
    }

    // The integer n of minimum_image: minimum_image(dx) = dx + H n (for |n| < 2^31). A particle
    // image shifted by H n moves with the extra affine velocity L H n (affine_deformation.hpp).
    Eigen::Vector3i minimum_image_shift(const Vector3<T>& dx) const noexcept {
        const Vector3<T> n0 = rounded_shift(dx);
        const Vector3<T> r0 = dx + h_ * n0;
        const T r0_sq = r0.squaredNorm();
        const Vector3<T> n = r0_sq < half_min_width_sq_ ? n0 : Vector3<T>(n0 + shortest_offset(r0, r0_sq));
        Eigen::Vector3i out;
        constexpr T limit = T(2147483520);  // largest float below 2^31, also exact in double
        for (int k = 0; k < 3; ++k) out[k] = static_cast<int>(std::clamp(n[k], -limit, limit));
        return out;
    }

    // w_k = 1 / |row k of H^-1|: the distance between the faces spanned by the other two edges.
    const Vector3<T>& perpendicular_widths() const noexcept { return widths_; }
    T min_perpendicular_width() const noexcept { return std::min({widths_[0], widths_[1], widths_[2]}); }

    // A cutoff c is hosted exactly iff 0 <= c < w_min / 2 (strict: at equality a pair could have
    // two images at the cutoff distance).
    T max_cutoff() const noexcept { return min_perpendicular_width() / T(2); }
    bool fits(T cutoff) const noexcept { return cutoff >= T(0) && cutoff < max_cutoff(); }

    // Throws invalid_parameter naming the parameter, its value, the allowed range and the cell
    // widths when the cell is too small for the largest interaction range.
    void require_cutoff(T cutoff, std::string_view name = "cutoff") const {
        if (fits(cutoff)) return;
        throw invalid_parameter("powdem: " + std::string(name) + " = " + detail::format_value(cutoff) +
                                " is outside the allowed range " +
                                detail::format_range(T(0), Bound::closed, max_cutoff(), Bound::open) +
                                " (half the smallest perpendicular width of the periodic cell; widths = " +
                                detail::format_value(widths_[0]) + ", " + detail::format_value(widths_[1]) +
                                ", " + detail::format_value(widths_[2]) +
                                "): enlarge the cell or reduce the interaction range");
    }

    // Replaces the cell matrix without throwing (for drivers); on failure the cell is unchanged.
    CellStatus set_matrix(const Matrix3<T>& cell_matrix) noexcept {
        if (!cell_matrix.allFinite()) return CellStatus::non_finite;
        const T det = cell_matrix.determinant();
        if (!std::isfinite(det)) return CellStatus::non_finite;
        if (!(det > T(0))) return CellStatus::non_positive_volume;
        const Matrix3<T> inv = cell_matrix.inverse();
        if (!inv.allFinite()) return CellStatus::non_finite;
        h_ = cell_matrix;
        h_inv_ = inv;
        volume_ = det;
        for (int k = 0; k < 3; ++k) widths_[k] = T(1) / h_inv_.row(k).norm();
        const T half = min_perpendicular_width() / T(2);
        half_min_width_sq_ = half * half;
        return CellStatus::ok;
    }

    // H <- (I + E) H, computed as H + E H so that a tiny increment E (a velocity gradient times a
    // time step) is not rounded away against the identity. E is the displacement-gradient
    // increment F - I; affine_deformation.hpp builds it from the velocity gradient. On failure the
    // cell is unchanged.
    CellStatus apply_displacement_gradient(const Matrix3<T>& increment) noexcept {
        if (!increment.allFinite()) return CellStatus::non_finite;
        return set_matrix(h_ + increment * h_);
    }

private:
    // The m minimising |r0 + H m|. The shortest image r* = r0 + H m has |r*| <= |r0|, so
    // |m_k| = |row_k(H^-1) (r* - r0)| <= 2 |r0| / w_k: a finite search box.
    Vector3<T> shortest_offset(const Vector3<T>& r0, T r0_sq) const noexcept {
        const T r0_norm = std::sqrt(r0_sq);
        Eigen::Vector3i reach;
        for (int k = 0; k < 3; ++k) reach[k] = static_cast<int>(std::floor(T(2) * r0_norm / widths_[k]));
        Vector3<T> best = Vector3<T>::Zero();
        T best_sq = r0_sq;
        for (int a = -reach[0]; a <= reach[0]; ++a) {
            for (int b = -reach[1]; b <= reach[1]; ++b) {
                for (int c = -reach[2]; c <= reach[2]; ++c) {
                    const Vector3<T> m(static_cast<T>(a), static_cast<T>(b), static_cast<T>(c));
                    const T sq = (r0 + h_ * m).squaredNorm();
                    if (sq < best_sq) {
                        best_sq = sq;
                        best = m;
                    }
                }
            }
        }
        return best;
    }

    Matrix3<T> h_ = Matrix3<T>::Identity();
    Matrix3<T> h_inv_ = Matrix3<T>::Identity();
    Vector3<T> widths_ = Vector3<T>::Ones();
    T volume_ = T(1);
    T half_min_width_sq_ = T(0.25);
};

}  // namespace powdem
