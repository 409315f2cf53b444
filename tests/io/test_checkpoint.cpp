// Checkpoint and restart (issue 3, part 9): a resumed run reproduces the uninterrupted one bit for
// bit, through a stream and through a file; damaged, truncated and foreign checkpoints are refused
// with a message that says why. No tolerance anywhere: every comparison is of bits.

#include <catch2/catch.hpp>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/control/strain_rate_control.hpp"
#include "powdem/io/checkpoint.hpp"
#include "powdem/packing/random_packing.hpp"
#include "powdem/simulation/simulation.hpp"

using namespace powdem;

namespace {

using Model = ContactModel<ElasticPlasticAdhesive<double>, CoulombFriction<double>>;
using Sim = Simulation<Model, LocalDamping<double>>;
using RotatingSim = Simulation<Model, LocalDamping<double>, true>;
using State = Sim::State;
using History = Model::history_type;

// 100 polydisperse Fig. 3 spheres at D = 0.35. Mass upscaling x100 lengthens the step tenfold, so
// the compaction to D = 0.62 takes ~7000 steps (well under a second) and still makes almost every
// contact plastic; dynamics do not matter here, only that the state is rich: plastic, adhesive
// and sliding contacts, rebuilds, a changing time step.
const Packing<double>& packing() {
    static const Packing<double> p = [] {
        PackingRequest<double> request;
        request.particles = 100;
        request.relative_density = 0.35;
        request.radii = {0.8e-4, 1.2e-4};
        request.seed = 7;
        return random_loose_packing(request);
    }();
    return p;
}

template <class S = Sim>
S make_simulation(const PeriodicCell<double>& cell, const std::vector<Vector3<double>>& positions) {
    SimulationSettings<double> settings;
    settings.mass_scaling = 100.0;
    const Packing<double>& p = packing();
    return S(Model(ElasticPlasticAdhesive<double>{}, CoulombFriction<double>{0.3}),
               SpeciesTable<double>({fig3_material<double>()}), cell, positions, p.radii, p.species,
               LocalDamping<double>(0.7), settings);
}

template <class S = Sim>
S make_simulation() {
    return make_simulation<S>(packing().cell, packing().positions);
}

// The test's loading path: isostatic compaction at 300 /s to D = 0.62, then Eq. 23
// non-proportional unloading at 300 /s. Both phase flags live outside the simulation: a restart
// that forgot them would compact again or unload along the wrong axes.
struct LoadingPath {
    enum class Phase : std::uint8_t { compacting, unloading };
    Phase phase = Phase::compacting;
    NonProportionalUnloading<double> unloading{300.0};

    template <class S>
    void step(S& sim) {
        if (phase == Phase::compacting && sim.relative_density() >= 0.62) phase = Phase::unloading;
        sim.set_velocity_gradient(phase == Phase::compacting ? Matrix3<double>(-300.0 * Matrix3<double>::Identity())
                                                             : unloading(sim));
        sim.step();
    }
    void save(CheckpointSections& s) const {
        s.put_value("path.phase", phase);
        s.put_value("path.axial_phase", unloading.axial_phase);
    }
    void restore(const CheckpointSections& s) {
        phase = s.get_value<Phase>("path.phase");
        unloading.axial_phase = s.get_value<bool>("path.axial_phase");
    }
};

template <class V>
bool same_bits(const std::vector<V>& a, const std::vector<V>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(V)) == 0);
}
template <class M>
bool same_bits_matrix(const M& a, const M& b) {
    return std::memcmp(a.data(), b.data(), sizeof(typename M::Scalar) * static_cast<std::size_t>(a.size())) == 0;
}
bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

