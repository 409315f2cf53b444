// libFuzzer target: bytes -> argv -> powdem_compact::parse_command_line
// (examples/powdem_compact/command_line.hpp): CLI11's split, the parameter table's strict
// parsing, a --scene file and the combination checks. It writes no file.
//
// The input is the arguments after the program name, separated by NUL bytes (a trailing NUL
// ends the last one; empty arguments are kept: a user can type ""). The argument "@SCENE" is
// replaced by the path of a valid scene file this target writes once into a temporary folder
// (removed at exit), so that inputs can reach the scene-file branch and the command line's
// overrides of it without depending on the working directory. Standard input is /dev/null: a
// `--scene /dev/stdin` must not wait for a terminal.
//
// What counts as a finding:
//   - any exception but the two parse_command_line documents, CLI::ParseError (syntax errors,
//     and --help / --version as CLI::CallForHelp / CLI::CallForVersion, which are ParseErrors)
//     and powdem::invalid_parameter; a crash, an ASan/UBSan report, a leak, a timeout;
//   - an accepted command line whose resolved scene.toml (what the run writes into --out) does
//     not read back into the same scene (scene_round_trip.hpp).

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>
#include <typeinfo>
#include <vector>

#include <CLI/CLI.hpp>

#include "powdem/core/error.hpp"

#include "command_line.hpp"
#include "scene.hpp"
#include "scene_round_trip.hpp"

namespace {

namespace fs = std::filesystem;

// A scene file with a value for most kinds of parameter, all valid.
constexpr const char* scene_text =
    "experiment = \"closed-die\"\n"
    "unloading = \"non-proportional\"\n"
    "particles = 24\n"
    "relative-density = 0.85\n"
    "friction = 0.2\n"
    "yield-stress = inf\n"
    "seed = 7\n"
    "adhesion-during-compaction = true\n";

struct SceneFile {
    fs::path folder, file;
    SceneFile() {
        std::string pattern = (fs::temp_directory_path() / "powdem-fuzz-command-line-XXXXXX").string();
        if (mkdtemp(pattern.data()) == nullptr) {
            std::perror("fuzz_command_line: mkdtemp");
            std::abort();
        }
        folder = pattern;
        file = folder / "scene.toml";
        std::ofstream(file) << scene_text;
    }
    ~SceneFile() {
        std::error_code ec;
        fs::remove_all(folder, ec);
    }
};

const SceneFile* scene_file = nullptr;
// POWDEM_FUZZ_VERBOSE=1: print each refusal (to see which seeds are accepted).
const bool verbose = std::getenv("POWDEM_FUZZ_VERBOSE") != nullptr;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    if (std::freopen("/dev/null", "r", stdin) == nullptr) {
        std::perror("fuzz_command_line: stdin from /dev/null");
        std::abort();
    }
    static const SceneFile file;  // destroyed at exit, with its folder
    scene_file = &file;
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::vector<std::string> args{"powdem-compact"};
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    for (std::size_t at = 0; at < bytes.size();) {
        const std::size_t end = std::min(bytes.find('\0', at), bytes.size());
        args.emplace_back(bytes.substr(at, end - at));
        at = end + 1;
    }
    for (std::string& a : args) {
        if (a == "@SCENE") a = scene_file->file.string();
    }
    std::vector<const char*> argv;
    for (const std::string& a : args) argv.push_back(a.c_str());
    argv.push_back(nullptr);

    powdem_compact::Scene s;
    try {
        s = powdem_compact::parse_command_line(static_cast<int>(args.size()), argv.data());
    } catch (const CLI::ParseError& e) {
        if (verbose) std::fprintf(stderr, "fuzz_command_line: CLI::ParseError %s: %s\n", e.get_name().c_str(), e.what());
        return 0;  // syntax, --help, --version
    } catch (const powdem::invalid_parameter& e) {
        if (verbose) std::fprintf(stderr, "fuzz_command_line: refused: %s\n", e.what());
        return 0;  // a value or a combination refused by name
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fuzz_command_line: undocumented exception %s: %s\n", typeid(e).name(), e.what());
        std::abort();
    }
    if (verbose) std::fprintf(stderr, "fuzz_command_line: accepted\n");
    powdem_fuzz::require_scene_round_trip("fuzz_command_line", s);
    return 0;
}
