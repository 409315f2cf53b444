// ParameterTable (powdem/tools/parameter_table.hpp): one list of a tool's inputs. Names are
// unique, every message starts with the place the user typed, each kind refuses what it does
// not hold, and the resolved scene (to_toml) read back gives exactly the same values.

#include <catch2/catch.hpp>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "powdem/tools/parameter_table.hpp"
#include "powdem/tools/scene_file.hpp"
#include "tools_test_support.hpp"

using namespace powdem;
using namespace powdem::tools_test;
using Catch::Matchers::Contains;

namespace {

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

// Every field of two scenes, the reals by their bits.
void require_same(const Scene& a, const Scene& b) {
    REQUIRE(bits(a.friction) == bits(b.friction));
    REQUIRE(bits(a.yield) == bits(b.yield));
    REQUIRE(bits(a.density) == bits(b.density));
    REQUIRE(bits(a.scale) == bits(b.scale));
    REQUIRE(a.particles == b.particles);
    REQUIRE(a.offset == b.offset);
    REQUIRE(a.law == b.law);
    REQUIRE(a.output == b.output);
    REQUIRE(a.verbose == b.verbose);
}

// Writes a's resolved scene, reads it into a fresh table, and requires the same values and the
// same resolved scene again.
void require_round_trip(Scene& a) {
    const ParameterTable ta = make_table(a);
    const std::string toml = ta.to_toml();
    INFO("resolved scene:\n" << toml);
    Scene b;
    b.friction = 9;  // every field different from a's before reading, so nothing passes by default
    b.yield = 2;
    b.density = 0.25;
    b.scale = 3;
    b.particles = 2;
    b.offset = 1;
    b.law = a.law == "hertz" ? "adhesive" : "hertz";
    b.output = a.output + "-other";
    b.verbose = !a.verbose;
    const ParameterTable tb = make_table(b);
    const auto refused = refusal([&] { read_scene_text(toml, "<resolved>", tb); });
    INFO("refused: " << refused.value_or("(no)"));
    REQUIRE_FALSE(refused.has_value());
    require_same(a, b);
    REQUIRE(tb.to_toml() == toml);
}

}  // namespace

TEST_CASE("ParameterTable: a name registered twice throws, and the first registration stays", "[tools][parameter-table]") {
    Scene s;
    ParameterTable t = make_table(s);
    double other = 0;
    bool other_flag = false;
    const auto same_kind = refusal([&] { t.real("friction", other, RealRange::closed(0, 1), "again"); });
    REQUIRE(same_kind.has_value());
    REQUIRE_THAT(*same_kind, Contains("'friction'"));
    const auto other_kind = refusal([&] { t.flag("law", other_flag, "again"); });
    REQUIRE(other_kind.has_value());
    REQUIRE_THAT(*other_kind, Contains("'law'"));
    REQUIRE(t.parameters().size() == 10);
    t.assign("friction", "0.5", "--friction");
    REQUIRE(s.friction == 0.5);
    REQUIRE(other == 0);
}

TEST_CASE("ParameterTable: every message starts with the 'where' the caller gives", "[tools][parameter-table]") {
    Scene s;
    const ParameterTable t = make_table(s);
    const std::string where = "scene.toml:3:1: friction";
    struct Case {
        const char* name;
        const char* text;
    };
    for (const Case c : {Case{"friction", "11"}, Case{"friction", "nan"}, Case{"particles", "1e6"}, Case{"offset", "-101"},
                         Case{"law", "rigid"}, Case{"output", "a\nb"}, Case{"verbose", "yes"}, Case{"no_such_name", "1"}}) {
        INFO(c.name << " = '" << c.text << "'");
        const auto m = refusal([&] { t.assign(c.name, c.text, where); });
        REQUIRE(m.has_value());
        INFO("message: " << *m);
        REQUIRE(starts_with(*m, where));
    }
    const auto unknown = refusal([&] { t.assign("no_such_name", "1", "--no_such_name"); });
    REQUIRE(unknown.has_value());
    REQUIRE_THAT(*unknown, Contains("no_such_name") && Contains("unknown"));
}

TEST_CASE("ParameterTable: a refused value leaves the variable unchanged", "[tools][parameter-table]") {
    Scene s;
    const ParameterTable t = make_table(s);
    const Scene before = s;
    for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{
             {"friction", "nan"}, {"yield", "0.5"}, {"density", "1"}, {"particles", "0"}, {"law", "Hertz"},
             {"output", "x\ty"}, {"verbose", "1"}}) {
        INFO(name << " = '" << text << "'");
        REQUIRE(refusal([&] { t.assign(name, text, "--" + name); }).has_value());
    }
    require_same(before, s);
}