// Field by field: the history has padding after the NormalState byte, which memcmp would compare.
bool same_bits(const History& a, const History& b) {
    const auto& n = a.normal;
    const auto& m = b.normal;
    bool same = same_bits(n.max_indentation, m.max_indentation) && same_bits(n.adhesion_parameter, m.adhesion_parameter) &&
                same_bits(n.detach_radius_ratio, m.detach_radius_ratio) &&
                same_bits(n.touch_indentation, m.touch_indentation) && n.state == m.state &&
                n.detachment_exact == m.detachment_exact;
    for (int k = 0; k < 3; ++k) same = same && same_bits(a.tangential.elongation[k], b.tangential.elongation[k]);
    return same;
}

template <class St>
void require_same_state(const St& a, const St& b) {
    REQUIRE(same_bits(a.particles.position, b.particles.position));
    REQUIRE(same_bits(a.particles.velocity, b.particles.velocity));
    REQUIRE(same_bits(a.particles.force, b.particles.force));
    REQUIRE(same_bits(a.particles.radius, b.particles.radius));
    REQUIRE(same_bits(a.particles.mass, b.particles.mass));
    REQUIRE(a.particles.species == b.particles.species);
    REQUIRE(a.particles.image == b.particles.image);
    REQUIRE(same_bits(a.particles.angular_velocity, b.particles.angular_velocity));
    REQUIRE(same_bits(a.particles.torque, b.particles.torque));
    REQUIRE(same_bits_matrix(a.cell_matrix, b.cell_matrix));
    REQUIRE(same_bits_matrix(a.velocity_gradient, b.velocity_gradient));
    REQUIRE(a.step == b.step);
    REQUIRE(same_bits(a.time, b.time));
    REQUIRE(same_bits(a.time_step, b.time_step));
    REQUIRE(same_bits(a.external_work, b.external_work));
    REQUIRE(same_bits(a.initial_kinetic_energy, b.initial_kinetic_energy));
    if constexpr (CheckpointStateWithForceResults<St>) {
        REQUIRE(same_bits_matrix(a.virial, b.virial));
        REQUIRE(a.contacts_in_touch == b.contacts_in_touch);
        REQUIRE(same_bits(a.critical_time_step, b.critical_time_step));
        REQUIRE(same_bits(a.energy_floor, b.energy_floor));
    }
    if constexpr (CheckpointStateWithParameters<St>) REQUIRE(a.parameters == b.parameters);
    REQUIRE(a.pairs == b.pairs);
    REQUIRE(a.histories.size() == b.histories.size());
    for (std::size_t p = 0; p < a.histories.size(); ++p) {
        INFO("history of pair " << p << " (" << a.pairs[p].first << ", " << a.pairs[p].second << ")");
        REQUIRE(same_bits(a.histories[p], b.histories[p]));
    }
}

// Everything a run's future depends on, read through the public interface (not through
// capture_state, which would force a rebuild and so change the runs it compares).
template <class S>
void require_same_simulation(const S& a, const S& b) {
    INFO("steps " << a.step_count() << " and " << b.step_count());
    REQUIRE(a.step_count() == b.step_count());
    REQUIRE(same_bits(a.particles().position, b.particles().position));
    REQUIRE(same_bits(a.particles().velocity, b.particles().velocity));
    REQUIRE(same_bits(a.particles().force, b.particles().force));
    REQUIRE(same_bits(a.particles().angular_velocity, b.particles().angular_velocity));
    REQUIRE(same_bits(a.particles().torque, b.particles().torque));
    REQUIRE(same_bits_matrix(a.cell().matrix(), b.cell().matrix()));
    REQUIRE(same_bits_matrix(a.velocity_gradient(), b.velocity_gradient()));
    REQUIRE(same_bits_matrix(a.stress(), b.stress()));
    REQUIRE(same_bits(a.time(), b.time()));
    REQUIRE(same_bits(a.time_step(), b.time_step()));
    REQUIRE(same_bits(a.external_work(), b.external_work()));
    std::vector<IndexPair> pairs_a, pairs_b;
    std::vector<History> hist_a, hist_b;
    a.for_each_listed_pair([&](std::size_t i, std::size_t j, const auto&, const History& h) {
        pairs_a.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
        hist_a.push_back(h);
    });
    b.for_each_listed_pair([&](std::size_t i, std::size_t j, const auto&, const History& h) {
        pairs_b.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
        hist_b.push_back(h);
    });
    REQUIRE(pairs_a == pairs_b);
    for (std::size_t p = 0; p < hist_a.size(); ++p) {
        INFO("history of pair " << p << " (" << pairs_a[p].first << ", " << pairs_a[p].second << ")");
        REQUIRE(same_bits(hist_a[p], hist_b[p]));
    }
}

