#pragma once
/// @file
/// The one list of a tool's inputs: each parameter's name, its variable, its type and allowed
/// values, and its help. The command line (command_line.hpp), the scene file (scene_file.hpp)
/// and the resolved scene a run writes (ParameterTable::to_toml) all go through it, so they share
/// one set of names, ranges and messages.

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "powdem/core/error.hpp"
#include "powdem/tools/strict_number.hpp"

namespace powdem {

/// The type of a parameter, as a scene file must spell it.
enum class ParameterKind {
    real,     ///< a number (TOML float or integer), checked against a RealRange
    integer,  ///< a decimal integer (TOML integer), checked against [lo, hi]
    choice,   ///< one of a list of words (TOML string)
    text,     ///< free text, e.g. a path (TOML string)
    flag      ///< true or false (TOML boolean; on the command line, present or absent)
};

/// One parameter of a ParameterTable.
struct Parameter {
    std::string name;                        ///< as typed: `--name` on the command line, `name = ...` in a scene file
    ParameterKind kind = ParameterKind::real;
    std::string help;                        ///< one line for --help
    std::string allowed;                     ///< the allowed values, printed in messages and --help
    bool in_scene = true;                    ///< written by to_toml (false: run control such as --resume)
    std::function<void(std::string_view text, std::string_view where)> assign;  ///< parses, checks, stores
    std::function<std::string()> value_text;  ///< the current value as a TOML value
};

namespace detail {

inline std::string toml_string(std::string_view s) {
    std::string out = "\"";
    for (const char ch : s) {
        if (ch == '"' || ch == '\\') {
            out += '\\';
            out += ch;
        } else if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) {
            static constexpr char digits[] = "0123456789ABCDEF";
            out += "\\u00";
            out += digits[(static_cast<unsigned char>(ch) >> 4) & 0xF];
            out += digits[static_cast<unsigned char>(ch) & 0xF];
        } else {
            out += ch;
        }
    }
    return out + "\"";
}

// Well-formed UTF-8: no stray continuation byte, no overlong form, no surrogate, nothing above U+10FFFF.
inline bool is_utf8(std::string_view s) {
    std::size_t i = 0;
    while (i < s.size()) {
        const auto c = static_cast<unsigned char>(s[i]);
        const int extra = c < 0x80 ? 0 : (c >> 5) == 0x6 ? 1 : (c >> 4) == 0xE ? 2 : (c >> 3) == 0x1E ? 3 : -1;
        if (extra < 0 || i + std::size_t(extra) >= s.size()) return false;
        std::uint32_t code = extra == 0 ? c : extra == 1 ? (c & 0x1Fu) : extra == 2 ? (c & 0x0Fu) : (c & 0x07u);
        for (int k = 1; k <= extra; ++k) {
            const auto next = static_cast<unsigned char>(s[i + std::size_t(k)]);
            if ((next >> 6) != 0x2) return false;
            code = (code << 6) | (next & 0x3Fu);
        }
        static constexpr std::uint32_t smallest[] = {0, 0x80, 0x800, 0x10000};
        if (code < smallest[extra] || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) return false;
        i += std::size_t(extra) + 1;
    }
    return true;
}

inline std::string toml_real(double v) {
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    std::string s = format_readable(v);
    // TOML floats need a point or an exponent: "400" would read back as an integer (also accepted).
    if (s.find_first_of(".eE") == std::string::npos) s += ".0";
    return s;
}

}  // namespace detail

/// A tool's parameters, bound to the variables that receive them. Registration returns *this
/// so a table reads as one list; names must be unique.
class ParameterTable {
public:
    /// A real parameter in range (NaN never; infinity only where range closes on it).
    ParameterTable& real(std::string name, double& value, RealRange range, std::string help) {
        const std::string allowed = range.describe();
        return add({std::move(name), ParameterKind::real, std::move(help), allowed, true,
                    [&value, range](std::string_view text, std::string_view where) { value = parse_real(text, where, range); },
                    [&value] { return detail::toml_real(value); }});
    }