TEST_CASE("ParameterTable: each kind parses its own values", "[tools][parameter-table]") {
    Scene s;
    const ParameterTable t = make_table(s);
    t.assign("friction", "0.25", "--friction");
    t.assign("yield", "inf", "--yield");
    t.assign("density", "0.75", "--density");
    t.assign("particles", "1000000", "--particles");
    t.assign("offset", "-100", "--offset");
    t.assign("law", "adhesive", "--law");
    t.assign("output", "runs/π ü", "--output");
    t.assign("verbose", "true", "--verbose");
    REQUIRE(s.friction == 0.25);
    REQUIRE(s.yield == inf);
    REQUIRE(s.density == 0.75);
    REQUIRE(s.particles == 1000000);
    REQUIRE(s.offset == -100);
    REQUIRE(s.law == "adhesive");
    REQUIRE(s.output == "runs/π ü");
    REQUIRE(s.verbose);
    t.assign("verbose", "false", "--verbose");
    REQUIRE_FALSE(s.verbose);
}

TEST_CASE("ParameterTable: a choice refuses an unknown word and lists the allowed ones", "[tools][parameter-table]") {
    Scene s;
    const ParameterTable t = make_table(s);
    for (const std::string word : {"rigid", "Hertz", "HERTZ", "", " hertz", "hertz ", "hertz|adhesive"}) {
        INFO("word '" << word << "'");
        const auto m = refusal([&] { t.assign("law", word, "--law"); });
        REQUIRE(m.has_value());
        REQUIRE_THAT(*m, Contains("--law") && Contains("'" + word + "'") && Contains("hertz") && Contains("adhesive"));
        REQUIRE(s.law == "hertz");
    }
    REQUIRE(t.find("law")->allowed == "hertz | adhesive");
}

TEST_CASE("ParameterTable: text refuses control characters", "[tools][parameter-table]") {
    Scene s;
    const ParameterTable t = make_table(s);
    for (const std::string& text : {std::string("a\nb"), std::string("a\rb"), std::string("tab\there"), std::string("\x1b[31mred"),
                                   std::string("nul\0inside", 10), std::string("bell\a"), std::string("del\x7f")}) {
        INFO("text with code " << [&] {
            for (const char ch : text) {
                if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) return int(static_cast<unsigned char>(ch));
            }
            return -1;
        }());
        const auto m = refusal([&] { t.assign("output", text, "--output"); });
        REQUIRE(m.has_value());
        REQUIRE_THAT(*m, Contains("--output") && Contains("control character"));
        REQUIRE(s.output == "out");
    }
    // Printable text of any kind is fine: spaces, quotes, backslashes, '#', '=', non-ASCII.
    for (const std::string text : {"a b", "quote\"d", "back\\slash", "C:\\runs\\\"x\"", "# not a comment = 1", "ünïcødé/π/日本",
                                   "'''", "\"\"\""}) {
        INFO("text '" << text << "'");
        t.assign("output", text, "--output");
        REQUIRE(s.output == text);
    }
}

TEST_CASE("ParameterTable: a flag is \"true\" or \"false\", nothing else", "[tools][parameter-table]") {
    Scene s;
    const ParameterTable t = make_table(s);
    for (const std::string text : {"True", "TRUE", "False", "1", "0", "yes", "no", "on", "off", "", " true", "true "}) {
        INFO("text '" << text << "'");
        const auto m = refusal([&] { t.assign("verbose", text, "--verbose"); });
        REQUIRE(m.has_value());
        REQUIRE_THAT(*m, Contains("--verbose") && Contains("'" + text + "'"));
        REQUIRE_FALSE(s.verbose);
    }
}