template <class S>
std::string encode(const S& s, const CheckpointSections& sections = {}) {
    std::ostringstream out(std::ios::binary);
    write_checkpoint(out, s, sections);
    return std::move(out).str();
}

template <class S = State>
Checkpoint<S> decode(const std::string& bytes) {
    std::istringstream in(bytes, std::ios::binary);
    return read_checkpoint<S>(in);
}

// A small hand-made state (no run needed) for the format tests.
template <Real T, class St>
St tiny_state() {
    St s{};
    for (int i = 0; i < 3; ++i) s.particles.add(Vector3<T>(T(i), T(0.5), T(0.25)), T(0.1), T(2), 0);
    s.particles.velocity[1] = Vector3<T>(T(1), T(-2), T(3));
    s.cell_matrix = Matrix3<T>::Identity() * T(4);
    s.velocity_gradient = Matrix3<T>::Identity() * T(-300);
    s.step = 12;
    s.time = T(1.5e-6);
    s.time_step = T(1.25e-7);
    s.external_work = T(3.5e-9);
    s.initial_kinetic_energy = T(0);
    s.pairs = {{0, 1}, {1, 2}};
    s.histories.resize(2);
    if constexpr (CheckpointStateWithForceResults<St>) {
        s.virial = Matrix3<T>::Constant(T(-2.5e-7));
        s.contacts_in_touch = 1;
        s.critical_time_step = T(6e-7);
        s.energy_floor = T(1e-20);
    }
    return s;
}

// Recomputes the trailer checksum of a hand-edited checkpoint, so that what follows the checksum
// (the consistency checks) can be tested on their own.
void reseal(std::string& bytes) {
    const std::size_t at = bytes.size() - 8;
    const std::uint64_t sum = detail::fnv1a(std::string_view(bytes).substr(0, at));
    std::memcpy(bytes.data() + at, &sum, 8);
}

// Byte offset of the particle count: prelude 33, five u32, the two type names, then the
// parameter block (a count, that many name-value pairs, a hash).
std::size_t particle_count_offset(const std::string& bytes) {
    std::size_t at = 33 + 20;
    const auto skip_string = [&] {
        std::uint64_t len;
        std::memcpy(&len, bytes.data() + at, 8);
        at += 8 + len;
    };
    skip_string();
    skip_string();
    std::uint64_t parameters;
    std::memcpy(&parameters, bytes.data() + at, 8);
    at += 8;
    for (std::uint64_t k = 0; k < 2 * parameters; ++k) skip_string();
    return at + 8;
}

struct TempDir {
    std::filesystem::path path;
    TempDir() {
        path = std::filesystem::temp_directory_path() /
               ("powdem_checkpoint_test_" + std::to_string(std::random_device{}()));
        std::filesystem::create_directories(path);
    }
    ~TempDir() {
        std::error_code ignored;
        std::filesystem::remove_all(path, ignored);
    }
};

}  // namespace

