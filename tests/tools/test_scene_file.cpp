// Scene files (powdem/tools/scene_file.hpp): TOML read by toml++. Every refusal says
// source:line:column; the numbers are checked against known bad lines. Types must match the
// parameter (an integer is a fine real, nothing else is converted); files above the size limit
// are refused before parsing. No test here measures time (a project rule): the large hostile
// files only have to be refused with a message, without a crash.

#include <catch2/catch.hpp>

#include <bit>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "powdem/tools/scene_file.hpp"
#include "tools_test_support.hpp"

using namespace powdem;
using namespace powdem::tools_test;
using Catch::Matchers::Contains;

namespace {

// The refusal of reading text as scene "s.toml" into a fresh table (REQUIREd to exist), with
// the values checked unchanged: a refused scene changes nothing when it fails in parsing.
std::string refused_scene(const std::string& text, std::size_t limit = scene_file_size_limit) {
    Scene s;
    const ParameterTable t = make_table(s);
    const auto m = refusal([&] { read_scene_text(text, "s.toml", t, limit); });
    INFO("scene (" << text.size() << " bytes): " << text.substr(0, 200));
    REQUIRE(m.has_value());
    return *m;
}

void write_file(const std::filesystem::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    REQUIRE(out.good());
}

// Valid TOML of exactly size bytes that sets friction = 0.5: the line, then a comment padding.
std::string scene_of_size(std::size_t size) {
    std::string text = "friction = 0.5\n#";
    REQUIRE(size >= text.size() + 1);
    text.append(size - text.size() - 1, 'x');
    return text + "\n";
}

}  // namespace

TEST_CASE("Scene file: values are read into the table, an integer is a fine real", "[tools][scene-file]") {
    Scene s;
    const ParameterTable t = make_table(s);
    read_scene_text("# a scene\nfriction = 1  # an integer for a real\nyield = inf\ndensity = 0.75\nparticles = 50\n"
                    "offset = -7\nlaw = \"adhesive\"\noutput = 'runs\\x'\nverbose = true\n",
                    "s.toml", t);
    REQUIRE(s.friction == 1.0);
    REQUIRE(s.yield == inf);
    REQUIRE(s.density == 0.75);
    REQUIRE(s.particles == 50);
    REQUIRE(s.offset == -7);
    REQUIRE(s.law == "adhesive");
    REQUIRE(s.output == "runs\\x");  // a TOML literal string: the backslash is itself
    REQUIRE(s.verbose);
}

TEST_CASE("Scene file: an empty file, blank lines and comments change nothing", "[tools][scene-file]") {
    for (const std::string text : {"", "\n", "\n\n   \n", "# only a comment", "# one\n# two\n\n", "\xef\xbb\xbf"}) {
        Scene s;
        const ParameterTable t = make_table(s);
        const std::string before = t.to_toml();
        INFO("scene '" << text << "'");
        read_scene_text(text, "s.toml", t);
        REQUIRE(t.to_toml() == before);
    }
    Scene s;
    const ParameterTable t = make_table(s);
    read_scene_text("friction = 0.5 # the rest of the line is a comment = 7\n", "s.toml", t);
    REQUIRE(s.friction == 0.5);
}

TEST_CASE("Scene file: a syntax error says source:line:column and changes nothing", "[tools][scene-file]") {
    // Line 2, "particles = = 2": the second '=' at column 13 is where a value should start.
    Scene s;
    const ParameterTable t = make_table(s);
    const auto m = refusal([&] { read_scene_text("friction = 0.5\nparticles = = 2\n", "bad.toml", t); });
    REQUIRE(m.has_value());
    INFO(*m);
    REQUIRE(starts_with(*m, "bad.toml:2:13: "));
    REQUIRE(s.friction == 0.3);  // line 1 was fine, but nothing is assigned from a file that does not parse

    REQUIRE(starts_with(refused_scene("friction = 0.5\nlaw = \"hertz\n"), "s.toml:2:"));    // unterminated string
    REQUIRE(starts_with(refused_scene("\n\n\nfriction 0.5\n"), "s.toml:4:"));              // no '='
    REQUIRE(starts_with(refused_scene("friction = 0.5\nfriction = 0.6\n"), "s.toml:2:"));  // duplicate key
    REQUIRE(starts_with(refused_scene("friction = 1e309\n"), "s.toml:1:"));                // beyond a double
    REQUIRE(starts_with(refused_scene("law = \"\xff\"\n"), "s.toml:1:"));                  // not UTF-8
}

TEST_CASE("Scene file: a duplicate key is refused with its line", "[tools][scene-file]") {
    const std::string m = refused_scene("friction = 0.1\nparticles = 5\n\nfriction = 0.2\n");
    INFO(m);
    REQUIRE(starts_with(m, "s.toml:4:"));
    REQUIRE_THAT(m, Contains("friction"));
}

