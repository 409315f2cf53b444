#pragma once
/// \file
/// A record of a packing at a mark of a loading path (D0, the unloaded state): what a summary
/// reports of it, in double.

#include <array>
#include <cstddef>
#include <cstdint>

#include "powdem/analysis/packing_statistics.hpp"
#include "powdem/contact/normal_response.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// The packing at one instant. Plain data (trivially copyable), so checkpoints store it.
struct PackingSnapshot {
    std::uint64_t step = 0;
    double relative_density = 0;
    double volume = 0;                   ///< of the cell, m^3
    double mean_pressure = 0;            ///< Pa, compression positive
    std::array<double, 6> stress{};      ///< xx yy zz xy xz yz of the symmetric stress, Pa
    std::array<double, 9> cell{};        ///< the cell matrix, row-major
    PackingStatistics<double> statistics;
    std::size_t unloading_contacts = 0;  ///< touching contacts whose normal law is on an unloading branch
    std::size_t unloading_pairs = 0;     ///< listed pairs on an unloading branch (touching or not)
};

/// Row-major copy of a 3x3 matrix, in double.
template <class T>
[[nodiscard]] std::array<double, 9> to_row_major(const Matrix3<T>& m) {
    std::array<double, 9> a{};
    for (int k = 0; k < 9; ++k) a[std::size_t(k)] = double(m(k / 3, k % 3));
    return a;
}

/// The matrix of a row-major array (to_row_major's inverse).
[[nodiscard]] inline Matrix3<double> from_row_major(const std::array<double, 9>& a) {
    Matrix3<double> m;
    for (int k = 0; k < 9; ++k) m(k / 3, k % 3) = a[std::size_t(k)];
    return m;
}

/// Takes a snapshot of sim (a Simulation, or anything packing_statistics accepts that also has
/// symmetric_stress(), cell() and for_each_listed_pair()).
template <class Sim>
[[nodiscard]] PackingSnapshot take_snapshot(const Sim& sim) {
    using T = typename Sim::scalar_type;
    const auto st = packing_statistics(sim);
    PackingSnapshot s;
    s.step = sim.step_count();
    s.relative_density = double(sim.relative_density());
    s.volume = double(sim.cell().volume());
    s.mean_pressure = double(sim.mean_pressure());
    const Matrix3<double> sigma = sim.symmetric_stress().template cast<double>();
    s.stress = {sigma(0, 0), sigma(1, 1), sigma(2, 2), sigma(0, 1), sigma(0, 2), sigma(1, 2)};
    s.cell = to_row_major<T>(sim.cell().matrix());
    s.statistics = {st.particles, st.contacts, st.elastic_contacts, st.detached_pairs, st.soft_contacts, st.outside_model,
                    double(st.coordination), double(st.elastic_contact_fraction), double(st.mean_contact_force),
                    double(st.elastic_energy), double(st.mean_radius_ratio), double(st.mean_adhesion_parameter)};
    sim.for_each_contact([&](const auto& c) {
        if constexpr (requires { c.force.normal.state; }) {
            if (c.force.normal.state == NormalState::unloading) ++s.unloading_contacts;
        }
    });
    sim.for_each_listed_pair([&](std::size_t, std::size_t, const auto&, const auto& history) {
        if constexpr (requires { history.normal.state; }) {
            if (history.normal.state == NormalState::unloading) ++s.unloading_pairs;
        }
    });
    return s;
}

}  // namespace powdem