    /// An integer parameter in [lo, hi], parsed as decimal.
    template <std::integral I>
    ParameterTable& integer(std::string name, I& value, I lo, I hi, std::string help) {
        // A TOML integer is a signed 64-bit number: a larger bound could not be written back.
        if (std::uintmax_t(hi) > std::uintmax_t(std::numeric_limits<std::int64_t>::max()) && hi > 0) {
            throw invalid_parameter("powdem: ParameterTable: '" + name + "': the upper bound " + std::to_string(hi) +
                                    " is above what a scene file can hold (2^63 - 1)");
        }
        const std::string allowed = "integers in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
        return add({std::move(name), ParameterKind::integer, std::move(help), allowed, true,
                    [&value, lo, hi](std::string_view text, std::string_view where) { value = parse_integer<I>(text, where, lo, hi); },
                    [&value] { return std::to_string(value); }});
    }

    /// A word from choices.
    ParameterTable& choice(std::string name, std::string& value, std::vector<std::string> choices, std::string help) {
        std::string allowed;
        for (const auto& c : choices) allowed += (allowed.empty() ? "" : " | ") + c;
        return add({std::move(name), ParameterKind::choice, std::move(help), allowed, true,
                    [&value, choices, allowed](std::string_view text, std::string_view where) {
                        if (std::find(choices.begin(), choices.end(), text) == choices.end()) {
                            throw invalid_parameter(std::string(where) + " = '" + std::string(text) + "' is not one of: " + allowed);
                        }
                        value = std::string(text);
                    },
                    [&value] { return detail::toml_string(value); }});
    }

    /// Free text (a path, an interpreter); refuses control characters, which no path a user
    /// means holds.
    ParameterTable& text(std::string name, std::string& value, std::string help) {
        return add({std::move(name), ParameterKind::text, std::move(help), "text", true,
                    [&value](std::string_view text, std::string_view where) {
                        for (const char ch : text) {
                            if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) {
                                throw invalid_parameter(std::string(where) + ": the text holds a control character (code " +
                                                        std::to_string(int(static_cast<unsigned char>(ch))) + ")");
                            }
                        }
                        // A scene file is UTF-8 (TOML): other bytes could not be written back into one.
                        if (!detail::is_utf8(text)) throw invalid_parameter(std::string(where) + ": the text is not valid UTF-8");
                        value = std::string(text);
                    },
                    [&value] { return detail::toml_string(value); }});
    }

    /// A switch: "true" or "false" (a command-line flag passes "true").
    ParameterTable& flag(std::string name, bool& value, std::string help) {
        return add({std::move(name), ParameterKind::flag, std::move(help), "true | false", true,
                    [&value](std::string_view text, std::string_view where) {
                        if (text != "true" && text != "false") {
                            throw invalid_parameter(std::string(where) + " = '" + std::string(text) + "' is not true or false");
                        }
                        value = text == "true";
                    },
                    [&value] { return std::string(value ? "true" : "false"); }});
    }

    /// Marks the last registered parameter as run control: not part of the resolved scene.
    ParameterTable& not_in_scene() {
        if (entries_.empty()) throw invalid_parameter("powdem: ParameterTable::not_in_scene: no parameter registered yet");
        entries_.back().in_scene = false;
        return *this;
    }

    /// The parameter called name, or nullptr.
    [[nodiscard]] const Parameter* find(std::string_view name) const {
        for (const auto& p : entries_) {
            if (p.name == name) return &p;
        }
        return nullptr;
    }

    /// Every parameter, in registration order.
    [[nodiscard]] const std::vector<Parameter>& parameters() const { return entries_; }

    /// Parses text into parameter name; where is what the user typed ("--friction",
    /// "scene.toml:3:1: friction") and starts every message. Throws invalid_parameter.
    void assign(std::string_view name, std::string_view text, std::string_view where) const {
        const Parameter* p = find(name);
        if (p == nullptr) throw invalid_parameter(std::string(where) + ": unknown parameter '" + std::string(name) + "'");
        p->assign(text, where);
    }

    /// `name = value` lines of every scene parameter: a scene file that reproduces the run.
    [[nodiscard]] std::string to_toml() const {
        std::string out;
        for (const auto& p : entries_) {
            if (p.in_scene) out += p.name + " = " + p.value_text() + "\n";
        }
        return out;
    }

private:
    ParameterTable& add(Parameter p) {
        if (find(p.name) != nullptr) throw invalid_parameter("powdem: ParameterTable: '" + p.name + "' registered twice");
        entries_.push_back(std::move(p));
        return *this;
    }

    std::vector<Parameter> entries_;
};

}  // namespace powdem
