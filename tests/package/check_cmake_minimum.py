#!/usr/bin/python3
"""No CMake file of powdem uses a command newer than the CMake version it declares (test
powdem.package.cmake_minimum).

    check_cmake_minimum.py <powdem source dir>

The library and its package declare 3.21 (PROJECT_IS_TOP_LEVEL; Ubuntu 22.04 ships 3.22), its own
tests, examples and benchmarks 3.25. Debian 12 has only CMake 3.25, so an older CMake cannot be run
here; this checks instead every CMake file against a table of the commands, options and generator
expressions added after 3.16, each with the version the CMake documentation gives for it ("New in
version X"). A file is held to its own cmake_minimum_required, or, when it has none (an included
file), to the version of the project part that includes it: the top-level minimum for the package
files, the development gate (3.25, the top-level CMakeLists.txt) for the development files.
Exits 1 naming file, line, construct and version for every use newer than allowed.
"""
import re
import sys
from pathlib import Path

# (pattern, version it appeared in, what it is, a line it must match: a check on the table itself)
NEWER_THAN_3_16 = [
    (r"-E\s+rm\b", "3.17", "cmake -E rm", "COMMAND cmake -E rm -rf x"),
    (r"\bcmake_language\s*\(", "3.18", "cmake_language()", "cmake_language(CALL f)"),
    (r"\bfile\s*\(\s*(ARCHIVE_CREATE|ARCHIVE_EXTRACT|CONFIGURE)\b", "3.18", "file(ARCHIVE_*/CONFIGURE)",
     "file(CONFIGURE OUTPUT a CONTENT b)"),
    (r"\bstring\s*\(\s*JSON\b", "3.19", "string(JSON)", "string(JSON v GET ${j} a)"),
    (r"\bfile\s*\(\s*(CHMOD|CHMOD_RECURSE|REAL_PATH)\b", "3.19", "file(CHMOD/REAL_PATH)", "file(REAL_PATH a b)"),
    (r"\bcmake_path\s*\(", "3.20", "cmake_path()", "cmake_path(GET p FILENAME f)"),
    (r"--test-dir\b", "3.20", "ctest --test-dir", "ctest --test-dir build"),
    (r"\bcxx_std_23\b", "3.20", "cxx_std_23", "target_compile_features(t PUBLIC cxx_std_23)"),
    (r"\bPROJECT_IS_TOP_LEVEL\b", "3.21", "PROJECT_IS_TOP_LEVEL", "if(PROJECT_IS_TOP_LEVEL)"),
    (r"\$<TARGET_RUNTIME_DLLS:", "3.21", "$<TARGET_RUNTIME_DLLS>", "$<TARGET_RUNTIME_DLLS:app>"),
    (r"\b(IMPORTED_RUNTIME_ARTIFACTS|RUNTIME_DEPENDENCY_SET)\b", "3.21", "install(IMPORTED_RUNTIME_ARTIFACTS/"
     "RUNTIME_DEPENDENCY_SET)", "install(IMPORTED_RUNTIME_ARTIFACTS t)"),
    (r"\bENVIRONMENT_MODIFICATION\b", "3.22", "ENVIRONMENT_MODIFICATION", "PROPERTIES ENVIRONMENT_MODIFICATION a=set:b"),
    (r"\bFILE_SET\b", "3.23", "FILE_SET (target_sources/install)", "target_sources(t PUBLIC FILE_SET HEADERS)"),
    (r"--fresh\b", "3.24", "cmake --fresh", "cmake --fresh -S a -B b"),
    (r"\$<PATH(_EQUAL)?:", "3.24", "$<PATH>", "$<PATH:GET_FILENAME,a>"),
    (r"\$<LINK_(LIBRARY|GROUP):", "3.24", "$<LINK_LIBRARY>", "$<LINK_LIBRARY:WHOLE_ARCHIVE,a>"),
    (r"\b(FIND_PACKAGE_ARGS|OVERRIDE_FIND_PACKAGE)\b", "3.24", "FetchContent FIND_PACKAGE_ARGS/OVERRIDE_FIND_PACKAGE",
     "FetchContent_Declare(a URL b FIND_PACKAGE_ARGS)"),
    (r"\bDOWNLOAD_EXTRACT_TIMESTAMP\b", "3.24", "DOWNLOAD_EXTRACT_TIMESTAMP", "URL a DOWNLOAD_EXTRACT_TIMESTAMP ON"),
    (r"\b(CMAKE_)?COMPILE_WARNING_AS_ERROR\b", "3.24", "COMPILE_WARNING_AS_ERROR", "set(CMAKE_COMPILE_WARNING_AS_ERROR ON)"),
    (r"\b(end)?block\s*\(", "3.25", "block()/endblock()", "block(SCOPE_FOR VARIABLES)"),
    (r"\breturn\s*\(\s*PROPAGATE\b", "3.25", "return(PROPAGATE)", "return(PROPAGATE x)"),
    (r"\b(add_subdirectory|FetchContent_Declare)\s*\([^)]*\bSYSTEM\b", "3.25", "add_subdirectory/FetchContent SYSTEM",
     "add_subdirectory(a b SYSTEM)"),
    (r"\bEXPORT_NO_SYSTEM\b", "3.25", "EXPORT_NO_SYSTEM", "set_target_properties(t PROPERTIES EXPORT_NO_SYSTEM ON)"),
    (r"\bcxx_std_26\b", "3.25", "cxx_std_26", "cxx_std_26"),
    (r"\$<BUILD_LOCAL_INTERFACE:", "3.26", "$<BUILD_LOCAL_INTERFACE>", "$<BUILD_LOCAL_INTERFACE:a>"),
    (r"\$<(LIST|COMPILE_ONLY):", "3.27", "$<LIST>/$<COMPILE_ONLY>", "$<LIST:LENGTH,a>"),
    (r"\bFetchContent_Declare\s*\([^)]*\bEXCLUDE_FROM_ALL\b", "3.28", "FetchContent EXCLUDE_FROM_ALL",
     "FetchContent_Declare(a URL b EXCLUDE_FROM_ALL)"),
    (r"\bTEST_LAUNCHER\b", "3.29", "TEST_LAUNCHER", "set_property(TARGET t PROPERTY TEST_LAUNCHER x)"),
]
PACKAGE_FILES = ("CMakeLists.txt", "cmake/powdemConfig.cmake.in", "tests/package/CMakeLists.txt")
SKIP_DIRS = ("build", ".git")


