// libFuzzer target: bytes -> powdem-compact's scene-file reader, powdem::read_scene_text
// (include/powdem/tools/scene_file.hpp, toml++) with the tool's table, scene_parameters()
// (examples/powdem_compact/scene.hpp), then the tool's combination checks (validate_scene).
//
// What counts as a finding:
//   - any exception but powdem::invalid_parameter, the one the reader documents (a toml::parse_error
//     or CLI11 exception escaping it, std::bad_alloc, std::out_of_range, ...), a crash, an
//     ASan/UBSan report, a leak, a timeout (the reader has a size limit, so no input may be slow);
//   - an accepted scene whose resolved scene.toml does not read back into the same scene
//     (scene_round_trip.hpp): the file a run writes must rerun it.
// toml++ is compiled into this target (POWDEM_FUZZ_TOML_FROM_SOURCE, fuzz/CMakeLists.txt), so its
// parser is instrumented too: coverage guides the fuzzer into it and ASan/UBSan and its own
// assertions watch it. toml++ 3.3.0 mishandles some inputs; read_scene_text must refuse those
// before toml++ sees them.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string_view>
#include <typeinfo>

#include "powdem/core/error.hpp"
#include "powdem/tools/scene_file.hpp"

#include "scene.hpp"
#include "scene_round_trip.hpp"

// POWDEM_FUZZ_VERBOSE=1: print each refusal (to see which seeds are accepted).
static const bool verbose = std::getenv("POWDEM_FUZZ_VERBOSE") != nullptr;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    powdem_compact::Scene s;
    try {
        powdem::read_scene_text(text, "fuzz.toml", powdem_compact::scene_parameters(s));
    } catch (const powdem::invalid_parameter& e) {
        // Refused with a message: the expected outcome for most inputs.
        if (verbose) std::fprintf(stderr, "fuzz_scene: refused: %s\n", e.what());
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fuzz_scene: undocumented exception %s: %s\n", typeid(e).name(), e.what());
        std::abort();
    }
    if (verbose) std::fprintf(stderr, "fuzz_scene: accepted\n");
    powdem_fuzz::require_scene_round_trip("fuzz_scene", s);
    try {
        powdem_compact::validate_scene(s);
    } catch (const powdem::invalid_parameter&) {
        // a combination that cannot work, refused by name
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fuzz_scene: validate_scene: undocumented exception %s: %s\n", typeid(e).name(), e.what());
        std::abort();
    }
    return 0;
}
