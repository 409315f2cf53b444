#pragma once
/// @file
/// EnergyTracking<Model>: any contact model whose laws report their stored energy
/// (ContactModel::has_potential), wrapped so that each contact books, step by step, the work done
/// on it and where that work went: stored by the normal or the tangential law, or dissipated by
/// friction, by the normal law's hysteresis, at a snap or at a re-touch (docs/theory.md section 10).
/// Simulation sums the books after each force evaluation (energy_ledger.hpp). A model that is not
/// wrapped pays nothing: this is a separate type, with its own larger history.

#include <array>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "powdem/contact/contact_history.hpp"
#include "powdem/contact/contact_kinematics.hpp"
#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/normal_response.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/contact/unloading_energy.hpp"
#include "powdem/core/parameter_fingerprint.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// What one contact's last evaluation did to the energy (J), read and cleared by the engine.
template <Real T>
struct ContactEnergyStep {
    T normal_work{};      ///< work done on the contact along its normal, trapezoid rule: (N0 + N1) dh / 2
    T tangential_work{};  ///< along the contact plane: -(T0 + T1) . dxi / 2 (T on the first particle)
    T friction{};         ///< tangential work not stored in the spring
    T normal_loss{};      ///< normal work not stored, while the contact stays in (or out of) touch
    T snap{};             ///< the same on the step the contact is lost (a snap or a separation)
    T retouch{};          ///< the same on the step a contact forms (negative: a re-touch creates energy)
};

/// The history of EnergyTracking<Model>: the model's own (the base, so that code reading e.g.
/// history.normal works unchanged), and what the last evaluation left.
template <class Inner, Real T>
struct EnergyTrackingHistory : Inner {
    T overlap{};                            ///< at the last evaluation
    T normal_force{};                       ///< N there
    std::array<T, 3> tangential_force{};    ///< on the first particle, there
    ContactEnergy<T> stored{};              ///< the laws' stored energy there
    NormalState state = NormalState::separated;  ///< the normal state there
    bool evaluated = false;                 ///< the law ran since the engine last read `step`
    ContactEnergyStep<T> step{};            ///< that evaluation's books

    /// Active while the model's history is, or while a force acts: a pair pulled out of range in
    /// one step is evaluated once more, so its last work is booked.
    [[nodiscard]] bool active() const noexcept {
        return history_is_active(static_cast<const Inner&>(*this)) || normal_force != T(0) || tangential_force[0] != T(0) ||
               tangential_force[1] != T(0) || tangential_force[2] != T(0);
    }
    /// The model's own rule, and the force on the first particle reversed.
    void swap_roles() noexcept {
        swap_history_roles(static_cast<Inner&>(*this));
        for (T& t : tangential_force) t = -t;
    }
};

/// Model with energy books per contact: the same forces, to the bit, and per contact the step's
/// work, stored energy and losses (ContactEnergyStep). Simulation<EnergyTracking<Model>> sums
/// them (Simulation::energy_ledger). Evaluated per contact, never in lanes: the books cost x2.5
/// per particle-step with Hertz and x9.3 with the adhesive law, whose stored energy needs each
/// branch's zero-load root and beta integral every step (docs/validation.md, "The energy balance").
template <class Model>
    requires Model::has_potential
class EnergyTracking {
public:
    using scalar_type = typename Model::scalar_type;  ///< the model's
    using T = scalar_type;                             ///< short for scalar_type
    using model_type = Model;                          ///< the wrapped model
    using history_type = EnergyTrackingHistory<typename Model::history_type, T>;  ///< the model's, with the books
    static constexpr bool has_tangential = Model::has_tangential;  ///< the model's
    static constexpr bool sees_motion = Model::sees_motion;        ///< the model's
    static constexpr bool tracks_energy = true;                    ///< what Simulation looks for

    /// Wraps a copy of model.
    explicit EnergyTracking(Model model = Model{}) : model_(std::move(model)) {}

    [[nodiscard]] const Model& model() const noexcept { return model_; }  ///< The wrapped model.
    [[nodiscard]] const auto& normal() const noexcept { return model_.normal(); }  ///< The model's normal law.
    [[nodiscard]] const auto& tangential() const noexcept { return model_.tangential(); }  ///< The model's tangential law.

