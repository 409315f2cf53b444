#pragma once
/// @file
/// A ParameterTable on the command line: every parameter becomes the long option `--name`
/// (a flag for ParameterKind::flag) of a CLI11 app (Debian's `libcli11-dev`). CLI11 only splits
/// the command line; the values go through the table's own strict parsing, after a scene file
/// if the tool reads one first, so the command line overrides the file. The last occurrence of
/// a repeated option wins (a script may append options).

#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "powdem/tools/parameter_table.hpp"

namespace powdem {

/// The options of a ParameterTable registered on a CLI11 app.
class ParameterOptions {
public:
    /// Registers `--name` on app for every parameter of table (which must outlive this object).
    ParameterOptions(CLI::App& app, const ParameterTable& table) {
        for (const Parameter& p : table.parameters()) {
            const std::string help = p.help + (p.kind == ParameterKind::flag || p.kind == ParameterKind::text ? "" : "; allowed: " + p.allowed);
            CLI::Option* option = nullptr;
            if (p.kind == ParameterKind::flag) {
                option = app.add_flag("--" + p.name, help)->disable_flag_override();  // "--quiet=false" is an error, not true
            } else {
                option = app.add_option("--" + p.name, CLI::callback_t{}, help);
                option->type_name(type_name(p.kind))->default_str(default_text(p));
            }
            option->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
            options_.emplace_back(&p, option);
        }
    }

    /// Applies the values given on the command line to the table, in the table's order; throws
    /// invalid_parameter naming the option ("--friction = 'nan' is not a number; allowed: ...").
    void apply() const {
        for (const auto& [p, option] : options_) {
            if (option->count() == 0) continue;
            const std::string where = "--" + p->name;
            if (p->kind == ParameterKind::flag) {
                p->assign("true", where);
            } else {
                p->assign(option->results().back(), where);
            }
        }
    }

    /// Whether option `--name` appeared on the command line.
    [[nodiscard]] bool given(std::string_view name) const {
        for (const auto& [p, option] : options_) {
            if (p->name == name) return option->count() > 0;
        }
        return false;
    }

private:
    static const char* type_name(ParameterKind kind) {
        switch (kind) {
            case ParameterKind::real: return "REAL";
            case ParameterKind::integer: return "INT";
            case ParameterKind::choice: return "WORD";
            default: return "TEXT";
        }
    }
    static std::string default_text(const Parameter& p) {
        std::string v = p.value_text();
        if (p.kind == ParameterKind::choice || p.kind == ParameterKind::text) return v.size() >= 2 ? v.substr(1, v.size() - 2) : v;
        return v;
    }

    std::vector<std::pair<const Parameter*, CLI::Option*>> options_;
};

}  // namespace powdem