def version_tuple(text):
    return tuple(int(part) for part in text.split("."))


def without_comments(text):
    """The text with '#' comments blanked (not inside a quoted string), keeping line numbers."""
    out = []
    for line in text.splitlines():
        in_string = False
        for i, ch in enumerate(line):
            if ch == '"' and (i == 0 or line[i - 1] != "\\"):
                in_string = not in_string
            elif ch == "#" and not in_string:
                line = line[:i]
                break
        out.append(line)
    return "\n".join(out)


def declared_minimum(text):
    m = re.search(r"cmake_minimum_required\s*\(\s*VERSION\s+([0-9]+\.[0-9]+)", text)
    return m.group(1) if m else None


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    root = Path(sys.argv[1])
    for pattern, version, what, sample in NEWER_THAN_3_16:  # a typo in the table must not pass silently
        if not re.search(pattern, sample):
            sys.exit(f"check_cmake_minimum: the pattern for {what} ({version}) does not match its own sample '{sample}'")

    top = (root / "CMakeLists.txt").read_text()
    package_minimum = declared_minimum(top)
    gate = re.search(r"CMAKE_VERSION\s+VERSION_LESS\s+([0-9]+\.[0-9]+)", top)
    if not package_minimum or not gate:
        sys.exit("check_cmake_minimum: CMakeLists.txt has no cmake_minimum_required or no 'CMAKE_VERSION VERSION_LESS' "
                 "gate for the development parts")
    development_minimum = gate.group(1)
    if version_tuple(package_minimum) > (3, 22):
        sys.exit(f"check_cmake_minimum: the package declares CMake {package_minimum}; Ubuntu 22.04 ships 3.22")

    files = [p for pattern in ("CMakeLists.txt", "*.cmake", "*.cmake.in") for p in root.rglob(pattern)
             if not any(part in SKIP_DIRS or part.startswith("build") for part in p.relative_to(root).parts)]
    problems = []
    for path in sorted(files):
        rel = path.relative_to(root).as_posix()
        text = without_comments(path.read_text())
        own = declared_minimum(text)
        allowed = own or (package_minimum if rel in PACKAGE_FILES else development_minimum)
        if rel in PACKAGE_FILES and own and own != package_minimum:
            problems.append(f"{rel}: declares CMake {own}, the package {package_minimum}")
        for pattern, version, what, _ in NEWER_THAN_3_16:
            for m in re.finditer(pattern, text):
                if version_tuple(version) > version_tuple(allowed):
                    line = text.count("\n", 0, m.start()) + 1
                    problems.append(f"{rel}:{line}: {what} needs CMake {version}, the file is held to {allowed}")
    print(f"check_cmake_minimum: {len(files)} CMake files; package {package_minimum}, development {development_minimum}")
    if problems:
        print("\n".join(problems))
        sys.exit(1)
    print("check_cmake_minimum: OK")


if __name__ == "__main__":
    main()
