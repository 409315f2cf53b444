#pragma once
// powdem-compact's command line: the scene's parameter table as options (include/powdem/tools/
// command_line.hpp), a --scene file read first so that the command line overrides it, and the
// combination checks. Nothing here writes a file.

#include <string>

#include <CLI/CLI.hpp>

#include "powdem/tools/command_line.hpp"
#include "powdem/tools/scene_file.hpp"

#include "scene.hpp"

namespace powdem_compact {

inline constexpr const char* tool_description =
    "The numerical experiments of docs/theory.md section 8 (powdem): isostatic or closed-die compaction of a\n"
    "random packing to D0, unloading to zero mean pressure and, isostatic, tension through the failure\n"
    "pressure. Writes summary.json (last), history.csv, scene.toml and plots into --out.\n"
    "Exit codes: 0 done, 1 simulation failure or output error, 2 bad input (nothing written), 4 stopped by --stop-after.";

// The app with every option of s registered; options.apply() moves the values into s.
struct CommandLine {
    explicit CommandLine(Scene& s) : table(scene_parameters(s)), options(register_scene(app), table) {
        app.get_formatter()->column_width(34);
    }
    CLI::App app{tool_description, "powdem-compact"};
    std::string scene_file;
    powdem::ParameterTable table;
    powdem::ParameterOptions options;

private:
    CLI::App& register_scene(CLI::App& a) {  // first, so --help lists it first
        a.add_option("--scene", scene_file, "scene file: TOML `name = value` lines (the long option names without '--'); "
                                            "the command line overrides it");
        return a;
    }
};

// Parses argv and the scene file it names into a checked scene. Throws CLI::ParseError (syntax,
// --help) or powdem::invalid_parameter (a value or a combination that cannot work).
inline Scene parse_command_line(int argc, const char* const* argv) {
    Scene s;
    CommandLine cl(s);
    cl.app.parse(argc, argv);
    if (!cl.scene_file.empty()) powdem::read_scene_file(cl.scene_file, "--scene", cl.table);
    cl.options.apply();
    validate_scene(s);
    return s;
}

}  // namespace powdem_compact
