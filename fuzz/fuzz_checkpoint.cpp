// libFuzzer target: bytes -> the checkpoint reader and everything powdem-compact does with a
// checkpoint it loads (experiment.hpp, Experiment::restore): the scene record, the protocol's and
// the tool's sections, a Simulation built from the state and restore_state on it.
//
// Each input is tried twice:
//   1. as it is: the prelude, length and checksum checks (read_verified_bytes);
//   2. repaired: the parameter hash, both length fields and the FNV-1a checksum recomputed, so that
//      the mutated body reaches the decoder, the section reads and restore_state. A random
//      mutation practically never keeps a 64-bit checksum right, and the checksum guards against
//      damage, not forgery: a crafted file with a recomputed checksum is an input the reader must
//      survive too.
//
// What counts as a finding. Caught (documented refusals): powdem::invalid_parameter, which
// includes powdem::checkpoint_error (read_checkpoint, CheckpointSections::get_value/get_values,
// the Simulation constructor, restore_state); nlohmann::json::exception for the scene record,
// which the tool parses with nlohmann::ordered_json::parse; and powdem::SimulationFailure from the
// Simulation constructor only, whose first force evaluation reports a runaway overlap of the
// stored positions that way (powdem-compact turns every exception of a restore into bad input,
// exit code 2). Everything else is a finding: a crash, an ASan/UBSan report, a leak, a timeout,
// an out-of-memory, and any other exception type, or one of these from elsewhere
// (std::bad_alloc, std::length_error, std::out_of_range, a SimulationFailure of restore_state,
// ...): the reader promises to refuse a bad file by name before allocating for it.
//
// The simulation type is powdem-compact's default scene (ElasticPlasticAdhesive<paper> +
// CoulombFriction, LocalDamping, double): the type the seed checkpoints were written with
// (fuzz/make_checkpoint_seeds.sh), so that the fingerprint matches and restore_state's
// own checks are reached.

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <typeinfo>

#include <nlohmann/json.hpp>

#include "powdem/analysis/observation.hpp"
#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/control/compaction_protocol.hpp"
#include "powdem/control/stage.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/parameter_fingerprint.hpp"
#include "powdem/io/checkpoint.hpp"
#include "powdem/io/record_journal.hpp"
#include "powdem/simulation/simulation.hpp"
#include "powdem/simulation/simulation_failure.hpp"

#include "experiment.hpp"
#include "scene.hpp"

