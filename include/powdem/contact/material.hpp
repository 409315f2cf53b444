#pragma once
// The material of one particle species (docs/theory.md section 1).

#include <limits>

#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// A perfectly plastic sphere material, or a purely elastic ("hard") one when yield_stress is +inf.
/// work_of_adhesion is this species' w; how unlike species mix it is decided by SpeciesTable.
template <Real T>
struct Material {
    T youngs_modulus{};                                        ///< E_p, Pa
    T poisson_ratio{};                                         ///< nu_p
    T yield_stress = std::numeric_limits<T>::infinity();       ///< Sigma_p, Pa; +inf: elastic
    T mass_density{};                                          ///< rho_p, kg/m^3
    T work_of_adhesion{};                                      ///< w, J/m^2

    /// True for a purely elastic ("hard") material: yield_stress = +inf.
    [[nodiscard]] bool is_elastic() const noexcept { return yield_stress == std::numeric_limits<T>::infinity(); }
};

/// Throws invalid_parameter naming the first field outside its range.
template <Real T>
const Material<T>& validate(const Material<T>& m) {
    constexpr T inf = std::numeric_limits<T>::infinity();
    require_positive("youngs_modulus", m.youngs_modulus);
    require_in_range("poisson_ratio", m.poisson_ratio, T(-1), Bound::open, T(0.5), Bound::open);
    require_in_range("yield_stress", m.yield_stress, T(0), Bound::open, inf, Bound::closed);
    require_positive("mass_density", m.mass_density);
    require_non_negative("work_of_adhesion", m.work_of_adhesion);
    return m;
}

/// The paper's reference material (docs/theory.md section 8, Fig. 3): E = 120 GPa, nu = 0.34,
/// Sigma = 400 MPa, w = 0.5 J/m^2. The paper gives no density; 7800 kg/m^3 (steel-like) is ours.
template <Real T>
Material<T> fig3_material() {
    return {T(120e9), T(0.34), T(400e6), T(7800), T(0.5)};
}

}  // namespace powdem
