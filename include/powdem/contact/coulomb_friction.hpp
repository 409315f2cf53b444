#pragma once
// Coulomb friction with a sticking spring (Eq. 14, docs/theory.md section 4).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "powdem/contact/detail/coulomb_step.hpp"
#include "powdem/contact/normal_response.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// The elastic tangential spring of a contact: the elongation xi, kept in the contact plane.
/// Plain array storage keeps the history trivially copyable (flat stores, binary checkpoints).
template <Real T>
struct TangentialSpring {
    std::array<T, 3> elongation{};

    /// The spring is stored for the first particle; exchanging the roles reverses it.
    void swap_roles() noexcept {
        for (T& e : elongation) e = -e;
    }
    /// True while the spring is stretched (a reset would lose it).
    [[nodiscard]] bool active() const noexcept { return elongation != std::array<T, 3>{}; }

    /// The elongation as an Eigen vector (a view of the array).
    [[nodiscard]] Eigen::Map<Vector3<T>> vector() noexcept { return Eigen::Map<Vector3<T>>(elongation.data()); }
    /// The elongation as a read-only Eigen vector.
    [[nodiscard]] Eigen::Map<const Vector3<T>> vector() const noexcept {
        return Eigen::Map<const Vector3<T>>(elongation.data());
    }
};

/// What limits sliding when the normal load is tensile (adhesive, N < 0). The paper writes
/// T = -mu N t for compressive N only.
enum class TensileSliding : std::uint8_t {
    absolute_load,  ///< |T| <= mu |N|: an adhered contact in tension still resists sliding (default)
    free,           ///< |T| <= mu max(N, 0): no tangential resistance in tension
};

/// Sticking: T = -k_t xi with k_t = stiffness_ratio * 2 E_pq a, a multiple of the elastic normal
/// stiffness at the current contact radius (2 E_pq a is dN/dh of Hertz and of elastic unloading).
/// mu and the stiffness ratio are the law's, or the pair's where it sets its own
/// (PairProperties::friction_coefficient, tangential_stiffness_ratio; SpeciesTable::set_friction).
/// Sliding (Eq. 14): when |k_t xi| exceeds mu N_limit the force is mu N_limit along -xi, and the
/// spring is shortened to match, so that |T| never exceeds the Coulomb bound. Each step the spring
/// is first rotated into the current contact plane (keeping its length), then the tangential part
/// of the relative displacement increment is added. A contact out of touch (a = 0) resets it.
template <Real T>
class CoulombFriction {
public:
    using scalar_type = T;                     ///< float, double or long double
    using history_type = TangentialSpring<T>;  ///< the sticking spring

    /// Throws invalid_parameter unless friction_coefficient (mu) >= 0 and stiffness_ratio > 0.
    explicit CoulombFriction(T friction_coefficient, T stiffness_ratio = T(1),
                             TensileSliding tensile = TensileSliding::absolute_load)
        : mu_(require_non_negative("friction_coefficient", friction_coefficient)),
          ratio_(require_positive("stiffness_ratio", stiffness_ratio)),
          tensile_(tensile) {}

    /// mu: the law's own, for pairs that do not set theirs (PairProperties::friction_coefficient).
    [[nodiscard]] T friction_coefficient() const noexcept { return mu_; }
    /// k_t / (2 E_pq a): the law's own, for pairs that do not set theirs.
    [[nodiscard]] T stiffness_ratio() const noexcept { return ratio_; }
    /// The pair's mu if it sets one (SpeciesTable::set_friction), else the law's.
    [[nodiscard]] T friction_coefficient(const PairProperties<T>& pair) const noexcept {
        return pair_value_or(pair.friction_coefficient, mu_);
    }
    /// The pair's stiffness ratio if it sets one, else the law's.
    [[nodiscard]] T stiffness_ratio(const PairProperties<T>& pair) const noexcept {
        return pair_value_or(pair.tangential_stiffness_ratio, ratio_);
    }
    /// What limits sliding under a tensile normal load.
    [[nodiscard]] TensileSliding tensile_sliding() const noexcept { return tensile_; }
    /// visit(name, value) for mu, the stiffness ratio and the tensile rule (core/parameter_fingerprint.hpp).
    template <class Visitor>
    void visit_parameters(Visitor&& visit) const {
        visit("friction_coefficient", mu_);
        visit("stiffness_ratio", ratio_);
        visit("tensile_sliding", tensile_);
    }

