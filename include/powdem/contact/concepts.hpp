#pragma once
/// @file
/// Everything a user type must meet to run in powdem's engine as a normal or a tangential contact
/// law, stated as concepts: NormalLaw, TangentialLaw (their histories are ContactHistory,
/// contact_history.hpp). docs/concepts/{normal_law,tangential_law}.md give them in full (valid
/// expressions, semantics, models). Each requirement is also a named piece in detail::, so that
/// ContactModel can fail with one short message per missing member (check_normal_law,
/// check_tangential_law below) rather than with a concept's whole substitution trace.

#include <concepts>
#include <type_traits>

#include "powdem/contact/contact_history.hpp"
#include "powdem/contact/contact_kinematics.hpp"
#include "powdem/contact/normal_response.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

namespace detail {
// The pieces of NormalLaw and TangentialLaw, one per requirement (see check_normal_law).
template <class L>
concept law_has_real_scalar = requires { typename L::scalar_type; } && Real<typename L::scalar_type>;
template <class L>
concept law_has_history = requires { typename L::history_type; };
template <class L>
concept law_history_is_contact_history = law_has_history<L> && ContactHistory<typename L::history_type>;
template <class L>
concept normal_law_evaluates_overlap = law_has_real_scalar<L> && law_has_history<L> &&
    requires(const L& law, typename L::scalar_type h, const PairProperties<typename L::scalar_type>& pair,
             typename L::history_type& history) {
        { law.evaluate(h, pair, history) } noexcept -> std::same_as<NormalResponse<typename L::scalar_type>>;
    };
template <class L>
concept normal_law_evaluates_motion = law_has_real_scalar<L> && law_has_history<L> &&
    requires(const L& law, const ContactKinematics<typename L::scalar_type>& k,
             const PairProperties<typename L::scalar_type>& pair, typename L::history_type& history) {
        { law.evaluate(k, pair, history) } noexcept -> std::same_as<NormalResponse<typename L::scalar_type>>;
    };
template <class L>
concept normal_law_evaluates = normal_law_evaluates_overlap<L> || normal_law_evaluates_motion<L>;
template <class L>
concept normal_law_has_stiffness = law_has_real_scalar<L> && law_has_history<L> &&
    requires(const L& law, typename L::scalar_type h, const PairProperties<typename L::scalar_type>& pair,
             const typename L::history_type& history) {
        { law.stiffness(h, pair, history) } -> std::convertible_to<typename L::scalar_type>;
    };
template <class L>
concept normal_law_has_range = law_has_real_scalar<L> &&
    requires(const L& law, const PairProperties<typename L::scalar_type>& pair) {
        { law.interaction_range(pair) } -> std::convertible_to<typename L::scalar_type>;
    };
template <class L>
concept tangential_law_evaluates = law_has_real_scalar<L> && law_has_history<L> &&
    requires(const L& law, const Vector3<typename L::scalar_type>& v,
             const NormalResponse<typename L::scalar_type>& normal,
             const PairProperties<typename L::scalar_type>& pair, typename L::history_type& history) {
        { law.evaluate(v, v, normal, pair, history) } noexcept -> std::same_as<Vector3<typename L::scalar_type>>;
    };
template <class L>
concept tangential_law_has_stiffness = law_has_real_scalar<L> &&
    requires(const L& law, const NormalResponse<typename L::scalar_type>& normal,
             const PairProperties<typename L::scalar_type>& pair) {
        { law.stiffness(normal, pair) } -> std::convertible_to<typename L::scalar_type>;
    };
}  // namespace detail

/// A normal contact law, L, with T = L::scalar_type and H = L::history_type:
///   - T is a floating-point type, H a ContactHistory (an empty type when the law needs no memory);
///   - L is copy-constructible (a model holds its laws by value);
///   - `law.evaluate(h, pair, history)`, const and noexcept: the NormalResponse<T> at overlap h
///     (> 0: interpenetration), advancing history. Its contact_radius a is the radius of the
///     contact (CoulombFriction's sticking stiffness is 2 E_pq a; a = 0: no tangential resistance).
///     A law that needs the contact's motion (a dashpot) has `law.evaluate(k, pair, history)` with
///     a ContactKinematics<T> k instead (NormalLawSeesMotion): it also gets dh/dt, m_pq and dt;
///   - `law.stiffness(h, pair, history)`, const: an upper bound of |dN/dh| in the current state, for
///     the critical time step (history is not advanced);
///   - `law.interaction_range(pair)`, const: the largest surface gap (m, >= 0) at which the law can
///     still give a force; 0 when the pair acts only while overlapping.
template <class L>
concept NormalLaw = detail::law_has_real_scalar<L> && detail::law_history_is_contact_history<L> &&
                    std::copy_constructible<L> && detail::normal_law_evaluates<L> &&
                    detail::normal_law_has_stiffness<L> && detail::normal_law_has_range<L>;

