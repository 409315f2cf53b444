#pragma once
// The Love-Weber average stress of a periodic packing (Eq. 15).

#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

// Accumulates sigma_ij = (1/V) sum_c l_i f_j over contacts, with l the minimum-image branch vector
// from the first particle of the pair to the second and f the force the first exerts on the
// second. With f = N n + T t this is Eq. 15, (1/V) sum_c l [N n_i n_j + T n_i t_j]: compression
// positive (a repulsive N > 0 gives a positive diagonal). Symmetric only when every particle is in
// moment equilibrium; symmetric_part() is what a continuum reading uses.
template <Real T>
class LoveWeberStress {
public:
    void add(const Vector3<T>& branch, const Vector3<T>& force_on_second) noexcept {
        sum_.noalias() += branch * force_on_second.transpose();
    }

    void add(const LoveWeberStress& other) noexcept { sum_ += other.sum_; }

    // A sum of branch x force_on_second outer products formed elsewhere (the engine's lanes).
    void add_sum(const Matrix3<T>& outer_products) noexcept { sum_ += outer_products; }

    void clear() noexcept { sum_.setZero(); }

    // The stress tensor for the cell volume V (validated: a stress needs a volume).
    [[nodiscard]] Matrix3<T> tensor(T volume) const {
        require_positive("volume", volume);
        return sum_ / volume;
    }

    [[nodiscard]] Matrix3<T> symmetric_part(T volume) const {
        const Matrix3<T> s = tensor(volume);
        return (s + s.transpose()) / T(2);
    }

    // P = tr(sigma) / 3, compression positive.
    [[nodiscard]] T mean_pressure(T volume) const { return tensor(volume).trace() / T(3); }

    // The virial sum itself, sum_c l f^T (N m).
    [[nodiscard]] const Matrix3<T>& virial() const noexcept { return sum_; }

private:
    Matrix3<T> sum_ = Matrix3<T>::Zero();
};

}  // namespace powdem