    /// The largest tangential force a contact can carry under normal load N, at the law's own mu.
    [[nodiscard]] T sliding_limit(T normal_force) const noexcept { return limit_at(mu_, normal_force); }
    /// The same for a contact of pair, at its mu (friction_coefficient(pair)).
    [[nodiscard]] T sliding_limit(T normal_force, const PairProperties<T>& pair) const noexcept {
        return limit_at(friction_coefficient(pair), normal_force);
    }

    /// The sticking stiffness k_t = stiffness_ratio 2 E_pq a, for the critical time step.
    [[nodiscard]] T stiffness(const NormalResponse<T>& normal, const PairProperties<T>& pair) const noexcept {
        return detail::coulomb::sticking_stiffness(stiffness_ratio(pair), pair.effective_modulus, normal.contact_radius);
    }

    /// The energy of the sticking spring, (1/2) k_t |xi|^2 (J), with this step's k_t. k_t follows
    /// the contact radius, so a growing contact stores more in the same elongation without work
    /// (the usual incremental spring; the energy bookkeeping books that under friction).
    [[nodiscard]] T potential(const NormalResponse<T>& normal, const PairProperties<T>& pair, const history_type& history) const noexcept {
        const auto& s = history.elongation;
        return stiffness(normal, pair) * (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]) / T(2);
    }

    /// Tangential force on the first particle (Eq. 14); n is the unit normal from the first to the
    /// second, increment the relative displacement of the first particle's contact point over the
    /// step. Advances the spring in history. Each step the spring is rotated into the current
    /// contact plane (keeping its length), the tangential part of the increment is added, and the
    /// force is capped at the Coulomb bound. The formulas are detail/coulomb_step.hpp's, which the
    /// lane kernel (lanes/coulomb_friction_lanes.hpp) runs too: both give the same bits.
    [[nodiscard]] Vector3<T> evaluate(const Vector3<T>& n, const Vector3<T>& increment, const NormalResponse<T>& normal,
                                      const PairProperties<T>& pair, history_type& history) const noexcept {
        namespace step = detail::coulomb;
        std::array<T, 3>& s = history.elongation;
        if (!step::is_held(in_contact(normal.state), normal.contact_radius)) {
            s = {};
            return Vector3<T>::Zero();
        }
        // Squared lengths, and square roots and divisions only where a decision needs them: the
        // force loop's cost is in its square roots and divisions.
        const step::PlaneProjection<T> projection = step::project_into_plane(s[0], s[1], s[2], n[0], n[1], n[2]);
        const T factor = step::needs_length_restore(projection) ? std::sqrt(step::restore_factor2(projection)) : T(1);
        const T k_t = step::sticking_stiffness(stiffness_ratio(pair), pair.effective_modulus, normal.contact_radius);
        Vector3<T> force;
        const T magnitude2 = step::load_spring(s[0], s[1], s[2], factor, n[0], n[1], n[2], increment[0], increment[1],
                                               increment[2], k_t, force[0], force[1], force[2]);
        const T limit = sliding_limit(normal.force, pair);
        if (step::is_sliding(magnitude2, limit)) {
            step::slide_to_limit(force[0], force[1], force[2], s[0], s[1], s[2], std::sqrt(magnitude2), limit, k_t);
        }
        return force;
    }

private:
    [[nodiscard]] T limit_at(T mu, T normal_force) const noexcept {
        return detail::coulomb::sliding_limit(mu, tensile_ == TensileSliding::absolute_load, normal_force,
                                              detail::coulomb::ConditionalSelect{});
    }

    T mu_;
    T ratio_;
    TensileSliding tensile_;
};

}  // namespace powdem
