#pragma once
// A contact model: one normal law composed with one tangential law (either may be the empty law),
// with the union of their histories. A model without friction costs no tangential work or memory.

#include <algorithm>
#include <string>
#include <string_view>
#include <type_traits>

#include "powdem/contact/concepts.hpp"
#include "powdem/contact/contact_history.hpp"
#include "powdem/contact/contact_kinematics.hpp"
#include "powdem/contact/lanes/contact_lanes.hpp"
#include "powdem/contact/lanes/coulomb_friction_lanes.hpp"
#include "powdem/contact/lanes/hertz_lanes.hpp"
#include "powdem/contact/lanes/lane_kernel.hpp"
#include "powdem/contact/no_law.hpp"
#include "powdem/contact/normal_response.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/core/parameter_fingerprint.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// The force of one contact, on its first particle.
template <Real T>
struct ContactForce {
    NormalResponse<T> normal;                      ///< N along -normal on the first particle
    Vector3<T> tangential = Vector3<T>::Zero();    ///< on the first particle
    /// Total force on the first particle; the second gets the opposite.
    [[nodiscard]] Vector3<T> on_first(const Vector3<T>& n) const { return -normal.force * n + tangential; }
};

/// The elastic energy one contact stores, by law (J): the laws' `potential` (EnergyTracking).
template <Real T>
struct ContactEnergy {
    T normal{};      ///< the normal law's
    T tangential{};  ///< the tangential law's (its spring)
};

namespace detail {

/// Both histories side by side; an empty one takes no room. When both are empty the whole history
/// is empty too (two members of the same empty type could not share an address, so that case holds
/// its empty members as statics).
template <class NormalHistory, class TangentialHistory,
          bool both_empty = std::is_empty_v<NormalHistory> && std::is_empty_v<TangentialHistory>>
struct CombinedHistory {
    [[no_unique_address]] NormalHistory normal{};
    [[no_unique_address]] TangentialHistory tangential{};

    /// Active (must not be dropped by a contact store) when either part is.
    [[nodiscard]] bool active() const noexcept { return history_is_active(normal) || history_is_active(tangential); }
    /// Exchanging which particle is first: each part that stores oriented data reverses it.
    void swap_roles() noexcept {
        swap_history_roles(normal);
        swap_history_roles(tangential);
    }
};

template <class NormalHistory, class TangentialHistory>
struct CombinedHistory<NormalHistory, TangentialHistory, true> {
    static inline NormalHistory normal{};
    static inline TangentialHistory tangential{};
};

}  // namespace detail

/// A normal law composed with a tangential law (NoTangentialForce: none), evaluated contact by
/// contact (evaluate) or a block of contacts at once (evaluate_lanes) where the laws have lane
/// kernels (lanes/lane_kernel.hpp). A law that misses a requirement of NormalLaw or TangentialLaw
/// (concepts.hpp) fails here with one message per missing member.
template <class Normal, class Tangential = NoTangentialForce<typename Normal::scalar_type>>
class ContactModel {
    static_assert(detail::check_normal_law<Normal>(), "ContactModel: Normal is not a NormalLaw (see the messages above)");
    static_assert(detail::check_tangential_law<Tangential>(),
                  "ContactModel: Tangential is not a TangentialLaw (see the messages above)");
    static_assert(std::same_as<typename Normal::scalar_type, typename Tangential::scalar_type>,
                  "ContactModel: the normal and tangential laws must have the same scalar_type");

public:
    using scalar_type = typename Normal::scalar_type;  ///< float, double or long double
    using normal_law = Normal;                         ///< the normal law
    using tangential_law = Tangential;                 ///< the tangential law
    /// Both laws' histories side by side (an empty one takes no room); a ContactHistory.
    using history_type = detail::CombinedHistory<typename Normal::history_type, typename Tangential::history_type>;
    /// False when the tangential law is NoTangentialForce: no tangential work or memory.
    static constexpr bool has_tangential = !std::is_same_v<Tangential, NoTangentialForce<scalar_type>>;
    /// True when the normal law reads the contact's motion (NormalLawSeesMotion): only then does
    /// the engine measure dh/dt and m_pq per contact.
    static constexpr bool sees_motion = NormalLawSeesMotion<Normal>;

