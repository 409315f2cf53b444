#pragma once
// Error types and the parameter checks that produce their messages.
//
// Parameters are validated once, where an object is built. The message always names the
// parameter, its value and the allowed range, e.g.
//   powdem: youngs_modulus = -1 is outside the allowed range (0, +inf)

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>

#include "powdem/core/types.hpp"

namespace powdem {

// Thrown for a bad argument; the message names parameter, value and allowed range.
class invalid_parameter : public std::invalid_argument {
public:
    using std::invalid_argument::invalid_argument;
};

// Thrown when a computation cannot produce a trustworthy number (no root, NaN, instability).
class numerical_failure : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

enum class Bound { open, closed };

namespace detail {

/// The shortest text that reads back as exactly `value` (std::to_chars): 0.7, not
/// 0.69999999999999996, so that a message shows the number as the user typed it. +inf and -inf
/// are signed.
template <Real T>
std::string format_value(T value) {
    if (std::isinf(value)) return value > 0 ? "+inf" : "-inf";
    std::array<char, 64> text{};
    const std::to_chars_result r = std::to_chars(text.data(), text.data() + text.size(), value);
    return std::string(text.data(), r.ptr);
}

template <Real T>
std::string format_range(T lo, Bound lo_kind, T hi, Bound hi_kind) {
    return (lo_kind == Bound::closed ? "[" : "(") + format_value(lo) + ", " + format_value(hi) +
           (hi_kind == Bound::closed ? "]" : ")");
}

}  // namespace detail

// Returns value if it lies in the interval, throws invalid_parameter otherwise. NaN is never in
// range; infinity only where the interval closes on it.
template <Real T>
T require_in_range(std::string_view name, T value, T lo, Bound lo_kind, T hi, Bound hi_kind) {
    const bool above_lo = lo_kind == Bound::closed ? value >= lo : value > lo;
    const bool below_hi = hi_kind == Bound::closed ? value <= hi : value < hi;
    if (!(above_lo && below_hi)) {  // negated so that NaN fails
        throw invalid_parameter("powdem: " + std::string(name) + " = " + detail::format_value(value) +
                                " is outside the allowed range " +
                                detail::format_range(lo, lo_kind, hi, hi_kind));
    }
    return value;
}

// A yes/no stored as a byte (0 or 1) in plain-data states that checkpoints hold: reading a byte
// other than 0 or 1 as a bool is undefined behaviour, so states store a byte and restoring them
// refuses any other value.
inline bool require_flag(std::string_view name, std::uint8_t value) {
    if (value > 1) {
        throw invalid_parameter("powdem: " + std::string(name) + " = " + std::to_string(int(value)) +
                                " is not a yes/no flag (0 or 1): the state is corrupt");
    }
    return value == 1;
}

// (0, +inf): finite and strictly positive.
template <Real T>
T require_positive(std::string_view name, T value) {
    return require_in_range(name, value, T(0), Bound::open, std::numeric_limits<T>::infinity(),
                            Bound::open);
}

// [0, +inf): finite and not negative.
template <Real T>
T require_non_negative(std::string_view name, T value) {
    return require_in_range(name, value, T(0), Bound::closed, std::numeric_limits<T>::infinity(),
                            Bound::open);
}

}  // namespace powdem
