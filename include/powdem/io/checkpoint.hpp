#pragma once
// Checkpoint and restart: the whole state of a simulation in one binary,
// versioned, checksummed file, so that a resumed run reproduces the uninterrupted one bit for bit.
//
// What is written. A simulation's State (Simulation::capture_state(): particles, with their
// rotational state when rotations are integrated, cell matrix, velocity gradient, step, time, dt,
// external work, initial kinetic energy, the listed pairs and their contact histories as raw
// bytes), plus named sections for whatever the driver keeps outside the simulation: the
// controller's phase (NonProportionalUnloading::axial_phase), a random engine (std::mt19937_64
// through operator<<, which the standard guarantees to restore exactly), counters.
// Scalars are stored as their bytes, never through text, so every value comes back bit for bit.
//
// Usage.
//     auto state = sim.capture_state();                 // forces a neighbour rebuild: the run that
//     CheckpointSections extra;                         // checkpoints is the reference run
//     extra.put_value("unloading.axial_phase", controller.axial_phase);
//     extra.put_streamed("rng", rng);
//     save_checkpoint("run.ckpt", state, extra);        // atomic: the old file survives a crash
//     ...
//     auto ck = load_checkpoint<Sim::State>("run.ckpt");  // Sim built from the same inputs
//     sim.restore_state(ck.state);                      // refuses other inputs, naming the first
//     controller.axial_phase = ck.sections.get_value<bool>("unloading.axial_phase");
//     ck.sections.get_streamed("rng", rng);
//
// Format, version 3 (version 2 had no image counters, and is read with them zero; version 1 had
// no parameter block). Integers are fixed width, everything in
// the writer's byte order (recorded, and a reader of the other order refuses the file rather
// than converting).
//   prelude, the same in every version (33 bytes):
//     char[17] "powdem checkpoint"   magic
//     u32      format version
//     u32      0x01020304            byte-order mark
//     u64      total length in bytes, trailer included
//   header:
//     u32 sizeof(scalar), u32 digits of the scalar (numeric_limits::digits: 24 float, 53 double)
//     u32 sizeof(history), u32 alignof(history)
//     u32 layout flags: bit 0 = the body holds the last force evaluation's results
//     str history type name, str state type name (u64 length + characters; the names as the
//         compiler spells them, spaces removed: the state's name includes the contact model and
//         the damping, so a checkpoint of one model cannot be loaded into another)
//     u64 parameter count e; e x (str name, str value); u64 ParameterFingerprint::hash() of them
//         (the State's `parameters`, CheckpointStateWithParameters; e = 0 for a State without)
//     u64 particle count n, u64 rotating particle count r (0 or n), u64 pair count m,
//     u64 section count s
//   body:
//     n x 3 scalars positions, velocities, forces; n scalars radii, masses; n u32 species;
//     n x 3 i32 image counters (from version 3)
//     r x 3 scalars angular velocities, torques
//     9 scalars cell matrix, 9 velocity gradient (column major, Eigen's storage order)
//     u64 step; scalars time, dt, external work, initial kinetic energy
//     if bit 0: 9 scalars virial (Love-Weber sum), u64 contacts in touch, scalars critical time
//         step, energy floor (CheckpointStateWithForceResults)
//     m x (u32 first, u32 second) pairs; m x sizeof(history) raw history bytes
//     s x (str name, str bytes), in name order
//   trailer, the same in every version (16 bytes):
//     u64 total length (again), u64 FNV-1a 64 of every byte before it.
// History bytes include the type's padding as found in memory: the loaded values are exact, but
// two checkpoints of one state need not be byte-identical files.
//
// Reading checks, in this order: magic ("not a powdem checkpoint"), byte order, length (a
// truncated file says how many bytes were expected and how many are there), checksum ("corrupt"),
// version, precision, history type and model, then every count against the bytes that hold it
// (an absurd count is refused before anything is allocated for it) and every value (finite
// positions, positive radii and masses, pair indices in range). All failures throw
// checkpoint_error (an invalid_parameter). The checksum is verified before any field after the
// prelude is trusted, so a damaged byte reads as "corrupt", not as a bogus mismatch.
//
// Exactness needs the State to carry the results of the last force evaluation
// (CheckpointStateWithForceResults below), and restore_state to take them instead of evaluating
// the contact laws again: an evaluation advances every history (the tangential spring by v dt).
//
// The simulation's construction inputs (the laws' and damping's parameters, the species table
// with its pair overrides, the settings) are not restored: they are recorded, as the State's
// ParameterFingerprint (simulation/simulation_fingerprint.hpp), and Simulation::restore_state
// refuses a state whose inputs differ from the simulation's, naming the first difference with
// both values; RestoreOptions{.accept_different_parameters = true} restores it anyway. Restart
// with a Simulation built from the same inputs; restore_state also checks that the particle
// count and the contact list match.

