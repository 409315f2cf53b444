#pragma once
/// @file
/// A normal dashpot that composes with any normal law: Tsuji's form, set by a coefficient of
/// restitution (docs/theory.md section 9). Its lane kernel, lanes/normal_dashpot_lanes.hpp, comes
/// with this header (included at its end), so a ContactModel of it always sees the kernel.

#include <cmath>
#include <string>
#include <string_view>

#include "powdem/contact/concepts.hpp"
#include "powdem/contact/contact_kinematics.hpp"
#include "powdem/contact/normal_response.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/contact/tsuji_damping.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/parameter_fingerprint.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// Law's force plus a dashpot in Tsuji's form, eta dh/dt with eta = alpha sqrt(m_pq (4/3) E_pq a),
/// while the law reports the surfaces in contact with a contact radius a > 0. For Hertz
/// (a = sqrt(r_pq h)) this is Tsuji's alpha sqrt(m K) h^(1/4) and every impact speed rebounds with
/// the set restitution e (alpha from tsuji_damping_factor, not from the polynomial fit). For a law
/// with another contact radius (the plastic and unloading branches) the dashpot scales with that
/// contact's elastic stiffness; its restitution then also carries the law's own losses.
/// The dashpot reads the contact's motion (NormalLawSeesMotion): a model without one pays nothing.
/// A caller that gives no effective mass (ContactKinematics::effective_mass = 0) gets no damping.
template <NormalLaw Law>
class NormalDashpot {
public:
    using scalar_type = typename Law::scalar_type;  ///< the law's
    using history_type = typename Law::history_type;  ///< the law's: the dashpot keeps no memory
    using law_type = Law;                           ///< the damped law

    /// Law damped to the restitution e in [tsuji_smallest_restitution, 1] (1: no damping);
    /// throws invalid_parameter naming `restitution` otherwise.
    NormalDashpot(Law law, scalar_type restitution)
        : law_(std::move(law)),
          restitution_(restitution),
          alpha_(static_cast<scalar_type>(tsuji_damping_factor(static_cast<double>(restitution)))) {}  // in double: float's 2^-40 would not do

    [[nodiscard]] const Law& law() const noexcept { return law_; }                ///< The damped law.
    [[nodiscard]] scalar_type restitution() const noexcept { return restitution_; }  ///< e, as set.
    [[nodiscard]] scalar_type damping_factor() const noexcept { return alpha_; }     ///< alpha(e).
    /// zeta = alpha / sqrt(6): the damping ratio eta / (2 sqrt(m_pq k)) against Hertz's tangent
    /// stiffness k = 2 E_pq a, the same at every overlap.
    [[nodiscard]] scalar_type damping_ratio() const noexcept { return alpha_ / std::sqrt(scalar_type(6)); }

    /// visit("restitution", e), visit("damping_factor", alpha), then the law's parameters as
    /// "law." + name (core/parameter_fingerprint.hpp).
    template <class Visitor>
    void visit_parameters(Visitor&& visit) const {
        visit("restitution", restitution_);
        visit("damping_factor", alpha_);
        if constexpr (HasVisitParameters<Law>) {
            law_.visit_parameters([&](std::string_view name, auto v) { visit("law." + std::string(name), v); });
        }
    }

    /// The law's response at k, plus eta dh/dt while in contact with a > 0.
    [[nodiscard]] NormalResponse<scalar_type> evaluate(const ContactKinematics<scalar_type>& k,
                                                       const PairProperties<scalar_type>& pair,
                                                       history_type& history) const noexcept {
        NormalResponse<scalar_type> r = evaluate_normal_law(law_, k, pair, history);
        if (in_contact(r.state) && r.contact_radius > scalar_type(0)) {
            r.force += damping_force(k.overlap_rate, k.effective_mass, pair.effective_modulus, r.contact_radius, alpha_);
        }
        return r;
    }

    /// The law's stiffness over (sqrt(1 + zeta^2) - zeta)^2: a damped oscillator's critical step
    /// 2 sqrt(m / k) (sqrt(1 + zeta^2) - zeta) is that of an undamped one this much stiffer.
    [[nodiscard]] scalar_type stiffness(scalar_type h, const PairProperties<scalar_type>& pair,
                                        const history_type& history) const {
        const scalar_type zeta = damping_ratio();
        const scalar_type shrink = std::sqrt(scalar_type(1) + zeta * zeta) - zeta;
        return law_.stiffness(h, pair, history) / (shrink * shrink);
    }

    /// The law's stored energy (the dashpot stores none), where the law has one.
    [[nodiscard]] scalar_type potential(scalar_type h, const PairProperties<scalar_type>& pair, const history_type& history) const
        requires requires(const Law& l) { l.potential(h, pair, history); }
    {
        return law_.potential(h, pair, history);
    }

    /// The law's.
    [[nodiscard]] scalar_type interaction_range(const PairProperties<scalar_type>& pair) const {
        return law_.interaction_range(pair);
    }

    /// Forwards to the law's hook (ContactModel::pair_properties_changed), if it has one.
    void pair_properties_changed(const PairProperties<scalar_type>& pair, history_type& history) const noexcept {
        if constexpr (requires { law_.pair_properties_changed(pair, history); }) law_.pair_properties_changed(pair, history);
    }

    /// eta dh/dt with eta = alpha sqrt((4/3) m E a): the one formula of evaluate() and of the lane
    /// kernel (lanes/normal_dashpot_lanes.hpp), so both give the same bits.
    [[nodiscard]] static scalar_type damping_force(scalar_type rate, scalar_type mass, scalar_type modulus,
                                                   scalar_type a, scalar_type alpha) noexcept {
        return alpha * std::sqrt(scalar_type(4) / scalar_type(3) * mass * modulus * a) * rate;
    }

private:
    Law law_;
    scalar_type restitution_;
    scalar_type alpha_;
};

}  // namespace powdem

// The lane kernel, with the law it vectorises (lane_kernel.hpp: visible wherever the model is named).
#include "powdem/contact/lanes/normal_dashpot_lanes.hpp"