    /// The model evaluates lanes of contacts at once (evaluate_lanes), which the engine then calls
    /// instead of evaluate per contact: when the tangential law has a lane kernel (LaneKernel), or
    /// there is none. A normal law without one (the state machines of the elastic-plastic laws) is
    /// evaluated lane by lane inside evaluate_lanes.
    static constexpr bool has_lane_kernel = LaneScalar<scalar_type> && (!has_tangential || LaneKernel<Tangential>);

    /// The model of the two laws (copied in).
    explicit ContactModel(Normal normal = Normal{}, Tangential tangential = Tangential{})
        : normal_(std::move(normal)), tangential_(std::move(tangential)) {}

    /// The normal law.
    [[nodiscard]] const Normal& normal() const noexcept { return normal_; }
    /// The tangential law.
    [[nodiscard]] const Tangential& tangential() const noexcept { return tangential_; }
    /// visit("normal." + name, value) and visit("tangential." + name, value) for each parameter the
    /// laws report through their optional visit_parameters (core/parameter_fingerprint.hpp); a law
    /// without it reports nothing.
    template <class Visitor>
    void visit_parameters(Visitor&& visit) const {
        if constexpr (HasVisitParameters<Normal>) {
            normal_.visit_parameters([&](std::string_view name, auto v) { visit("normal." + std::string(name), v); });
        }
        if constexpr (HasVisitParameters<Tangential>) {
            tangential_.visit_parameters([&](std::string_view name, auto v) { visit("tangential." + std::string(name), v); });
        }
    }

    /// One contact: the normal law at k.overlap, then the tangential law with its response;
    /// advances history.
    [[nodiscard]] ContactForce<scalar_type> evaluate(const ContactKinematics<scalar_type>& k,
                                                     const PairProperties<scalar_type>& pair,
                                                     history_type& history) const noexcept {
        ContactForce<scalar_type> out;
        out.normal = evaluate_normal_law(normal_, k, pair, history.normal);
        if constexpr (has_tangential) {
            out.tangential = tangential_.evaluate(k.normal, k.tangential_increment, out.normal, pair, history.tangential);
        }
        return out;
    }

    /// evaluate() for every lane of c; history(k) is lane k's history_type and pair(k) its
    /// PairProperties (called for k < c.size only). The normal law's lane kernel fills the normal
    /// columns (without one, its evaluate() runs lane by lane through pair_needs_evaluation, as the
    /// engine's per-contact loop), then the tangential law's kernel the tangential ones.
    template <class HistoryOf, class PairOf>
        requires has_lane_kernel
    void evaluate_lanes(ContactLanes<scalar_type>& c, HistoryOf&& history, PairOf&& pair) const noexcept {
        if constexpr (LaneKernel<Normal>) {
            lane_kernel<Normal>::evaluate(
                normal_, c, [&](int k) -> typename Normal::history_type& { return history(k).normal; }, pair);
        } else {
            c.normal_force.fill(scalar_type(0));
            c.contact_radius.fill(scalar_type(0));
            c.touching.fill(scalar_type(0));
            for (int k = 0; k < c.size; ++k) {
                history_type& h = history(k);
                const PairProperties<scalar_type> p = pair(k);
                // As the engine's scalar loop: a pair out of range with nothing recorded is not evaluated.
                if (!pair_needs_evaluation(c.overlap[k], normal_.interaction_range(p), h)) continue;
                ContactKinematics<scalar_type> kin;
                kin.overlap = c.overlap[k];
                if constexpr (sees_motion) {
                    kin.overlap_rate = c.overlap_rate[k];
                    kin.effective_mass = c.effective_mass[k];
                    kin.time_step = c.time_step;
                }
                const NormalResponse<scalar_type> r = evaluate_normal_law(normal_, kin, p, h.normal);
                c.normal_force[k] = r.force;
                c.contact_radius[k] = r.contact_radius;
                c.touching[k] = in_contact(r.state) ? scalar_type(1) : scalar_type(0);
            }
        }
        if constexpr (has_tangential) {
            lane_kernel<Tangential>::evaluate(
                tangential_, c, [&](int k) -> typename Tangential::history_type& { return history(k).tangential; }, pair);
        } else {
            c.tangential_x.fill(scalar_type(0));
            c.tangential_y.fill(scalar_type(0));
            c.tangential_z.fill(scalar_type(0));
        }
    }

