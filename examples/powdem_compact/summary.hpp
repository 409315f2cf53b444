#pragma once
// The end of a powdem-compact run: summary.json (every key check_compact.py and powdem-sweep
// read), history.csv and the printed summary. Included at the end of experiment.hpp.

namespace powdem_compact {

template <class Model>
void Experiment<Model>::finish() {
    const double wall = clocks_.before + seconds_since(t_start_);
    const auto& st = protocol_.state();
    const auto& d0 = st.at_d0;
    const auto& un = st.unloaded;
    const auto& tension = protocol_.tension();
    const auto pair = wet_.checked_pair(0, 0, T(s_.radius), T(s_.radius));
    const double p0 = double(pair.contact_pressure());  // 3 Sigma of the soft-soft pair
    const double effective_modulus = double(pair.effective_modulus);
    const double springback = std::log(un.volume / d0.volume);
    const double cbar = d0.statistics.mean_adhesion_parameter, z0 = d0.statistics.coordination, z_un = un.statistics.coordination;
    const bool plastic = std::isfinite(p0), isostatic = !s_.closed_die();
    const double e0u = plastic ? powdem::cohesionless_springback(p0, effective_modulus, s_.radius, d0.relative_density) : NAN;
    const double e0u_small = plastic ? powdem::cohesionless_springback_small_strain(p0, effective_modulus, d0.relative_density) : NAN;
    const double eu21 = plastic ? powdem::adhesive_springback(e0u, cbar).value_or(NAN) : NAN;  // Eq. 21 (NaN: no root of Eq. 20)
    const std::optional<double> x0 = powdem::zero_load_radius_ratio(cbar);                     // Eq. 20
    const double pf = tension.failure_pressure();
    const auto e = powdem::hencky_strain(powdem::from_row_major(un.cell), powdem::from_row_major(d0.cell));
    const double axial = e[2], transverse = (e[0] + e[1]) / 2;
    // Eq. 18 and 21 with the measured jamming density as D_i (docs/theory.md section 7 takes 0.637).
    const double di = st.marks.jamming_density;
    const double e0u_di = plastic && di > 0 && di < d0.relative_density
                              ? powdem::cohesionless_springback(p0, effective_modulus, s_.radius, d0.relative_density,
                                                                            powdem::PlasticSimilarity<double>::default_similarity_constant, di)
                              : NAN;
    const double eu21_di = std::isfinite(e0u_di) ? powdem::adhesive_springback(e0u_di, cbar).value_or(NAN) : NAN;
    ordered_json never_yielded = ordered_json::object();  // the compaction's elastic contact fraction at these D
    for (std::size_t k = 0; k < protocol_.stages().size(); ++k) {
        if (protocol_.phase(k) != powdem::ProtocolPhase::compaction) continue;
        for (const double d : {0.60, 0.65, 0.70, 0.75}) {
            const auto f = powdem::elastic_fraction_at_density(rows_, std::uint32_t(k + 1), d);
            char key[8];
            std::snprintf(key, sizeof key, "%.2f", d);
            never_yielded[key] = f ? ordered_json(*f) : ordered_json(nullptr);
        }
    }
    // The impacts of the compaction against the pair's yield speed: relative speeds ~ rate x d.
    const double yield_speed = yield_impact_speed(s_);
    const double approach = s_.compaction_control == "inertial" ? resolved_approach_rate(s_) : s_.strain_rate * s_.gas_rate_factor;
    std::uint64_t steps = 0;
    for (const auto& r : reports_) steps += r.steps;
    auto number = [](double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); };
    auto only = [](bool ok, const ordered_json& v) { return ok ? v : ordered_json(nullptr); };

