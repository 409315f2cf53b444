// Whole-scene benchmark (issue 5, item 1): the peers' dense compaction scene in powdem, timed the
// way ../shared/peers/RESULTS.md times LAMMPS and LIGGGHTS, so that one run of benchmarks/peers
// can print powdem / LAMMPS per configuration.
//
//   powdem_scene_bench --particles N --density D --law hertz|adhesive --threads T --steps S
//                      [--warmup W] [--seed K] [--json FILE] [--cache-dir DIR] [--energy]
//                      [--checkpoint-cost DIR]
//   powdem_scene_bench --lammps-data FILE [--restitution E] [--tsuji-fit] [--spin-lever-arm radius]
//                      --threads T --steps S ...
//   (either form: [--strain-rate R], default -5 1/s)
//
// The scene (peers' lmp_bench.in / lmp_compress.in): monosize spheres d = 300 um, E = 70 GPa,
// nu = 0.3, rho = 2700 kg/m^3, no mass scaling, fixed dt = 2e-8 s, neighbour skin 0.1 d, triply
// periodic cube, then W warm-up and S timed steps of slow isostatic compression, L = -5 I 1/s
// (LAMMPS `fix deform erate -5`).
// Particles are re-numbered in linked-cell order at neighbour rebuilds (reorder_particles), and
// --threads sets SimulationSettings::threads (results are bit-identical for any count).
//   hertz:    Hertz + Coulomb friction mu = 0.1 with its sticking spring (the peers' scene; they
//             use Mindlin with Tsuji damping, we use Cundall's local damping: damping is a
//             per-particle cost, the same for both).
//   adhesive: the paper's elastic-plastic adhesive law (Martin 2003) with the same elastic
//             constants, yield stress 400 MPa and w = 0.5 J/m^2 (the Fig. 3 values), and the same
//             friction. The yield overlap h_y is about 0.2 um against mean overlaps of microns at
//             D = 0.70, so contacts are plastic, and under the jitter of a quasi-static run they
//             switch between plastic loading and adhesive elastic unloading: the JSON reports how
//             many contacts are in each state at the end.
//   --lammps-data FILE: the peers' identical scene (issue 13, part 3). The run starts from the
//             positions, velocities and spins of LAMMPS's `write_data` FILE (the end of the peers'
//             compression, benchmarks/peers/identical_scene.py) and models what the peers' deck
//             does: Hertz with Tsuji's dashpot (NormalDashpot) of restitution E (0.5), Coulomb
//             friction mu = 0.1 with LAMMPS's Mindlin stiffness k_t = 8 G_pq a (stiffness ratio
//             2 (1 - nu) / (2 - nu) against 2 E_pq a), rotations, no other damping. --tsuji-fit
//             gives the dashpot the factor of LAMMPS's polynomial fit of alpha(E) instead of the
//             exact one (the peers' deck then and powdem damp alike); --spin-lever-arm radius takes
//             the spin into the sliding velocity at r, as LAMMPS does (powdem's default: r - h/2,
//             the torque's arm; SimulationSettings::spin_lever_arm). No contact history is read,
//             as LAMMPS's read_data keeps none. Reported in addition: the translational kinetic
//             energy (LAMMPS's `ke`) and the rotational one.
// Preparation (not timed): random sequential addition at D = 0.35 (seeded), compaction at
// 1e4 1/s while a loose gas (to 0.50), then 1e3 1/s to D, then 2000 settling steps at the slow
// rate. The prepared state is cached as a powdem checkpoint in --cache-dir (keyed by law, N, D,
// seed and a hash of the normal law's arithmetic), so a matrix of runs compacts each packing once.
//
// Reported: microseconds per particle-step and nanoseconds per contact-step (wall time of the S
// timed steps only), coordination Z and mean (Love-Weber) pressure at the end, threads,
// neighbour rebuilds in the timed steps, peak RSS (VmHWM) per particle, and the machine.
// --checkpoint-cost DIR adds what a checkpoint of the final state costs, written in DIR: bytes per
// particle and microseconds per particle to capture the state, encode and write it (atomically,
// synced to the disk), read and verify it, and restore it into a new Simulation; the best of 3.

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdint>
#include <ctime>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "machine_info.hpp"
#include "powdem/powdem.hpp"

