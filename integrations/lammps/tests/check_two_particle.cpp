// Checks a LAMMPS run of two_particle.in against powdem's own contact model: the same law, driven
// step by step through the overlaps and slips of the positions and velocities LAMMPS dumped (the
// way examples/contact_curve drives a law), must give the force LAMMPS's pair_style powdem put on
// atom 1 at every step. It also requires that the path went through every branch it is meant to
// test, so that a path that never snaps or slides cannot pass.
//
// usage: check_two_particle --dump FILE --law NAME [--friction MU] --youngs-modulus E
//        [--restitution E] --poisson-ratio NU [--yield-stress S] [--work-of-adhesion W] --radius R --dt DT
//        [--expect plastic,unloading,tensile,detached,reformed,sliding]
//        [--switch-step S --switch-work-of-adhesion W]   (pair_coeff set w = W after step S)

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/normal_dashpot.hpp"
#include "powdem/contact/pair_properties.hpp"

namespace {

struct Atom {
    double mass, x[3], v[3], f[3];
};
struct Frame {
    long step;
    Atom a1, a2;
};

std::vector<Frame> read_dump(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open " + path);
    std::vector<Frame> frames;
    std::string line;
    while (std::getline(in, line)) {
        if (line != "ITEM: TIMESTEP") continue;
        Frame fr{};
        in >> fr.step;
        std::getline(in, line);
        std::getline(in, line);  // ITEM: NUMBER OF ATOMS
        int n = 0;
        in >> n;
        if (n != 2) throw std::runtime_error("step " + std::to_string(fr.step) + ": " + std::to_string(n) + " atoms, not 2");
        std::getline(in, line);
        for (int k = 0; k < 4; ++k) std::getline(in, line);  // box bounds
        std::getline(in, line);
        if (line != "ITEM: ATOMS id mass x y z vx vy vz fx fy fz") throw std::runtime_error("unexpected columns: " + line);
        for (int k = 0; k < 2; ++k) {
            int id = 0;
            Atom a{};
            in >> id >> a.mass >> a.x[0] >> a.x[1] >> a.x[2] >> a.v[0] >> a.v[1] >> a.v[2] >> a.f[0] >> a.f[1] >> a.f[2];
            (id == 1 ? fr.a1 : fr.a2) = a;
        }
        if (!in) throw std::runtime_error("truncated dump at step " + std::to_string(fr.step));
        frames.push_back(fr);
    }
    return frames;
}

struct Options {
    std::string dump, law, expect;
    std::optional<double> friction, restitution, pair_friction;
    powdem::Material<double> material;
    std::optional<powdem::Material<double>> second;  // atom 2's material, when it differs
    double radius = 0, dt = 0;
    long switch_step = -1;          // pair_coeff changed w after this step (-1: never)
    double switch_adhesion = 0;
};

template <class Model>
int check(const Model& model, const Options& o) {
    using T = double;
    const std::vector<Frame> frames = read_dump(o.dump);
    if (frames.size() < 2) throw std::runtime_error("fewer than two frames in " + o.dump);
    // The pair's w as docs/theory.md section 1 mixes it, written out here rather than taken from
    // SpeciesTable (which the plugin uses): a soft-hard pair takes the soft material's w.
    const powdem::Material<double>& m2 = o.second ? *o.second : o.material;
    const double w = o.material.is_elastic() ? m2.work_of_adhesion
                     : m2.is_elastic()       ? o.material.work_of_adhesion
                                             : std::sqrt(o.material.work_of_adhesion * m2.work_of_adhesion);
    powdem::PairProperties<T> pair = powdem::make_pair_properties(o.material, o.radius, m2, o.radius, w);
    if (o.pair_friction) pair.friction_coefficient = *o.pair_friction;
    typename Model::history_type history{};
    std::set<std::string> seen;
    double peak = 0, worst = 0;
    long worst_step = -1;
    std::vector<std::pair<long, double>> errors;
    std::vector<std::array<double, 3>> reference(frames.size()), lammps(frames.size());
    for (std::size_t s = 0; s < frames.size(); ++s) {
        const Frame& fr = frames[s];
        powdem::ContactKinematics<T> k;
        const powdem::Vector3<T> branch(fr.a2.x[0] - fr.a1.x[0], fr.a2.x[1] - fr.a1.x[1], fr.a2.x[2] - fr.a1.x[2]);
        const T distance = std::sqrt(branch.squaredNorm());
        k.overlap = 2 * o.radius - distance;
        k.normal = branch / distance;
        // Step 0 is LAMMPS's setup: no slip, and the history is not advanced.
        const T dt = fr.step == 0 ? T(0) : o.dt;
        const powdem::Vector3<T> relative(fr.a1.v[0] - fr.a2.v[0], fr.a1.v[1] - fr.a2.v[1], fr.a1.v[2] - fr.a2.v[2]);
        k.tangential_increment = relative * dt;
        if constexpr (Model::sees_motion) {
            k.overlap_rate = k.normal.dot(relative);
            k.effective_mass = fr.a1.mass * fr.a2.mass / (fr.a1.mass + fr.a2.mass);
            k.time_step = dt;
        }
        if (o.switch_step >= 0 && fr.step > o.switch_step && pair.work_of_adhesion != o.switch_adhesion) {
            // The run after the pair_coeff: the new w, and the laws' hook on the history once,
            // as powdem's Simulation::replace_species (the plugin must do the same).
            pair.work_of_adhesion = o.switch_adhesion;
            model.pair_properties_changed(pair, history);
            seen.insert("switched");
        }
        typename Model::history_type h = history;
        powdem::Vector3<T> f = powdem::Vector3<T>::Zero();
        if (powdem::pair_needs_evaluation(k.overlap, T(0), h)) {
            const powdem::ContactForce<T> out = model.evaluate(k, pair, h);
            seen.insert(std::string(powdem::to_string(out.normal.state)));
            if (powdem::in_contact(out.normal.state)) {
                f = out.on_first(k.normal);
                if (out.normal.force < 0) seen.insert("tensile");
                if constexpr (Model::has_tangential) {
                    const T limit = model.tangential().sliding_limit(out.normal.force, pair);
                    // Sliding: the tangential force at the Coulomb bound (to rounding).
                    if (limit > 0 && out.tangential.norm() >= limit * (1 - 1e-12)) seen.insert("sliding");
                }
            }
        }
        if (fr.step != 0) history = h;
        for (int d = 0; d < 3; ++d) {
            reference[s][d] = f[d];
            lammps[s][d] = fr.a1.f[d];
        }
        peak = std::max(peak, f.norm());
    }
    // Tolerance: 1e-12 of the largest force of the path. Both sides evaluate the same law on the
    // same doubles (the dump's %.17g round-trips them), so only a reordered sum could differ; a
    // relative test per step would be meaningless where the force passes through zero.
    for (std::size_t s = 0; s < frames.size(); ++s) {
        double e = 0;
        for (int d = 0; d < 3; ++d) e = std::max(e, std::abs(reference[s][d] - lammps[s][d]));
        if (e > worst) {
            worst = e;
            worst_step = frames[s].step;
        }
    }
    std::printf("%zu steps; peak force %.6g N; largest difference %.3g N (%.3g of the peak) at step %ld\n",
                frames.size(), peak, worst, peak > 0 ? worst / peak : 0.0, worst_step);
    std::printf("branches visited:");
    for (const auto& b : seen) std::printf(" %s", b.c_str());
    std::printf("\n");
    int failures = 0;
    if (!(peak > 0)) {
        std::printf("FAIL: the contact never carried a force\n");
        ++failures;
    }
    if (!(worst <= 1e-12 * peak)) {
        const std::size_t s = [&] {
            for (std::size_t q = 0; q < frames.size(); ++q)
                if (frames[q].step == worst_step) return q;
            return std::size_t(0);
        }();
        std::printf("FAIL: at step %ld LAMMPS gives (%.17g, %.17g, %.17g), powdem (%.17g, %.17g, %.17g)\n", worst_step,
                    lammps[s][0], lammps[s][1], lammps[s][2], reference[s][0], reference[s][1], reference[s][2]);
        ++failures;
    }
    std::stringstream want(o.expect);
    for (std::string b; std::getline(want, b, ',');) {
        if (!b.empty() && !seen.count(b)) {
            std::printf("FAIL: the path never reached the branch '%s'\n", b.c_str());
            ++failures;
        }
    }
    std::printf(failures == 0 ? "PASS\n" : "FAILED (%d)\n", failures);
    return failures == 0 ? 0 : 1;
}

template <class Normal>
int with_friction(const Normal& normal, const Options& o) {
    if (o.restitution) {
        const powdem::NormalDashpot<Normal> damped(normal, *o.restitution);
        if (o.friction)
            return check(powdem::ContactModel<powdem::NormalDashpot<Normal>, powdem::CoulombFriction<double>>(
                             damped, powdem::CoulombFriction<double>(*o.friction)), o);
        return check(powdem::ContactModel<powdem::NormalDashpot<Normal>>(damped), o);
    }
    if (o.friction) return check(powdem::ContactModel<Normal, powdem::CoulombFriction<double>>(normal, powdem::CoulombFriction<double>(*o.friction)), o);
    return check(powdem::ContactModel<Normal>(normal), o);
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Compares a LAMMPS two-particle run of pair_style powdem with powdem's contact model"};
    Options o;
    double friction = -1, restitution = -1;
    o.material.mass_density = 1;  // not read by the laws
    app.add_option("--dump", o.dump, "LAMMPS dump of two_particle.in")->required();
    app.add_option("--law", o.law, "hertz, elastic_plastic, adhesive or adhesive/consistent")->required();
    app.add_option("--friction", friction, "Coulomb friction coefficient (none: frictionless)");
    app.add_option("--restitution", restitution, "Tsuji's dashpot at this restitution (none: undamped)");
    app.add_option("--youngs-modulus", o.material.youngs_modulus, "Pa")->required();
    app.add_option("--poisson-ratio", o.material.poisson_ratio)->required();
    app.add_option("--yield-stress", o.material.yield_stress, "Pa (default: elastic)");
    app.add_option("--work-of-adhesion", o.material.work_of_adhesion, "J/m^2");
    powdem::Material<double> second;
    second.mass_density = 1;
    auto* second_e = app.add_option("--second-youngs-modulus", second.youngs_modulus, "atom 2's material, Pa");
    app.add_option("--second-poisson-ratio", second.poisson_ratio)->needs(second_e);
    app.add_option("--second-yield-stress", second.yield_stress, "Pa (default: elastic)")->needs(second_e);
    app.add_option("--second-work-of-adhesion", second.work_of_adhesion, "J/m^2")->needs(second_e);
    double pair_friction = -1;
    app.add_option("--pair-friction", pair_friction, "the pair's own mu (pair_coeff 1 2 friction)");
    app.add_option("--radius", o.radius, "m")->required();
    app.add_option("--dt", o.dt, "s")->required();
    app.add_option("--expect", o.expect, "comma-separated branches the path must visit");
    auto* switch_step = app.add_option("--switch-step", o.switch_step, "pair_coeff set a new w after this step");
    app.add_option("--switch-work-of-adhesion", o.switch_adhesion, "that w, J/m^2")->needs(switch_step);
    CLI11_PARSE(app, argc, argv);
    if (friction >= 0) o.friction = friction;
    if (restitution >= 0) o.restitution = restitution;
    if (pair_friction >= 0) o.pair_friction = pair_friction;
    if (*second_e) o.second = second;
    try {
        using powdem::AdhesionModel;
        if (o.law == "hertz") return with_friction(powdem::Hertz<double>{}, o);
        if (o.law == "elastic_plastic") return with_friction(powdem::ElasticPlasticAdhesive<double, AdhesionModel::none>{}, o);
        if (o.law == "adhesive") return with_friction(powdem::ElasticPlasticAdhesive<double, AdhesionModel::paper>{}, o);
        if (o.law == "adhesive/consistent")
            return with_friction(powdem::ElasticPlasticAdhesive<double, AdhesionModel::displacement_consistent>{}, o);
        std::cerr << "check_two_particle: unknown --law " << o.law << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "check_two_particle: " << e.what() << "\n";
        return 2;
    }
}