/// A NormalLaw whose evaluate reads the contact's motion (ContactKinematics: dh/dt, m_pq, dt), not
/// the overlap alone. The engine measures the motion only for such a law.
template <class L>
concept NormalLawSeesMotion = NormalLaw<L> && detail::normal_law_evaluates_motion<L>;

/// law's response to the contact k, whichever form its evaluate takes: a law that does not see
/// the motion gets k.overlap alone.
template <NormalLaw L>
[[nodiscard]] NormalResponse<typename L::scalar_type> evaluate_normal_law(
    const L& law, const ContactKinematics<typename L::scalar_type>& k,
    const PairProperties<typename L::scalar_type>& pair, typename L::history_type& history) noexcept {
    if constexpr (detail::normal_law_evaluates_motion<L>) {
        return law.evaluate(k, pair, history);
    } else {
        return law.evaluate(k.overlap, pair, history);
    }
}

/// A tangential contact law, L, with T = L::scalar_type and H = L::history_type:
///   - T, H and copying as for NormalLaw;
///   - `law.evaluate(n, dxi, normal, pair, history)`, const and noexcept: the tangential force
///     (Vector3<T>) on the first particle, given the unit normal n (first towards second), the
///     relative tangential displacement increment dxi of the first particle over the step and this
///     step's NormalResponse, advancing history;
///   - `law.stiffness(normal, pair)`, const: the tangential stiffness, for the critical time step.
template <class L>
concept TangentialLaw = detail::law_has_real_scalar<L> && detail::law_history_is_contact_history<L> &&
                        std::copy_constructible<L> && detail::tangential_law_evaluates<L> &&
                        detail::tangential_law_has_stiffness<L>;

namespace detail {

/// Asserts each requirement of NormalLaw with its own message naming the missing member; true when
/// L is a NormalLaw. Used in ContactModel: `static_assert(detail::check_normal_law<Normal>())`.
template <class L>
constexpr bool check_normal_law() {
    static_assert(law_has_real_scalar<L>, "NormalLaw: needs `using scalar_type = float, double or long double`");
    static_assert(law_has_history<L>, "NormalLaw: needs `using history_type = ...` (NoHistory when it keeps none)");
    if constexpr (law_has_history<L>) check_contact_history<typename L::history_type>();
    static_assert(std::copy_constructible<L>, "NormalLaw: the law must be copy-constructible");
    static_assert(normal_law_evaluates<L>,
                  "NormalLaw: needs `NormalResponse<T> evaluate(T overlap, const PairProperties<T>&, history_type&) "
                  "const noexcept` (or, to see the motion, the same with `const ContactKinematics<T>&` first)");
    static_assert(normal_law_has_stiffness<L>,
                  "NormalLaw: needs `T stiffness(T overlap, const PairProperties<T>&, const history_type&) const`");
    static_assert(normal_law_has_range<L>,
                  "NormalLaw: needs `T interaction_range(const PairProperties<T>&) const` (0: contact only)");
    return NormalLaw<L>;
}

/// As check_normal_law, for TangentialLaw.
template <class L>
constexpr bool check_tangential_law() {
    static_assert(law_has_real_scalar<L>, "TangentialLaw: needs `using scalar_type = float, double or long double`");
    static_assert(law_has_history<L>,
                  "TangentialLaw: needs `using history_type = ...` (NoHistory when it keeps none)");
    if constexpr (law_has_history<L>) check_contact_history<typename L::history_type>();
    static_assert(std::copy_constructible<L>, "TangentialLaw: the law must be copy-constructible");
    static_assert(tangential_law_evaluates<L>,
                  "TangentialLaw: needs `Vector3<T> evaluate(const Vector3<T>& n, const Vector3<T>& increment, "
                  "const NormalResponse<T>&, const PairProperties<T>&, history_type&) const noexcept`");
    static_assert(tangential_law_has_stiffness<L>,
                  "TangentialLaw: needs `T stiffness(const NormalResponse<T>&, const PairProperties<T>&) const`");
    return TangentialLaw<L>;
}

}  // namespace detail

}  // namespace powdem
