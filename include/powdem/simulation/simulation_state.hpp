#pragma once
/// @file
/// Everything that defines the state of a Simulation, for checkpoints and restarts
/// (io/checkpoint.hpp). Simulation<Model, D, Rotations>::State derives from SimulationState<T, history>
/// and adds nothing but its name.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "powdem/core/error.hpp"
#include "powdem/core/parameter_fingerprint.hpp"
#include "powdem/core/types.hpp"
#include "powdem/integrate/particles.hpp"
#include "powdem/neighbour/index_pair.hpp"
#include "powdem/stress/love_weber.hpp"

namespace powdem {

/// The state a Simulation captures (capture_state) and restores (restore_state): particles, cell,
/// clock, energy bookkeeping, the listed pairs and their histories, and the results of the last
/// force evaluation.
template <Real T, class History>
struct SimulationState {
    Particles<T> particles;          ///< positions wrapped into the cell, in the simulation's order
    Matrix3<T> cell_matrix;          ///< lattice vectors as columns
    Matrix3<T> velocity_gradient;    ///< the imposed L
    std::uint64_t step;              ///< steps taken
    T time, time_step, external_work, initial_kinetic_energy;  ///< s, s, J, J (EnergyBudget)
    std::vector<IndexPair> pairs;    ///< the listed pairs, in list order
    std::vector<History> histories;  ///< one per listed pair
    // Results of the last force evaluation. A restore cannot recompute them: evaluating the
    // laws again would advance every history a second time (the spring by v dt).
    Matrix3<T> virial;  ///< Love-Weber sum (stress x volume): the next step's work, stress controllers
    std::uint64_t contacts_in_touch;  ///< contacts in touch at the last force evaluation
    T critical_time_step, energy_floor;  ///< s, J
    /// The inputs the simulation was built from (simulation_fingerprint): restore_state refuses a
    /// state of other inputs, and a checkpoint stores them.
    ParameterFingerprint parameters;
};

/// Throws invalid_parameter unless the particles of a state fit a simulation of `particles`
/// spheres over `species` species (with or without rotations): finite kinematics, species in the
/// table, positive radii and masses.
template <Real T>
void require_restorable_particles(const Particles<T>& p, std::size_t particles, std::size_t species, bool rotations) {
    if (p.size() != particles) {
        throw invalid_parameter("powdem: checkpoint holds " + std::to_string(p.size()) + " particles, the simulation " +
                                std::to_string(particles));
    }
    for (std::size_t i = 0; i < p.size(); ++i) {
        const bool finite = p.position[i].allFinite() && p.velocity[i].allFinite() && p.force[i].allFinite();
        if (!finite) throw invalid_parameter("powdem: checkpoint particle " + std::to_string(i) + " has a non-finite state");
        if (p.species[i] >= species || !(p.radius[i] > T(0)) || !(p.mass[i] > T(0))) {
            throw invalid_parameter("powdem: checkpoint particle " + std::to_string(i) + " has a species outside [0, " +
                                    std::to_string(species - 1) + "] or a non-positive radius or mass");
        }
    }
    if (!p.image.empty() && p.image.size() != p.size()) {
        throw invalid_parameter("powdem: checkpoint holds " + std::to_string(p.image.size()) + " image counters for " +
                                std::to_string(p.size()) + " particles");
    }
    if (p.has_rotations() != rotations) {
        throw invalid_parameter("powdem: checkpoint rotational state does not match the simulation's Rotations");
    }
}

/// Throws invalid_parameter unless the list rebuilt from a restored state holds the captured pairs
/// in the captured order (the histories are stored by entry).
inline void require_same_pairs(const std::vector<IndexPair>& rebuilt, const std::vector<IndexPair>& captured) {
    if (rebuilt.size() != captured.size() || !std::equal(rebuilt.begin(), rebuilt.end(), captured.begin())) {
        throw invalid_parameter("powdem: checkpoint contact list does not match the restored positions");
    }
}

/// The Love-Weber sum whose virial() is `virial`, to the bit: each add() puts one row of it into a
/// zero matrix (1 x v and 0 x v are exact; a sum that starts from +0 is never -0, so no sign of
/// zero is lost). A restore cannot recompute the sum from the laws (that would advance the histories).
template <Real T>
[[nodiscard]] LoveWeberStress<T> love_weber_from_virial(const Matrix3<T>& virial) noexcept {
    LoveWeberStress<T> stress;
    for (int k = 0; k < 3; ++k) stress.add(Vector3<T>::Unit(k), virial.row(k).transpose());
    return stress;
}

}  // namespace powdem
