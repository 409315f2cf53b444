// ParameterOptions (powdem/tools/command_line.hpp): a ParameterTable as the long options of a
// CLI11 app. CLI11 only splits the command line; apply() then assigns through the table, in
// the table's order, so a scene file read before it is overridden option by option.

#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "powdem/tools/command_line.hpp"
#include "powdem/tools/scene_file.hpp"
#include "tools_test_support.hpp"

using namespace powdem;
using namespace powdem::tools_test;
using Catch::Matchers::Contains;

namespace {

// Parses args (without the program name) as CLI11 does a real command line.
void parse(CLI::App& app, std::vector<std::string> args) {
    std::string program = "powdem-tool";
    std::vector<char*> argv{program.data()};
    for (auto& a : args) argv.push_back(a.data());
    app.parse(static_cast<int>(argv.size()), argv.data());
}

// A table, its app and its options, wired as a tool wires them.
struct Tool {
    Scene scene;
    ParameterTable table = make_table(scene);
    CLI::App app{"a tool"};
    ParameterOptions options{app, table};
};

}  // namespace

TEST_CASE("Command line: values are applied by apply(), after parsing", "[tools][command-line]") {
    Tool tool;
    parse(tool.app, {"--friction", "0.25", "--particles=50", "--law", "adhesive", "--output", "runs/π", "--yield", "inf",
                     "--offset", "-5"});
    REQUIRE(tool.scene.friction == 0.3);  // parsing alone assigns nothing
    REQUIRE(tool.scene.particles == 400);
    tool.options.apply();
    REQUIRE(tool.scene.friction == 0.25);
    REQUIRE(tool.scene.particles == 50);
    REQUIRE(tool.scene.law == "adhesive");
    REQUIRE(tool.scene.output == "runs/π");
    REQUIRE(tool.scene.yield == inf);
    REQUIRE(tool.scene.offset == -5);
    REQUIRE(tool.scene.density == 0.5);  // not given: untouched
}

TEST_CASE("Command line: the first bad value in the table's order is the one reported", "[tools][command-line]") {
    // friction is registered before particles; the command line order does not matter.
    for (const std::vector<std::string>& args : {std::vector<std::string>{"--friction", "nan", "--particles", "0"},
                                                 std::vector<std::string>{"--particles", "0", "--friction", "nan"}}) {
        Tool tool;
        parse(tool.app, args);
        const auto m = refusal([&] { tool.options.apply(); });
        REQUIRE(m.has_value());
        INFO(*m);
        REQUIRE(starts_with(*m, "--friction = 'nan'"));
    }
}

TEST_CASE("Command line: the last occurrence of a repeated option wins", "[tools][command-line]") {
    Tool tool;
    parse(tool.app, {"--friction", "0.1", "--particles", "7", "--friction=0.2", "--law", "adhesive", "--law", "hertz"});
    tool.options.apply();
    REQUIRE(tool.scene.friction == 0.2);
    REQUIRE(tool.scene.particles == 7);
    REQUIRE(tool.scene.law == "hertz");
}

TEST_CASE("Command line: a flag sets true; absent, it stays as it was", "[tools][command-line]") {
    {
        Tool tool;
        parse(tool.app, {"--verbose"});
        tool.options.apply();
        REQUIRE(tool.scene.verbose);
        REQUIRE_FALSE(tool.scene.resume);
    }
    {
        Tool tool;
        tool.scene.verbose = true;
        parse(tool.app, {});
        tool.options.apply();
        REQUIRE(tool.scene.verbose);
    }
}

TEST_CASE("Command line: --flag=false never sets the flag", "[tools][command-line]") {
    // CLI11 accepts a value on a flag ("--verbose=false"); reading it as "present, so true" would
    // do the opposite of what the user typed. Refusing it (a CLI11 parse error) is fine too.
    for (const std::string arg : {"--verbose=false", "--verbose=0", "--verbose=no"}) {
        Tool tool;
        INFO(arg);
        bool refused = false;
        try {
            parse(tool.app, {arg});
            tool.options.apply();
        } catch (const CLI::ParseError&) {
            refused = true;
        } catch (const invalid_parameter&) {
            refused = true;
        }
        INFO("refused: " << refused);
        REQUIRE_FALSE(tool.scene.verbose);
    }
}

TEST_CASE("Command line: an invalid value throws invalid_parameter naming --name", "[tools][command-line]") {
    struct Case {
        const char* option;
        const char* value;
        const char* allowed;
    };
    for (const Case c : {Case{"--friction", "nan", "[0, 10]"}, Case{"--friction", "1e309", "[0, 10]"},
                         Case{"--density", "1", "(0, 1)"}, Case{"--particles", "1e6", "[1, 1000000]"},
                         Case{"--particles", "-1", "[1, 1000000]"}, Case{"--offset", "040x", "[-100, 100]"},
                         Case{"--law", "rigid", "hertz | adhesive"}}) {
        Tool tool;
        INFO(c.option << " " << c.value);
        parse(tool.app, {std::string(c.option) + "=" + c.value});
        const auto m = refusal([&] { tool.options.apply(); });
        REQUIRE(m.has_value());
        INFO(*m);
        REQUIRE(starts_with(*m, std::string(c.option) + " = '" + c.value + "'"));
        REQUIRE_THAT(*m, Contains(c.allowed));
    }
}

TEST_CASE("Command line: given() says which options appeared", "[tools][command-line]") {
    Tool tool;
    parse(tool.app, {"--friction", "0.5", "--verbose"});
    REQUIRE(tool.options.given("friction"));
    REQUIRE(tool.options.given("verbose"));
    REQUIRE_FALSE(tool.options.given("particles"));
    REQUIRE_FALSE(tool.options.given("resume"));
    REQUIRE_FALSE(tool.options.given("no_such_name"));
    REQUIRE_FALSE(tool.options.given("--friction"));  // the name, not the option's spelling
}

TEST_CASE("Command line: a scene file, then the command line, which wins", "[tools][command-line]") {
    Tool tool;
    parse(tool.app, {"--friction", "0.2", "--verbose", "--resume"});
    read_scene_text("friction = 0.7\nparticles = 50\nverbose = false\nlaw = \"adhesive\"\n", "scene.toml", tool.table);
    tool.options.apply();
    REQUIRE(tool.scene.friction == 0.2);   // both: the command line
    REQUIRE(tool.scene.verbose);           // both: the command line
    REQUIRE(tool.scene.particles == 50);   // only the scene
    REQUIRE(tool.scene.law == "adhesive");  // only the scene
    REQUIRE(tool.scene.resume);            // only the command line (run control)
    REQUIRE(tool.scene.density == 0.5);    // neither
}

TEST_CASE("Command line: --help shows every option with its allowed values", "[tools][command-line]") {
    Tool tool;
    const std::string help = tool.app.help();
    INFO(help);
    for (const char* part : {"--friction", "[0, 10]", "--yield", "[1, +inf]", "--density", "(0, 1)", "--particles",
                             "[1, 1000000]", "--law", "hertz | adhesive", "--output", "--verbose", "--resume"}) {
        REQUIRE_THAT(help, Contains(part));
    }
}
