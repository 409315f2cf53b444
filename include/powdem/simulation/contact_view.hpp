#pragma once
/// @file
/// One listed pair as the statistics see it (Simulation::for_each_contact), and the geometry of a
/// listed pair through the lattice image fixed at the last neighbour build.

#include <array>
#include <cstddef>
#include <span>

#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// Branch, unit normal, centre distance and overlap of one pair.
template <Real T>
struct PairGeometry {
    Vector3<T> branch;  ///< minimum image at the last build, first to second (m)
    Vector3<T> normal;  ///< unit, first to second; +x for coincident centres
    T distance;         ///< |branch| (m)
    T overlap;          ///< r_i + r_j - distance (m); > 0: interpenetration
};

/// The geometry of the pair (i, j) whose second particle is seen through the lattice shift
/// `shift` (PairLayout::lattice_shifts of its image), computed as the force loop does, so that a
/// ContactView shows the forces the step used.
template <Real T>
[[nodiscard]] PairGeometry<T> pair_geometry(std::span<const Vector3<T>> position, std::span<const T> radius,
                                            std::size_t i, std::size_t j, const Vector3<T>& shift) noexcept {
    PairGeometry<T> g;
    g.branch = (position[j] - position[i]) + shift;
    g.distance = g.branch.norm();
    g.normal = g.distance > T(0) ? Vector3<T>(g.branch * (T(1) / g.distance)) : Vector3<T>(Vector3<T>::UnitX());
    g.overlap = radius[i] + radius[j] - g.distance;
    return g;
}

/// One contact in touch, handed to the visitor of Simulation::for_each_contact.
template <class Model>
struct ContactView {
    using T = typename Model::scalar_type;  ///< the model's scalar
    std::size_t first, second;              ///< particle indices (current numbering)
    const PairProperties<T>& pair;          ///< the pair's properties (Eq. 1-3)
    const typename Model::history_type& history;  ///< the stored history, not advanced
    ContactForce<T> force;  ///< re-evaluated on a copy of the history: the state is not advanced
    Vector3<T> branch;      ///< minimum image, first to second
    Vector3<T> normal;      ///< unit, first to second
    T overlap;              ///< h (m)
};

}  // namespace powdem
