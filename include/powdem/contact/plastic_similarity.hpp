#pragma once
// Fully plastic loading by Storåkers' similarity solution (Eq. 4-5), started by Hertz and switched
// at the crossing h_y where the force is continuous (docs/theory.md section 2).

#include <cmath>
#include <limits>
#include <numbers>

#include "powdem/contact/hertz.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// Storåkers' similarity solution for fully plastic loading (Eq. 4-5), the loading curve that
/// follows Hertz beyond the yield indentation h_y.
template <Real T>
class PlasticSimilarity {
public:
    /// Storåkers' constant c^2 of the paper (not the adhesion parameter c of Eq. 6).
    static constexpr T default_similarity_constant = T(1.43);

    /// Throws invalid_parameter unless similarity_constant (c^2) > 0.
    explicit PlasticSimilarity(T similarity_constant = default_similarity_constant)
        : c2_(require_positive("similarity_constant", similarity_constant)) {}

    /// Storåkers' c^2.
    [[nodiscard]] T similarity_constant() const noexcept { return c2_; }
    /// visit("similarity_constant", c^2) (core/parameter_fingerprint.hpp).
    template <class Visitor>
    void visit_parameters(Visitor&& visit) const {
        visit("similarity_constant", c2_);
    }

    /// h_y = r_pq (9 pi c2 Sigma_pq / (2 E_pq))^2; +inf for a hard-hard pair.
    [[nodiscard]] T yield_indentation(const PairProperties<T>& pair) const noexcept {
        if (pair.is_elastic()) return std::numeric_limits<T>::infinity();
        const T s = T(9) * pi * c2_ * pair.yield_stress / (T(2) * pair.effective_modulus);
        return pair.effective_radius * s * s;
    }

    /// The head-on impact speed that brings a Hertz contact to h_y: the kinetic energy m_pq v^2 / 2
    /// of the relative motion equals Hertz's (8/15) E_pq sqrt(r_pq) h_y^(5/2). Slower impacts stay
    /// elastic (docs/theory.md section 8, quasi-static compaction); +inf for a hard-hard pair.
    /// \param reduced_mass m_pq = m_p m_q / (m_p + m_q), kg (> 0)
    [[nodiscard]] T yield_impact_speed(const PairProperties<T>& pair, T reduced_mass) const {
        require_positive("reduced_mass", reduced_mass);
        const T hy = yield_indentation(pair);
        if (!std::isfinite(hy)) return std::numeric_limits<T>::infinity();
        return std::sqrt(T(16) * pair.effective_modulus * std::sqrt(pair.effective_radius) * hy * hy * std::sqrt(hy) / (T(15) * reduced_mass));
    }

    /// Eq. 4-5: N_p = 3 pi Sigma a^2 with pi a^2 = 2 pi c2 r h, i.e. N_p = 6 pi c2 Sigma r h.
    [[nodiscard]] T plastic_force(T h, const PairProperties<T>& pair) const noexcept {
        return T(6) * pi * c2_ * pair.yield_stress * pair.effective_radius * h;
    }

    /// Eq. 5: a^2 = 2 c2 r h
    [[nodiscard]] T plastic_contact_radius(T h, const PairProperties<T>& pair) const noexcept {
        return std::sqrt(T(2) * c2_ * pair.effective_radius * h);
    }

    /// dN_p/dh
    [[nodiscard]] T plastic_stiffness(const PairProperties<T>& pair) const noexcept {
        return T(6) * pi * c2_ * pair.yield_stress * pair.effective_radius;
    }

    /// The monotonic loading curve: Hertz up to h_y, plastic beyond.
    [[nodiscard]] T loading_force(T h, const PairProperties<T>& pair) const noexcept {
        return h <= yield_indentation(pair) ? Hertz<T>::force(h, pair) : plastic_force(h, pair);
    }

    /// The contact radius on the monotonic loading curve: Hertz up to h_y, Eq. 5 beyond.
    [[nodiscard]] T loading_contact_radius(T h, const PairProperties<T>& pair) const noexcept {
        return h <= yield_indentation(pair) ? Hertz<T>::contact_radius(h, pair) : plastic_contact_radius(h, pair);
    }

private:
    static constexpr T pi = std::numbers::pi_v<T>;
    T c2_;
};

}  // namespace powdem
