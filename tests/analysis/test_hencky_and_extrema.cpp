// hencky_strain (the strain columns of history.csv) and QuasiStaticExtrema (the summary's
// quasi_static_worst).

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "powdem/analysis/hencky_strain.hpp"
#include "powdem/analysis/quasi_static_extrema.hpp"
#include "powdem/core/types.hpp"

using namespace powdem;

TEST_CASE("hencky_strain of a diagonal path is ln of the stretches; rotation-free shear is symmetric", "[analysis]") {
    // Proves: E_ii = ln(L_i / L_i0) for a cell stretched along its axes (any reference size),
    // and a pure rotation of the cell gives zero strain (the Lagrangian measure ignores it).
    const Matrix3<double> h0 = Vector3<double>(2e-3, 3e-3, 4e-3).asDiagonal();
    const Matrix3<double> h = Vector3<double>(2e-3 * 1.1, 3e-3 * 0.9, 4e-3 * 0.5).asDiagonal();
    const auto e = hencky_strain(h, h0);
    INFO("E = " << e[0] << " " << e[1] << " " << e[2] << " " << e[3] << " " << e[4] << " " << e[5]);
    // The eigen-decomposition of a diagonal matrix is exact up to a few ulps of the log.
    REQUIRE(e[0] == Approx(std::log(1.1)).epsilon(1e-12));
    REQUIRE(e[1] == Approx(std::log(0.9)).epsilon(1e-12));
    REQUIRE(e[2] == Approx(std::log(0.5)).epsilon(1e-12));
    REQUIRE(std::abs(e[3]) + std::abs(e[4]) + std::abs(e[5]) < 1e-15);

    const double a = 0.3;
    Matrix3<double> rotation;
    rotation << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
    const auto r = hencky_strain(rotation * h0, h0);
    for (double v : r) REQUIRE(std::abs(v) < 1e-14);  // F^T F = I up to rounding of cos^2 + sin^2
}

TEST_CASE("QuasiStaticExtrema keeps the maxima of finite indicators and counts every observation", "[analysis]") {
    QuasiStaticExtrema w;
    const double inf = std::numeric_limits<double>::infinity();
    w.add({0.02, 1e-4, 1e-5});
    w.add({0.01, 3e-4, inf});   // the inertial number at P = 0 is infinite: counted, not a maximum
    w.add({0.05, 2e-4, 4e-5});
    REQUIRE(w.observations == 3);
    REQUIRE(w.unbalanced_force_ratio == 0.05);
    REQUIRE(w.kinetic_energy_ratio == 3e-4);
    REQUIRE(w.inertial_number == 4e-5);
}