TEST_CASE("Scene file: an unknown key is refused with line:column and its name", "[tools][scene-file]") {
    const std::string m = refused_scene("friction = 0.1\n\n  bogus = 1\n");
    INFO(m);
    REQUIRE(starts_with(m, "s.toml:3:3: bogus: "));
    REQUIRE_THAT(m, Contains("unknown"));
    // The long option's spelling is not a key.
    REQUIRE_THAT(refused_scene("\"--friction\" = 0.1\n"), Contains("--friction") && Contains("unknown"));
}

TEST_CASE("Scene file: a value of the wrong type is refused, naming what was expected and found", "[tools][scene-file]") {
    struct Case {
        const char* text;
        const char* expected;
        const char* found;
    };
    for (const Case c : {Case{"friction = [0.1, 0.2]", "a number", "an array"},
                         Case{"friction = []", "a number", "an array"},
                         Case{"[friction]\nx = 1", "a number", "a table"},
                         Case{"friction.x = 1", "a number", "a table"},
                         Case{"friction = { x = 1 }", "a number", "a table"},
                         Case{"[[friction]]\nx = 1", "a number", "an array"},
                         Case{"particles = 1.5", "an integer", "a float"},
                         Case{"particles = 4e2", "an integer", "a float"},
                         Case{"particles = 400.0", "an integer", "a float"},
                         Case{"friction = \"0.5\"", "a number", "a string"},
                         Case{"particles = \"5\"", "an integer", "a string"},
                         Case{"friction = true", "a number", "a boolean"},
                         Case{"law = 1", "a string", "an integer"},
                         Case{"output = [\"a\"]", "a string", "an array"},
                         Case{"verbose = 1", "a boolean", "an integer"},
                         Case{"verbose = \"true\"", "a boolean", "a string"}}) {
        const std::string m = refused_scene(c.text);
        INFO(m);
        REQUIRE(starts_with(m, "s.toml:1:"));
        REQUIRE_THAT(m, Contains(c.expected) && Contains(c.found));
    }
    // A date is refused by the scan before toml++ parses (toml++ 3.3 mishandles some times).
    REQUIRE_THAT(refused_scene("friction = 1979-05-27"), Contains("s.toml:1:16: a date"));
}

TEST_CASE("Scene file: values are checked like command-line values, with the place in the file", "[tools][scene-file]") {
    REQUIRE_THAT(refused_scene("friction = 11\n"), Contains("s.toml:1:1: friction") && Contains("[0, 10]"));
    for (const std::string text : {"friction = nan", "friction = -nan", "friction = +nan", "scale = nan"}) {
        REQUIRE_THAT(refused_scene(text), Contains("s.toml:1:1: ") && Contains("nan"));
    }
    REQUIRE_THAT(refused_scene("\nfriction = inf\n"), Contains("s.toml:2:1: friction") && Contains("[0, 10]"));
    REQUIRE_THAT(refused_scene("density = inf\n"), Contains("(0, 1)"));
    REQUIRE_THAT(refused_scene("particles = 0\n"), Contains("s.toml:1:1: particles") && Contains("[1, 1000000]"));
    REQUIRE_THAT(refused_scene("law = \"rigid\"\n"), Contains("s.toml:1:1: law") && Contains("hertz"));
    REQUIRE_THAT(refused_scene("output = \"a\\nb\"\n"), Contains("s.toml:1:1: output") && Contains("control"));
    Scene s;
    const ParameterTable t = make_table(s);
    read_scene_text("yield = +inf\n", "s.toml", t);
    REQUIRE(s.yield == inf);
    read_scene_text("yield = 1\n", "s.toml", t);
    REQUIRE(s.yield == 1.0);
    read_scene_text("particles = 0x10\n", "s.toml", t);  // TOML's own hexadecimal integers are TOML
    REQUIRE(s.particles == 16);
}

TEST_CASE("Scene file: text above the size limit is refused before parsing; at the limit it is read", "[tools][scene-file]") {
    // 65 bytes of garbage with a limit of 64: refused for its size, not for its syntax.
    const std::string garbage(65, '=');
    const std::string m = refused_scene(garbage, 64);
    INFO(m);
    REQUIRE_THAT(m, Contains("65 bytes") && Contains("64 bytes"));
    REQUIRE_FALSE(starts_with(m, "s.toml:1:"));
    for (const std::size_t limit : {std::size_t{64}, scene_file_size_limit}) {
        INFO("limit " << limit);
        Scene s;
        const ParameterTable t = make_table(s);
        read_scene_text(scene_of_size(limit), "s.toml", t, limit);
        REQUIRE(s.friction == 0.5);
        REQUIRE_THAT(refused_scene(scene_of_size(limit + 1), limit), Contains("limit"));
    }
    REQUIRE(scene_file_size_limit == std::size_t{1} << 20);
}

