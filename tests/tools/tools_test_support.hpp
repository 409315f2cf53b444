#pragma once
// Shared by the tools tests: the message of a refusal, a scratch folder, and one parameter table
// with a parameter of every kind (the shape of powdem-compact's table, in miniature).

#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <system_error>

#include "powdem/core/error.hpp"
#include "powdem/tools/parameter_table.hpp"

namespace powdem::tools_test {

/// The message of the invalid_parameter that f throws, or nullopt if it throws none. Any other
/// exception escapes, so the test fails on it instead of counting it as a refusal.
template <class F>
std::optional<std::string> refusal(F&& f) {
    try {
        f();
    } catch (const invalid_parameter& e) {
        return std::string(e.what());
    }
    return std::nullopt;
}

/// Whether text starts with prefix (messages must start with the place the user typed).
inline bool starts_with(const std::string& text, const std::string& prefix) { return text.rfind(prefix, 0) == 0; }

/// A folder under the system temporary folder, removed with everything in it at the end.
struct ScratchFolder {
    std::filesystem::path path;
    ScratchFolder() {
        path = std::filesystem::temp_directory_path() /
               ("powdem_tools_test_" + std::to_string(std::random_device{}()) + std::to_string(std::random_device{}()));
        std::filesystem::create_directories(path);
    }
    ScratchFolder(const ScratchFolder&) = delete;
    ScratchFolder& operator=(const ScratchFolder&) = delete;
    ~ScratchFolder() {
        std::error_code ignored;
        std::filesystem::remove_all(path, ignored);
    }
};

inline constexpr double inf = std::numeric_limits<double>::infinity();

/// The variables a table fills; the defaults differ from every value the tests assign.
struct Scene {
    double friction = 0.3;       // [0, 10]
    double yield = inf;          // [1, +inf]: a yield stress may be infinite (no plasticity)
    double density = 0.5;        // (0, 1)
    double scale = 1.0;          // [-inf, +inf]: the widest range, for extreme values
    std::int64_t particles = 400;  // [1, 1000000]
    int offset = 0;                // [-100, 100]
    std::string law = "hertz";     // hertz | adhesive
    std::string output = "out";
    bool verbose = false;
    bool resume = false;           // run control: not part of a scene
};

/// Registration order: friction, yield, density, scale, particles, offset, law, output,
/// verbose, resume.
inline ParameterTable make_table(Scene& s) {
    ParameterTable t;
    t.real("friction", s.friction, RealRange::closed(0, 10), "Coulomb friction coefficient")
        .real("yield", s.yield, RealRange::closed(1, inf), "yield stress / Pa")
        .real("density", s.density, RealRange{0, 1, Bound::open, Bound::open}, "initial relative density")
        .real("scale", s.scale, RealRange{}, "a factor")
        .integer<std::int64_t>("particles", s.particles, 1, 1000000, "number of particles")
        .integer<int>("offset", s.offset, -100, 100, "an offset")
        .choice("law", s.law, {"hertz", "adhesive"}, "contact law")
        .text("output", s.output, "output folder")
        .flag("verbose", s.verbose, "print progress")
        .flag("resume", s.resume, "resume from the checkpoint")
        .not_in_scene();
    return t;
}

}  // namespace powdem::tools_test
