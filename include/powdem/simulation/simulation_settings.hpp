#pragma once
/// @file
/// The settings of a Simulation: the time-step control, mass scaling, neighbour skin, failure
/// thresholds, deformation scheme, threads and particle re-ordering, and their validation.

#include <cstddef>
#include <limits>

#include "powdem/cell/affine_deformation.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// How a Simulation runs; every field has a working default. Checked by validated_settings().
template <Real T>
struct SimulationSettings {
    T time_step = T(0);             ///< s; 0: adaptive, time_step_safety x the critical step
    T time_step_safety = T(0.2);    ///< fraction of the critical step, (0, 1]
    T mass_scaling = T(1);          ///< uniform factor on every mass, >= 1
    T skin_ratio = T(0.2);          ///< Verlet skin over the smallest radius (0.2 R = 0.1 d, as the peers; polydisperse: the small spheres' lists stay short)
    T max_overlap_ratio = T(0.5);   ///< h / min(r_p, r_q) above which the run stops
    T energy_blow_up_factor = T(2); ///< kinetic energy above this x (work in + initial) stops the run; +inf: off
    std::size_t time_step_update_every = 50;  ///< steps between critical-step estimates
    DeformationScheme deformation = DeformationScheme::exponential;  ///< E from L dt (cell/affine_deformation.hpp)
    /// Threads for the force and integration loops: 1 serial, 0 OpenMP's default, n. The results
    /// are the same to the last bit for every count (core/parallel.hpp); without OpenMP always 1.
    int threads = 1;
    /// Re-number the particles in linked-cell order at every neighbour rebuild, so that neighbours
    /// sit close in memory (large packings run faster). Particle indices then change at rebuilds:
    /// Simulation::original_index() maps them back. Needs a reorderable history
    /// (history_is_reorderable, contact/contact_history.hpp).
    bool reorder_particles = false;
};

/// The settings unchanged if every field is in its range; otherwise throws invalid_parameter
/// naming the field, its value and the allowed range.
template <Real T>
const SimulationSettings<T>& validated_settings(const SimulationSettings<T>& s) {
    require_non_negative("time_step", s.time_step);
    require_in_range("time_step_safety", s.time_step_safety, T(0), Bound::open, T(1), Bound::closed);
    require_in_range("mass_scaling", s.mass_scaling, T(1), Bound::closed, std::numeric_limits<T>::infinity(), Bound::open);
    require_non_negative("skin_ratio", s.skin_ratio);
    require_positive("max_overlap_ratio", s.max_overlap_ratio);
    require_in_range("energy_blow_up_factor", s.energy_blow_up_factor, T(1), Bound::open, std::numeric_limits<T>::infinity(),
                     Bound::closed);
    require_in_range("threads", T(s.threads), T(0), Bound::closed, T(1024), Bound::closed);
    if (s.time_step_update_every == 0) {
        throw invalid_parameter("powdem: time_step_update_every = 0 is outside the allowed range [1, +inf)");
    }
    return s;
}

}  // namespace powdem