#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <ios>
#include <istream>
#include <limits>
#include <locale>
#include <map>
#include <ostream>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "powdem/core/error.hpp"
#include "powdem/core/parameter_fingerprint.hpp"
#include "powdem/core/types.hpp"
#include "powdem/integrate/particles.hpp"
#include "powdem/io/atomic_file.hpp"
#include "powdem/io/checkpoint_sections.hpp"
#include "powdem/io/detail/checkpoint_bytes.hpp"
#include "powdem/neighbour/index_pair.hpp"

namespace powdem {

inline constexpr std::string_view checkpoint_magic = "powdem checkpoint";
/// The format written; version 2 (before the image counters) is read with zero counters, version 1
/// (before the parameter fingerprint) is refused by name.
inline constexpr std::uint32_t checkpoint_format_version = 3;
inline constexpr std::uint32_t oldest_readable_checkpoint_version = 2;

// CheckpointSections: io/checkpoint_sections.hpp.

namespace detail {
template <class S>
using state_scalar_t = std::remove_cvref_t<decltype(std::declval<S&>().time)>;
template <class S>
using state_history_t = typename std::remove_cvref_t<decltype(std::declval<S&>().histories)>::value_type;
}  // namespace detail

// What a checkpoint holds of a simulation: Simulation<Model, Damping>::State models it.
template <class S>
concept CheckpointState = std::default_initializable<S> && requires(S& s) {
    requires Real<detail::state_scalar_t<S>>;
    requires std::same_as<decltype(s.particles), Particles<detail::state_scalar_t<S>>>;
    requires std::same_as<decltype(s.cell_matrix), Matrix3<detail::state_scalar_t<S>>>;
    requires std::same_as<decltype(s.velocity_gradient), Matrix3<detail::state_scalar_t<S>>>;
    requires std::same_as<decltype(s.step), std::uint64_t>;
    requires std::same_as<decltype(s.time_step), detail::state_scalar_t<S>>;
    requires std::same_as<decltype(s.external_work), detail::state_scalar_t<S>>;
    requires std::same_as<decltype(s.initial_kinetic_energy), detail::state_scalar_t<S>>;
    requires std::same_as<decltype(s.pairs), std::vector<IndexPair>>;
    requires std::same_as<decltype(s.histories), std::vector<detail::state_history_t<S>>>;
    // Raw bytes in and out: only valid for trivially copyable histories (ContactStore requires it).
    requires std::is_trivially_copyable_v<detail::state_history_t<S>>;
};

// A State that also carries the results of its last force evaluation: forces alone are in every
// State, but the Love-Weber sum (read by the next step's work and by stress controllers), the
// contact count and the time-step bookkeeping are not, and a restore cannot recompute them
// without evaluating the contact laws again, which would advance every history a second time.
template <class S>
concept CheckpointStateWithForceResults = CheckpointState<S> && requires(S& s) {
    requires std::same_as<decltype(s.virial), Matrix3<detail::state_scalar_t<S>>>;
    requires std::same_as<decltype(s.contacts_in_touch), std::uint64_t>;
    requires std::same_as<decltype(s.critical_time_step), detail::state_scalar_t<S>>;
    requires std::same_as<decltype(s.energy_floor), detail::state_scalar_t<S>>;
};

/// A State that records the parameters it was computed with (Simulation<...>::State does:
/// SimulationState::parameters); the checkpoint stores them and restore_state compares them.
template <class S>
concept CheckpointStateWithParameters = CheckpointState<S> && requires(S& s) {
    requires std::same_as<decltype(s.parameters), ParameterFingerprint>;
};

template <CheckpointState State>
struct Checkpoint {
    State state;
    CheckpointSections sections;
};

namespace detail {

inline constexpr std::uint32_t byte_order_mark = 0x01020304u;
inline constexpr std::size_t prelude_bytes = 17 + 4 + 4 + 8;
inline constexpr std::size_t trailer_bytes = 8 + 8;
// Particle indices are 32-bit (IndexPair); the list reserves the largest value.
inline constexpr std::uint64_t max_particles = std::numeric_limits<std::uint32_t>::max() - 1;
static_assert(sizeof(IndexPair) == 8 && std::is_trivially_copyable_v<IndexPair>);

// Every array of Particles is written; a member added there must be added here too (and the
// format version raised), or a restart would silently lose it.
template <Real T>
inline constexpr bool particles_layout_known = sizeof(Particles<T>) == 9 * sizeof(std::vector<T>);

// Layout flags of the header: which optional blocks the body holds.
inline constexpr std::uint32_t has_force_results = 1u;

template <class State>
constexpr std::uint32_t layout_flags() noexcept {
    return CheckpointStateWithForceResults<State> ? has_force_results : 0u;
}

template <CheckpointState State>
std::string encode_checkpoint(const State& s, const CheckpointSections& sections) {
    using T = state_scalar_t<State>;
    using H = state_history_t<State>;
    static_assert(particles_layout_known<T>, "io/checkpoint.hpp: Particles has an array the checkpoint does not write");
    const Particles<T>& p = s.particles;
    const std::size_t n = p.size();
    const std::size_t r = p.angular_velocity.size();
    if (p.velocity.size() != n || p.force.size() != n || p.radius.size() != n || p.mass.size() != n ||
        p.species.size() != n || (!p.image.empty() && p.image.size() != n) || p.torque.size() != r ||
        (r != 0 && r != n)) {
        throw invalid_parameter("powdem: write_checkpoint: the particle arrays differ in length (positions " +
                                std::to_string(n) + ", velocities " + std::to_string(p.velocity.size()) + ", forces " +
                                std::to_string(p.force.size()) + ", radii " + std::to_string(p.radius.size()) +
                                ", masses " + std::to_string(p.mass.size()) + ", species " +
                                std::to_string(p.species.size()) + ", image counters " +
                                std::to_string(p.image.size()) + ", angular velocities " + std::to_string(r) +
                                ", torques " + std::to_string(p.torque.size()) + ")");
    }
    if (n > max_particles) {
        throw invalid_parameter("powdem: write_checkpoint: particle count = " + std::to_string(n) +
                                " is outside the allowed range [0, " + std::to_string(max_particles) + "]");
    }
    if (s.histories.size() != s.pairs.size()) {
        throw invalid_parameter("powdem: write_checkpoint: " + std::to_string(s.pairs.size()) + " pairs but " +
                                std::to_string(s.histories.size()) + " histories");
    }

    ByteWriter w;
    w.bytes(checkpoint_magic.data(), checkpoint_magic.size());
    w.value(checkpoint_format_version);
    w.value(byte_order_mark);
    w.value(std::uint64_t{0});  // total length, patched below
    w.value(static_cast<std::uint32_t>(sizeof(T)));
    w.value(static_cast<std::uint32_t>(std::numeric_limits<T>::digits));
    w.value(static_cast<std::uint32_t>(sizeof(H)));
    w.value(static_cast<std::uint32_t>(alignof(H)));
    w.value(layout_flags<State>());
    w.string(type_name<H>());
    w.string(type_name<State>());
    ParameterFingerprint none;
    const ParameterFingerprint* parameters = &none;
    if constexpr (CheckpointStateWithParameters<State>) parameters = &s.parameters;
    w.value(static_cast<std::uint64_t>(parameters->entries().size()));
    for (const auto& e : parameters->entries()) {
        w.string(e.name);
        w.string(e.value);
    }
    w.value(parameters->hash());
    w.value(static_cast<std::uint64_t>(n));
    w.value(static_cast<std::uint64_t>(r));
    w.value(static_cast<std::uint64_t>(s.pairs.size()));
    w.value(static_cast<std::uint64_t>(sections.size()));

    for (const auto* field : {&p.position, &p.velocity, &p.force}) {
        for (const Vector3<T>& v : *field) w.array(v.data(), 3);
    }
    w.array(p.radius.data(), n);
    w.array(p.mass.data(), n);
    w.array(p.species.data(), n);
    for (std::size_t i = 0; i < n; ++i) {  // a state without counters (built by hand) has them zero
        const Eigen::Vector3i image = p.image.empty() ? Eigen::Vector3i::Zero() : p.image[i];
        const std::array<std::int32_t, 3> counters{image[0], image[1], image[2]};
        w.array(counters.data(), 3);
    }
    for (const auto* field : {&p.angular_velocity, &p.torque}) {
        for (const Vector3<T>& v : *field) w.array(v.data(), 3);
    }
    w.array(s.cell_matrix.data(), 9);
    w.array(s.velocity_gradient.data(), 9);
    w.value(s.step);
    w.value(s.time);
    w.value(s.time_step);
    w.value(s.external_work);
    w.value(s.initial_kinetic_energy);
    if constexpr (CheckpointStateWithForceResults<State>) {
        w.array(s.virial.data(), 9);
        w.value(s.contacts_in_touch);
        w.value(s.critical_time_step);
        w.value(s.energy_floor);
    }
    w.array(s.pairs.data(), s.pairs.size());
    w.array(s.histories.data(), s.histories.size());
    for (const auto& [name, bytes] : sections.all()) {
        w.string(name);
        w.string(bytes);
    }

    std::string& out = w.buffer();
    const std::uint64_t total = out.size() + trailer_bytes;
    std::memcpy(out.data() + prelude_bytes - 8, &total, 8);
    w.value(total);
    const std::uint64_t checksum = fnv1a(out);
    w.value(checksum);
    return std::move(out);
}

template <class V>
V load_at(std::string_view bytes, std::size_t offset) noexcept {
    V v;
    std::memcpy(&v, bytes.data() + offset, sizeof(V));
    return v;
}

// Whether bytes are a whole checkpoint whose prelude length field alone is damaged: the trailer
// gives bytes.size() as the length, and its checksum matches once that length is put back in the
// prelude. (A file cut short ends in arbitrary bytes, which practically never pass both checks.)
inline bool whole_but_length_damaged(std::string_view bytes) noexcept {
    if (bytes.size() < prelude_bytes + trailer_bytes) return false;
    const std::size_t at = bytes.size() - trailer_bytes;
    const auto length = load_at<std::uint64_t>(bytes, at);
    if (length != bytes.size()) return false;
    std::uint64_t sum = fnv1a(bytes.substr(0, prelude_bytes - 8));
    sum = fnv1a(std::string_view(reinterpret_cast<const char*>(&length), 8), sum);
    sum = fnv1a(bytes.substr(prelude_bytes, at + 8 - prelude_bytes), sum);
    return load_at<std::uint64_t>(bytes, at + 8) == sum;
}

// Reads at most n more bytes into buffer, in bounded chunks: a damaged length field can make n
// huge, and memory must follow the bytes actually present, not the claim.
inline void read_up_to(std::istream& in, std::string& buffer, std::uint64_t n) {
    constexpr std::uint64_t chunk = std::uint64_t{1} << 20;
    while (n > 0 && in) {
        const std::size_t want = static_cast<std::size_t>(std::min(n, chunk));
        const std::size_t old = buffer.size();
        buffer.resize(old + want);
        in.read(buffer.data() + old, static_cast<std::streamsize>(want));
        const auto got = static_cast<std::size_t>(in.gcount());
        buffer.resize(old + got);
        n -= got;
        if (got < want) break;
    }
}

[[noreturn]] inline void reject(std::string_view context, const std::string& why) {
    throw checkpoint_error("powdem: " + std::string(context) + ": " + why);
}

// The bytes of one checkpoint from the stream (exactly its declared length, so that a stream may
// hold several), with magic, byte order, length and checksum verified.
inline std::string read_verified_bytes(std::istream& in, std::string_view context) {
    std::string bytes;
    read_up_to(in, bytes, prelude_bytes);
    const std::size_t magic_seen = std::min(bytes.size(), checkpoint_magic.size());
    if (bytes.compare(0, magic_seen, checkpoint_magic.substr(0, magic_seen)) != 0 || bytes.empty()) {
        reject(context, bytes.empty() ? "not a powdem checkpoint (no data)"
                                      : "not a powdem checkpoint (it does not start with \"powdem checkpoint\")");
    }
    if (bytes.size() < prelude_bytes) {
        reject(context, "truncated checkpoint: " + std::to_string(bytes.size()) +
                            " bytes present, the fixed prelude alone is " + std::to_string(prelude_bytes));
    }
    const auto mark = load_at<std::uint32_t>(bytes, 21);
    if (mark != byte_order_mark) {
        reject(context, mark == 0x04030201u ? "checkpoint written on a machine of the opposite byte order"
                                            : "corrupt checkpoint: byte-order mark " + hex(mark) + " is damaged");
    }
    const auto total = load_at<std::uint64_t>(bytes, 25);
    if (total < prelude_bytes + trailer_bytes) {
        reject(context, "corrupt checkpoint: its length field says " + std::to_string(total) +
                            " bytes, less than the smallest possible checkpoint");
    }
    read_up_to(in, bytes, total - prelude_bytes);
    if (bytes.size() < total) {
        // A complete file whose length field was damaged ends in a matching trailer; a cut one not.
        if (whole_but_length_damaged(bytes)) {
            reject(context, "corrupt checkpoint: the length field says " + std::to_string(total) +
                                " bytes, the trailer (checksum intact) says " + std::to_string(bytes.size()));
        }
        reject(context, "truncated checkpoint: expected " + std::to_string(total) + " bytes, only " +
                            std::to_string(bytes.size()) + " present (" + std::to_string(total - bytes.size()) +
                            " missing)");
    }
    const std::size_t at = bytes.size() - trailer_bytes;
    const auto stored_total = load_at<std::uint64_t>(bytes, at);
    const auto stored_sum = load_at<std::uint64_t>(bytes, at + 8);
    const std::uint64_t sum = fnv1a(std::string_view(bytes).substr(0, at + 8));
    if (stored_total != total || stored_sum != sum) {
        reject(context, "corrupt checkpoint: checksum mismatch (stored " + hex(stored_sum) + ", computed " + hex(sum) +
                            (stored_total != total ? ", and the trailer length " + std::to_string(stored_total) +
                                                         " differs from the prelude's " + std::to_string(total)
                                                   : std::string()) +
                            ")");
    }
    return bytes;
}

template <Real T>
void require_finite(ByteReader& r, const T* data, std::size_t n, std::string_view what) {
    for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(data[i])) r.fail(std::string(what) + " entry " + std::to_string(i) + " is not finite");
    }
}

