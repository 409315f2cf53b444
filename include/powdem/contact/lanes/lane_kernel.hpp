#pragma once
/// @file
/// The lane kernel of a contact law, as a trait outside the law: `lane_kernel<Law>` is empty (no
/// kernel) unless specialised, by powdem for its own laws (hertz_lanes.hpp,
/// coulomb_friction_lanes.hpp) or by a user for theirs, in their own code. The law itself stays a
/// scalar type that knows nothing of lanes. docs/concepts/lane_kernel.md states the requirements.
///
/// A specialisation provides
///
///     template <class HistoryOf, class PairOf>
///     static void evaluate(const Law& law, ContactLanes<T>& c, HistoryOf&& history, PairOf&& pair) noexcept;
///
/// where history(k) is lane k's `Law::history_type&` and pair(k) its PairProperties<T> (both valid
/// for k < c.size only). A normal law's kernel fills normal_force, contact_radius and touching of
/// every lane; a tangential law's kernel fills tangential_x/y/z from the normal columns. For every
/// lane k < c.size, the result (and history(k)) must be what `law.evaluate` gives for that contact
/// when pair_needs_evaluation holds, and no force, not touching, history untouched otherwise.
/// Lanes k >= c.size hold separated pairs; their outputs must be 0 (not touching, no force).
/// The pair's properties are columns of ContactLanes; anything else per lane (a plastic overlap)
/// the kernel gathers from history(k) into columns of its own (LaneColumn<T>), and writes back
/// through history(k).
///
/// The specialisation must be visible wherever ContactModel<..., Law, ...> is instantiated (include
/// it before, or with, the code that names the model): ContactModel::has_lane_kernel asks for it then.

#include <concepts>

#include "powdem/contact/lanes/contact_lanes.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// The lane kernel of Law: none unless specialised (see the file comment for what a
/// specialisation provides).
template <class Law>
struct lane_kernel {};

namespace detail {
/// The shape of the history(k) callable a kernel is given, for LaneKernel below.
template <class History>
struct LaneHistoryOf {
    History& operator()(int) const noexcept;
};
/// The shape of the pair(k) callable a kernel is given, for LaneKernel below.
template <class T>
struct LanePairOf {
    PairProperties<T> operator()(int) const noexcept;
};
}  // namespace detail

/// Law has a lane kernel: its scalar type is a lane type (float, double) and
/// `lane_kernel<Law>::evaluate(law, lanes, history_of, pair_of)` is valid.
template <class Law>
concept LaneKernel = LaneScalar<typename Law::scalar_type> &&
    requires(const Law& law, ContactLanes<typename Law::scalar_type>& lanes,
             detail::LaneHistoryOf<typename Law::history_type> history_of,
             detail::LanePairOf<typename Law::scalar_type> pair_of) {
        lane_kernel<Law>::evaluate(law, lanes, history_of, pair_of);
    };

}  // namespace powdem
