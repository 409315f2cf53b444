#pragma once
// contact_curve's plot: runs plot_contact_curve.py (python3 + matplotlib) through the shell on the
// CSV files the program wrote. Nothing here knows the contact: it finds the script, quotes the
// command and reports the script's exit code.

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>

#if !defined(_WIN32)
#include <sys/wait.h>
#endif

// Set by CMakeLists.txt; the fallback keeps a hand build (g++ contact_curve.cpp) working.
#ifndef CONTACT_CURVE_PLOT_SCRIPT
#define CONTACT_CURVE_PLOT_SCRIPT ""
#endif

namespace contact_curve {

namespace fs = std::filesystem;

/// `s` quoted for the shell std::system runs.
inline std::string shell_quote(const std::string& s) {
#if defined(_WIN32)
    return "\"" + s + "\"";
#else
    std::string out = "'";
    for (const char ch : s) out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    return out + "'";
#endif
}

/// The plot script: --plot-script, else beside the executable (copied there at build time; keep
/// them together when installing), else in the source tree this binary was configured from.
inline std::optional<fs::path> find_plot_script(const std::string& plot_script, const char* argv0) {
    if (!plot_script.empty()) return fs::path(plot_script);
    std::error_code ec;
    fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (ec) self = argv0 && fs::path(argv0).has_parent_path() ? fs::absolute(argv0, ec) : fs::path();
    const fs::path beside = self.parent_path() / "plot_contact_curve.py";
    if (fs::is_regular_file(beside, ec)) return beside;
    const fs::path configured(CONTACT_CURVE_PLOT_SCRIPT);
    if (!configured.empty() && fs::is_regular_file(configured, ec)) return configured;
    return std::nullopt;
}

/// Runs plot_contact_curve.py (found by find_plot_script from --plot-script) with `python` on the
/// two CSV files, writing the PNGs beside them. Returns true when they were written; otherwise it
/// has said why on stderr (no script, no interpreter, no matplotlib: exit code 3, or a failure).
inline bool make_plots(const std::string& python, const std::string& plot_script, const char* argv0, const fs::path& fig3_csv,
                       const fs::path& fig2_csv) {
    const auto script = find_plot_script(plot_script, argv0);
    std::error_code ec;
    if (!script) {
        std::fprintf(stderr, "contact_curve: plot skipped: plot_contact_curve.py not found (beside the executable or at '%s'); "
                             "pass --plot-script\n", CONTACT_CURVE_PLOT_SCRIPT);
        return false;
    }
    if (!fs::is_regular_file(*script, ec)) {
        std::fprintf(stderr, "contact_curve: plot skipped: plot script '%s' not found\n", script->string().c_str());
        return false;
    }
    if (fs::path(python).is_absolute() && !fs::exists(python, ec)) {
        std::fprintf(stderr, "contact_curve: plot skipped: python interpreter '%s' not found (pass --python)\n", python.c_str());
        return false;
    }
    const std::string command = shell_quote(python) + " " + shell_quote(script->string()) + " --fig3 " +
                                shell_quote(fig3_csv.string()) + " --fig2 " + shell_quote(fig2_csv.string()) +
                                " --out-dir " + shell_quote(fig3_csv.parent_path().string());
    std::fflush(stdout);
    const int status = std::system(command.c_str());
#if defined(_WIN32)
    const int code = status;
#else
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
#endif
    if (code == 0) return true;
    if (code == 3) {
        std::fprintf(stderr, "contact_curve: plot skipped: matplotlib is not available to '%s' "
                             "(Debian: apt-get install python3-matplotlib); the CSV files are written\n", python.c_str());
    } else if (code == 127) {
        std::fprintf(stderr, "contact_curve: plot skipped: could not run '%s' (pass --python)\n", python.c_str());
    } else {
        std::fprintf(stderr, "contact_curve: plot failed: '%s' exited with %d\n", command.c_str(), code);
    }
    return false;
}

}  // namespace contact_curve