template <CheckpointState State>
Checkpoint<State> decode_checkpoint(std::string_view bytes, std::string_view context) {
    using T = state_scalar_t<State>;
    using H = state_history_t<State>;
    static_assert(particles_layout_known<T>, "io/checkpoint.hpp: Particles has an array the checkpoint does not read");

    const auto version = load_at<std::uint32_t>(bytes, 17);
    if (version < oldest_readable_checkpoint_version || version > checkpoint_format_version) {
        reject(context, "checkpoint format version " + std::to_string(version) + ", this build of powdem reads versions " +
                            std::to_string(oldest_readable_checkpoint_version) + " to " +
                            std::to_string(checkpoint_format_version) +
                            (version > checkpoint_format_version ? " (written by a newer powdem)"
                             : version == 1 ? " (version 1 predates the parameter fingerprint: write the checkpoint again)"
                                            : ""));
    }
    ByteReader r(bytes.substr(prelude_bytes, bytes.size() - prelude_bytes - trailer_bytes), context);

    const auto scalar_bytes = r.value<std::uint32_t>("scalar size");
    const auto scalar_digits = r.value<std::uint32_t>("scalar digits");
    if (scalar_bytes != sizeof(T) || scalar_digits != static_cast<std::uint32_t>(std::numeric_limits<T>::digits)) {
        reject(context, "precision mismatch: the checkpoint holds " + std::to_string(scalar_bytes) + "-byte scalars (" +
                            std::to_string(scalar_digits) + " mantissa digits), this simulation uses " +
                            type_name<T>() + " (" + std::to_string(sizeof(T)) + " bytes, " +
                            std::to_string(std::numeric_limits<T>::digits) + " digits)");
    }
    const auto history_bytes = r.value<std::uint32_t>("history size");
    const auto history_align = r.value<std::uint32_t>("history alignment");
    const auto flags = r.value<std::uint32_t>("layout flags");
    const std::string history_name = r.string("history type name");
    const std::string state_name = r.string("state type name");
    if (history_bytes != sizeof(H) || history_align != alignof(H) || history_name != type_name<H>()) {
        reject(context, "model mismatch: the checkpoint's contact history is " + history_name + " (" +
                            std::to_string(history_bytes) + " bytes), this simulation's is " + type_name<H>() + " (" +
                            std::to_string(sizeof(H)) + " bytes)");
    }
    if (state_name != type_name<State>()) {
        reject(context, "model mismatch: the checkpoint was written by " + state_name + ", this simulation is " +
                            type_name<State>());
    }
    ParameterFingerprint parameters;
    const std::size_t parameter_count =
        r.count("parameter count", 2 * sizeof(std::uint64_t), std::numeric_limits<std::uint64_t>::max());
    for (std::size_t k = 0; k < parameter_count; ++k) {
        std::string name = r.string("parameter name");
        std::string value = r.string("parameter '" + name + "'");
        parameters.add_text(std::move(name), std::move(value));
    }
    if (const auto stored = r.value<std::uint64_t>("parameter hash"); stored != parameters.hash()) {
        r.fail("the parameter hash " + hex(stored) + " does not match its entries (" + hex(parameters.hash()) + ")");
    }
    if (flags != layout_flags<State>()) {
        const auto with = [](std::uint32_t f) { return (f & has_force_results) ? "with" : "without"; };
        reject(context, "layout mismatch: the checkpoint was written " + std::string(with(flags)) +
                            " the results of the last force evaluation (virial, contacts in touch, critical "
                            "time step, energy floor), this simulation's State is " + with(layout_flags<State>()) +
                            " them");
    }

    const bool has_images = version >= 3;
    const std::size_t per_particle =
        3 * 3 * sizeof(T) + 2 * sizeof(T) + sizeof(std::uint32_t) + (has_images ? 3 * sizeof(std::int32_t) : 0);
    const std::size_t n = r.count("particle count", per_particle, max_particles);
    const std::size_t rotating = r.count("rotating particle count", 2 * 3 * sizeof(T), max_particles);
    if (rotating != 0 && rotating != n) {
        r.fail("rotating particle count = " + std::to_string(rotating) + " is neither 0 nor the particle count " +
               std::to_string(n));
    }
    const std::size_t m = r.count("pair count", sizeof(IndexPair) + sizeof(H), std::numeric_limits<std::uint64_t>::max());
    const std::size_t s_count = r.count("section count", 2 * sizeof(std::uint64_t), std::numeric_limits<std::uint64_t>::max());

    Checkpoint<State> out{};
    State& s = out.state;
    if constexpr (CheckpointStateWithParameters<State>) s.parameters = std::move(parameters);
    Particles<T>& p = s.particles;
    p.position.resize(n);
    p.velocity.resize(n);
    p.force.resize(n);
    p.radius.resize(n);
    p.mass.resize(n);
    p.species.resize(n);
    for (auto [field, what] : {std::pair{&p.position, "positions"}, {&p.velocity, "velocities"}, {&p.force, "forces"}}) {
        for (Vector3<T>& v : *field) r.array(v.data(), 3, what);
    }
    r.array(p.radius.data(), n, "radii");
    r.array(p.mass.data(), n, "masses");
    r.array(p.species.data(), n, "species");
    p.image.assign(n, Eigen::Vector3i::Zero());
    if (has_images) {
        for (Eigen::Vector3i& image : p.image) {
            std::array<std::int32_t, 3> counters{};
            r.array(counters.data(), 3, "image counters");
            image = Eigen::Vector3i(counters[0], counters[1], counters[2]);
        }
    }
    p.angular_velocity.resize(rotating);
    p.torque.resize(rotating);
    for (auto [field, what] : {std::pair{&p.angular_velocity, "angular velocities"}, {&p.torque, "torques"}}) {
        for (Vector3<T>& v : *field) r.array(v.data(), 3, what);
    }
    r.array(s.cell_matrix.data(), 9, "cell matrix");
    r.array(s.velocity_gradient.data(), 9, "velocity gradient");
    s.step = r.value<std::uint64_t>("step");
    s.time = r.value<T>("time");
    s.time_step = r.value<T>("time step");
    s.external_work = r.value<T>("external work");
    s.initial_kinetic_energy = r.value<T>("initial kinetic energy");
    if constexpr (CheckpointStateWithForceResults<State>) {
        r.array(s.virial.data(), 9, "virial");
        s.contacts_in_touch = r.value<std::uint64_t>("contacts in touch");
        s.critical_time_step = r.value<T>("critical time step");
        s.energy_floor = r.value<T>("energy floor");
    }
    s.pairs.resize(m);
    s.histories.resize(m);
    r.array(s.pairs.data(), m, "pairs");
    r.array(s.histories.data(), m, "histories");
    for (std::size_t k = 0; k < s_count; ++k) {
        std::string name = r.string("section name");
        std::string data = r.string("section '" + name + "'");
        if (out.sections.contains(name)) r.fail("section '" + name + "' appears twice");
        out.sections.put(std::move(name), std::move(data));
    }
    if (r.remaining() != 0) r.fail(std::to_string(r.remaining()) + " unread bytes before the trailer");

    // The checksum proves the bytes are the ones written; these prove the writer wrote a state.
    for (auto [field, what] : {std::pair{&p.position, "position"}, {&p.velocity, "velocity"}, {&p.force, "force"},
                               {&p.angular_velocity, "angular velocity"}, {&p.torque, "torque"}}) {
        for (std::size_t i = 0; i < field->size(); ++i) {
            if (!(*field)[i].allFinite()) r.fail(std::string(what) + " of particle " + std::to_string(i) + " is not finite");
        }
    }
    for (std::size_t i = 0; i < n; ++i) {
        if (!(std::isfinite(p.radius[i]) && p.radius[i] > T(0))) {
            r.fail("radius of particle " + std::to_string(i) + " = " + format_value(p.radius[i]) + " is not positive and finite");
        }
        if (!(std::isfinite(p.mass[i]) && p.mass[i] > T(0))) {
            r.fail("mass of particle " + std::to_string(i) + " = " + format_value(p.mass[i]) + " is not positive and finite");
        }
    }
    require_finite(r, s.cell_matrix.data(), 9, "cell matrix");
    require_finite(r, s.velocity_gradient.data(), 9, "velocity gradient");
    const auto require_finite_scalar = [&](std::string_view what, T v) {
        if (!std::isfinite(v)) r.fail(std::string(what) + " = " + format_value(v) + " is not finite");
    };
    require_finite_scalar("time", s.time);
    require_finite_scalar("time step", s.time_step);
    require_finite_scalar("external work", s.external_work);
    require_finite_scalar("initial kinetic energy", s.initial_kinetic_energy);
    if constexpr (CheckpointStateWithForceResults<State>) {
        require_finite(r, s.virial.data(), 9, "virial");
        require_finite_scalar("energy floor", s.energy_floor);
        // +inf is a critical step with nothing stiff in it; NaN or <= 0 is no step at all.
        if (!(s.critical_time_step > T(0))) r.fail("critical time step = " + format_value(s.critical_time_step) + " is not positive");
        if (s.contacts_in_touch > m) {
            r.fail("contacts in touch = " + std::to_string(s.contacts_in_touch) + " exceeds the pair count " + std::to_string(m));
        }
    }
    for (std::size_t k = 0; k < m; ++k) {
        const IndexPair& q = s.pairs[k];
        if (!(q.first < q.second && q.second < n)) {
            r.fail("pair " + std::to_string(k) + " = (" + std::to_string(q.first) + ", " + std::to_string(q.second) +
                   ") is not first < second < particle count " + std::to_string(n));
        }
    }
    return out;
}

}  // namespace detail