TEST_CASE("ParameterTable: to_toml read back by read_scene_text gives exactly the same values", "[tools][parameter-table]") {
    SECTION("ordinary values") {
        Scene a;
        a.friction = 0.1;
        a.yield = 2.5e7;
        a.density = 0.7;
        a.scale = 400;  // an integral real: written "400.0" or read back from an integer, the same double
        a.particles = 1000000;
        a.offset = -100;
        a.law = "adhesive";
        a.output = "runs/a b";
        a.verbose = true;
        require_round_trip(a);
    }
    SECTION("infinity, the extremes of a double, negative zero") {
        for (const double x : {inf, -inf, std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(),
                               std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::min(), -0.0, 0.0, 1e23,
                               9007199254740993.0}) {
            INFO("scale = " << format_readable(x));
            Scene a;
            a.scale = x;
            a.yield = std::isinf(x) ? inf : 1.0;
            require_round_trip(a);
        }
    }
    SECTION("strings with quotes, backslashes, TOML syntax and unicode") {
        for (const std::string text : {"quote\"d", "back\\slash", "C:\\runs\\\"x\"\\", "# not a comment", "x = 1", "[table]",
                                       "'''", "\"\"\"", "\\u0041", "ünïcødé/π/日本/🙂", "", " "}) {
            INFO("output '" << text << "'");
            Scene a;
            a.output = text;
            require_round_trip(a);
        }
    }
    SECTION("random reals") {
        std::mt19937_64 random(11);
        int done = 0;
        while (done < 500) {
            const double x = std::bit_cast<double>(random());
            if (std::isnan(x)) continue;
            Scene a;
            a.scale = x;
            INFO("scale = " << format_readable(x));
            require_round_trip(a);
            ++done;
        }
    }
}

TEST_CASE("ParameterTable: a text the table accepts is one the resolved scene can hold", "[tools][parameter-table]") {
    // A command line can carry bytes that are not UTF-8 (a Latin-1 file name), but a TOML file
    // cannot. Either the text parameter refuses them, or the resolved scene reads back the same.
    for (const std::string& text : {std::string("caf\xe9"), std::string("\xff\xfe"), std::string("\xc3"),
                                   std::string("\xed\xa0\x80")}) {  // the last: a UTF-16 surrogate, not valid UTF-8
        Scene a;
        const ParameterTable t = make_table(a);
        const auto refused = refusal([&] { t.assign("output", text, "--output"); });
        INFO("refused: " << refused.value_or("(no)"));
        if (refused) {
            REQUIRE_THAT(*refused, Contains("--output"));
            REQUIRE(a.output == "out");
        } else {
            require_round_trip(a);
        }
    }
}

TEST_CASE("ParameterTable: an integer the table accepts is one the resolved scene can hold", "[tools][parameter-table]") {
    // TOML integers are 64-bit signed: a uint64 parameter above 2^63 - 1 (a seed, say) cannot be
    // written as one. Either such a range is refused when registered, or the value reads back.
    std::uint64_t seed = 1;
    ParameterTable t;
    const auto registration = refusal([&] {
        t.integer<std::uint64_t>("seed", seed, 0, std::numeric_limits<std::uint64_t>::max(), "random seed");
    });
    INFO("registration refused: " << registration.value_or("(no)"));
    if (!registration) {
        t.assign("seed", "18446744073709551615", "--seed");
        std::uint64_t back = 0;
        ParameterTable tb;
        tb.integer<std::uint64_t>("seed", back, 0, std::numeric_limits<std::uint64_t>::max(), "random seed");
        const std::string toml = t.to_toml();
        INFO("resolved scene: " << toml);
        const auto refused = refusal([&] { read_scene_text(toml, "<resolved>", tb); });
        INFO("refused: " << refused.value_or("(no)"));
        REQUIRE_FALSE(refused.has_value());
        REQUIRE(back == seed);
    }
}

TEST_CASE("ParameterTable: to_toml lists the scene parameters in order, run control left out", "[tools][parameter-table]") {
    Scene s;
    s.resume = true;
    const ParameterTable t = make_table(s);
    const std::string toml = t.to_toml();
    INFO(toml);
    std::istringstream lines(toml);
    std::vector<std::string> names;
    for (std::string line; std::getline(lines, line);) names.push_back(line.substr(0, line.find(" = ")));
    REQUIRE(names == std::vector<std::string>{"friction", "yield", "density", "scale", "particles", "offset", "law", "output",
                                              "verbose"});
    REQUIRE_FALSE(t.find("resume")->in_scene);
    REQUIRE(t.find("friction")->in_scene);

    // A scene file may not set run control; the message says where and what to do instead.
    Scene r;
    const ParameterTable tr = make_table(r);
    const auto m = refusal([&] { read_scene_text("friction = 0.5\nresume = true\n", "s.toml", tr); });
    REQUIRE(m.has_value());
    REQUIRE_THAT(*m, Contains("s.toml:2:1") && Contains("resume") && Contains("--resume"));
    REQUIRE_FALSE(r.resume);
}
