#pragma once
// The empty laws: compose a ContactModel without a normal or without a tangential force. They hold
// nothing, remember nothing and cost nothing.

#include "powdem/contact/normal_response.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// The empty normal law: no force, never in contact.
template <Real T>
struct NoNormalForce {
    using scalar_type = T;           ///< float, double or long double
    using history_type = NoHistory;  ///< no memory
    /// Separated, no force.
    [[nodiscard]] NormalResponse<T> evaluate(T, const PairProperties<T>&, history_type&) const noexcept { return {}; }
    /// 0.
    [[nodiscard]] T stiffness(T, const PairProperties<T>&, const history_type&) const noexcept { return T(0); }
    /// 0.
    [[nodiscard]] T interaction_range(const PairProperties<T>&) const noexcept { return T(0); }
};

/// The empty tangential law: a ContactModel with it has no friction (has_tangential false).
template <Real T>
struct NoTangentialForce {
    using scalar_type = T;           ///< float, double or long double
    using history_type = NoHistory;  ///< no memory
    /// No force.
    [[nodiscard]] Vector3<T> evaluate(const Vector3<T>&, const Vector3<T>&, const NormalResponse<T>&,
                                      const PairProperties<T>&, history_type&) const noexcept {
        return Vector3<T>::Zero();
    }
    /// 0.
    [[nodiscard]] T stiffness(const NormalResponse<T>&, const PairProperties<T>&) const noexcept { return T(0); }
};

}  // namespace powdem
