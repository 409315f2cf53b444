#pragma once
/// \file
/// history.csv: one line per Observation (analysis/observation.hpp).

#include <cstdio>
#include <filesystem>
#include <ostream>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "powdem/analysis/observation.hpp"
#include "powdem/io/atomic_file.hpp"

namespace powdem {

namespace detail {

inline void write_history_rows(std::ostream& out, std::span<const Observation> rows,
                               std::span<const std::string> stage_names) {
    out << "step,time,stage,strain_xx,strain_yy,strain_zz,strain_xy,strain_xz,strain_yz,"
           "stress_xx,stress_yy,stress_zz,stress_xy,stress_xz,stress_yz,mean_pressure,relative_density,coordination,"
           "elastic_contact_fraction,snapped_contacts,mean_radius_ratio,mean_adhesion_parameter,"
           "unbalanced_force_ratio,kinetic_energy_ratio,inertial_number\n";
    char line[768];
    for (const Observation& r : rows) {
        if (r.stage >= stage_names.size()) {
            throw std::runtime_error("write_history_csv: row at step " + std::to_string(r.step) + " has stage " +
                                     std::to_string(r.stage) + ", outside the " + std::to_string(stage_names.size()) + " names");
        }
        std::snprintf(line, sizeof line,
                      "%llu,%.9g,%s,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.6g,%.6g,%zu,"
                      "%.6g,%.6g,%.6g,%.6g,%.6g\n",
                      static_cast<unsigned long long>(r.step), r.time, stage_names[r.stage].c_str(), r.strain[0], r.strain[1],
                      r.strain[2], r.strain[3], r.strain[4], r.strain[5], r.stress[0], r.stress[1], r.stress[2], r.stress[3],
                      r.stress[4], r.stress[5], r.mean_pressure, r.relative_density, r.coordination, r.elastic_contact_fraction,
                      r.snapped_contacts, r.mean_radius_ratio, r.mean_adhesion_parameter, r.unbalanced_force_ratio,
                      r.kinetic_energy_ratio, r.inertial_number);
        out << line;
    }
}

}  // namespace detail

/// Writes rows to file as CSV with a header line; column `stage` is stage_names[row.stage].
/// Stresses and strains with 9 significant digits, ratios with 6. The file is replaced
/// atomically (write_file_atomically): a kill or a full disk leaves the previous file whole,
/// never a truncated one. Throws std::runtime_error, before anything is written, if a row's stage
/// has no name, and std::filesystem::filesystem_error (a std::runtime_error) naming the file and
/// the reason if it cannot be written.
inline void write_history_csv(const std::filesystem::path& file, std::span<const Observation> rows,
                              std::span<const std::string> stage_names) {
    write_file_atomically_with(file, [&](std::ostream& out) { detail::write_history_rows(out, rows, stage_names); });
}

}  // namespace powdem
