#pragma once
/// @file
/// Contacts side by side: the structure-of-arrays form in which the engine hands a block of pairs
/// to a contact model that evaluates them all at once, in plain loops over lanes that the compiler
/// turns into SIMD instructions (lane_math.hpp).
///
/// The columns are those every model needs: the geometry and the pair's properties in, the normal
/// and tangential forces out. A law's lane kernel (lane_kernel.hpp) reads whatever else it needs
/// per lane (its history) through the history(k) callable it is given, into columns of its own.
/// ContactModel::has_lane_kernel says whether a model can be evaluated in lanes; lanes give
/// evaluate()'s results (tests/contact/test_contact_lanes.cpp, tests/simulation/test_lanes_engine.cpp).

#include <limits>

#include "powdem/contact/lanes/lane_math.hpp"
#include "powdem/contact/pair_properties.hpp"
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
    // In, the pair's properties (PairProperties; set_pair or fill_pair sets them all).
    Column effective_radius, effective_modulus;      ///< r_pq, E_pq (Eq. 1-2)
    Column yield_stress = filled(std::numeric_limits<T>::infinity());  ///< Sigma_pq (Eq. 3)
    Column work_of_adhesion = filled(T(0));          ///< w of the pair
    // In, the pair's own tangential parameters (PairProperties): NaN, the default, where the pair
    // takes the tangential law's (so a caller that does not fill them gets the law's).
    Column friction_coefficient = filled(std::numeric_limits<T>::quiet_NaN());        ///< mu of the pair
    Column tangential_stiffness_ratio = filled(std::numeric_limits<T>::quiet_NaN());  ///< k_t / (2 E_pq a) of the pair
    // In, filled only for a model whose normal law sees the motion (ContactModel::sees_motion).
    Column overlap_rate;                             ///< dh/dt, > 0 approaching
    Column effective_mass;                           ///< m_pq (1 in unused lanes)
    T time_step{};                                   ///< dt of the step

    // Out, per contact, as NormalResponse and the tangential force hold them.
    Column normal_force;                             ///< N, compressive positive
    Column contact_radius;                           ///< a
    Column touching;                                 ///< 1 where in contact (in_contact(state)), else 0
    Column tangential_x, tangential_y, tangential_z; ///< tangential force on the first particle

    /// Lane k's pair properties, every column of them.
    void set_pair(int k, const PairProperties<T>& p) noexcept {
        effective_radius[k] = p.effective_radius;
        effective_modulus[k] = p.effective_modulus;
        yield_stress[k] = p.yield_stress;
        work_of_adhesion[k] = p.work_of_adhesion;
        friction_coefficient[k] = p.friction_coefficient;
        tangential_stiffness_ratio[k] = p.tangential_stiffness_ratio;
    }
    /// The same pair properties in every lane (a uniform packing).
    void fill_pair(const PairProperties<T>& p) noexcept {
        for (int k = 0; k < width; ++k) set_pair(k, p);
    }

private:
    static Column filled(T value) noexcept {
        Column c;
        c.fill(value);
        return c;
    }
};

}  // namespace powdem