TEST_CASE("Scene file: megabyte-sized hostile files are refused with a message", "[tools][scene-file]") {
    // Each built to just under the 1 MiB limit, so it reaches the parser. Only "refused with a
    // message" is asserted (no timing in unit tests); a crash or a hang fails the test.
    const std::size_t size = scene_file_size_limit - 64;
    auto repeat = [&](std::string head, const std::string& unit, const std::string& tail) {
        while (head.size() + unit.size() + tail.size() <= size) head += unit;
        return head + tail;
    };
    SECTION("a long array for a scalar") { REQUIRE_THAT(refused_scene(repeat("friction = [", "0,", "0]\n")), Contains("an array")); }
    SECTION("a long array for an unknown key") { REQUIRE_THAT(refused_scene(repeat("junk = [", "1.5e3,", "1]\n")), Contains("junk")); }
    SECTION("nested arrays") { REQUIRE_THAT(refused_scene(repeat("friction = ", "[", "")), Contains("s.toml:1:")); }
    SECTION("closed nested arrays") {
        const std::size_t depth = size / 2;
        REQUIRE(refused_scene("friction = " + std::string(depth, '[') + std::string(depth, ']') + "\n").size() > 0);
    }
    SECTION("nested inline tables") { REQUIRE_THAT(refused_scene(repeat("friction = ", "{a=", "")), Contains("s.toml:1:")); }
    SECTION("an array of arrays of strings") {
        REQUIRE_THAT(refused_scene(repeat("law = [", "[\"hertz\",\"adhesive\"],", "[]]\n")), Contains("an array"));
    }
    SECTION("many tables") { REQUIRE_THAT(refused_scene(repeat("", "[[friction]]\n", "")), Contains("friction")); }
    SECTION("many unknown keys") {
        std::string text;
        for (int i = 0; text.size() < size - 32; ++i) text += "k" + std::to_string(i) + " = 1\n";
        REQUIRE_THAT(refused_scene(text), Contains("unknown"));
    }
    SECTION("one long string for a text") {
        Scene s;
        const ParameterTable t = make_table(s);
        read_scene_text("output = \"" + std::string(size, 'a') + "\"\n", "s.toml", t);  // valid: accepted, whole
        REQUIRE(s.output.size() == size);
    }
}

TEST_CASE("Scene file on disk: missing, a folder, too large; otherwise read with the path in messages", "[tools][scene-file]") {
    ScratchFolder folder;
    Scene s;
    const ParameterTable t = make_table(s);
    const std::string missing = (folder.path / "missing.toml").string();
    auto refused_file = [&](const std::filesystem::path& path, std::size_t limit = scene_file_size_limit) {
        const auto m = refusal([&] { read_scene_file(path, "--scene", t, limit); });
        REQUIRE(m.has_value());
        INFO(*m);
        REQUIRE_THAT(*m, Contains("--scene") && Contains(path.string()));
        return *m;
    };
    REQUIRE_THAT(refused_file(missing), Contains("cannot open"));
    REQUIRE_THAT(refused_file(folder.path), Contains("folder"));

    const auto big = folder.path / "big.toml";
    write_file(big, scene_of_size(scene_file_size_limit + 1));
    REQUIRE_THAT(refused_file(big), Contains("limit"));
    write_file(big, scene_of_size(101));
    REQUIRE_THAT(refused_file(big, 100), Contains("limit"));
    REQUIRE(s.friction == 0.3);

    const auto exact = folder.path / "exact.toml";
    write_file(exact, scene_of_size(scene_file_size_limit));
    read_scene_file(exact, "--scene", t);
    REQUIRE(s.friction == 0.5);

    const auto bad = folder.path / "bad.toml";
    write_file(bad, "friction = 0.25\nparticles = = 2\n");
    const auto m = refusal([&] { read_scene_file(bad, "--scene", t); });
    REQUIRE(m.has_value());
    INFO(*m);
    REQUIRE(starts_with(*m, bad.string() + ":2:13: "));

    const auto good = folder.path / "good.toml";
    write_file(good, "particles = 77\n");
    read_scene_file(good, "--scene", t);
    REQUIRE(s.particles == 77);
}

TEST_CASE("Scene file: a deeply dotted key or table header is refused, not a crash", "[tools][scene-file]") {
    // toml++ limits the nesting of arrays and inline tables, not of dotted keys: each '.a' is one
    // more level of tables. 40 000 levels is an 80 KB file, far under the size limit; a scene has
    // flat keys, so any such file may be refused, with its place instead of a stack overflow.
    for (const int levels : {40000, 500000}) {
        std::string dotted = "friction";
        for (int i = 0; i < levels; ++i) dotted += ".a";
        INFO("levels " << levels);
        REQUIRE(starts_with(refused_scene(dotted + " = 1\n"), "s.toml:1:"));
        REQUIRE(starts_with(refused_scene("[" + dotted + "]\n"), "s.toml:1:"));
    }
}

