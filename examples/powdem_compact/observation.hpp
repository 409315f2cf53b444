#pragma once
// One observation of the packing (a row of history.csv), taken through the public API only:
// the cell, the Love-Weber stress, powdem::packing_statistics and the quasi-static indicators.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "powdem/analysis/packing_statistics.hpp"
#include "powdem/analysis/quasi_static_indicators.hpp"
#include "powdem/core/types.hpp"

namespace powdem_compact {

struct Row {
    std::uint64_t step = 0;
    double time = 0;
    std::string stage;
    std::array<double, 6> strain{};  // xx yy zz xy xz yz: Hencky, from the initial cell, extension positive
    std::array<double, 6> stress{};  // same order, Pa, compression positive (the symmetric part of Eq. 15)
    double mean_pressure = 0, relative_density = 0, coordination = 0, elastic_contact_fraction = 0;
    std::size_t snapped_contacts = 0;
    double mean_radius_ratio = 0, mean_adhesion_parameter = 0;
    double unbalanced_force_ratio = 0, kinetic_energy_ratio = 0, inertial_number = 0;
    std::size_t contacts = 0, elastic_contacts = 0;
};

// Lagrangian Hencky strain E = log(U) = (1/2) log(F^T F) of F = H H0^-1 (exact for any path; for
// the diagonal paths here E_ii = ln(L_i / L_i0)).
inline std::array<double, 6> hencky_strain(const powdem::Matrix3<double>& h, const powdem::Matrix3<double>& h0) {
    const powdem::Matrix3<double> f = h * h0.inverse();
    const Eigen::SelfAdjointEigenSolver<powdem::Matrix3<double>> eig(f.transpose() * f);
    const powdem::Matrix3<double> e = eig.eigenvectors() * eig.eigenvalues().array().log().matrix().asDiagonal() *
                                      eig.eigenvectors().transpose() / 2;
    return {e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(0, 2), e(1, 2)};
}

template <class Sim>
Row observe(const Sim& sim, const std::string& stage, const powdem::Matrix3<double>& initial_cell) {
    const auto st = powdem::packing_statistics(sim);
    const auto q = powdem::quasi_static_indicators(sim, st);
    const powdem::Matrix3<double> s = sim.symmetric_stress().template cast<double>();
    Row r;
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

// Rows round-trip through JSON for checkpoints (nlohmann writes doubles in shortest round-trip
// form). JSON has no inf or NaN (the inertial number at P = 0 is inf): those go as strings.
inline nlohmann::json encode(double v) {
    if (std::isfinite(v)) return v;
    return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
}
inline double decode(const nlohmann::json& j) {
    if (j.is_number()) return j.get<double>();
    const std::string s = j.get<std::string>();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
    return std::numeric_limits<double>::quiet_NaN();
}

inline void to_json(nlohmann::json& j, const Row& r) {
    j = nlohmann::json::array({r.step, encode(r.time), r.stage, r.strain, r.stress, encode(r.mean_pressure),
                               encode(r.relative_density), encode(r.coordination), encode(r.elastic_contact_fraction),
                               r.snapped_contacts, encode(r.mean_radius_ratio), encode(r.mean_adhesion_parameter),
                               encode(r.unbalanced_force_ratio), encode(r.kinetic_energy_ratio), encode(r.inertial_number),
                               r.contacts, r.elastic_contacts});
}

inline void from_json(const nlohmann::json& j, Row& r) {
    std::size_t k = 0;
    j.at(k++).get_to(r.step);
    r.time = decode(j.at(k++));
    j.at(k++).get_to(r.stage);
    j.at(k++).get_to(r.strain);
    j.at(k++).get_to(r.stress);
    for (double* v : {&r.mean_pressure, &r.relative_density, &r.coordination, &r.elastic_contact_fraction}) *v = decode(j.at(k++));
    j.at(k++).get_to(r.snapped_contacts);
    for (double* v : {&r.mean_radius_ratio, &r.mean_adhesion_parameter, &r.unbalanced_force_ratio, &r.kinetic_energy_ratio,
                      &r.inertial_number}) {
        *v = decode(j.at(k++));
    }
    j.at(k++).get_to(r.contacts);
    j.at(k++).get_to(r.elastic_contacts);
}

inline void write_history(const std::filesystem::path& file, const std::vector<Row>& rows) {
    std::ofstream out(file);
    if (!out) throw std::runtime_error("cannot write '" + file.string() + "'");
    out << "step,time,stage,strain_xx,strain_yy,strain_zz,strain_xy,strain_xz,strain_yz,"
           "stress_xx,stress_yy,stress_zz,stress_xy,stress_xz,stress_yz,mean_pressure,relative_density,coordination,"
           "elastic_contact_fraction,snapped_contacts,mean_radius_ratio,mean_adhesion_parameter,"
           "unbalanced_force_ratio,kinetic_energy_ratio,inertial_number\n";
    char line[768];
    for (const Row& r : rows) {
        std::snprintf(line, sizeof line,
                      "%llu,%.9g,%s,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.6g,%.6g,%zu,"
                      "%.6g,%.6g,%.6g,%.6g,%.6g\n",
                      static_cast<unsigned long long>(r.step), r.time, r.stage.c_str(), r.strain[0], r.strain[1],
                      r.strain[2], r.strain[3], r.strain[4], r.strain[5], r.stress[0], r.stress[1], r.stress[2],
                      r.stress[3], r.stress[4], r.stress[5], r.mean_pressure, r.relative_density, r.coordination,
                      r.elastic_contact_fraction, r.snapped_contacts, r.mean_radius_ratio, r.mean_adhesion_parameter,
                      r.unbalanced_force_ratio, r.kinetic_energy_ratio, r.inertial_number);
        out << line;
    }
    if (!out) throw std::runtime_error("error writing '" + file.string() + "'");
}

}  // namespace powdem_compact
