#pragma once
// The shape check a scene file passes before toml++ parses it.
//
// A scene is flat: blank lines, comments and `name = value` lines, where name is a bare or
// quoted key and value a one-line string, a number or a boolean. toml++ 3.3 (Debian 12) has
// undefined behaviour on some malformed TOML (it reaches __builtin_unreachable or a failing
// internal assumption on a non-ASCII character outside a string, on a header starting with a dot
// or a comma, on a time without digits...; fuzz/README.md lists what fuzz_scene found) and
// recurses without limit on dotted keys. So only the flat shape reaches it: everything else
// (tables, arrays, inline tables, dotted keys, multi-line strings, dates, characters TOML does
// not allow) is refused here with its place. Parsing the values is left to toml++.

#include <algorithm>
#include <functional>
#include <string>
#include <string_view>

#include "powdem/core/error.hpp"

namespace powdem::detail {

inline bool is_bare_key_character(char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
}
inline bool is_hex_digit(char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F'); }

// Refuses text that is not a flat scene, naming source:line:column, the key and what stands
// there; expected(name) says what the key's value must be ("a number"), or "" for an unknown key.
inline void require_flat_toml(std::string_view text, std::string_view source,
                              const std::function<std::string(std::string_view)>& expected) {
    std::size_t line_number = 0, pos = text.starts_with("\xef\xbb\xbf") ? 3 : 0;  // a byte order mark is allowed
    while (pos <= text.size()) {
        ++line_number;
        const std::size_t end = std::min(text.find('\n', pos), text.size());
        std::string_view line = text.substr(pos, end - pos);
        pos = end + 1;
        if (line.ends_with('\r')) line.remove_suffix(1);
        std::string key;
        auto refuse = [&](std::size_t column, const std::string& what) {
            const std::string wanted = key.empty() ? std::string() : expected(key);
            throw invalid_parameter(std::string(source) + ":" + std::to_string(line_number) + ":" + std::to_string(column + 1) + ": " +
                                    (key.empty() ? "" : key + ": ") + (wanted.empty() ? "" : "expected " + wanted + ", found ") +
                                    what + " (a scene holds `name = value` lines: one-line strings, numbers, true or false)");
        };
        auto character_at = [&](std::size_t i, const char* otherwise) -> std::string {
            if (i == line.size()) return "the end of the line";
            return static_cast<unsigned char>(line[i]) >= 0x80 ? "a non-ASCII character outside a string or comment" : otherwise;
        };
        for (std::size_t i = 0; i < line.size(); ++i) {  // TOML allows no control character but tab, even in comments
            const auto b = static_cast<unsigned char>(line[i]);
            if ((b < 0x20 && b != '\t') || b == 0x7f) refuse(i, "a control character (code " + std::to_string(int(b)) + ")");
        }
        std::size_t i = 0;
        auto skip_blanks = [&] {
            while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
        };
        // A one-line string at i (a quoted key or a value); i ends after its closing quote.
        auto skip_string = [&] {
            const char quote = line[i];
            if (line.substr(i, 3) == std::string(3, quote)) refuse(i, "a multi-line string");
            const std::size_t open = i++;
            while (i < line.size() && line[i] != quote) {
                if (quote == '"' && line[i] == '\\') {
                    const char e = i + 1 < line.size() ? line[i + 1] : '\0';
                    if (e == '\0' || std::string_view("btnfr\"\\uU").find(e) == std::string_view::npos) refuse(i, "an unknown escape");
                    const std::size_t digits = e == 'u' ? 4 : e == 'U' ? 8 : 0;
                    for (std::size_t k = 0; k < digits; ++k) {
                        if (i + 2 + k >= line.size() || !is_hex_digit(line[i + 2 + k])) refuse(i, "an escape without its hex digits");
                    }
                    i += 2 + digits;
                } else {
                    ++i;
                }
            }
            if (i >= line.size()) refuse(open, "a string without its closing quote");
            ++i;
        };
        skip_blanks();
        if (i == line.size() || line[i] == '#') continue;  // blank line or comment
        if (line[i] == '[') {  // named by its table's key when it has one, for the message
            std::size_t k = line.find_first_not_of("[ \t", i);
            while (k != std::string_view::npos && k < line.size() && is_bare_key_character(line[k])) key += line[k++];
            refuse(i, std::string(line.substr(i, 2) == "[[" ? "an array of tables (" : "a table header (") + std::string(line.substr(i, 40)) + ")");
        }
        const std::size_t key_start = i;
        if (line[i] == '"' || line[i] == '\'') {
            skip_string();
            key = std::string(line.substr(key_start + 1, i - key_start - 2));  // as typed, for the message
        } else {
            while (i < line.size() && is_bare_key_character(line[i])) ++i;
            if (i == key_start) refuse(i, character_at(i, "expected a parameter name"));
            key = std::string(line.substr(key_start, i - key_start));
        }
        skip_blanks();
        if (i < line.size() && line[i] == '.') refuse(i, "a dotted key (a table)");
        if (i == line.size() || line[i] != '=') refuse(i, character_at(i, "no '=' after the name"));
        ++i;
        skip_blanks();
        if (i == line.size()) refuse(i, "nothing after '='");
        if (line[i] == '[') refuse(i, "an array");
        if (line[i] == '{') refuse(i, "an inline table (a table)");
        if (line[i] == '"' || line[i] == '\'') {
            skip_string();
        } else {  // a number, inf, nan, true or false: toml++ checks which
            const std::size_t token = i;
            while (i < line.size() && (is_bare_key_character(line[i]) || line[i] == '.' || line[i] == '+')) ++i;
            if (i == token) refuse(i, character_at(i, "no value"));
            const std::string_view t = line.substr(token, i - token);
            if (t.size() > 4 && t[4] == '-' && t.substr(0, 4).find_first_not_of("0123456789") == std::string_view::npos) {
                refuse(token, "a date");  // toml++ 3.3 assumes digits it does not check in dates and times
            }
        }
        skip_blanks();
        if (i < line.size() && line[i] != '#') refuse(i, character_at(i, "more text after the value"));
        if (end == text.size()) break;
    }
}

}  // namespace powdem::detail