// Without and with rotations (the paper omits them; with them the angular velocities and torques
// are state too).
TEMPLATE_TEST_CASE("A resumed run reproduces the uninterrupted run bit for bit", "[io][checkpoint]", Sim, RotatingSim) {
    using S = TestType;
    using St = typename S::State;
    // Run A: the reference run, which checkpoints at step M (capture_state forces a neighbour
    // rebuild, so the run that checkpoints is the reference) and goes on to step N.
    S a = make_simulation<S>();
    LoadingPath path_a;
    // M: in the lateral phase of the unloading, once contacts hold in tension: neither phase flag
    // has its default value, and the contacts are plastic, adhesive (N < 0) and sliding.
    std::size_t plastic = 0, touching = 0, springs = 0, tensile = 0;
    const auto count_contacts = [&] {
        plastic = touching = springs = tensile = 0;
        a.for_each_contact([&](const auto& c) {
            ++touching;
            if (c.history.normal.max_indentation > 0) ++plastic;
            if (c.history.tangential.active()) ++springs;
            if (c.force.normal.force < 0) ++tensile;
        });
    };
    std::uint64_t lateral_since = 0;
    while (true) {
        path_a.step(a);
        REQUIRE(a.step_count() < 20000);  // the path must get there
        if (path_a.phase != LoadingPath::Phase::unloading || path_a.unloading.axial_phase) continue;
        if (lateral_since == 0) lateral_since = a.step_count();
        count_contacts();
        if (tensile >= 10) break;
    }
    const std::uint64_t m = a.step_count();
    INFO("checkpoint at step " << m << " (lateral unloading since " << lateral_since << "): " << touching
                               << " contacts, " << plastic << " plastic, " << springs << " with a spring, " << tensile
                               << " adhesive in tension, mean pressure " << a.mean_pressure() << " Pa");
    REQUIRE(plastic > 50);
    REQUIRE(springs > 50);
    if constexpr (S::rotations) {
        REQUIRE(a.particles().angular_velocity.size() == a.particles().size());
        REQUIRE(a.particles().angular_velocity[0].norm() > 0);
    }

    const St captured = a.capture_state();
    CheckpointSections sections;
    path_a.save(sections);
    const std::string bytes = encode(captured, sections);
    TempDir dir;
    const std::filesystem::path file = dir.path / "run.ckpt";
    save_checkpoint(file, captured, sections);

    // N - M = 1000 steps: 20 time-step updates and neighbour rebuilds carrying the histories.
    const std::uint64_t builds_at_m = a.neighbours().build_count();
    const std::uint64_t n = m + 1000;
    while (a.step_count() < n) path_a.step(a);
    INFO("neighbour rebuilds between M and N: " << a.neighbours().build_count() - builds_at_m);
    REQUIRE(a.neighbours().build_count() > builds_at_m);

    // The checkpoint holds exactly the captured state, through a stream and through a file.
    const Checkpoint<St> from_stream = decode<St>(bytes);
    require_same_state(from_stream.state, captured);
    REQUIRE(from_stream.sections == sections);
    const Checkpoint<St> from_file = load_checkpoint<St>(file);
    require_same_state(from_file.state, captured);
    REQUIRE(from_file.sections == sections);

    // Without the last force evaluation's results in the State, restore_state has to evaluate the
    // contact laws again, which advances every history once more: no bitwise restart is possible.
    INFO((CheckpointStateWithForceResults<St>
              ? "Sim::State carries the last force evaluation's results"
              : "Sim::State lacks virial / contacts_in_touch / critical_time_step / energy_floor "
                "(CheckpointStateWithForceResults): restore_state re-evaluates the forces, see the io/checkpoint.hpp notes"));

    // Run B: a fresh simulation from the same inputs, restored, driven N - M steps.
    for (const Checkpoint<St>* ck : {&from_stream, &from_file}) {
        S b = make_simulation<S>();
        LoadingPath path_b;  // defaults: compacting, axial phase; both wrong at M
        b.restore_state(ck->state);
        path_b.restore(ck->sections);
        REQUIRE(path_b.phase == LoadingPath::Phase::unloading);
        REQUIRE_FALSE(path_b.unloading.axial_phase);
        REQUIRE(b.step_count() == m);
        while (b.step_count() < n) path_b.step(b);
        require_same_simulation(a, b);
    }

    // Run C: restored into a simulation that has touching contacts of its own (built from the
    // captured positions shifted by one index, so other pairs touch). Their histories belong to
    // the state being replaced; dropping them is no error, and the result is again run A.
    {
        std::vector<Vector3<double>> shifted = captured.particles.position;
        std::rotate(shifted.begin(), shifted.begin() + 1, shifted.end());
        S c = make_simulation<S>(PeriodicCell<double>(captured.cell_matrix), shifted);
        INFO("the simulation restored into has " << c.contacts_in_touch() << " contacts of its own");
        REQUIRE(c.contacts_in_touch() > 50);
        LoadingPath path_c;
        c.restore_state(from_stream.state);
        path_c.restore(from_stream.sections);
        while (c.step_count() < n) path_c.step(c);
        require_same_simulation(a, c);
    }
}

