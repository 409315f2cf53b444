#pragma once
/// @file
/// Scene files: TOML (`name = value` lines with a ParameterTable's names), read by toml++
/// (Debian's `libtomlplusplus-dev`; link `tomlplusplus::tomlplusplus` or build it header-only).
/// A scene is flat TOML: comments and `name = value` lines with one-line strings, numbers and
/// booleans; tables, arrays, dotted keys, multi-line strings and dates are refused before toml++
/// parses (detail/flat_toml_scan.hpp says why). Every error says file:line:column: a syntax
/// error, a duplicate key (TOML forbids them), an unknown key, a wrong type (a float for an
/// integer, a string for a number) or a value outside its range; files above a size limit are
/// refused before they are read.

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <toml++/toml.h>

#include "powdem/core/error.hpp"
#include "powdem/tools/detail/flat_toml_scan.hpp"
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

// What a parameter of this kind needs in a scene file.
inline std::string expected_value(ParameterKind kind) {
    switch (kind) {
        case ParameterKind::real: return "a number";
        case ParameterKind::integer: return "an integer";
        case ParameterKind::flag: return "a boolean (true or false)";
        default: return "a string";
    }
}

// The node's value as the text Parameter::assign parses; false when its TOML type is not the kind's.
inline bool scene_value_text(const toml::node& node, ParameterKind kind, std::string& text) {
    switch (kind) {
        case ParameterKind::real:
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
            if (const auto* v = node.as_integer()) {
                text = std::to_string(v->get());
                return true;
            }
            return false;
        case ParameterKind::choice:
        case ParameterKind::text:
            if (const auto* v = node.as_string()) {
                text = v->get();
                return true;
            }
            return false;
        case ParameterKind::flag:
            if (const auto* v = node.as_boolean()) {
                text = v->get() ? "true" : "false";
                return true;
            }
            return false;
    }
    return false;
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
    detail::require_flat_toml(text, source, [&table](std::string_view name) {  // only the flat shape reaches toml++ (see there why)
        const Parameter* p = table.find(name);
        return p == nullptr ? std::string() : detail::expected_value(p->kind);
    });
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
        if (!detail::scene_value_text(node, p->kind, value)) {
            throw invalid_parameter(where + ": expected " + detail::expected_value(p->kind) + ", found " + detail::toml_type_name(node.type()));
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
