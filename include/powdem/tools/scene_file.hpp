#pragma once
/// @file
/// Scene files: TOML (`name = value` lines with a ParameterTable's names), read by toml++
/// (Debian's `libtomlplusplus-dev`; link `tomlplusplus::tomlplusplus` or build it header-only).
/// Every error says file:line:column: a TOML syntax error, a duplicate key (TOML forbids them),
/// an unknown key, a table or array where a value belongs, a wrong type (a float for an integer,
/// a string for a number) or a value outside its range; files above a size limit are refused
/// before they are read.

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>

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

}  // namespace detail

/// Reads a scene from text into table; source names it in messages (a path, or "<scene>").
/// Throws invalid_parameter with "source:line:column: ..." for every problem.
inline void read_scene_text(std::string_view text, std::string_view source, const ParameterTable& table,
                            std::size_t size_limit = scene_file_size_limit) {
    if (text.size() > size_limit) {
        throw invalid_parameter(std::string(source) + ": the scene file is " + std::to_string(text.size()) +
                                " bytes, above the limit of " + std::to_string(size_limit) + " bytes");
    }
    toml::table root;
    try {
        root = toml::parse(text, source);
    } catch (const toml::parse_error& e) {
        throw invalid_parameter(detail::scene_place(source, e.source()) + ": " + std::string(e.description()));
    }
    for (const auto& [key, node] : root) {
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