namespace {

using Model = powdem::ContactModel<powdem::ElasticPlasticAdhesive<double, powdem::AdhesionModel::paper>,
                                   powdem::CoulombFriction<double>>;
using Sim = powdem::Simulation<Model, powdem::LocalDamping<double>>;
using State = Sim::State;

// The scene of the seed checkpoints (fuzz/make_checkpoint_seeds.sh): the defaults with
// these four options, so that the stored scene record compares equal field by field.
powdem_compact::Scene seed_scene() {
    powdem_compact::Scene s;
    s.particles = 20;
    s.observe_every = 2000;
    s.checkpoint_every = 500;
    return s;
}

// --- repairing the integrity fields (see the file comment) ------------------------------------

template <class V>
bool load(const std::string& bytes, std::size_t at, V& v) {
    if (at > bytes.size() || bytes.size() - at < sizeof(V)) return false;
    std::memcpy(&v, bytes.data() + at, sizeof(V));
    return true;
}

// Skips one length-prefixed string at `at`; false if it does not fit.
bool skip_string(const std::string& bytes, std::size_t& at, std::string* out = nullptr) {
    std::uint64_t n = 0;
    if (!load(bytes, at, n)) return false;
    at += sizeof n;
    if (n > bytes.size() - at) return false;
    if (out) out->assign(bytes, at, static_cast<std::size_t>(n));
    at += static_cast<std::size_t>(n);
    return true;
}

// Recomputes ParameterFingerprint::hash() of the stored entries (io/checkpoint.hpp's header
// layout), where the entries can be walked within the bytes before the trailer.
void repair_parameter_hash(std::string& bytes) {
    const std::size_t end = bytes.size() - powdem::detail::trailer_bytes;
    std::string body = bytes.substr(0, end);
    std::size_t at = powdem::detail::prelude_bytes + 5 * sizeof(std::uint32_t);
    if (!skip_string(body, at) || !skip_string(body, at)) return;  // history and state type names
    std::uint64_t count = 0;
    if (!load(body, at, count) || count > body.size()) return;
    at += sizeof count;
    powdem::ParameterFingerprint fingerprint;
    for (std::uint64_t k = 0; k < count; ++k) {
        std::string name, value;
        if (!skip_string(body, at, &name) || !skip_string(body, at, &value)) return;
        fingerprint.add_text(std::move(name), std::move(value));
    }
    if (end - at < sizeof(std::uint64_t)) return;
    const std::uint64_t hash = fingerprint.hash();
    std::memcpy(bytes.data() + at, &hash, sizeof hash);
}

// The input with the parameter hash, the prelude's and the trailer's length and the checksum
// made consistent; empty if it is too short to hold a prelude and a trailer.
std::string repaired(std::string bytes) {
    using powdem::detail::prelude_bytes;
    using powdem::detail::trailer_bytes;
    if (bytes.size() < prelude_bytes + trailer_bytes) return {};
    repair_parameter_hash(bytes);
    const std::uint64_t total = bytes.size();
    std::memcpy(bytes.data() + prelude_bytes - sizeof total, &total, sizeof total);
    std::memcpy(bytes.data() + bytes.size() - trailer_bytes, &total, sizeof total);
    const std::uint64_t sum = powdem::detail::fnv1a(std::string_view(bytes).substr(0, bytes.size() - sizeof sum));
    std::memcpy(bytes.data() + bytes.size() - sizeof sum, &sum, sizeof sum);
    return bytes;
}

// --- what powdem-compact does with a checkpoint ---------------------------------------------

// POWDEM_FUZZ_VERBOSE=1: print each refusal (to see how far the seeds get).
const bool verbose = std::getenv("POWDEM_FUZZ_VERBOSE") != nullptr;

// One name per section the tool reads (experiment.hpp: save / restore).
void read_tool_sections(const powdem::CheckpointSections& c, powdem::CompactionProtocol<Sim>& protocol,
                        powdem::StagePosition& at) {
    protocol.restore(c.get_value<powdem::CompactionProtocolState>("powdem.compaction_protocol"));
    (void)c.get_value<std::array<double, 9>>("powdem-compact.initial_cell");
    (void)c.get_value<powdem_compact::Clocks>("powdem-compact.clocks");
    if (c.contains("powdem-compact.rows_journal")) {
        // A --checkpoint-every checkpoint: the rows are in <out>/rows.journal, which is not part of
        // the input. The tool reads that file against this mark (RecordJournal::read, whose refusals
        // tests/io/test_record_journal.cpp covers); here the mark itself is decoded.
        (void)c.get_value<powdem::JournalMark>("powdem-compact.rows_journal");
    } else {  // a --save-compacted file, or a checkpoint written before the journal: the rows inline
        (void)c.get_values<powdem::Observation>("powdem-compact.rows");
    }
    (void)c.get_values<powdem_compact::StageReport>("powdem-compact.stages");
    at = c.get_value<powdem::StagePosition>("powdem.stage_position");
    powdem::require_stage_position(at, protocol.stages().size());
}

// Experiment::restore_checked on the bytes: either inputs record ("powdem-compact.scene", a checkpoint
// of --checkpoint-every, or "powdem-compact.compaction", a --save-compacted file).
void restore_like_the_tool(const std::string& bytes) {
    std::istringstream in(bytes);
    auto ck = powdem::read_checkpoint<State>(in);

    static const powdem_compact::Scene scene = seed_scene();
    const bool resume = ck.sections.contains("powdem-compact.scene");
    const auto inputs = resume ? powdem_compact::physics_inputs(scene) : powdem_compact::compaction_inputs(scene);
    const std::string record = ck.sections.get(resume ? "powdem-compact.scene" : "powdem-compact.compaction");
    (void)powdem_compact::first_difference(inputs, nlohmann::ordered_json::parse(record));

    const auto wet = powdem_compact::species_of<double>(scene, true, false);
    const auto dry = powdem_compact::species_of<double>(scene, scene.adhesion_during_compaction, true);
    powdem::CompactionProtocol<Sim> protocol(powdem_compact::protocol_parameters(scene), wet);
    powdem::StagePosition at;
    read_tool_sections(ck.sections, protocol, at);

    powdem::SimulationSettings<double> settings;  // as Experiment's constructor sets them
    settings.mass_scaling = scene.mass_scaling;
    settings.time_step_safety = scene.time_step_safety;
    settings.skin_ratio = scene.skin;
    settings.max_overlap_ratio = scene.max_overlap_ratio;
    settings.threads = 1;
    settings.reorder_particles = true;
    const bool adhesive = scene.adhesion_during_compaction || protocol.adhesive_at(at);
    std::optional<Sim> sim;
    try {
        sim.emplace(Model(powdem::ElasticPlasticAdhesive<double, powdem::AdhesionModel::paper>{},
                          powdem::CoulombFriction<double>{scene.friction}),
                    adhesive ? wet : dry, powdem::PeriodicCell<double>(ck.state.cell_matrix), ck.state.particles.position,
                    ck.state.particles.radius, ck.state.particles.species, powdem::LocalDamping<double>(scene.damping),
                    settings);
    } catch (const powdem::SimulationFailure& e) {
        // The first force evaluation found the stored positions overlapping beyond max_overlap_ratio.
        if (verbose) std::fprintf(stderr, "fuzz_checkpoint: the Simulation constructor: %s\n", e.what());
        return;
    }
    sim->restore_state(ck.state);
}

void try_one(const std::string& bytes, const char* form) {
    try {
        restore_like_the_tool(bytes);
        if (verbose) std::fprintf(stderr, "fuzz_checkpoint: %s: restored\n", form);
    } catch (const powdem::invalid_parameter& e) {
        // A refusal the API documents (checkpoint_error is one): the expected outcome for most inputs.
        if (verbose) std::fprintf(stderr, "fuzz_checkpoint: %s: refused: %s\n", form, e.what());
    } catch (const nlohmann::json::exception& e) {
        // The scene record is not JSON (the tool reports it as an error, exit code 1).
        if (verbose) std::fprintf(stderr, "fuzz_checkpoint: %s: scene record: %s\n", form, e.what());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fuzz_checkpoint: undocumented exception %s: %s\n", typeid(e).name(), e.what());
        std::abort();
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string bytes(reinterpret_cast<const char*>(data), size);
    try_one(bytes, "as given");
    if (std::string fixed = repaired(bytes); !fixed.empty() && fixed != bytes) try_one(fixed, "repaired");
    return 0;
}
