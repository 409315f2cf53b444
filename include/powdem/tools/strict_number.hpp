#pragma once
/// @file
/// Strict parsing of the numbers a user types (command lines, scene files): the whole text must
/// be one decimal number, NaN is never accepted, infinity only where the allowed range closes on
/// it, integers are decimal (no sign wrap, no octal, no overflow), and the error names the option
/// the user typed, the text and the allowed range in a readable form.

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <concepts>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "powdem/core/error.hpp"

namespace powdem {

/// Shortest text that reads back as the same double ("0.1", "1e+308", "+inf"), never 309 digits.
[[nodiscard]] inline std::string format_readable(double value) {
    if (std::isnan(value)) return "nan";
    if (std::isinf(value)) return value > 0 ? "+inf" : "-inf";
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    return std::string(buffer, result.ptr);
}

/// An interval of allowed reals. Infinity is inside only where the interval closes on it
/// (a yield stress may be +inf: [1, +inf]); NaN is never inside.
struct RealRange {
    double lo = -std::numeric_limits<double>::infinity();  ///< lower end
    double hi = std::numeric_limits<double>::infinity();   ///< upper end
    Bound lo_kind = Bound::closed;                          ///< whether lo itself is allowed
    Bound hi_kind = Bound::closed;                          ///< whether hi itself is allowed

    /// The open-ended interval (lo, +inf) of finite numbers above lo.
    static constexpr RealRange above(double lo) {
        return {lo, std::numeric_limits<double>::infinity(), Bound::open, Bound::open};
    }
    /// The closed interval [lo, hi].
    static constexpr RealRange closed(double lo, double hi) { return {lo, hi, Bound::closed, Bound::closed}; }

    /// Whether value lies inside (false for NaN).
    [[nodiscard]] bool contains(double value) const {
        const bool above_lo = lo_kind == Bound::closed ? value >= lo : value > lo;
        const bool below_hi = hi_kind == Bound::closed ? value <= hi : value < hi;
        return above_lo && below_hi;
    }
    /// "[0, 10]", "(0, +inf)": the form every message prints.
    [[nodiscard]] std::string describe() const {
        return (lo_kind == Bound::closed ? "[" : "(") + format_readable(lo) + ", " + format_readable(hi) +
               (hi_kind == Bound::closed ? "]" : ")");
    }
};

namespace detail {

inline std::string_view trim_blanks(std::string_view text) {
    const auto first = text.find_first_not_of(" \t");
    if (first == std::string_view::npos) return {};
    return text.substr(first, text.find_last_not_of(" \t") - first + 1);
}

inline bool equals_ignoring_case(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
        const char x = a[i] >= 'A' && a[i] <= 'Z' ? char(a[i] - 'A' + 'a') : a[i];
        if (x != b[i]) return false;
    }
    return true;
}

[[noreturn]] inline void refuse_number(std::string_view option, std::string_view text, std::string_view what,
                                       const std::string& range) {
    throw invalid_parameter(std::string(option) + " = '" + std::string(text) + "' " + std::string(what) +
                            "; allowed: " + range);
}

}  // namespace detail

/// Parses text as a real in range; throws invalid_parameter naming option, text and range.
/// Accepts an optional sign, decimal digits, a point and an exponent, or inf/infinity (any case,
/// with a sign); refuses NaN, hexadecimal, trailing characters and values beyond a double.
[[nodiscard]] inline double parse_real(std::string_view text, std::string_view option, const RealRange& range) {
    const std::string_view t = detail::trim_blanks(text);
    std::string_view body = t;
    bool negative = false;
    if (!body.empty() && (body.front() == '+' || body.front() == '-')) {
        negative = body.front() == '-';
        body.remove_prefix(1);
    }
    double value = 0;
    if (detail::equals_ignoring_case(body, "inf") || detail::equals_ignoring_case(body, "infinity")) {
        value = negative ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
    } else {
        // from_chars would read "nan" and "inf" too: only digits, '.', and an exponent may start here.
        const bool starts_like_a_number = !body.empty() && ((body.front() >= '0' && body.front() <= '9') || body.front() == '.');
        if (!starts_like_a_number) detail::refuse_number(option, text, "is not a number", range.describe());
        auto [end, error] = std::from_chars(body.data(), body.data() + body.size(), value, std::chars_format::general);
        if (error == std::errc::result_out_of_range && end == body.data() + body.size()) {
            // Too large, or too small: a value below the smallest double reads as the nearest one
            // (0 or a subnormal), as a TOML parser reads it, so a scene file and the command line agree.
            value = std::strtod(std::string(body).c_str(), nullptr);
            if (std::isinf(value)) detail::refuse_number(option, text, "is beyond the range of a double", range.describe());
            error = std::errc{};
        }
        if (error != std::errc{} || end != body.data() + body.size()) {
            detail::refuse_number(option, text, "is not a number", range.describe());
        }
        if (negative) value = -value;
    }
    if (!range.contains(value)) detail::refuse_number(option, text, "is outside the allowed range", range.describe());
    return value;
}

/// The items of a comma-separated list ("0, 1,sep"), each trimmed of blanks. An empty text gives
/// no item; an empty item (",," or a trailing ",") is kept as "" for the caller to refuse.
[[nodiscard]] inline std::vector<std::string> split_list(std::string_view text) {
    std::vector<std::string> items;
    if (text.empty()) return items;
    for (std::size_t start = 0;;) {
        const std::size_t comma = text.find(',', start);
        items.emplace_back(detail::trim_blanks(text.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
        if (comma == std::string_view::npos) return items;
        start = comma + 1;
    }
}

/// Parses text as a decimal integer in [lo, hi]; throws invalid_parameter naming option, text
/// and range. "040" is forty, "-1" is refused for an unsigned type (never 2^64 - 1), "1e6" and
/// "12abc" are refused, and so is any value that does not fit.
template <std::integral I>
[[nodiscard]] I parse_integer(std::string_view text, std::string_view option, I lo = std::numeric_limits<I>::min(),
                              I hi = std::numeric_limits<I>::max()) {
    const std::string range = "integers in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    std::string_view body = detail::trim_blanks(text);
    if (!body.empty() && body.front() == '+') {
        body.remove_prefix(1);
        if (!body.empty() && body.front() == '-') detail::refuse_number(option, text, "is not a decimal integer", range);
    }
    const bool digits_only = !body.empty() && body.find_first_not_of("0123456789", body.front() == '-' ? 1 : 0) == std::string_view::npos &&
                             body != "-";
    if (!digits_only) detail::refuse_number(option, text, "is not a decimal integer", range);
    if (body.front() == '-' && !std::is_signed_v<I>) detail::refuse_number(option, text, "is negative", range);
    I value{};
    const auto [end, error] = std::from_chars(body.data(), body.data() + body.size(), value, 10);
    if (error == std::errc::result_out_of_range) detail::refuse_number(option, text, "does not fit", range);
    if (error != std::errc{} || end != body.data() + body.size()) detail::refuse_number(option, text, "is not a decimal integer", range);
    if (value < lo || value > hi) detail::refuse_number(option, text, "is outside the allowed range", range);
    return value;
}

}  // namespace powdem