TEST_CASE("Random engines and controller flags round-trip through checkpoint sections", "[io][checkpoint]") {
    std::mt19937_64 rng(2024);
    rng.discard(1000);
    CheckpointSections sections;
    sections.put_streamed("rng", rng);
    sections.put_value("unloading.axial_phase", false);
    sections.put_value("observer.samples", std::uint64_t{417});
    const std::string binary("a\0b\xff", 4);  // sections are bytes, not C strings
    sections.put("blob", binary);

    const auto state = tiny_state<double, State>();
    const Checkpoint<State> back = decode(encode(state, sections));
    REQUIRE(back.sections == sections);
    REQUIRE(back.sections.get("blob") == binary);
    REQUIRE(back.sections.get_value<bool>("unloading.axial_phase") == false);
    REQUIRE(back.sections.get_value<std::uint64_t>("observer.samples") == 417);

    std::mt19937_64 resumed;  // default seed: differs until restored
    back.sections.get_streamed("rng", resumed);
    REQUIRE(resumed == rng);
    for (int k = 0; k < 100; ++k) REQUIRE(resumed() == rng());

    REQUIRE_THROWS_AS(back.sections.get("controller"), checkpoint_error);
    REQUIRE_THROWS_WITH(back.sections.get("controller"), Catch::Contains("no section 'controller'") && Catch::Contains("'rng'"));
    REQUIRE_THROWS_WITH(back.sections.get_value<double>("unloading.axial_phase"),
                        Catch::Contains("holds 1 bytes") && Catch::Contains("has 8"));
    std::mt19937_64 wrong;
    REQUIRE_THROWS_WITH(back.sections.get_streamed("blob", wrong), Catch::Contains("does not read back"));
}

TEST_CASE("A checkpoint round-trips a hand-made state exactly, values of every kind included", "[io][checkpoint]") {
    auto s = tiny_state<double, State>();
    s.particles.force[2] = Vector3<double>(-0.0, 5e-324, 1.7976931348623157e308);  // signed zero, denormal, max
    s.histories[1].normal.max_indentation = 1e-6;
    s.histories[1].normal.state = NormalState::plastic;
    s.histories[1].tangential.elongation = {1e-9, -2e-9, 0.0};
    s.particles.image[0] = Eigen::Vector3i(-7, 0, 2147483647);  // image counters, the 32-bit extreme included
    const Checkpoint<State> back = decode(encode(s));
    require_same_state(back.state, s);
    REQUIRE(back.state.particles.image == s.particles.image);
    REQUIRE(back.sections.size() == 0);

    // With rotations the angular velocities and torques come back too.
    auto r = tiny_state<double, RotatingSim::State>();
    r.particles.enable_rotations();
    r.particles.angular_velocity[0] = Vector3<double>(1e3, -0.0, 2.5);
    r.particles.torque[2] = Vector3<double>(0.0, 4e-12, -1e-300);
    require_same_state(decode<RotatingSim::State>(encode(r)).state, r);
    r.particles.torque.pop_back();
    REQUIRE_THROWS_WITH(encode(r), Catch::Contains("angular velocities 3, torques 2"));

    // Several checkpoints in one stream are read one after another.
    auto t = s;
    t.step = 13;
    std::stringstream both(std::ios::in | std::ios::out | std::ios::binary);
    write_checkpoint(both, s);
    write_checkpoint(both, t);
    REQUIRE(read_checkpoint<State>(both).state.step == 12);
    REQUIRE(read_checkpoint<State>(both).state.step == 13);
}

