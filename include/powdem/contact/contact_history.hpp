#pragma once
/// @file
/// What the rest of powdem asks of a per-contact history, in one place: whether it holds
/// something a reset would lose (history_is_active), whether it can follow a re-numbering of the
/// particles (swap_roles / swap_symmetric), and the one gate that decides whether a listed pair
/// is handed to its law at all (pair_needs_evaluation). The contact store, the contact model and
/// the engine all use these. The ContactHistory concept states them together;
/// docs/concepts/contact_history.md gives them in full.

#include <concepts>
#include <type_traits>

#include "powdem/core/types.hpp"

namespace powdem {

namespace detail {
template <class H>
concept history_with_active = requires(const H& h) {
    { h.active() } -> std::convertible_to<bool>;
};
template <class H>
concept history_with_swap_roles = requires(H& h) {
    h.swap_roles();
};
template <class H>
concept history_swap_symmetric = requires {
    requires H::swap_symmetric;
};
template <class>
inline constexpr bool always_false = false;
}  // namespace detail

/// A history is active when it differs from the default state: the law has recorded something a
/// silent reset would lose. History may define `bool active() const`; otherwise it is compared with
/// History{} through operator==. An empty history is never active.
template <class History>
constexpr bool history_is_active(const History& history) {
    if constexpr (std::is_empty_v<History>) {
        return false;
    } else if constexpr (detail::history_with_active<History>) {
        return history.active();
    } else if constexpr (std::equality_comparable<History>) {
        return !(history == History{});
    } else {
        static_assert(detail::always_false<History>,
                      "history_is_active: give History `bool active() const` or operator==");
        return true;
    }
}

/// True when a history can follow an exchange of its pair's first and second particle: it is
/// empty, has `swap_roles()` (reverses the oriented data it stores) or declares
/// `static constexpr bool swap_symmetric = true` (it stores none).
template <class History>
inline constexpr bool history_is_reorderable = std::is_empty_v<History> || detail::history_with_swap_roles<History> ||
                                               detail::history_swap_symmetric<History>;

/// Reverses the oriented data of a history when its pair's roles exchange (no-op when it has none).
template <class History>
constexpr void swap_history_roles(History& history) noexcept {
    if constexpr (detail::history_with_swap_roles<History>) history.swap_roles();
}

/// The evaluation gate: a listed pair is handed to its law when its surfaces are within the law's
/// interaction range (overlap >= -range) or its history is active (a neck stretched past the
/// range, a remembered plastic indentation). A NaN overlap passes, so that the law propagates it.
template <Real T, class History>
[[nodiscard]] constexpr bool pair_needs_evaluation(T overlap, T interaction_range, const History& history) noexcept {
    return !(overlap < -interaction_range) || history_is_active(history);
}

namespace detail {
/// H can say whether it is active: it is empty, has `bool active() const`, or compares with H{}.
template <class H>
concept history_reports_activity = std::is_empty_v<H> || history_with_active<H> || std::equality_comparable<H>;
}  // namespace detail

/// A per-contact memory the engine can store, reset and re-number:
///   - trivially copyable (flat contact stores, binary checkpoints, no destructor to run);
///   - default-initializable, the default state being that of a pair that has never touched;
///   - it says whether it holds anything a silent reset would lose: `bool active() const`, or
///     operator== (active = differs from H{}), or it is empty (history_is_active);
///   - it follows an exchange of its pair's particles: `swap_roles()` (reverses what it stores
///     oriented from the first particle to the second), `static constexpr bool swap_symmetric =
///     true` (it stores nothing oriented), or it is empty (history_is_reorderable).
template <class H>
concept ContactHistory = std::is_trivially_copyable_v<H> && std::default_initializable<H> &&
                         detail::history_reports_activity<H> && history_is_reorderable<H>;

namespace detail {

/// Asserts each requirement of ContactHistory with its own message; true when H is one. The
/// checks of NormalLaw and TangentialLaw (concepts.hpp) run it on their law's history_type.
template <class H>
constexpr bool check_contact_history() {
    static_assert(std::is_trivially_copyable_v<H>,
                  "ContactHistory: history_type must be trivially copyable (flat contact stores, checkpoints)");
    static_assert(std::default_initializable<H>,
                  "ContactHistory: history_type must be default-initializable (the state of an untouched pair)");
    static_assert(history_reports_activity<H>,
                  "ContactHistory: history_type needs `bool active() const` or operator== (may a store drop it?)");
    static_assert(history_is_reorderable<H>,
                  "ContactHistory: history_type needs `void swap_roles()` or `static constexpr bool swap_symmetric "
                  "= true` (re-numbered particles)");
    return ContactHistory<H>;
}

}  // namespace detail

}  // namespace powdem