    /// The wrapped model's parameters (the books add none).
    template <class Visitor>
    void visit_parameters(Visitor&& visit) const {
        if constexpr (HasVisitParameters<Model>) model_.visit_parameters(visit);
    }

    /// The model's force, and the step's books in history.step.
    [[nodiscard]] ContactForce<T> evaluate(const ContactKinematics<T>& k, const PairProperties<T>& pair,
                                           history_type& history) const noexcept {
        const ContactForce<T> f = model_.evaluate(k, pair, inner(history));
        // A pair not evaluated last step (out of range, nothing held) has no force to integrate
        // from: its work starts where the law can first act, the edge of its range.
        const T from = history.normal_force != T(0) ? history.overlap : std::max(history.overlap, -model_.interaction_range(pair));
        ContactEnergyStep<T> s;
        s.normal_work = (history.normal_force + f.normal.force) * (k.overlap - from) / T(2);
        if constexpr (has_tangential) {
            const Vector3<T> before(history.tangential_force[0], history.tangential_force[1], history.tangential_force[2]);
            s.tangential_work = -(before + f.tangential).dot(k.tangential_increment) / T(2);
        }
        const ContactEnergy<T> stored = stored_energy(k.overlap, f.normal, pair, history);
        s.friction = s.tangential_work - (stored.tangential - history.stored.tangential);
        const T loss = s.normal_work - (stored.normal - history.stored.normal);
        const bool was_in = in_contact(history.state);
        const bool is_in = in_contact(f.normal.state);
        if (was_in && !is_in) {
            s.snap = loss;
        } else if (!was_in && is_in) {
            s.retouch = loss;
        } else {
            s.normal_loss = loss;
        }
        history.overlap = k.overlap;
        history.normal_force = is_in ? f.normal.force : T(0);
        history.tangential_force = {f.tangential[0], f.tangential[1], f.tangential[2]};
        history.stored = stored;
        history.state = f.normal.state;
        history.evaluated = true;
        history.step = s;
        return f;
    }

    /// The model's.
    [[nodiscard]] T stiffness(T overlap, const PairProperties<T>& pair, const history_type& history) const {
        return model_.stiffness(overlap, pair, inner(history));
    }
    /// The model's.
    [[nodiscard]] T interaction_range(const PairProperties<T>& pair) const { return model_.interaction_range(pair); }

    /// The model's hook, then the stored energy at the contact's last overlap under the new
    /// properties (history.stored; its change is not work: Simulation books it apart).
    void pair_properties_changed(const PairProperties<T>& pair, history_type& history) const noexcept {
        if constexpr (model_has_pair_properties_hook_v) model_.pair_properties_changed(pair, inner(history));
        if (!in_contact(history.state)) return;
        typename Model::history_type scratch = inner(history);  // the response at the last overlap, without advancing the history
        ContactKinematics<T> at_rest;
        at_rest.overlap = history.overlap;
        const ContactForce<T> f = model_.evaluate(at_rest, pair, scratch);
        history.stored = stored_energy(history.overlap, f.normal, pair, history);
    }

private:
    // The model's potential; NaN if a law's root search fails: the books say so, the forces go on.
    ContactEnergy<T> stored_energy(T overlap, const NormalResponse<T>& normal, const PairProperties<T>& pair,
                                   const history_type& history) const noexcept {
        try {
            return model_.potential(overlap, normal, pair, inner(history));
        } catch (...) {
            const T nan = std::numeric_limits<T>::quiet_NaN();
            return {nan, nan};
        }
    }

    using inner_history = typename Model::history_type;
    static inner_history& inner(history_type& h) noexcept { return h; }
    static const inner_history& inner(const history_type& h) noexcept { return h; }
    static constexpr bool model_has_pair_properties_hook_v =
        requires(const Model& m, const PairProperties<T>& p, typename Model::history_type& h) { m.pair_properties_changed(p, h); };
    Model model_;
};

}  // namespace powdem