TEST_CASE("Damaged, truncated and foreign checkpoints are refused with the reason", "[io][checkpoint]") {
    const std::string good = encode(tiny_state<double, State>());
    REQUIRE_NOTHROW(decode(good));

    SECTION("one flipped byte anywhere is corrupt") {
        // Every byte of the prelude, header and trailer, and every 7th byte in between: all are
        // covered by the checksum, which is verified before any field after the prelude is trusted.
        for (std::size_t at = 0; at < good.size(); at += (at < 600 || at + 16 >= good.size()) ? 1 : 7) {
            std::string bad = good;
            bad[at] = static_cast<char>(bad[at] ^ 0x20);
            INFO("byte " << at << " of " << good.size() << " flipped");
            if (at < 17) {
                REQUIRE_THROWS_WITH(decode(bad), Catch::Contains("not a powdem checkpoint"));
            } else {
                REQUIRE_THROWS_AS(decode(bad), checkpoint_error);
                REQUIRE_THROWS_WITH(decode(bad), Catch::Contains("corrupt"));
            }
        }
        std::string middle = good;
        middle[good.size() / 2] = static_cast<char>(middle[good.size() / 2] ^ 0x01);
        REQUIRE_THROWS_WITH(decode(middle), Catch::Contains("corrupt checkpoint: checksum mismatch"));
    }

    SECTION("a truncated checkpoint says how many bytes are missing") {
        for (const std::size_t length : {std::size_t{1}, std::size_t{10}, std::size_t{17}, std::size_t{32},
                                         std::size_t{33}, std::size_t{100}, good.size() / 2, good.size() - 16,
                                         good.size() - 1}) {
            INFO("cut to " << length << " bytes");
            const std::string cut = good.substr(0, length);
            REQUIRE_THROWS_AS(decode(cut), checkpoint_error);
            REQUIRE_THROWS_WITH(decode(cut), Catch::Contains("truncated checkpoint"));
            if (length >= 33) {
                REQUIRE_THROWS_WITH(decode(cut), Catch::Contains("expected " + std::to_string(good.size()) + " bytes, only " +
                                                                 std::to_string(length) + " present"));
            }
        }
        REQUIRE_THROWS_WITH(decode(std::string()), Catch::Contains("not a powdem checkpoint (no data)"));
    }

    SECTION("something else is not a checkpoint") {
        REQUIRE_THROWS_WITH(decode(std::string("x,y,z\n1,2,3\n")), Catch::Contains("not a powdem checkpoint"));
        std::string other = good;
        other.replace(0, 6, "POWDEM");
        REQUIRE_THROWS_WITH(decode(other), Catch::Contains("not a powdem checkpoint"));
    }

    SECTION("another format version is named") {
        std::string future = good;
        const std::uint32_t version = 4;
        std::memcpy(future.data() + 17, &version, 4);
        reseal(future);
        REQUIRE_THROWS_WITH(decode(future), Catch::Contains("format version 4") && Catch::Contains("reads versions 2 to 3") &&
                                                Catch::Contains("newer powdem"));
        // Version 1 files (before the parameter fingerprint) are named as such.
        std::string old = good;
        const std::uint32_t one = 1;
        std::memcpy(old.data() + 17, &one, 4);
        reseal(old);
        REQUIRE_THROWS_AS(decode(old), checkpoint_error);
        REQUIRE_THROWS_WITH(decode(old), Catch::Contains("format version 1") && Catch::Contains("reads versions 2 to 3") &&
                                             Catch::Contains("predates the parameter fingerprint"));
    }

    SECTION("a version-2 file (before the image counters) is read with zero counters") {
        // Version 3 less its image block is version 2: the block follows the species, after the
        // four counts (particles, rotating, pairs, sections) and n x (9 + 2) scalars + n u32.
        auto with_images = tiny_state<double, State>();
        with_images.particles.image[1] = Eigen::Vector3i(3, -2, 1);
        std::string v2 = encode(with_images);
        std::uint64_t n;
        const std::size_t counts = particle_count_offset(v2);
        std::memcpy(&n, v2.data() + counts, 8);
        const std::size_t images_at = counts + 4 * 8 + n * (11 * sizeof(double) + 4);
        v2.erase(images_at, n * 12);
        const std::uint32_t two = 2;
        std::memcpy(v2.data() + 17, &two, 4);
        const std::uint64_t total = v2.size();
        std::memcpy(v2.data() + 25, &total, 8);
        std::memcpy(v2.data() + v2.size() - 16, &total, 8);
        reseal(v2);
        const Checkpoint<State> back = decode(v2);
        REQUIRE(back.state.particles.image == std::vector<Eigen::Vector3i>(n, Eigen::Vector3i::Zero()));
        REQUIRE(back.state.particles.position == with_images.particles.position);
        REQUIRE(back.state.step == with_images.step);
        // The same bytes as version 3 are short of the image block: refused, not misread.
        std::memcpy(v2.data() + 17, &good[17], 4);
        reseal(v2);
        REQUIRE_THROWS_AS(decode(v2), checkpoint_error);
    }

    SECTION("a float checkpoint is not loaded as double, nor one model as another") {
        using FloatModel = ContactModel<ElasticPlasticAdhesive<float>, CoulombFriction<float>>;
        using FloatState = Simulation<FloatModel, LocalDamping<float>>::State;
        const std::string single = encode(tiny_state<float, FloatState>());
        REQUIRE_NOTHROW(decode<FloatState>(single));
        REQUIRE_THROWS_AS(decode(single), checkpoint_error);
        REQUIRE_THROWS_WITH(decode(single), Catch::Contains("precision mismatch") && Catch::Contains("4-byte scalars") &&
                                                Catch::Contains("uses double"));

        // Same precision, no friction: another history type.
        using FrictionlessState = Simulation<ContactModel<ElasticPlasticAdhesive<double>>, LocalDamping<double>>::State;
        REQUIRE_THROWS_WITH(decode(encode(tiny_state<double, FrictionlessState>())),
                            Catch::Contains("model mismatch") && Catch::Contains("TangentialSpring"));
        // Same history, another law or damping: the state's type names the whole assembly.
        using ConsistentModel = ContactModel<ElasticPlasticAdhesive<double, AdhesionModel::displacement_consistent>,
                                             CoulombFriction<double>>;
        static_assert(std::is_same_v<ConsistentModel::history_type, History>);
        using ConsistentState = Simulation<ConsistentModel, LocalDamping<double>>::State;
        REQUIRE_THROWS_WITH(decode(encode(tiny_state<double, ConsistentState>())),
                            Catch::Contains("model mismatch") && Catch::Contains("displacement_consistent"));
        using UndampedState = Simulation<Model, NoDamping<double>>::State;
        REQUIRE_THROWS_WITH(decode(encode(tiny_state<double, UndampedState>())),
                            Catch::Contains("model mismatch") && Catch::Contains("NoDamping"));
    }

    SECTION("absurd counts are refused before anything is allocated") {
        std::string absurd = good;
        const std::uint64_t huge = std::uint64_t{1} << 40;
        std::memcpy(absurd.data() + particle_count_offset(absurd), &huge, 8);
        reseal(absurd);
        REQUIRE_THROWS_WITH(decode(absurd), Catch::Contains("particle count = 1099511627776 is absurd"));
        std::string more = good;
        const std::uint64_t four = 4;  // one more particle than the bytes hold
        std::memcpy(more.data() + particle_count_offset(more), &four, 8);
        reseal(more);
        REQUIRE_THROWS_WITH(decode(more), Catch::Contains("inconsistent checkpoint"));
    }

    SECTION("values a simulation never writes are refused") {
        auto s = tiny_state<double, State>();
        s.pairs[1] = {2, 1};
        REQUIRE_THROWS_WITH(decode(encode(s)), Catch::Contains("pair 1 = (2, 1)"));
        s = tiny_state<double, State>();
        s.particles.radius[0] = -1.0;
        REQUIRE_THROWS_WITH(decode(encode(s)), Catch::Contains("radius of particle 0 = -1"));
        s = tiny_state<double, State>();
        s.particles.position[2].y() = std::numeric_limits<double>::quiet_NaN();
        REQUIRE_THROWS_WITH(decode(encode(s)), Catch::Contains("position of particle 2 is not finite"));
        s = tiny_state<double, State>();
        s.histories.pop_back();
        REQUIRE_THROWS_AS(encode(s), invalid_parameter);
    }
}

