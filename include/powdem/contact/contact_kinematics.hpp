#pragma once
/// @file
/// The geometry and motion of one contact for one step, as the caller (the engine, the test
/// harness, a collision driver) measures it and hands it to a contact model.

#include "powdem/core/types.hpp"

namespace powdem {

/// One contact for one step. The first three members are what every law reads; the motion
/// members are filled by the engine only for a model whose normal law reads them
/// (NormalLawSeesMotion, concepts.hpp), so a rate-independent model pays nothing for them.
template <Real T>
struct ContactKinematics {
    T overlap{};                                                  ///< h = r_p + r_q - |x_q - x_p|
    Vector3<T> normal = Vector3<T>::UnitX();                      ///< unit, from the first particle to the second
    Vector3<T> tangential_increment = Vector3<T>::Zero();         ///< relative displacement of the first particle
    /// dh/dt (m/s), > 0 while the surfaces approach: the normal component of the first particle's
    /// velocity relative to the second's (affine field included), n . (v_p - v_q).
    T overlap_rate{};
    /// m_pq = m_p m_q / (m_p + m_q) (kg, the engine's scaled masses); 0 when the caller has none.
    T effective_mass{};
    T time_step{};  ///< the step over which tangential_increment was made (s); 0 when the caller has none
};

}  // namespace powdem
