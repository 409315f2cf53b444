#pragma once
/// @file
/// The settings of a Simulation: the time-step control, mass scaling, neighbour skin, failure
/// thresholds, deformation scheme, threads and particle re-ordering, and their validation.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>

#include "powdem/cell/affine_deformation.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// Where a contact takes the spheres' spin into its sliding velocity (Rotations = true only):
/// the relative velocity of the contact point adds (arm_p w_p + arm_q w_q) x n.
enum class SpinLeverArm : std::uint8_t {
    /// arm = r - h/2, the contact point at the middle of the overlap: the torque's own lever arm,
    /// so the friction's work on the spins is what its spring stores and dissipates.
    contact_point,
    /// arm = r, each sphere's undeformed surface, while the torque still acts at r - h/2: what
    /// LAMMPS's pair_style granular does. For reproducing such a code's runs step for step.
    radius,
};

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
    /// The spin's lever arm in the contact-point velocity (SpinLeverArm; rotations only).
    SpinLeverArm spin_lever_arm = SpinLeverArm::contact_point;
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
    if (s.spin_lever_arm != SpinLeverArm::contact_point && s.spin_lever_arm != SpinLeverArm::radius) {
        throw invalid_parameter("powdem: spin_lever_arm = " + std::to_string(int(s.spin_lever_arm)) +
                                " is not a SpinLeverArm (allowed: contact_point, radius)");
    }
    return s;
}

}  // namespace powdem