    ordered_json j = {{"experiment", s_.experiment}, {"law", law_}, {"relative_density_initial", d0.relative_density},
                      {"relative_density_unloaded", un.relative_density}, {"springback", springback},
                      {"springback_eq18", number(e0u)}, {"springback_eq19", number(e0u_small)}, {"springback_eq21", number(eu21)},
                      {"springback_over_eq18", number(springback / e0u)}, {"cbar", cbar}, {"coordination_before_unloading", z0},
                      {"coordination_unloaded", z_un}, {"contact_loss", z0 - z_un},
                      {"contact_radius_ratio_unloaded", only(un.statistics.soft_contacts > 0, un.statistics.mean_radius_ratio)},
                      {"contact_radius_ratio_eq20", number(x0.value_or(NAN))}, {"tensile_failure_pressure", only(isostatic, pf)},
                      {"pf_over_p0", only(isostatic && plastic, pf / p0)},
                      {"pf_over_compaction_pressure", only(isostatic, pf / d0.mean_pressure)},
                      {"first_plastic_density", only(st.marks.first_plastic_density >= 0, st.marks.first_plastic_density)},
                      {"half_plastic_density", only(st.marks.half_plastic_density >= 0, st.marks.half_plastic_density)},
                      {"jamming_density", only(di > 0, di)}, {"jamming_coordination", only(di > 0, st.marks.jamming_coordination)},
                      {"jamming_pressure", protocol_.parameters().jamming_pressure}, {"yield_impact_speed", number(yield_speed)},
                      {"approach_speed_over_yield_speed", number(approach * 2 * s_.radius / yield_speed)}, {"never_yielded_fraction", never_yielded},
                      {"springback_eq18_at_jamming_density", number(e0u_di)}, {"springback_eq21_at_jamming_density", number(eu21_di)},
                      {"compaction_pressure", d0.mean_pressure}, {"contact_pressure_p0", number(p0)},
                      {"effective_modulus", effective_modulus}, {"hard_fraction", s_.hard_fraction},
                      {"hard_volume_fraction_phi2", s_.hard_fraction * d0.relative_density}};
    if (s_.closed_die()) {
        j["unloading"] = s_.unloading;
        j["springback_axial"] = axial;
        j["springback_transverse"] = transverse;
        j["springback_axial_over_transverse"] = only(transverse != 0, axial / transverse);
    }
    const ordered_json at_marks = {{"stress_at_d0", d0.stress}, {"stress_unloaded", un.stress}, {"mean_pressure_unloaded", un.mean_pressure},
                                   {"soft_contacts_at_d0", d0.statistics.soft_contacts},
                                   {"contacts_outside_model_at_d0", d0.statistics.outside_model},
                                   {"unloading_contacts_at_d0", d0.unloading_contacts},
                                   {"unloading_branches_restarted_with_w", d0.unloading_pairs},  // by replace_species at D0
                                   {"elastic_contact_fraction_at_d0", d0.statistics.elastic_contact_fraction},
                                   {"snapped_contacts_unloaded", un.statistics.detached_pairs}};
    for (const auto& [key, value] : at_marks.items()) j[key] = value;
    if (isostatic) {
        j["tension"] = {{"pressure_after_settling", st.pressure_settled},
                        {"pressure_range_while_settling", protocol_.settle().pressure_range()},
                        {"settling_steps", protocol_.parameters().settle_steps},
                        {"relative_density_at_failure", number(tension.density_at_failure())},
                        {"coordination_at_failure", number(tension.coordination_at_failure())},
                        {"failure_step", tension.failure_step()},
                        {"stopped_because", std::string(powdem::to_string(tension.reason()))}};
    }
    auto worst = [](const powdem::QuasiStaticExtrema& w) {
        return ordered_json{{"observations", w.observations}, {"unbalanced_force_ratio", w.unbalanced_force_ratio},
                            {"kinetic_energy_ratio", w.kinetic_energy_ratio}, {"inertial_number", w.inertial_number}};
    };
    j["quasi_static_worst"] = {{"compaction_above_random_close_packing", worst(st.marks.compaction_above_rcp)},
                               {"unloading_above_0.1_p0", worst(st.marks.unloading_above_tenth)},
                               {"unloading_0.01_to_0.1_p0", worst(st.marks.unloading_tapered)}};
    for (const auto& r : reports_) {  // json, not ordered_json: the keys of each stage in sorted order, as always
        j["stages"].push_back(ordered_json(nlohmann::json{{"name", names_[r.stage]}, {"rate", r.rate}, {"rate_end", r.rate_end}, {"steps", r.steps},
                                                {"d_start", r.d_start}, {"d_end", r.d_end}, {"p_end", r.p_end}, {"z_end", r.z_end},
                                                {"wall", r.wall}}));
    }
    {  // the radii the packing realised (--radius-distribution)
        std::vector<double> radii(sim_->particles().radius.begin(), sim_->particles().radius.end());
        const auto r = powdem::radius_statistics(std::move(radii));
        j["radii"] = {{"distribution", s_.radius_distribution}, {"min", r.min}, {"max", r.max}, {"mean", r.mean},
                      {"standard_deviation", r.standard_deviation}, {"r10", r.r10}, {"r50", r.r50}, {"r90", r.r90},
                      {"r50_volume", r.r50_volume}};
    }
    j["inputs"] = physics_inputs(s_);
    const double us = wall * 1e6 / (double(std::max<std::uint64_t>(steps, 1)) * double(s_.particles));
    j["performance"] = {{"wall_time", wall}, {"steps", steps}, {"us_per_particle_step", us}, {"threads", s_.threads}, {"precision", s_.precision}};

