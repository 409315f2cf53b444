#pragma once
// Materials of several particle species and how unlike pairs mix (docs/theory.md section 1).

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "powdem/contact/material.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/core/error.hpp"

namespace powdem {

/// Precomputes E_pq (Eq. 2), Sigma_pq (Eq. 3) and w_pq for every species pair, so that a force
/// loop builds a pair's properties from two species indices and two radii without validation.
///
/// Work of adhesion of unlike species, where the paper is silent for soft-soft pairs:
///   - hard-hard (both elastic): 0, always (section 1);
///   - soft-hard: the soft species' w (section 8.3: "soft-hard contacts have the soft-soft w");
///   - two different soft species: the geometric mean sqrt(w_p w_q), the usual combining rule for
///     dispersion-dominated adhesion. set_work_of_adhesion overrides any pair.
///
/// Friction and the tangential stiffness ratio are the tangential law's unless set_friction or
/// set_tangential_stiffness_ratio gives a pair its own (PairProperties' NaN: not set).
template <Real T>
class SpeciesTable {
public:
    /// Validates every material (throws invalid_parameter naming the field) and mixes every pair;
    /// at least one material.
    explicit SpeciesTable(std::vector<Material<T>> materials) : materials_(std::move(materials)) {
        if (materials_.empty()) {
            throw invalid_parameter("powdem: number of materials = 0 is outside the allowed range [1, +inf)");
        }
        for (const auto& m : materials_) validate(m);
        const std::size_t n = materials_.size();
        pairs_.resize(n * n);
        for (std::size_t p = 0; p < n; ++p) {
            for (std::size_t q = 0; q < n; ++q) {
                const auto& mp = materials_[p];
                const auto& mq = materials_[q];
                PairProperties<T>& pair = pairs_[p * n + q];
                pair.effective_modulus = effective_modulus(mp, mq);
                pair.yield_stress = std::min(mp.yield_stress, mq.yield_stress);
                pair.work_of_adhesion = mixed_work_of_adhesion(mp, mq);
            }
        }
    }

    /// The number of species.
    [[nodiscard]] std::size_t size() const noexcept { return materials_.size(); }
    /// The material of a species (throws invalid_parameter outside [0, size())).
    [[nodiscard]] const Material<T>& material(std::size_t species) const {
        require_species(species);
        return materials_[species];
    }

    /// Overrides w for the unordered pair (p, q). Hard-hard pairs must stay cohesionless.
    void set_work_of_adhesion(std::size_t p, std::size_t q, T w) {
        require_species(p);
        require_species(q);
        require_non_negative("work_of_adhesion", w);
        if (materials_[p].is_elastic() && materials_[q].is_elastic() && w != T(0)) {
            throw invalid_parameter("powdem: work_of_adhesion = " + detail::format_value(w) +
                                    " for a hard-hard pair is outside the allowed range [0, 0]");
        }
        set_both_orders(p, q, &PairProperties<T>::work_of_adhesion, w);
    }

    /// Overrides mu for the unordered pair (p, q): contacts of that pair slide at mu instead of the
    /// tangential law's own coefficient (friction_coefficient >= 0; NaN removes the override).
    void set_friction(std::size_t p, std::size_t q, T friction_coefficient) {
        require_species(p);
        require_species(q);
        if (friction_coefficient == friction_coefficient) require_non_negative("friction_coefficient", friction_coefficient);
        set_both_orders(p, q, &PairProperties<T>::friction_coefficient, friction_coefficient);
    }

    /// Overrides the tangential stiffness ratio k_t / (2 E_pq a) for the unordered pair (p, q)
    /// (stiffness_ratio > 0; NaN removes the override).
    void set_tangential_stiffness_ratio(std::size_t p, std::size_t q, T stiffness_ratio) {
        require_species(p);
        require_species(q);
        if (stiffness_ratio == stiffness_ratio) require_positive("tangential_stiffness_ratio", stiffness_ratio);
        set_both_orders(p, q, &PairProperties<T>::tangential_stiffness_ratio, stiffness_ratio);
    }

    /// Properties of a contact between a particle of species p (radius r_p) and one of species q.
    /// Not validated: species indices and radii are checked where particles are created.
    [[nodiscard]] PairProperties<T> pair(std::size_t p, std::size_t q, T r_p, T r_q) const noexcept {
        PairProperties<T> pair = pairs_[p * size() + q];
        pair.effective_radius = effective_radius(r_p, r_q);
        return pair;
    }

    /// Checked variant for set-up code and tests.
    [[nodiscard]] PairProperties<T> checked_pair(std::size_t p, std::size_t q, T r_p, T r_q) const {
        require_species(p);
        require_species(q);
        require_positive("radius_p", r_p);
        require_positive("radius_q", r_q);
        return pair(p, q, r_p, r_q);
    }

private:
    static T mixed_work_of_adhesion(const Material<T>& p, const Material<T>& q) {
        if (p.is_elastic() && q.is_elastic()) return T(0);
        if (p.is_elastic()) return q.work_of_adhesion;
        if (q.is_elastic()) return p.work_of_adhesion;
        return std::sqrt(p.work_of_adhesion * q.work_of_adhesion);
    }

    // A per-pair value, for (p, q) and (q, p) alike.
    void set_both_orders(std::size_t p, std::size_t q, T PairProperties<T>::*field, T value) noexcept {
        pairs_[p * size() + q].*field = value;
        pairs_[q * size() + p].*field = value;
    }

    void require_species(std::size_t s) const {
        if (s >= size()) {
            throw invalid_parameter("powdem: species = " + std::to_string(s) + " is outside the allowed range [0, " +
                                    std::to_string(size() - 1) + "]");
        }
    }

    std::vector<Material<T>> materials_;
    std::vector<PairProperties<T>> pairs_;  ///< row-major species x species
};

}  // namespace powdem
