#pragma once
// Quasi-static indicators (docs/theory.md section 6): evidence that a run stayed near equilibrium.
//   unbalanced force ratio   mean_i |F_i| / mean_c |F_c|     (0 in static equilibrium)
//   kinetic / elastic ratio  E_kin / sum_c N^2/(2 k_n)
//   inertial number          I = eps_dot d sqrt(rho / |P|)   (I < 1e-3: quasi-static)
// With mass scaling, rho and E_kin are the scaled ones: the indicators judge the run as computed.

#include <cmath>
#include <limits>

#include "powdem/analysis/packing_statistics.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

template <Real T>
struct QuasiStaticIndicators {
    T unbalanced_force_ratio = T(0);
    T kinetic_elastic_ratio = T(0);
    T inertial_number = T(0);
};

template <class Sim>
[[nodiscard]] QuasiStaticIndicators<typename Sim::scalar_type> quasi_static_indicators(
    const Sim& sim, const PackingStatistics<typename Sim::scalar_type>& stats) {
    using T = typename Sim::scalar_type;
    constexpr T inf = std::numeric_limits<T>::infinity();
    QuasiStaticIndicators<T> q;
    const auto& p = sim.particles();
    T net = T(0), mass = T(0), diameter = T(0);
    for (std::size_t i = 0; i < p.size(); ++i) {
        net += p.force[i].norm();
        mass += p.mass[i];
        diameter += T(2) * p.radius[i];
    }
    net /= T(p.size());
    diameter /= T(p.size());
    q.unbalanced_force_ratio = stats.mean_contact_force > T(0) ? net / stats.mean_contact_force : (net > T(0) ? inf : T(0));
    const T kinetic = sim.kinetic_energy();
    q.kinetic_elastic_ratio = stats.elastic_energy > T(0) ? kinetic / stats.elastic_energy : (kinetic > T(0) ? inf : T(0));
    const T rate = sim.velocity_gradient().cwiseAbs().maxCoeff();
    const T density = mass / p.solid_volume();
    const T pressure = std::abs(sim.mean_pressure());
    q.inertial_number = pressure > T(0) ? rate * diameter * std::sqrt(density / pressure) : (rate > T(0) ? inf : T(0));
    return q;
}

}  // namespace powdem
