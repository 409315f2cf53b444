#pragma once
// The requirements a normal or tangential contact law meets, so that ContactModel, the engine
// and the test harness accept a user's own law beside powdem's.
//
// NormalLaw L, with T = L::scalar_type, H = L::history_type:
//   L::scalar_type                      floating-point type
//   L::history_type                     per-contact memory; default-constructed = untouched pair;
//                                       trivially copyable; an empty type when the law needs none
//   law.evaluate(h, pair, history)      NormalResponse<T> for overlap h (> 0: interpenetration),
//                                       updating history. noexcept, never throws. Its
//                                       contact_radius is the radius a of the contact: CoulombFriction
//                                       takes its sticking stiffness 2 E_pq a from it, and a = 0 means
//                                       no tangential resistance
//   law.stiffness(h, pair, history)     an upper bound of |dN/dh| in the current state, for the
//                                       critical time step
//   law.interaction_range(pair)         the largest surface gap (m, >= 0) at which the law can still
//                                       give a force; 0 when the pair acts only while overlapping
//
// TangentialLaw L:
//   L::scalar_type, L::history_type     as above
//   law.evaluate(n, dxi, normal, pair, history)
//                                       tangential force on the first particle of the pair, given the
//                                       unit normal n (first towards second), the relative tangential
//                                       displacement increment dxi of the first particle over the step,
//                                       and the normal response of this step
//   law.stiffness(normal, pair)         tangential stiffness, for the critical time step

#include <concepts>
#include <type_traits>

#include "powdem/contact/normal_response.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

template <class L>
concept NormalLaw = Real<typename L::scalar_type> && std::is_trivially_copyable_v<typename L::history_type> &&
                    std::default_initializable<typename L::history_type> &&
                    requires(const L& law, typename L::scalar_type h,
                             const PairProperties<typename L::scalar_type>& pair,
                             typename L::history_type& history) {
                        { law.evaluate(h, pair, history) } -> std::same_as<NormalResponse<typename L::scalar_type>>;
                        { law.stiffness(h, pair, history) } -> std::convertible_to<typename L::scalar_type>;
                        { law.interaction_range(pair) } -> std::convertible_to<typename L::scalar_type>;
                    };

template <class L>
concept TangentialLaw = Real<typename L::scalar_type> && std::is_trivially_copyable_v<typename L::history_type> &&
                        std::default_initializable<typename L::history_type> &&
                        requires(const L& law, const Vector3<typename L::scalar_type>& v,
                                 const NormalResponse<typename L::scalar_type>& normal,
                                 const PairProperties<typename L::scalar_type>& pair,
                                 typename L::history_type& history) {
                            { law.evaluate(v, v, normal, pair, history) } -> std::same_as<Vector3<typename L::scalar_type>>;
                            { law.stiffness(normal, pair) } -> std::convertible_to<typename L::scalar_type>;
                        };

}  // namespace powdem
