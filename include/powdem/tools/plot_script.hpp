#pragma once
/// @file
/// Running a tool's Python plot script (matplotlib) after its data files are written: finding
/// the script, quoting the command for the shell and saying on stderr why a plot was skipped.
/// A plot is a convenience: the tools report a skipped plot and still succeed.

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#if !defined(_WIN32)
#include <sys/wait.h>
#endif

namespace powdem {

/// `s` quoted for the shell std::system runs.
[[nodiscard]] inline std::string shell_quote(const std::string& s) {
#if defined(_WIN32)
    return "\"" + s + "\"";
#else
    std::string out = "'";
    for (const char ch : s) out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    return out + "'";
#endif
}

/// The plot script: explicit if given (the user's --plot-script), else file_name beside the
/// running executable (copied there at build and install time), else configured (the source
/// tree the binary was built from); nullopt when none exists.
[[nodiscard]] inline std::optional<std::filesystem::path> find_plot_script(const std::string& explicit_script,
                                                                           const std::string& file_name,
                                                                           const std::string& configured) {
    namespace fs = std::filesystem;
    if (!explicit_script.empty()) return fs::path(explicit_script);
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (!ec && fs::is_regular_file(self.parent_path() / file_name, ec)) return self.parent_path() / file_name;
    if (!configured.empty() && fs::is_regular_file(configured, ec)) return fs::path(configured);
    return std::nullopt;
}

/// Runs `python script args...`; returns true when it succeeded, otherwise says on stderr, after
/// "<tool>: ", why the plot was skipped: no script, no interpreter, no matplotlib (the scripts
/// exit with 3 then) or a failure with its exit code.
inline bool run_plot_script(const std::string& tool, const std::string& python, const std::optional<std::filesystem::path>& script,
                            const std::vector<std::string>& args) {
    std::error_code ec;
    if (!script || !std::filesystem::is_regular_file(*script, ec)) {
        std::fprintf(stderr, "%s: plot skipped: plot script %s not found (pass --plot-script)\n", tool.c_str(),
                     script ? ("'" + script->string() + "'").c_str() : "");
        return false;
    }
    std::string command = shell_quote(python) + " " + shell_quote(script->string());
    for (const auto& a : args) command += " " + shell_quote(a);
    std::fflush(stdout);
    const int status = std::system(command.c_str());
#if defined(_WIN32)
    const int code = status;
#else
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
#endif
    if (code == 3) {
        std::fprintf(stderr, "%s: plot skipped: matplotlib is not available to '%s' (Debian: apt-get install python3-matplotlib)\n",
                     tool.c_str(), python.c_str());
    } else if (code == 127) {
        std::fprintf(stderr, "%s: plot skipped: could not run '%s' (pass --python)\n", tool.c_str(), python.c_str());
    } else if (code != 0) {
        std::fprintf(stderr, "%s: plot script failed with exit code %d: %s\n", tool.c_str(), code, command.c_str());
    }
    return code == 0;
}

}  // namespace powdem