// Writes one checkpoint to out. Throws invalid_parameter for an inconsistent state and
// std::ios_base::failure when the stream fails.
template <CheckpointState State>
void write_checkpoint(std::ostream& out, const State& state, const CheckpointSections& sections = {}) {
    const std::string bytes = detail::encode_checkpoint(state, sections);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw std::ios_base::failure("powdem: write_checkpoint: the output stream failed");
}

// Reads one checkpoint from in (exactly its bytes: a stream may hold several in a row).
// Throws checkpoint_error naming what is wrong.
template <CheckpointState State>
[[nodiscard]] Checkpoint<State> read_checkpoint(std::istream& in) {
    const std::string bytes = detail::read_verified_bytes(in, "read_checkpoint");
    return detail::decode_checkpoint<State>(bytes, "read_checkpoint");
}

// Writes the checkpoint to a temporary file beside path, flushes it to disk and renames it over
// path: whatever happens mid-write, path holds the previous checkpoint or the new one, whole.
// I/O failures throw std::filesystem::filesystem_error naming path and the reason (the previous
// file is then untouched; io/atomic_file.hpp).
template <CheckpointState State>
void save_checkpoint(const std::filesystem::path& path, const State& state, const CheckpointSections& sections = {}) {
    write_file_atomically(path, detail::encode_checkpoint(state, sections));
}

// Reads the checkpoint in path; the file must hold exactly one checkpoint. A missing or unreadable
// file throws std::filesystem::filesystem_error, a bad one checkpoint_error naming the path.
template <CheckpointState State>
[[nodiscard]] Checkpoint<State> load_checkpoint(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) detail::throw_file_error("load_checkpoint", "cannot open the checkpoint", path, errno);
    const std::string context = "load_checkpoint(" + path.string() + ")";
    const std::string bytes = detail::read_verified_bytes(in, context);
    if (in.peek() != std::char_traits<char>::eof()) {
        detail::reject(context, "corrupt checkpoint file: more bytes follow the checkpoint's " +
                                    std::to_string(bytes.size()));
    }
    if (in.bad()) detail::throw_file_error("load_checkpoint", "cannot read the checkpoint", path, errno);
    return detail::decode_checkpoint<State>(bytes, context);
}

}  // namespace powdem
