// Strict numbers (powdem/tools/strict_number.hpp): the whole text is one decimal number, NaN is
// never accepted, infinity only where the range closes on it, integers never wrap and are never
// octal, and every refusal names the option, the text and a readable range. No tolerance: every
// accepted value is compared bit for bit with the double the text means.

#include <catch2/catch.hpp>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "powdem/tools/strict_number.hpp"
#include "tools_test_support.hpp"

using namespace powdem;
using powdem::tools_test::inf;
using powdem::tools_test::refusal;
using Catch::Matchers::Contains;

namespace {

constexpr double largest = std::numeric_limits<double>::max();

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

// Accepted: returns the value. The caller compares bits.
double real(const std::string& text, const RealRange& range = RealRange{}) {
    return parse_real(text, "--value", range);
}

// The refusal of text under range; REQUIREs that there is one and that it names the option,
// the text as typed and the range as describe() prints it.
std::string refused_real(const std::string& text, const RealRange& range = RealRange{}) {
    const auto message = refusal([&] { (void)parse_real(text, "--value", range); });
    INFO("text: '" << text << "', range " << range.describe());
    REQUIRE(message.has_value());
    REQUIRE_THAT(*message, Contains("--value") && Contains("'" + text + "'") && Contains(range.describe()));
    return *message;
}

}  // namespace

TEST_CASE("parse_real refuses NaN in every spelling, even where every real is allowed", "[tools][strict-number]") {
    // RealRange{} is [-inf, +inf]: the widest range; NaN is outside every range.
    for (const std::string text : {"nan", "NaN", "NAN", "-nan", "+nan", "nan(0x1)", "nan()", "-NaN(123)", "nanq", "snan",
                                   " nan", "nan "}) {
        refused_real(text);
        refused_real(text, RealRange::closed(0, 10));
    }
}

TEST_CASE("parse_real accepts infinity only where the range closes on it", "[tools][strict-number]") {
    const RealRange yield = RealRange::closed(1, inf);  // a yield stress may be +inf: no plasticity
    for (const std::string text : {"inf", "+inf", "INF", "Inf", "infinity", "+Infinity", "INFINITY"}) {
        INFO("text: " << text);
        REQUIRE(real(text, yield) == inf);
        refused_real(text, RealRange::closed(0, 10));
        refused_real(text, RealRange::above(0));  // (0, +inf): open at infinity, finite numbers only
        refused_real(text, RealRange{0, inf, Bound::closed, Bound::open});
    }
    refused_real("-inf", yield);
    REQUIRE(real("-inf", RealRange{-inf, 0, Bound::closed, Bound::closed}) == -inf);
    REQUIRE(real("-Infinity") == -inf);
    refused_real("-inf", RealRange{-inf, 0, Bound::open, Bound::closed});
    // Near misses of the spelling are not numbers.
    for (const std::string text : {"in", "infinit", "inff", "infinityy", "+-inf", "--inf", "i nf"}) refused_real(text, yield);
}

TEST_CASE("parse_real refuses values beyond a double instead of turning them into infinity", "[tools][strict-number]") {
    REQUIRE(bits(real("1e308")) == bits(1e308));
    REQUIRE(bits(real("1.7976931348623157e308")) == bits(largest));
    REQUIRE(bits(real("-1.7976931348623157e308")) == bits(-largest));
    // Even where +inf itself is allowed: 1e309 is a typo or an overflow, not a request for infinity.
    for (const RealRange& range : {RealRange{}, RealRange::closed(1, inf), RealRange::closed(0, 10)}) {
        refused_real("1e309", range);
        refused_real("-1e309", range);
        refused_real("1.7976931348623159e308", range);  // above the largest double by more than half an ulp
        refused_real("1e99999999999999999999", range);
    }
}

TEST_CASE("parse_real reads only decimal text: no hexadecimal, no trailing characters, no empty text", "[tools][strict-number]") {
    for (const std::string text : {"0x1p3", "0X1P3", "0x10", "-0x1p3", "0x1.8p1", "0b101",
                                   "1.5abc", "1.5 x", "1 5", "1,5", "1.5.", "1..5", "1e", "1e+", "1e-", "e5", ".e5", "5f", "1.5;",
                                   "", " ", "\t", "  \t  ", "+", "-", ".", "-.", "+.", "++5", "+-5", "-+5", "--5", "5-", "1_000",
                                   "\xd9\xa1"}) {  // the last: an Arabic-Indic digit one
        refused_real(text);
    }
}

