#pragma once
// Shared by fuzz_scene and fuzz_command_line: what must hold of every scene powdem-compact
// accepts. A run writes scene_toml(s) into its output folder as "scene.toml" and tells the user
// to rerun with --scene scene.toml; so that file must read back, through the same parser, into
// the same scene (the same resolved text again: every value, every bit of every double).

#include <cstdio>
#include <cstdlib>
#include <string>

#include "powdem/core/error.hpp"
#include "powdem/tools/scene_file.hpp"

#include "scene.hpp"

namespace powdem_fuzz {

[[noreturn]] inline void finding(const char* target, const std::string& what, const std::string& text) {
    std::fprintf(stderr, "%s: FINDING: %s\n--- scene.toml ---\n%s--- end ---\n", target, what.c_str(), text.c_str());
    std::abort();
}

// Aborts (a finding) unless scene_toml(s) reads back into a scene with the same scene_toml.
inline void require_scene_round_trip(const char* target, const powdem_compact::Scene& s) {
    const std::string written = powdem_compact::scene_toml(s);
    powdem_compact::Scene back;
    try {
        powdem::read_scene_text(written, "scene.toml", powdem_compact::scene_parameters(back));
    } catch (const powdem::invalid_parameter& e) {
        finding(target, std::string("the scene.toml of an accepted scene does not read back: ") + e.what(), written);
    }
    if (const std::string again = powdem_compact::scene_toml(back); again != written) {
        finding(target, "the scene.toml of an accepted scene reads back as another scene:\n" + again, written);
    }
}

}  // namespace powdem_fuzz