    powdem::write_history_csv(out_ / "history.csv", rows_, names_);
    powdem::write_file_atomically(out_ / "summary.json", j.dump(2) + "\n");  // last: its presence means a complete run

    std::printf("\n%-11s %12s %9s %8s -> %-8s %12s %7s %8s\n", "stage", "rate 1/s", "steps", "D start", "D end", "P end MPa", "Z end", "wall s");
    for (const auto& r : reports_) {
        std::printf("%-11s %12.4g %9llu %8.4f -> %-8.4f %12.5g %7.3f %8.2f\n", names_[r.stage].c_str(), r.rate, (unsigned long long)r.steps,
                    r.d_start, r.d_end, r.p_end / 1e6, r.z_end, r.wall);
    }
    std::printf("\nAt D0 = %.4f: P0 = %.5g MPa, Z0 = %.3f, c-bar = %.4g over %zu soft-soft contacts (%zu with c > 0.1)\n", d0.relative_density,
                d0.mean_pressure / 1e6, z0, cbar, d0.statistics.soft_contacts, d0.statistics.outside_model);
    std::printf("Springback e_u = %.5g (D %.4f -> %.4f)", springback, d0.relative_density, un.relative_density);
    if (std::isfinite(e0u)) std::printf("; Eq. 18: %.5g (e_u/e0u = %.4g)", e0u, springback / e0u);
    if (std::isfinite(eu21)) std::printf("; Eq. 21: %.5g", eu21);
    std::printf("\n");
    if (s_.closed_die()) {
        std::printf("Closed die, %s unloading: axial %.5g, transverse %.5g, ratio %.4g\n", s_.unloading.c_str(), axial, transverse,
                    transverse != 0 ? axial / transverse : NAN);
    }
    std::printf("Z: %.3f -> %.3f (contact loss %.3f); a/a0 unloaded %s (Eq. 20: %s)\n", z0, z_un, z0 - z_un,
                j["contact_radius_ratio_unloaded"].dump().c_str(), x0 ? std::to_string(*x0).c_str() : "no root");
    if (isostatic) {
        std::printf("Tensile failure pressure pf = %.5g kPa, pf/p0 = %.4g (%s)\n", pf / 1e3, pf / p0,
                    std::string(powdem::to_string(tension.reason())).c_str());
    }
    std::printf("Wall time %.1f s, %llu steps, %.3g us per particle-step. Wrote %s/summary.json and history.csv\n", wall,
                (unsigned long long)steps, us, s_.out.c_str());
    std::fflush(stdout);
}

}  // namespace powdem_compact
