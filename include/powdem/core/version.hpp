#pragma once
// Library version. CMake reads these three lines for project(VERSION) and the package version file.

#define POWDEM_VERSION_MAJOR 0
#define POWDEM_VERSION_MINOR 1
#define POWDEM_VERSION_PATCH 0

namespace powdem {
inline constexpr int version_major = POWDEM_VERSION_MAJOR;
inline constexpr int version_minor = POWDEM_VERSION_MINOR;
inline constexpr int version_patch = POWDEM_VERSION_PATCH;
}  // namespace powdem
