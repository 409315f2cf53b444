// Uses powdem only through the installed package: include paths, C++20 and the Eigen/Boost
// dependencies must all arrive through powdem::powdem.
#include <cstdio>
#include <exception>

#include "powdem/core/error.hpp"
#include "powdem/core/version.hpp"

int main() {
    std::printf("powdem %d.%d.%d\n", powdem::version_major, powdem::version_minor,
                powdem::version_patch);
    try {
        if (powdem::require_positive("x", 1.0) != 1.0) {
            std::fprintf(stderr, "require_positive(\"x\", 1.0) did not return 1.0\n");
            return 1;
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "unexpected exception: %s\n", e.what());
        return 1;
    }
    std::printf("package consumer: OK\n");
    return 0;
}
