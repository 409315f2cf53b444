#pragma once
/// @file
/// What the engine asks of a contact model (docs/concepts/simulation_contact_model.md).
/// ContactModel<Normal, Tangential> models it; a user's own model may too. The concept is a
/// conjunction of named parts, so a type that misses one is rejected with the name of the part
/// (e.g. `detail::model_has_stiffness`) and the expression that is not valid.

#include <concepts>
#include <type_traits>

#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/lanes/contact_lanes.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

namespace detail {

/// M::scalar_type names a floating-point type.
template <class M>
concept model_has_scalar_type = requires { typename M::scalar_type; } && Real<typename M::scalar_type>;

/// M::history_type names the per-contact memory: default-constructed for an untouched pair and
/// trivially copyable (ContactStore keeps it beside the neighbour list; checkpoints copy its bytes).
template <class M>
concept model_has_history_type = requires { typename M::history_type; } &&
                                 std::default_initializable<typename M::history_type> &&
                                 std::is_trivially_copyable_v<typename M::history_type>;

/// m.evaluate(kinematics, pair, history) -> ContactForce, noexcept: it runs in the parallel pair loop.
template <class M>
concept model_has_evaluate = requires(const M& m, const ContactKinematics<typename M::scalar_type>& k,
                                      const PairProperties<typename M::scalar_type>& pair,
                                      typename M::history_type& history) {
    { m.evaluate(k, pair, history) } noexcept -> std::same_as<ContactForce<typename M::scalar_type>>;
};

/// m.stiffness(overlap, pair, history): an upper bound of the contact's stiffness (N/m) for the
/// critical time step; it does not advance the history.
template <class M>
concept model_has_stiffness = requires(const M& m, typename M::scalar_type overlap,
                                       const PairProperties<typename M::scalar_type>& pair,
                                       const typename M::history_type& history) {
    { m.stiffness(overlap, pair, history) } -> std::convertible_to<typename M::scalar_type>;
};

/// m.interaction_range(pair): the largest surface gap (m, >= 0) at which the pair can feel a force.
template <class M>
concept model_has_interaction_range = requires(const M& m, const PairProperties<typename M::scalar_type>& pair) {
    { m.interaction_range(pair) } -> std::convertible_to<typename M::scalar_type>;
};

/// `static constexpr bool has_tangential`: false lets the engine skip relative velocities.
template <class M>
concept model_declares_has_tangential = requires {
    { M::has_tangential } -> std::convertible_to<bool>;
    requires (M::has_tangential || !M::has_tangential);  // a constant expression
};

/// The optional lane kernel: a model that declares `has_lane_kernel = true` provides
/// `evaluate_lanes(ContactLanes<T>&, history_of, pair_of)` with history_of(k) -> history_type&
/// and pair_of(k) -> PairProperties<T> for lane k.
template <class M>
concept model_lane_kernel_consistent =
    !requires { requires M::has_lane_kernel; } ||
    requires(const M& m, ContactLanes<typename M::scalar_type>& c, typename M::history_type& (*history_of)(int),
             PairProperties<typename M::scalar_type> (*pair_of)(int)) { m.evaluate_lanes(c, history_of, pair_of); };

}  // namespace detail

/// What Simulation asks of a contact model M (docs/concepts/simulation_contact_model.md):
/// scalar_type, history_type, evaluate (noexcept), stiffness, interaction_range, has_tangential,
/// and, if it declares a lane kernel, evaluate_lanes. The hook pair_properties_changed(pair,
/// history) is optional (model_has_pair_properties_hook).
template <class M>
concept SimulationContactModel = detail::model_has_scalar_type<M> && detail::model_has_history_type<M> &&
                                 detail::model_has_evaluate<M> && detail::model_has_stiffness<M> &&
                                 detail::model_has_interaction_range<M> && detail::model_declares_has_tangential<M> &&
                                 detail::model_lane_kernel_consistent<M>;

/// True when a model has the optional hook `pair_properties_changed(pair, history)`, which
/// Simulation::replace_species calls for every listed pair; without it histories are kept as they are.
template <class M>
inline constexpr bool model_has_pair_properties_hook =
    requires(const M& m, const PairProperties<typename M::scalar_type>& pair, typename M::history_type& history) {
        m.pair_properties_changed(pair, history);
    };

/// True when M declares `static constexpr bool sees_motion = true` (ContactModel: its normal law is
/// a NormalLawSeesMotion): the engine then fills ContactKinematics' overlap_rate, effective_mass
/// and time_step (and the lanes' columns of them); for any other model it leaves them 0.
template <class M>
inline constexpr bool model_sees_motion = requires { requires M::sees_motion; };

/// True when M declares `static constexpr bool tracks_energy = true` (EnergyTracking,
/// contact/energy_tracking.hpp): the engine then keeps the energy books (Simulation::energy_ledger).
template <class M>
inline constexpr bool model_tracks_energy = requires { requires M::tracks_energy; };

/// True when the engine evaluates M in lanes: the model declares a lane kernel and the build has
/// SIMD selects (lanes_vectorise, contact/lanes/contact_lanes.hpp).
template <class M>
inline constexpr bool model_uses_lanes = lanes_vectorise && requires { requires M::has_lane_kernel; };

}  // namespace powdem