namespace {

using namespace powdem;
using T = double;
using HertzModel = ContactModel<Hertz<T>, CoulombFriction<T>>;
using AdhesiveModel = ContactModel<ElasticPlasticAdhesive<T>, CoulombFriction<T>>;
using PeerModel = ContactModel<NormalDashpot<Hertz<T>>, CoulombFriction<T>>;  // --lammps-data

// The peers' scene integrates spins and damps only at the contacts; powdem's own scenes damp
// every particle (Cundall) and carry no spin.
template <class Model>
struct SimOf {
    using type = Simulation<Model, LocalDamping<T>>;
};
template <>
struct SimOf<PeerModel> {
    using type = Simulation<PeerModel, NoDamping<T>, true>;
};
template <class Model>
using Sim = typename SimOf<Model>::type;

constexpr T radius = 150e-6;
constexpr T time_step = 2e-8;
constexpr T friction = 0.1;
constexpr T slow_rate = -5.0;     // 1/s, the peers' erate
constexpr T damping = 0.7;        // Cundall local damping, compaction and timed steps alike
constexpr int settle_steps = 2000;
// Bump when the preparation's bits change outside the normal law (the law's own are in the key:
// law_probe). 2: the adhesive packings of format 1 were prepared before the law's arc cosine
// changed its bits (2026-12-24), and were still served after it.
constexpr int cache_format = 2;

struct Options {
    std::size_t particles = 4000;
    T density = 0.70;
    std::string law = "hertz";
    unsigned threads = 1;
    std::uint64_t steps = 2000;
    std::uint64_t warmup = 1000;
    std::uint64_t seed = 4242;
    std::string json_path;
    std::string cache_dir;
    bool energy = false;
    std::string checkpoint_dir;  // --checkpoint-cost: where the measured checkpoint is written
    std::string lammps_data;     // --lammps-data: the peers' identical scene from this file
    T restitution = 0.5;         // its dashpot's e
    bool tsuji_fit = false;      // its dashpot's alpha from LAMMPS's polynomial fit
    T strain_rate = slow_rate;   // of the warm-up and timed steps (1/s, each axis)
    std::string spin_lever_arm = "contact-point";  // --lammps-data: "radius" is LAMMPS's
};

constexpr T poisson_ratio = 0.3;
// LAMMPS's `tangential mindlin NULL` k_t = 8 G_pq a with 1/G_pq = 2 (2 - nu) / G for equal spheres,
// against powdem's k_t = ratio 2 E_pq a with E_pq = E / (2 (1 - nu^2)).
constexpr T mindlin_stiffness_ratio = T(2) * (T(1) - poisson_ratio) / (T(2) - poisson_ratio);

// The restitution powdem's dashpot is built with: E itself, or (--tsuji-fit) the one whose exact
// alpha is LAMMPS's fitted alpha(E).
T dashpot_restitution(const Options& o) {
    return o.tsuji_fit ? T(tsuji_restitution(tsuji_polynomial_factor(double(o.restitution)))) : o.restitution;
}

Material<T> material_of(const std::string& law) {
    if (law == "hertz") return {70e9, poisson_ratio, std::numeric_limits<T>::infinity(), 2700.0, 0.0};
    return {70e9, poisson_ratio, 400e6, 2700.0, 0.5};
}

template <class Model>
Model model_of(const Options& o) {
    if constexpr (model_tracks_energy<Model>) {
        return Model(model_of<typename Model::model_type>(o));
    } else if constexpr (std::is_same_v<Model, PeerModel>) {
        return PeerModel{NormalDashpot<Hertz<T>>(Hertz<T>{}, dashpot_restitution(o)),
                         CoulombFriction<T>{friction, mindlin_stiffness_ratio}};
    } else if constexpr (std::is_same_v<Model, HertzModel>) {
        return HertzModel{Hertz<T>{}, CoulombFriction<T>{friction}};
    } else {
        return AdhesiveModel{ElasticPlasticAdhesive<T>{}, CoulombFriction<T>{friction}};
    }
}

SimulationSettings<T> settings_of(const Options& o) {
    SimulationSettings<T> s;
    s.time_step = time_step;
    s.skin_ratio = 0.2;  // 0.2 R = 0.1 d
    s.threads = static_cast<int>(o.threads);
    s.reorder_particles = true;  // cell order at rebuilds: what makes 32000 particles cost what 500 do
    s.spin_lever_arm = o.spin_lever_arm == "radius" ? SpinLeverArm::radius : SpinLeverArm::contact_point;
    return s;
}

template <class Model>
std::unique_ptr<Sim<Model>> make_sim(const Options& o, const PeriodicCell<T>& cell, std::span<const Vector3<T>> x,
                                     std::span<const T> r, std::span<const std::uint32_t> species) {
    if constexpr (std::is_same_v<Model, PeerModel>) {
        return std::make_unique<Sim<Model>>(model_of<Model>(o), SpeciesTable<T>({material_of(o.law)}), cell, x, r, species,
                                            NoDamping<T>{}, settings_of(o));
    } else {
        return std::make_unique<Sim<Model>>(model_of<Model>(o), SpeciesTable<T>({material_of(o.law)}), cell, x, r, species,
                                            LocalDamping<T>(damping), settings_of(o));
    }
}

// The bits of the model's normal law over a load, unload and reload cycle of the scene's pair,
// hashed (FNV-1a over force and contact radius): part of the cache key, so that a packing compacted
// under a law whose arithmetic has since changed is prepared again, not served.
template <class Model>
std::uint32_t law_probe(const Options& o) {
    if constexpr (model_tracks_energy<Model>) {
        return law_probe<typename Model::model_type>(o);
    } else {
        const Model model = model_of<Model>(o);
        const auto& law = model.normal();
        const PairProperties<T> pair = make_pair_properties(material_of(o.law), radius, radius);
        typename std::remove_cvref_t<decltype(law)>::history_type history{};
        std::uint64_t hash = 14695981039346656037ull;
        const auto mix = [&](T value) {
            const auto bits = std::bit_cast<std::uint64_t>(value);
            for (int b = 0; b < 8; ++b) hash = (hash ^ ((bits >> (8 * b)) & 0xFF)) * 1099511628211ull;
        };
        for (int step = 0; step <= 60; ++step) {  // to 8 % of the radius (past yield), below the snap, to 10 %
            const int k = step <= 16 ? step : step <= 36 ? 32 - step : step - 40;
            const NormalResponse<T> r = law.evaluate(T(k) * T(5e-3) * radius, pair, history);
            mix(r.force);
            mix(r.contact_radius);
        }
        return static_cast<std::uint32_t>(hash ^ (hash >> 32));
    }
}

template <class Model>
std::filesystem::path cache_path(const Options& o) {
    char name[160];
    std::snprintf(name, sizeof name, "scene-v%d-%s%s-n%zu-d%.4f-seed%llu-law%08x.ckpt", cache_format, o.law.c_str(),
                  o.energy ? "-energy" : "", o.particles, o.density, static_cast<unsigned long long>(o.seed),
                  static_cast<unsigned>(law_probe<Model>(o)));
    return std::filesystem::path(o.cache_dir) / name;
}

// A new simulation in the saved state.
template <class Model>
std::unique_ptr<Sim<Model>> restored(const Options& o, const typename Sim<Model>::State& state) {
    const auto& p = state.particles;
    auto sim = make_sim<Model>(o, PeriodicCell<T>(state.cell_matrix), p.position, p.radius, p.species);
    sim->restore_state(state);
    return sim;
}

template <class Model>
std::unique_ptr<Sim<Model>> load_cached(const Options& o, const std::filesystem::path& path) {
    return restored<Model>(o, load_checkpoint<typename Sim<Model>::State>(path).state);
}

template <class Model>
std::unique_ptr<Sim<Model>> compact(const Options& o) {
    PackingRequest<T> request;
    request.particles = o.particles;
    request.relative_density = 0.35;
    request.radii = RadiusDistribution<T>::monosize(radius);
    request.seed = o.seed;
    const Packing<T> p = random_loose_packing(request);
    auto sim = make_sim<Model>(o, p.cell, p.positions, p.radii, p.species);
    run(*sim, isostatic(T(-1e4)), ReachRelativeDensity<T>(std::min(T(0.50), o.density)), 100'000'000);
    run(*sim, isostatic(T(-1e3)), ReachRelativeDensity<T>(o.density), 100'000'000);
    sim->set_velocity_gradient(slow_rate * Matrix3<T>::Identity());
    sim->advance(settle_steps);
    return sim;
}

// The peers' packing as LAMMPS wrote it: one species of the scene's material (its density must
// be the file's), positions, velocities (LAMMPS's v, the fluctuation about the box's affine
// motion under `remap x`) and spins.
std::unique_ptr<Sim<PeerModel>> from_lammps_data(const Options& o) {
    std::ifstream in(o.lammps_data);
    if (!in) throw std::runtime_error("--lammps-data: cannot open '" + o.lammps_data + "'");
    const LammpsData d = read_lammps_data(in, o.lammps_data);
    const T rho = material_of(o.law).mass_density;
    for (std::size_t i = 0; i < d.id.size(); ++i) {
        if (d.type[i] != 1 || std::abs(d.density[i] - rho) > 1e-9 * rho) {
            throw std::runtime_error("--lammps-data '" + o.lammps_data + "': atom " + std::to_string(d.id[i]) + " has type " +
                                     std::to_string(d.type[i]) + " and density " + std::to_string(d.density[i]) +
                                     "; the scene has one type of density " + std::to_string(rho) + " kg/m^3");
        }
    }
    const std::vector<std::uint32_t> species(d.id.size(), 0u);
    auto sim = make_sim<PeerModel>(o, PeriodicCell<T>(d.cell), d.position, d.radius, species);
    sim->set_velocities(d.velocity);
    sim->set_angular_velocities(d.angular_velocity);
    return sim;
}

template <class Model>
std::unique_ptr<Sim<Model>> prepare(const Options& o, nlohmann::json& info) {
    const auto start = std::chrono::steady_clock::now();
    std::unique_ptr<Sim<Model>> sim;
    std::string how = "off";
    if constexpr (std::is_same_v<Model, PeerModel>) {
        sim = from_lammps_data(o);
        info["lammps_data"] = o.lammps_data;
        how = "lammps-data";
    } else if (!o.cache_dir.empty()) {
        const auto path = cache_path<Model>(o);
        info["cache_file"] = path.string();
        if (std::filesystem::exists(path)) {
            try {
                sim = load_cached<Model>(o, path);
                how = "hit";
            } catch (const std::exception& e) {
                std::cerr << "powdem_scene_bench: ignoring the cached packing " << path << ": " << e.what() << "\n";
            }
        }
        if (!sim) {
            sim = compact<Model>(o);
            std::filesystem::create_directories(path.parent_path());
            save_checkpoint(path, sim->capture_state());
            how = "miss";
        }
    } else {
        sim = compact<Model>(o);
    }
    sim->rebuild_neighbours();  // cell order now, whatever order the cache was written in
    info["cache"] = how;
    info["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return sim;
}

template <class S>
nlohmann::json normal_states(const S& sim) {
    nlohmann::json out = nlohmann::json::object();
    if constexpr (requires(const typename S::history_type& h) { h.normal.state; }) {
        std::array<std::size_t, 6> count{};
        sim.for_each_listed_pair([&](std::size_t, std::size_t, const auto&, const auto& h) {
            ++count[static_cast<std::size_t>(h.normal.state)];
        });
        for (std::size_t s = 0; s < count.size(); ++s) {
            out[std::string(to_string(static_cast<NormalState>(s)))] = count[s];
        }
    }
    return out;
}

double process_cpu_seconds() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// FNV-1a 64 of the final positions and velocities in particle order: equal checksums mean a
// bit-identical trajectory (thread counts, optimisations that must not change the physics).
template <class S>
std::string state_checksum(const S& sim) {
    std::uint64_t h = 14695981039346656037ull;
    auto mix = [&](const auto& v) {
        const auto* bytes = reinterpret_cast<const unsigned char*>(v.data());
        for (std::size_t k = 0; k < v.size() * sizeof(v[0]); ++k) h = (h ^ bytes[k]) * 1099511628211ull;
    };
    mix(sim.particles().position);
    mix(sim.particles().velocity);
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
    return text;
}

template <class Model>
nlohmann::json run_scene(const Options& o) {
    nlohmann::json prep;
    auto sim = prepare<Model>(o, prep);
    sim->set_velocity_gradient(o.strain_rate * Matrix3<T>::Identity());
    sim->advance(o.warmup);

    const std::uint64_t builds_before = sim->neighbours().build_count();
    const std::size_t contacts_before = sim->contacts_in_touch();
    const T density_before = sim->relative_density();
    const double cpu_start = process_cpu_seconds();
    const auto start = std::chrono::steady_clock::now();
    sim->advance(o.steps);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double cpu = process_cpu_seconds() - cpu_start;
    const std::size_t contacts_after = sim->contacts_in_touch();

    const double n = static_cast<double>(sim->particles().size());
    const double steps = static_cast<double>(o.steps);
    const double contacts = 0.5 * static_cast<double>(contacts_before + contacts_after);
    const std::size_t rss = powdem_scene::peak_rss_bytes();

    nlohmann::json j;
    j["code"] = "powdem";
    j["powdem_version"] = std::to_string(version_major) + "." + std::to_string(version_minor) + "." +
                          std::to_string(version_patch);
    j["law"] = o.law;
    j["particles"] = sim->particles().size();
    j["density_target"] = o.density;
    j["density_start"] = density_before;
    j["density_end"] = sim->relative_density();
    j["threads"] = o.threads;
    j["steps"] = o.steps;
    j["warmup"] = o.warmup;
    j["seed"] = o.seed;
    j["time_step"] = sim->time_step();
    j["strain_rate"] = o.strain_rate;
    j["wall_seconds"] = wall;
    j["us_per_particle_step"] = wall * 1e6 / (n * steps);
    // CPU time of all threads: on a loaded shared machine the steadier figure for 1 thread.
    j["cpu_seconds"] = cpu;
    j["cpu_us_per_particle_step"] = cpu * 1e6 / (n * steps);
    j["ns_per_contact_step"] = contacts > 0 ? wall * 1e9 / (contacts * steps) : 0.0;
    j["contacts"] = contacts_after;
    j["coordination"] = sim->coordination();
    j["mean_pressure_pa"] = sim->mean_pressure();
    j["pairs_listed_per_particle"] = static_cast<double>(sim->neighbours().num_pairs()) / n;
    j["neighbour_rebuilds"] = sim->neighbours().build_count() - builds_before;
    j["thread_chunks"] = sim->pair_forces().chunks();  // the pair loop's split, and the particles it shares
    j["shared_particles"] = sim->pair_forces().shared_particles();
    j["peak_rss_bytes"] = rss;
    j["peak_rss_bytes_per_particle"] = static_cast<double>(rss) / n;
    j["normal_states"] = normal_states(*sim);
    j["state_checksum"] = state_checksum(*sim);
    j["machine"] = {{"cpu", powdem_scene::cpu_model()},
                    {"logical_cpus", powdem_scene::logical_cpus()},
                    {"compiler", powdem_scene::compiler()}};
    j["preparation"] = prep;
    j["energy_books"] = o.energy;
    const auto& p = sim->particles();
    double translational = 0;  // LAMMPS's thermo `ke`: (1/2) sum m v^2 of the atoms' v
    for (std::size_t i = 0; i < p.size(); ++i) translational += 0.5 * p.mass[i] * p.velocity[i].squaredNorm();
    j["kinetic_energy_translational"] = translational;
    j["kinetic_energy_rotational"] = sim->kinetic_energy() - translational;
    if constexpr (std::is_same_v<Model, PeerModel>) {
        const auto& dashpot = sim->model().normal();
        j["scene"] = "lammps-data";
        j["restitution_set"] = o.restitution;
        j["tsuji_fit"] = o.tsuji_fit;
        j["dashpot_restitution"] = dashpot.restitution();
        j["dashpot_factor"] = dashpot.damping_factor();
        j["tangential_stiffness_ratio"] = mindlin_stiffness_ratio;
        j["spin_lever_arm"] = o.spin_lever_arm;
    }
    if (!o.checkpoint_dir.empty()) j["checkpoint"] = checkpoint_cost<Model>(o, *sim);
    if constexpr (Sim<Model>::tracks_energy) {
        const auto& l = sim->energy_ledger();
        j["energy"] = {{"cell_work", l.cell_work}, {"residual", l.residual()}, {"damping", l.dissipated.damping},
                       {"friction", l.dissipated.friction}, {"plasticity", l.dissipated.plasticity}};
    }
    return j;
}

// What one checkpoint of sim costs, per particle (--checkpoint-cost): each phase timed alone, the
// best of 3 repetitions, and the restored state checked against the original's checksum.
// Capturing rebuilds the neighbour list (so that the restored run continues alike): its cost counts.
template <class Model>
nlohmann::json checkpoint_cost(const Options& o, Sim<Model>& sim) {
    const std::filesystem::path path = std::filesystem::path(o.checkpoint_dir) / "powdem_scene_bench-cost.ckpt";
    if (std::filesystem::exists(path)) {
        throw std::runtime_error("--checkpoint-cost: " + path.string() + " exists; remove it or give another folder");
    }
    using clock = std::chrono::steady_clock;
    auto seconds = [](clock::time_point a, clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
    double capture = std::numeric_limits<double>::infinity(), write = capture, read = capture, restore = capture;
    for (int k = 0; k < 3; ++k) {
        const auto t0 = clock::now();
        const auto state = sim.capture_state();
        const auto t1 = clock::now();
        const std::string expected = state_checksum(sim);  // after the capture's re-numbering
        save_checkpoint(path, state);
        const auto t2 = clock::now();
        auto ck = load_checkpoint<typename Sim<Model>::State>(path);
        const auto t3 = clock::now();
        const auto copy = restored<Model>(o, ck.state);
        const auto t4 = clock::now();
        if (state_checksum(*copy) != expected) {
            throw std::runtime_error("--checkpoint-cost: the restored state differs from the saved one");
        }
        capture = std::min(capture, seconds(t0, t1));
        write = std::min(write, seconds(t1, t2));
        read = std::min(read, seconds(t2, t3));
        restore = std::min(restore, seconds(t3, t4));
    }
    const double bytes = static_cast<double>(std::filesystem::file_size(path));
    std::filesystem::remove(path);
    const double n = static_cast<double>(sim.particles().size());
    return {{"bytes_per_particle", bytes / n},
            {"capture_us_per_particle", capture * 1e6 / n},
            {"write_us_per_particle", write * 1e6 / n},
            {"read_us_per_particle", read * 1e6 / n},
            {"restore_us_per_particle", restore * 1e6 / n},
            {"total_us_per_particle", (capture + write + read + restore) * 1e6 / n},
            {"contacts_listed_per_particle", static_cast<double>(sim.neighbours().num_pairs()) / n}};
}

void print_line(const nlohmann::json& j) {
    std::printf("# law       N      D  threads  steps  us/particle-step  ns/contact-step      Z   P[MPa]  rebuilds"
                "  RSS[B]/particle  cpu-us/particle-step\n");
    std::printf("%-8s %6zu  %5.3f  %7u  %5llu  %16.4f  %15.2f  %5.2f  %7.1f  %8llu  %15.0f  %19.4f\n",
                j["law"].get<std::string>().c_str(), j["particles"].get<std::size_t>(),
                j["density_end"].get<double>(), j["threads"].get<unsigned>(),
                static_cast<unsigned long long>(j["steps"].get<std::uint64_t>()), j["us_per_particle_step"].get<double>(),
                j["ns_per_contact_step"].get<double>(), j["coordination"].get<double>(),
                j["mean_pressure_pa"].get<double>() / 1e6,
                static_cast<unsigned long long>(j["neighbour_rebuilds"].get<std::uint64_t>()),
                j["peak_rss_bytes_per_particle"].get<double>(), j["cpu_us_per_particle_step"].get<double>());
    if (j.contains("checkpoint")) {
        const auto& c = j["checkpoint"];
        std::printf("# checkpoint: B/particle  capture  write  read  restore  total (us/particle, best of 3)\n");
        std::printf("%24.1f  %7.3f  %5.3f  %4.3f  %7.3f  %5.3f\n", c["bytes_per_particle"].get<double>(),
                    c["capture_us_per_particle"].get<double>(), c["write_us_per_particle"].get<double>(),
                    c["read_us_per_particle"].get<double>(), c["restore_us_per_particle"].get<double>(),
                    c["total_us_per_particle"].get<double>());
    }
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    CLI::App app{"powdem whole-scene benchmark: the peers' dense compaction scene, timed"};
    app.add_option("--particles", o.particles, "number of spheres")->check(CLI::Range(std::size_t(50), std::size_t(10'000'000)));
    app.add_option("--density", o.density, "solid fraction of the timed packing (compacted from 0.35)")
        ->check(CLI::Range(0.36, 0.95));
    app.add_option("--law", o.law, "contact law")->check(CLI::IsMember({"hertz", "adhesive"}));
    app.add_option("--threads", o.threads, "threads")->check(CLI::Range(1u, 256u));
    app.add_option("--steps", o.steps, "timed steps")->check(CLI::Range(std::uint64_t(1), std::uint64_t(1) << 40));
    app.add_option("--warmup", o.warmup, "untimed steps before the timed ones");
    app.add_option("--seed", o.seed, "seed of the random packing");
    app.add_option("--json", o.json_path, "write the result as JSON to this file");
    app.add_option("--cache-dir", o.cache_dir, "folder for compacted packings (empty: no cache)");
    app.add_flag("--energy", o.energy, "keep the energy books (EnergyTracking): what they cost");
    app.add_option("--checkpoint-cost", o.checkpoint_dir,
                   "also measure a checkpoint of the final state, written in this existing folder")
        ->check(CLI::ExistingDirectory);
    auto* data = app.add_option("--lammps-data", o.lammps_data,
                                "the peers' identical scene: start from this LAMMPS data file (Tsuji dashpot, Mindlin "
                                "spring, rotations; --law hertz)")
                     ->check(CLI::ExistingFile);
    app.add_option("--restitution", o.restitution, "--lammps-data: the dashpot's coefficient of restitution")
        ->check(CLI::Range(0.01, 1.0))
        ->needs(data);
    app.add_option("--spin-lever-arm", o.spin_lever_arm,
                   "--lammps-data: the spin's lever arm in the sliding velocity, r - h/2 (contact-point, powdem's) or r "
                   "(radius, LAMMPS's pair_style granular)")
        ->check(CLI::IsMember({"contact-point", "radius"}))
        ->needs(data);
    app.add_flag("--tsuji-fit", o.tsuji_fit, "--lammps-data: the dashpot's alpha from LAMMPS's polynomial fit of alpha(e)")
        ->needs(data);
    app.add_option("--strain-rate", o.strain_rate,
                   "strain rate of the warm-up and timed steps along each axis, 1/s (the peers' erate)")
        ->check(CLI::Range(-100.0, 100.0));
    o.cache_dir = (std::filesystem::temp_directory_path() / "powdem-scene-cache").string();
    CLI11_PARSE(app, argc, argv);
    if (!o.lammps_data.empty() && (o.law != "hertz" || o.energy)) {
        std::cerr << "powdem_scene_bench: --lammps-data runs the peers' Hertz scene: --law = " << o.law
                  << (o.energy ? " with --energy" : "") << " is not allowed with it (allowed: --law hertz, no --energy)\n";
        return 2;
    }

    if (o.threads != 1 && !parallel_available) {
        std::cerr << "powdem_scene_bench: --threads = " << o.threads
                  << " is outside the allowed range [1, 1]: this build has no OpenMP (POWDEM_OPENMP)\n";
        return 2;
    }
    try {
        const nlohmann::json j = !o.lammps_data.empty() ? run_scene<PeerModel>(o)
                                 : o.law == "hertz" ? (o.energy ? run_scene<EnergyTracking<HertzModel>>(o) : run_scene<HertzModel>(o))
                                                  : (o.energy ? run_scene<EnergyTracking<AdhesiveModel>>(o) : run_scene<AdhesiveModel>(o));
        print_line(j);
        if (!o.json_path.empty()) {
            std::ofstream out(o.json_path);
            out << j.dump(2) << "\n";
            if (!out) throw std::runtime_error("cannot write " + o.json_path);
        }
    } catch (const std::exception& e) {
        std::cerr << "powdem_scene_bench: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
