#pragma once
// Hertz elastic contact (docs/theory.md section 2): reversible, no adhesion, no memory. The only law of
// hard-hard pairs, and the start of every soft contact.

#include <algorithm>
#include <cmath>

#include "powdem/contact/normal_response.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// Hertz elastic contact (docs/theory.md section 2): N = (4/3) E_pq sqrt(r_pq) h^(3/2), a^2 = r_pq h.
/// Reversible, no adhesion, no memory. Its lane kernel: lanes/hertz_lanes.hpp.
template <Real T>
class Hertz {
public:
    using scalar_type = T;           ///< float, double or long double
    using history_type = NoHistory;  ///< no memory

    /// N_H = (4/3) E_pq sqrt(r_pq) h^(3/2), written (4/3) E_pq a h with a = sqrt(r_pq h): one square
    /// root, shared with the contact radius (the force loop's cost is in its square roots).
    /// A NaN overlap gives a NaN force (never a plausible 0).
    [[nodiscard]] static T force(T h, const PairProperties<T>& pair) noexcept {
        if (h <= T(0)) return T(0);
        return force_at_radius(h, std::sqrt(pair.effective_radius * h), pair.effective_modulus);
    }

    /// a^2 = r_pq h
    [[nodiscard]] static T contact_radius(T h, const PairProperties<T>& pair) noexcept {
        return h <= T(0) ? T(0) : std::sqrt(pair.effective_radius * h);
    }

    /// The force and contact radius at overlap h; separated (no force) for h <= 0.
    [[nodiscard]] NormalResponse<T> evaluate(T h, const PairProperties<T>& pair, history_type&) const noexcept {
        if (h <= T(0)) return {T(0), T(0), NormalState::separated};
        const T a = std::sqrt(pair.effective_radius * h);
        return {force_at_radius(h, a, pair.effective_modulus), a, NormalState::elastic};
    }

    /// dN/dh = 2 E_pq a
    [[nodiscard]] T stiffness(T h, const PairProperties<T>& pair, const history_type&) const noexcept {
        return T(2) * pair.effective_modulus * contact_radius(h, pair);
    }

    /// The elastic energy stored at overlap h: the work of N from 0 to h, (8/15) E_pq sqrt(r_pq)
    /// h^(5/2) = (2/5) N h (J); 0 for h <= 0.
    [[nodiscard]] T potential(T h, const PairProperties<T>& pair, const history_type&) const noexcept {
        return h <= T(0) ? T(0) : T(2) / T(5) * force(h, pair) * h;
    }

    /// 0: Hertz acts only while the surfaces overlap.
    [[nodiscard]] T interaction_range(const PairProperties<T>&) const noexcept { return T(0); }

    /// N_H = (4/3) E_pq a h at overlap h > 0 with contact radius a = sqrt(r_pq h): the one formula
    /// of evaluate() and of the lane kernel (lanes/hertz_lanes.hpp), so both give the same bits.
    [[nodiscard]] static T force_at_radius(T h, T a, T effective_modulus) noexcept {
        return T(4) / T(3) * effective_modulus * a * h;
    }
};

}  // namespace powdem
