#pragma once
/// @file
/// Contacts side by side: the structure-of-arrays form in which the engine hands a block of pairs
/// to a contact model that evaluates them all at once, in plain loops over lanes that the compiler
/// turns into SIMD instructions (lane_math.hpp).
///
/// The columns are those every model needs: the geometry in, the normal and tangential forces
/// out. A law's lane kernel (lane_kernel.hpp) reads whatever else it needs per lane (its history,
/// the pair's yield stress or work of adhesion) through the history(k) and pair(k) callables it is
/// given, into columns of its own. ContactModel::has_lane_kernel says whether a model can be
/// evaluated in lanes; lanes give evaluate()'s results (tests/contact/test_contact_lanes.cpp,
/// tests/simulation/test_lanes_engine.cpp).

#include <limits>

#include "powdem/contact/lanes/lane_math.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// One block of up to `width` contacts, a column per quantity.
template <Real T>
struct ContactLanes {
    static constexpr int width = lane_width;  ///< contacts per block
    using Column = LaneColumn<T>;             ///< one quantity for every lane

    /// Lanes holding contacts, [0, size); the caller sets the others to a separated pair
    /// (overlap < 0, unit normal, positive pair properties) and gives them no history or pair.
    int size = 0;

    // In, per contact, as ContactKinematics and PairProperties hold them.
    Column overlap;                                  ///< h
    Column normal_x, normal_y, normal_z;             ///< unit normal, first to second
    Column increment_x, increment_y, increment_z;    ///< tangential displacement increment of the first
    Column effective_radius, effective_modulus;      ///< r_pq, E_pq (Eq. 1-2)
    // In, the pair's own tangential parameters (PairProperties): NaN, the default, where the pair
    // takes the tangential law's (so a caller that does not fill them gets the law's).
    Column friction_coefficient = not_set();         ///< mu of the pair
    Column tangential_stiffness_ratio = not_set();   ///< k_t / (2 E_pq a) of the pair
    // In, filled only for a model whose normal law sees the motion (ContactModel::sees_motion).
    Column overlap_rate;                             ///< dh/dt, > 0 approaching
    Column effective_mass;                           ///< m_pq (1 in unused lanes)
    T time_step{};                                   ///< dt of the step

    // Out, per contact, as NormalResponse and the tangential force hold them.
    Column normal_force;                             ///< N, compressive positive
    Column contact_radius;                           ///< a
    Column touching;                                 ///< 1 where in contact (in_contact(state)), else 0
    Column tangential_x, tangential_y, tangential_z; ///< tangential force on the first particle

private:
    static Column not_set() noexcept {
        Column c;
        c.fill(std::numeric_limits<T>::quiet_NaN());
        return c;
    }
};

}  // namespace powdem