TEST_CASE("parse_real accepts the usual decimal forms exactly", "[tools][strict-number]") {
    struct Case {
        const char* text;
        double value;
    };
    for (const Case c : {Case{"5", 5.0}, Case{"+5", 5.0}, Case{"-5", -5.0}, Case{".5", 0.5}, Case{"+.5", 0.5}, Case{"-.5", -0.5},
                         Case{"5.", 5.0}, Case{"0.1", 0.1}, Case{"1e3", 1000.0}, Case{"1E3", 1000.0}, Case{"1e+3", 1000.0},
                         Case{"1e-3", 0.001}, Case{"2.5e-3", 2.5e-3}, Case{".5e1", 5.0}, Case{"5.e1", 50.0}, Case{"007", 7.0},
                         Case{"4.9406564584124654e-324", std::numeric_limits<double>::denorm_min()},
                         Case{"2.2250738585072014e-308", std::numeric_limits<double>::min()}}) {
        INFO("text: " << c.text);
        REQUIRE(bits(real(c.text)) == bits(c.value));
    }
    REQUIRE(bits(real("-0")) == bits(-0.0));
}

TEST_CASE("parse_real: open and closed ends of a range", "[tools][strict-number]") {
    const RealRange closed = RealRange::closed(0, 10);
    const RealRange open{0, 10, Bound::open, Bound::open};
    const RealRange half{0, 10, Bound::open, Bound::closed};
    REQUIRE(real("0", closed) == 0.0);
    REQUIRE(real("10", closed) == 10.0);
    REQUIRE(real("-0", closed) == 0.0);  // -0 == 0: inside [0, 10]
    refused_real(format_readable(std::nextafter(10.0, 11.0)), closed);
    refused_real(format_readable(-std::numeric_limits<double>::denorm_min()), closed);
    refused_real("0", open);
    refused_real("-0", open);
    refused_real("10", open);
    REQUIRE(real("4.9406564584124654e-324", open) == std::numeric_limits<double>::denorm_min());
    REQUIRE(real(format_readable(std::nextafter(10.0, 0.0)), open) == std::nextafter(10.0, 0.0));
    refused_real("0", half);
    REQUIRE(real("10", half) == 10.0);
    REQUIRE(open.describe() == "(0, 10)");
    REQUIRE(half.describe() == "(0, 10]");
    REQUIRE(closed.describe() == "[0, 10]");
    REQUIRE(RealRange::above(0).describe() == "(0, +inf)");
    REQUIRE(RealRange::closed(1, inf).describe() == "[1, +inf]");
}

TEST_CASE("parse_real messages name the option, the text and a readable range", "[tools][strict-number]") {
    const std::string message = refused_real("abc", RealRange::closed(0, 10));
    REQUIRE_THAT(message, Contains("--value = 'abc'") && Contains("[0, 10]"));
    REQUIRE_THAT(refused_real("11", RealRange::closed(0, 10)), Contains("outside"));

    // A range ending at the largest double prints it in its shortest form, not as 309 digits.
    const RealRange widest_finite = RealRange::closed(-largest, largest);
    REQUIRE(widest_finite.describe() == "[-1.7976931348623157e+308, 1.7976931348623157e+308]");
    for (const std::string text : {"nan", "inf", "1e309", "x"}) {
        const std::string m = refused_real(text, widest_finite);
        INFO(m);
        // option + text + the two 24-character bounds + the words: far below 200 characters.
        REQUIRE(m.size() < 200);
    }
    REQUIRE(RealRange::closed(std::numeric_limits<double>::denorm_min(), 1).describe() == "[5e-324, 1]");
}

TEST_CASE("format_readable: parse_real(format_readable(x)) == x bit for bit", "[tools][strict-number]") {
    std::mt19937_64 random(20261217);
    std::vector<double> values = {0.0, -0.0, 0.1, 1.0 / 3.0, largest, -largest, std::numeric_limits<double>::min(),
                                  std::numeric_limits<double>::denorm_min(), -std::numeric_limits<double>::denorm_min(),
                                  std::nextafter(1.0, 2.0), 1e23, 5e-324, 9007199254740993.0, inf, -inf};
    // Every bit pattern but NaN: all exponents, subnormals included (about 1 in 2000).
    while (values.size() < 4000) {
        const double x = std::bit_cast<double>(random());
        if (!std::isnan(x)) values.push_back(x);
    }
    // Ordinary magnitudes, where the shortest form is short and rounding is most often tested.
    std::uniform_real_distribution<double> ordinary(-1e3, 1e3);
    for (int i = 0; i < 2000; ++i) values.push_back(ordinary(random));

    std::size_t failures = 0;
    std::string first_failure;
    std::size_t longest = 0;
    for (const double x : values) {
        const std::string text = format_readable(x);
        longest = std::max(longest, text.size());
        double back = 0;
        const auto refused = refusal([&] { back = parse_real(text, "--value", RealRange{}); });
        if (refused || bits(back) != bits(x)) {
            if (failures++ == 0) first_failure = text + (refused ? ": " + *refused : ": read back as " + format_readable(back));
        }
    }
    INFO("values " << values.size() << ", failures " << failures << ", first: " << first_failure);
    REQUIRE(failures == 0);
    // The shortest round-trip form of a double has at most 17 digits, a sign, a point and "e-308".
    REQUIRE(longest <= 24);
    REQUIRE(format_readable(std::nan("")) == "nan");
    REQUIRE(format_readable(inf) == "+inf");
    REQUIRE(format_readable(-inf) == "-inf");
    REQUIRE(format_readable(0.1) == "0.1");
}

