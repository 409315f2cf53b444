#pragma once
/// @file
/// The construction inputs of a Simulation as a ParameterFingerprint (core/parameter_fingerprint.hpp):
/// what capture_state records in a State and restore_state compares, so that a checkpoint is not
/// continued by a simulation built from other inputs without saying so.

#include <cstddef>
#include <string>

#include "powdem/contact/species_table.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/parameter_fingerprint.hpp"
#include "powdem/core/types.hpp"
#include "powdem/simulation/simulation_settings.hpp"

namespace powdem {

/// How restore_state treats a state written with other parameters.
struct RestoreOptions {
    /// Restore even when the state's parameters differ from the simulation's (a compaction run
    /// with w = 0 continued with w, say). Off: the first difference is an invalid_parameter.
    bool accept_different_parameters = false;
};

/// "species[k].<field>" for every material, then "species_pair[p][q].work_of_adhesion" for every
/// p <= q: the w the pair acts with (mixed, or as set_work_of_adhesion overrode it), and its
/// friction_coefficient and tangential_stiffness_ratio where the table overrides them.
template <Real T>
[[nodiscard]] ParameterFingerprint species_fingerprint(const SpeciesTable<T>& species) {
    ParameterFingerprint f;
    for (std::size_t k = 0; k < species.size(); ++k) {
        const Material<T>& m = species.material(k);
        const std::string at = "species[" + std::to_string(k) + "].";
        f.add(at + "youngs_modulus", m.youngs_modulus);
        f.add(at + "poisson_ratio", m.poisson_ratio);
        f.add(at + "yield_stress", m.yield_stress);
        f.add(at + "mass_density", m.mass_density);
        f.add(at + "work_of_adhesion", m.work_of_adhesion);
    }
    for (std::size_t p = 0; p < species.size(); ++p) {
        for (std::size_t q = p; q < species.size(); ++q) {
            // The radii do not enter w; 1 and 1 are any valid pair.
            const PairProperties<T> pair = species.pair(p, q, T(1), T(1));
            const std::string at = "species_pair[" + std::to_string(p) + "][" + std::to_string(q) + "].";
            f.add(at + "work_of_adhesion", pair.work_of_adhesion);
            // The tangential overrides only where set: a table without them keeps its fingerprint.
            if (pair.friction_coefficient == pair.friction_coefficient) f.add(at + "friction_coefficient", pair.friction_coefficient);
            if (pair.tangential_stiffness_ratio == pair.tangential_stiffness_ratio) {
                f.add(at + "tangential_stiffness_ratio", pair.tangential_stiffness_ratio);
            }
        }
    }
    return f;
}

/// "settings.<field>" for every field that shapes the trajectory. Not threads: the results are
/// the same to the bit for every thread count (core/parallel.hpp).
template <Real T>
[[nodiscard]] ParameterFingerprint settings_fingerprint(const SimulationSettings<T>& s) {
    ParameterFingerprint f;
    f.add("settings.time_step", s.time_step);
    f.add("settings.time_step_safety", s.time_step_safety);
    f.add("settings.mass_scaling", s.mass_scaling);
    f.add("settings.skin_ratio", s.skin_ratio);
    f.add("settings.max_overlap_ratio", s.max_overlap_ratio);
    f.add("settings.energy_blow_up_factor", s.energy_blow_up_factor);
    f.add("settings.time_step_update_every", s.time_step_update_every);
    f.add("settings.deformation", s.deformation);
    f.add("settings.reorder_particles", s.reorder_particles);
    // Listed only when not the default, so that the checkpoints written before the setting existed
    // (all with the default) still restore.
    if (s.spin_lever_arm != SpinLeverArm::contact_point) f.add("settings.spin_lever_arm", s.spin_lever_arm);
    return f;
}

/// Everything a Simulation is built from, apart from the particles and the cell (which a state
/// carries itself): "model." + the model's parameters (parameters_of), the species, the settings
/// and "damping." + the damping policy's parameters. Types are not listed: a checkpoint records
/// the State's type name, which names the model and the damping.
template <class Model, class D, Real T>
[[nodiscard]] ParameterFingerprint simulation_fingerprint(const Model& model, const SpeciesTable<T>& species,
                                                          const SimulationSettings<T>& settings, const D& damping) {
    ParameterFingerprint f;
    f.append("model.", parameters_of(model));
    f.append("", species_fingerprint(species));
    f.append("", settings_fingerprint(settings));
    f.append("damping.", parameters_of(damping));
    return f;
}

/// Throws invalid_parameter naming the first differing entry with both values, unless the two
/// are equal or options.accept_different_parameters.
inline void require_same_parameters(const ParameterFingerprint& written, const ParameterFingerprint& here,
                                    const RestoreOptions& options) {
    if (options.accept_different_parameters) return;
    if (const auto diff = first_parameter_difference(written, here)) {
        throw invalid_parameter("powdem: restore_state: " + *diff +
                                " (build the simulation from the checkpoint's inputs, or pass "
                                "RestoreOptions{.accept_different_parameters = true})");
    }
}

}  // namespace powdem