TEST_CASE("Checkpoint files are replaced atomically and checked on load", "[io][checkpoint]") {
    TempDir dir;
    const std::filesystem::path file = dir.path / "state.ckpt";
    auto first = tiny_state<double, State>();
    save_checkpoint(file, first);
    auto second = first;
    second.step = 99;
    save_checkpoint(file, second);
    REQUIRE(load_checkpoint<State>(file).state.step == 99);
    // Nothing but the checkpoint is left in the directory: the temporary was renamed, not copied.
    REQUIRE(std::distance(std::filesystem::directory_iterator(dir.path), std::filesystem::directory_iterator()) == 1);

    // A save that fails leaves the previous checkpoint as it was.
    auto broken = second;
    broken.histories.pop_back();
    REQUIRE_THROWS_AS(save_checkpoint(file, broken), invalid_parameter);
    REQUIRE_THROWS_AS(save_checkpoint(dir.path / "no such dir" / "x.ckpt", second), std::filesystem::filesystem_error);
    REQUIRE(load_checkpoint<State>(file).state.step == 99);
    REQUIRE(std::distance(std::filesystem::directory_iterator(dir.path), std::filesystem::directory_iterator()) == 1);

    REQUIRE_THROWS_AS(load_checkpoint<State>(dir.path / "missing.ckpt"), std::filesystem::filesystem_error);

    // A file with bytes after its checkpoint, or cut short, names the path.
    {
        std::ofstream out(file, std::ios::binary | std::ios::app);
        out << "junk";
    }
    REQUIRE_THROWS_WITH(load_checkpoint<State>(file), Catch::Contains("state.ckpt") && Catch::Contains("more bytes follow"));
    const std::string bytes = encode(second);
    {
        std::ofstream out(file, std::ios::binary | std::ios::trunc);
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() - 5));
    }
    REQUIRE_THROWS_WITH(load_checkpoint<State>(file), Catch::Contains("state.ckpt") && Catch::Contains("truncated"));
}

TEST_CASE("Checkpoint sections: a byte other than 0 or 1 is never read as a bool", "[io][checkpoint]") {
    // Found by fuzz_checkpoint: a crafted section (checksums recomputed) with the byte 2 where a
    // bool was stored made get_value<bool> produce an invalid bool (undefined behaviour).
    CheckpointSections c;
    c.put("flag", std::string(1, '\2'));
    c.put("good", std::string(1, '\1'));
    REQUIRE_THROWS_AS(c.get_value<bool>("flag"), checkpoint_error);
    REQUIRE(c.get_value<bool>("good"));
}
