#pragma once
// What the scene benchmark records about the machine and the process: the CPU model, the number
// of logical CPUs, the compiler, and the peak resident set size (Linux /proc; "unknown" or 0
// elsewhere). Timings on a shared VM mean little without them.

#include <cstddef>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace powdem_scene {

inline std::string cpu_model() {
    std::ifstream in("/proc/cpuinfo");
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("model name", 0) == 0) {
            const auto colon = line.find(':');
            if (colon != std::string::npos) return line.substr(line.find_first_not_of(" \t", colon + 1));
        }
    }
    return "unknown";
}

inline unsigned logical_cpus() { return std::thread::hardware_concurrency(); }

inline std::string compiler() {
#if defined(__clang__)
    return "clang " __clang_version__;
#elif defined(__GNUC__)
    return "g++ " __VERSION__;
#else
    return "unknown";
#endif
}

// Peak resident set size of this process in bytes (VmHWM), 0 if /proc is not there.
inline std::size_t peak_rss_bytes() {
    std::ifstream in("/proc/self/status");
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("VmHWM:", 0) == 0) {
            std::istringstream fields(line.substr(6));
            std::size_t kib = 0;
            fields >> kib;
            return kib * 1024;
        }
    }
    return 0;
}

}  // namespace powdem_scene