TEST_CASE("parse_integer is decimal, never wraps and never reads octal", "[tools][strict-number]") {
    using u64 = std::uint64_t;
    using i64 = std::int64_t;
    // The "-1" that strtoull would turn into 18446744073709551615.
    const auto minus_one = refusal([] { (void)parse_integer<u64>("-1", "--seed"); });
    REQUIRE(minus_one.has_value());
    REQUIRE_THAT(*minus_one, Contains("--seed") && Contains("'-1'"));
    REQUIRE(refusal([] { (void)parse_integer<unsigned>("-1", "--seed"); }).has_value());
    REQUIRE(refusal([] { (void)parse_integer<std::uint8_t>("-1", "--seed"); }).has_value());

    REQUIRE(parse_integer<int>("040", "--n") == 40);  // strtol with base 0 would read 32
    REQUIRE(parse_integer<int>("007", "--n") == 7);
    REQUIRE(parse_integer<int>("+5", "--n") == 5);
    REQUIRE(parse_integer<int>("-5", "--n") == -5);
    REQUIRE(parse_integer<int>("-0", "--n") == 0);

    // Limits, exact at both ends.
    REQUIRE(parse_integer<u64>("18446744073709551615", "--seed") == std::numeric_limits<u64>::max());
    REQUIRE(parse_integer<u64>("0", "--seed") == 0);
    REQUIRE(parse_integer<i64>("9223372036854775807", "--n") == std::numeric_limits<i64>::max());
    REQUIRE(parse_integer<i64>("-9223372036854775808", "--n") == std::numeric_limits<i64>::min());
    REQUIRE(parse_integer<std::uint8_t>("255", "--n") == 255);
    for (const std::string text : {"18446744073709551616", "99999999999999999999999"}) {
        const auto m = refusal([&] { (void)parse_integer<u64>(text, "--seed"); });
        INFO("text " << text);
        REQUIRE(m.has_value());
        REQUIRE_THAT(*m, Contains("--seed") && Contains("'" + text + "'") && Contains("[0, 18446744073709551615]"));
    }
    REQUIRE(refusal([] { (void)parse_integer<i64>("9223372036854775808", "--n"); }).has_value());
    REQUIRE(refusal([] { (void)parse_integer<i64>("-9223372036854775809", "--n"); }).has_value());
    REQUIRE(refusal([] { (void)parse_integer<std::uint8_t>("256", "--n"); }).has_value());

    // A range of the caller's: both ends inside, one past each refused, named in the message.
    REQUIRE(parse_integer<int>("1", "--n", 1, 10) == 1);
    REQUIRE(parse_integer<int>("10", "--n", 1, 10) == 10);
    for (const std::string text : {"0", "11", "-1"}) {
        const auto m = refusal([&] { (void)parse_integer<int>(text, "--particles", 1, 10); });
        INFO("text " << text);
        REQUIRE(m.has_value());
        REQUIRE_THAT(*m, Contains("--particles") && Contains("'" + text + "'") && Contains("[1, 10]"));
    }
}

TEST_CASE("parse_integer refuses everything that is not one decimal integer", "[tools][strict-number]") {
    for (const std::string text : {"1e6", "12abc", "", " ", "-", "+", "+-5", "-+5", "--5", "++5", "0x10", "1.0", "1.", ".5",
                                   "5-", "1 000", "1_000", "1,000", "inf", "nan", "\xd9\xa1\xd9\xa2"}) {
        INFO("text '" << text << "'");
        const auto m = refusal([&] { (void)parse_integer<int>(text, "--particles"); });
        REQUIRE(m.has_value());
        REQUIRE_THAT(*m, Contains("--particles") && Contains("'" + text + "'"));
        REQUIRE(refusal([&] { (void)parse_integer<std::uint64_t>(text, "--particles"); }).has_value());
    }
}

TEST_CASE("split_list: trimmed items of a comma list, empty items kept for the caller to refuse", "[tools][strict-number]") {
    using V = std::vector<std::string>;
    CHECK(split_list("") == V{});
    CHECK(split_list("0.5") == V{"0.5"});
    CHECK(split_list(" 0, 1 ,sep ") == V{"0", "1", "sep"});
    CHECK(split_list("1,,2") == V{"1", "", "2"});
    CHECK(split_list("1,") == V{"1", ""});   // a trailing comma is an empty last item
    CHECK(split_list(",") == V{"", ""});
    CHECK(split_list(" ") == V{""});
}