    /// Tells each law that pair's properties have changed (Simulation::replace_species), through
    /// its optional hook `pair_properties_changed(pair, history)`; a law without one keeps its history.
    void pair_properties_changed(const PairProperties<scalar_type>& pair, history_type& history) const noexcept {
        if constexpr (requires { normal_.pair_properties_changed(pair, history.normal); }) {
            normal_.pair_properties_changed(pair, history.normal);
        }
        if constexpr (requires { tangential_.pair_properties_changed(pair, history.tangential); }) {
            tangential_.pair_properties_changed(pair, history.tangential);
        }
    }

    /// True when each law reports the energy it stores: `normal.potential(h, pair, history)` and,
    /// with friction, `tangential.potential(normal_response, pair, history)` (Hertz,
    /// ElasticPlasticAdhesive, NormalDashpot of either, CoulombFriction). EnergyTracking needs it.
    static constexpr bool has_potential =
        requires(const Normal& n, scalar_type h, const PairProperties<scalar_type>& p, const typename Normal::history_type& hn) {
            { n.potential(h, p, hn) } -> std::convertible_to<scalar_type>;
        } && (!has_tangential || requires(const Tangential& t, const NormalResponse<scalar_type>& r,
                                          const PairProperties<scalar_type>& p, const typename Tangential::history_type& ht) {
            { t.potential(r, p, ht) } -> std::convertible_to<scalar_type>;
        });

    /// The energy each law stores in the state evaluate() left (history) at this overlap and
    /// normal response; requires has_potential.
    [[nodiscard]] ContactEnergy<scalar_type> potential(scalar_type overlap, const NormalResponse<scalar_type>& normal,
                                                       const PairProperties<scalar_type>& pair, const history_type& history) const
        requires has_potential
    {
        ContactEnergy<scalar_type> e;
        e.normal = normal_.potential(overlap, pair, history.normal);
        if constexpr (has_tangential) e.tangential = tangential_.potential(normal, pair, history.tangential);
        return e;
    }

    /// The larger of the normal and tangential stiffness, for the critical time step.
    [[nodiscard]] scalar_type stiffness(scalar_type overlap, const PairProperties<scalar_type>& pair,
                                        const history_type& history) const noexcept {
        const scalar_type kn = normal_.stiffness(overlap, pair, history.normal);
        if constexpr (!has_tangential) {
            return kn;
        } else {
            auto scratch = history.normal;  ///< the state is not advanced by a stiffness query
            ContactKinematics<scalar_type> at_rest;  // the contact radius is that of the contact at rest
            at_rest.overlap = overlap;
            const auto response = evaluate_normal_law(normal_, at_rest, pair, scratch);
            return std::max(kn, tangential_.stiffness(response, pair));
        }
    }

    /// The normal law's interaction range: the largest surface gap at which the pair still acts.
    [[nodiscard]] scalar_type interaction_range(const PairProperties<scalar_type>& pair) const noexcept {
        return normal_.interaction_range(pair);
    }

private:
    [[no_unique_address]] Normal normal_;
    [[no_unique_address]] Tangential tangential_;
};

}  // namespace powdem