TEST_CASE("Scene file: dotted keys hidden in inline tables or after multi-line strings are still refused", "[tools][scene-file]") {
    // The pre-scan must track where keys stand: inside an inline table, after a multi-line string
    // holding brackets and quotes (which a line-by-line scan would take for an open array), and
    // for quoted parts. A value's dots (floats, paths) are not keys and are never counted.
    std::string deep = "a", quoted_deep = "\"a\"";
    for (int i = 0; i < 40000; ++i) deep += ".a", quoted_deep += ".\"a\"";
    for (const std::string& text : {"x = {" + deep + " = 1}\n", "x = {b = 1, " + deep + " = 1}\n",
                                    "python = \"\"\"\ny = [\n\"\"\"\n" + deep + " = 1\n", "python = '''\n[\n'''\n" + deep + " = 1\n",
                                    quoted_deep + " = 1\n", "x = [1, {" + deep + " = 2}]\n"}) {
        INFO("text starts " << text.substr(0, 40));
        REQUIRE(starts_with(refused_scene(text), "s.toml:"));
    }
    // A thousand floats on one line are a value: refused for what they are, not as nested keys.
    std::string floats = "friction = [";
    for (int i = 0; i < 1000; ++i) floats += "1.5, ";
    REQUIRE_THAT(refused_scene(floats + "2.5]\n"), Contains("expected a number"));
}

TEST_CASE("Scene file: the first bad line in the file is the one reported", "[tools][scene-file]") {
    // toml::table iterates its keys sorted by name; the reader goes in file order instead.
    REQUIRE(starts_with(refused_scene("zzz-unknown = 1\naaa-unknown = 2\n"), "s.toml:1:1: zzz-unknown"));
}

TEST_CASE("Scene file: what toml++ 3.3 mishandles is refused with its place before it parses", "[tools][scene-file]") {
    // Found by fuzz_scene with toml++ compiled in (fuzz/regressions/fuzz_scene/toml_*.toml): a
    // non-ASCII character outside a string reaches __builtin_unreachable, a control character in
    // a table header and a time without digits fail toml++'s internal assumptions.
    const std::pair<std::string, std::string> cases[] = {
        {"friction = 0.1 \xc3\xa9\n", "s.toml:1:16: a non-ASCII"},
        {"\xc3\xa9 = 1\n", "s.toml:1:1: a non-ASCII"},
        {"output = \"\"\"a \\\xc3\xa9\"\"\"\n", "s.toml:1:15: a backslash"},
        {"[\x01]\n", "s.toml:1:2: a control character"},
        {"d=1979-05-27T:\n", "s.toml:1:7: a date or time"},
        {"d = 07:32:00\n", "s.toml:1:7: a date or time"},
    };
    for (const auto& [text, start] : cases) {
        INFO("text " << text);
        REQUIRE(starts_with(refused_scene(text), start));
    }
    // Non-ASCII text where TOML allows it, in strings and comments, still reads.
    Scene s;
    const ParameterTable t = make_table(s);
    REQUIRE_NOTHROW(read_scene_text("# caf\xc3\xa9\noutput = \"caf\xc3\xa9\" # \xc3\xa9\n", "s.toml", t));
    REQUIRE(s.output == "caf\xc3\xa9");
}

TEST_CASE("Scene file and command line agree on every number", "[tools][scene-file]") {
    // The same text, typed as `--scale TEXT` or written `scale = TEXT`, is refused by both or
    // gives the same bits from both (texts valid as TOML numbers only).
    for (const std::string text : {"0.1", "-0.0", "1e308", "1e309", "-1e309", "5e-324", "2.5e-320", "1e-400", "-1e-400",
                                   "4.9e-325", "inf", "-inf", "nan", "1.7976931348623157e308", "1.7976931348623159e308"}) {
        INFO("text " << text);
        double from_line = 0;
        const auto line = refusal([&] { from_line = parse_real(text, "--scale", RealRange{}); });
        Scene s;
        const ParameterTable t = make_table(s);
        const auto file = refusal([&] { read_scene_text("scale = " + text + "\n", "s.toml", t); });
        INFO("command line: " << line.value_or(format_readable(from_line)));
        INFO("scene file: " << file.value_or(format_readable(s.scale)));
        REQUIRE(line.has_value() == file.has_value());
        if (!line) REQUIRE(std::bit_cast<std::uint64_t>(from_line) == std::bit_cast<std::uint64_t>(s.scale));
    }
}
