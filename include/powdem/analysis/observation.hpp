#pragma once
/// \file
/// One observation of a packing: strain, stress, D, Z, the contact statistics and the
/// quasi-static indicators (a row of powdem-compact's history.csv, io/history_csv.hpp).

#include <array>
#include <cstdint>

#include "powdem/analysis/hencky_strain.hpp"
#include "powdem/analysis/packing_statistics.hpp"
#include "powdem/analysis/quasi_static_indicators.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// One observation, in double whatever the simulation's scalar type. Plain data (trivially
/// copyable): a checkpoint stores a vector of them as bytes (CheckpointSections::put_values).
struct Observation {
    std::uint64_t step = 0;
    double time = 0;
    std::uint32_t stage = 0;             ///< an index the caller chooses (e.g. the stage's, see run_stages)
    std::array<double, 6> strain{};      ///< xx yy zz xy xz yz: Hencky (hencky_strain), extension positive
    std::array<double, 6> stress{};      ///< same order, Pa, compression positive (symmetric part of Eq. 15)
    double mean_pressure = 0, relative_density = 0, coordination = 0, elastic_contact_fraction = 0;
    std::size_t snapped_contacts = 0;    ///< listed pairs detached (PackingStatistics::detached_pairs)
    double mean_radius_ratio = 0, mean_adhesion_parameter = 0;
    double unbalanced_force_ratio = 0, kinetic_energy_ratio = 0, inertial_number = 0;
    std::size_t contacts = 0, elastic_contacts = 0;

    /// The three quasi-static indicators of this observation.
    [[nodiscard]] QuasiStaticIndicators<double> indicators() const noexcept {
        return {unbalanced_force_ratio, kinetic_energy_ratio, inertial_number};
    }
};

/// Observes sim now. Needs what packing_statistics and quasi_static_indicators need (Simulation
/// has it), plus symmetric_stress(), time() and cell().
/// \param stage        stored in Observation::stage
/// \param initial_cell the reference of the strain (the cell matrix at the start of the run)
template <class Sim>
[[nodiscard]] Observation observe(const Sim& sim, std::uint32_t stage, const Matrix3<double>& initial_cell) {
    const auto st = packing_statistics(sim);
    const auto q = quasi_static_indicators(sim, st);
    const Matrix3<double> s = sim.symmetric_stress().template cast<double>();
    Observation r;
    r.step = sim.step_count();
    r.time = double(sim.time());
    r.stage = stage;
    r.strain = hencky_strain(sim.cell().matrix().template cast<double>(), initial_cell);
    r.stress = {s(0, 0), s(1, 1), s(2, 2), s(0, 1), s(0, 2), s(1, 2)};
    r.mean_pressure = s.trace() / 3;
    r.relative_density = double(sim.relative_density());
    r.coordination = double(st.coordination);
    r.elastic_contact_fraction = double(st.elastic_contact_fraction);
    r.snapped_contacts = st.detached_pairs;
    r.mean_radius_ratio = double(st.mean_radius_ratio);
    r.mean_adhesion_parameter = double(st.mean_adhesion_parameter);
    r.unbalanced_force_ratio = double(q.unbalanced_force_ratio);
    r.kinetic_energy_ratio = double(q.kinetic_elastic_ratio);
    r.inertial_number = double(q.inertial_number);
    r.contacts = st.contacts;
    r.elastic_contacts = st.elastic_contacts;
    return r;
}

}  // namespace powdem
