#pragma once
/// @file
/// Scene files: TOML (`name = value` lines with a ParameterTable's names), read by toml++
/// (Debian's `libtomlplusplus-dev`; link `tomlplusplus::tomlplusplus` or build it header-only).
/// Every error says file:line:column: a TOML syntax error, a duplicate key (TOML forbids them),
/// an unknown key, a table or array where a value belongs, a wrong type (a float for an integer,
/// a string for a number) or a value outside its range; files above a size limit are refused
/// before they are read.

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <toml++/toml.h>

#include "powdem/core/error.hpp"
#include "powdem/tools/parameter_table.hpp"

namespace powdem {

/// The default size limit of a scene file: a scene is a few dozen lines; 1 MiB is far above any
/// real one and bounds the work a mistaken or hostile file can cause.
inline constexpr std::size_t scene_file_size_limit = std::size_t{1} << 20;

namespace detail {

inline std::string scene_place(std::string_view source, const toml::source_region& at) {
    return std::string(source) + ":" + std::to_string(at.begin.line) + ":" + std::to_string(at.begin.column);
}

inline const char* toml_type_name(toml::node_type t) {
    switch (t) {
        case toml::node_type::table: return "a table";
        case toml::node_type::array: return "an array";
        case toml::node_type::string: return "a string";
        case toml::node_type::integer: return "an integer";
        case toml::node_type::floating_point: return "a float";
        case toml::node_type::boolean: return "a boolean";
        case toml::node_type::date: return "a date";
        case toml::node_type::time: return "a time";
        case toml::node_type::date_time: return "a date-time";
        default: return "nothing";
    }
}

// The node's value as the text Parameter::assign parses, or empty with expected set.
inline bool scene_value_text(const toml::node& node, ParameterKind kind, std::string& text, const char*& expected) {
    switch (kind) {
        case ParameterKind::real:
            expected = "a number";
            if (const auto* v = node.as_floating_point()) {
                text = format_readable(v->get());  // shortest round trip: the same double back
                return true;
            }
            if (const auto* v = node.as_integer()) {
                text = std::to_string(v->get());
                return true;
            }
            return false;
        case ParameterKind::integer:
            expected = "an integer";
            if (const auto* v = node.as_integer()) {
                text = std::to_string(v->get());
                return true;
            }
            return false;
        case ParameterKind::choice:
        case ParameterKind::text:
            expected = "a string";
            if (const auto* v = node.as_string()) {
                text = v->get();
                return true;
            }
            return false;
        case ParameterKind::flag:
            expected = "a boolean (true or false)";
            if (const auto* v = node.as_boolean()) {
                text = v->get() ? "true" : "false";
                return true;
            }
            return false;
    }
    return false;
}

// A scan before toml++ sees the text, for what a scene never holds and toml++ 3.3 (Debian 12)
// mishandles: it nests one table per part of a dotted key (`a.b.c = 1`, `[a.b.c]`) without
// limit, so tens of thousands of parts overflow the stack; it reaches __builtin_unreachable on a
// non-ASCII character outside a string, or after a backslash in a string; and it assumes digits
// it does not check in times. So: keys of more than 64 parts, non-ASCII or control characters
// outside strings and comments, a backslash before a non-ASCII character, and dates and times
// (no scene value is one) are refused with their place. The scan knows just enough TOML: strings
// (one- and three-quote, basic and literal), comments, and where keys stand (a line's start, a
// table header, after '{' or ',' in an inline table) as opposed to values.
inline void refuse_unsafe_scene_text(std::string_view text, std::string_view source) {
    constexpr int parts_limit = 64;
    std::size_t line = 1, line_start = 0;
    std::vector<char> nest;  // the arrays '[' and inline tables '{' a value is inside
    bool in_key = true;
    int dots = 0;
    auto refuse = [&](std::size_t at, const std::string& what) {
        throw invalid_parameter(std::string(source) + ":" + std::to_string(line) + ":" + std::to_string(at - line_start + 1) + ": " + what);
    };
    const std::size_t bom = text.starts_with("\xef\xbb\xbf") ? 3 : 0;  // a UTF-8 byte order mark, which TOML allows
    for (std::size_t i = bom; i < text.size(); ++i) {
        const char ch = text[i];
        const auto byte = static_cast<unsigned char>(ch);
        if (byte >= 0x80) refuse(i, "a non-ASCII character outside a string or comment");
        if ((byte < 0x20 && ch != '\t' && ch != '\n' && ch != '\r') || byte == 0x7f) {
            refuse(i, "a control character (code " + std::to_string(int(byte)) + ")");
        }
        if (ch == '\n') {
            ++line;
            line_start = i + 1;
            if (nest.empty()) in_key = true, dots = 0;
        } else if (ch == '#') {
            const std::size_t end = text.find('\n', i);
            if (end == std::string_view::npos) break;
            i = end - 1;  // the newline is handled next
        } else if (ch == '"' || ch == '\'') {
            const bool triple = text.compare(i, 3, std::string(3, ch)) == 0;
            std::size_t j = i + (triple ? 3 : 1);
            while (j < text.size()) {
                if (ch == '"' && text[j] == '\\') {
                    if (j + 1 < text.size() && static_cast<unsigned char>(text[j + 1]) >= 0x80) {
                        refuse(j, "a backslash before a non-ASCII character in a string");
                    }
                    j += 2;
                    continue;
                }
                if (text[j] == '\n') {
                    if (!triple) break;  // an unterminated string: the parser reports it
                    ++line;
                    line_start = j + 1;
                }
                if (triple ? text.compare(j, 3, std::string(3, ch)) == 0 : text[j] == ch) break;
                ++j;
            }
            i = (j < text.size() && text[j] == '\n') ? j - 1 : j + (triple ? 2 : 0);
        } else if (in_key) {
            if (ch == '.' && ++dots > parts_limit) {
                refuse(i, "a key of more than " + std::to_string(parts_limit) + " dotted parts: a scene holds flat `name = value` lines");
            }
            if (ch == '=') in_key = false, dots = 0;
            if (ch == '}' && !nest.empty()) nest.pop_back(), in_key = false;  // an empty inline table
        } else if (ch == ':' || (ch == '-' && i >= 4 && text.substr(i - 4, 4).find_first_not_of("0123456789") == std::string_view::npos)) {
            refuse(i, "a date or time: no scene value is one");
        } else if (ch == '[' || ch == '{') {
            nest.push_back(ch);
            if (ch == '{') in_key = true, dots = 0;
        } else if ((ch == ']' || ch == '}') && !nest.empty()) {
            nest.pop_back();
        } else if (ch == ',' && !nest.empty() && nest.back() == '{') {
            in_key = true, dots = 0;
        }
    }
}

}  // namespace detail

/// Reads a scene from text into table; source names it in messages (a path, or "<scene>").
/// Throws invalid_parameter with "source:line:column: ..." for every problem.
inline void read_scene_text(std::string_view text, std::string_view source, const ParameterTable& table,
                            std::size_t size_limit = scene_file_size_limit) {
    if (text.size() > size_limit) {
        throw invalid_parameter(std::string(source) + ": the scene file is " + std::to_string(text.size()) +
                                " bytes, above the limit of " + std::to_string(size_limit) + " bytes");
    }
    detail::refuse_unsafe_scene_text(text, source);
    toml::table root;
    try {
        root = toml::parse(text, source);
    } catch (const toml::parse_error& e) {
        throw invalid_parameter(detail::scene_place(source, e.source()) + ": " + std::string(e.description()));
    }
    // In the file's order (toml::table is sorted by key): the first bad line is the one reported.
    std::vector<std::pair<const toml::key*, const toml::node*>> entries;
    for (const auto& [key, node] : root) entries.emplace_back(&key, &node);
    std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) {
        const auto &x = a.first->source().begin, &y = b.first->source().begin;
        return x.line != y.line ? x.line < y.line : x.column < y.column;
    });
    for (const auto& [key_pointer, node_pointer] : entries) {
        const toml::key& key = *key_pointer;
        const toml::node& node = *node_pointer;
        const std::string where = detail::scene_place(source, key.source()) + ": " + std::string(key.str());
        const Parameter* p = table.find(key.str());
        if (p == nullptr) {
            throw invalid_parameter(where + ": unknown parameter (the names are the long options without '--', e.g. '" +
                                    (table.parameters().empty() ? std::string("particles") : table.parameters().front().name) +
                                    "'; --help lists them)");
        }
        if (!p->in_scene) {
            throw invalid_parameter(where + ": run control, not part of a scene: pass --" + p->name + " on the command line");
        }
        std::string value;
        const char* expected = "";
        if (!detail::scene_value_text(node, p->kind, value, expected)) {
            throw invalid_parameter(where + ": expected " + expected + ", found " + detail::toml_type_name(node.type()));
        }
        p->assign(value, where);
    }
}

/// Reads the scene file at path into table (see read_scene_text); an unreadable file, a folder
/// or a file above size_limit is refused naming option (e.g. "--scene") and the path.
inline void read_scene_file(const std::filesystem::path& path, std::string_view option, const ParameterTable& table,
                            std::size_t size_limit = scene_file_size_limit) {
    const std::string name = path.string();
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw invalid_parameter(std::string(option) + " '" + name + "': is a folder, not a file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw invalid_parameter(std::string(option) + " '" + name + "': cannot open the file (" + std::strerror(errno) + ")");
    std::string text(size_limit + 1, '\0');  // one byte more than allowed: a longer file is refused unread
    in.read(text.data(), static_cast<std::streamsize>(text.size()));
    if (in.bad()) throw invalid_parameter(std::string(option) + " '" + name + "': cannot read the file");
    text.resize(static_cast<std::size_t>(in.gcount()));
    if (text.size() > size_limit) {
        throw invalid_parameter(std::string(option) + " '" + name + "': the scene file is above the limit of " +
                                std::to_string(size_limit) + " bytes");
    }
    read_scene_text(text, name, table, size_limit);
}

}  // namespace powdem
