// Love-Weber stress (Eq. 15): hand-computed configurations and closed forms.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "powdem/core/error.hpp"
#include "powdem/stress/love_weber.hpp"

using namespace powdem;

TEMPLATE_TEST_CASE("Love stress of two particles pressed along x equals l N / V by hand", "[stress]", float, double) {
    using T = TestType;
    // Two spheres 2 mm apart along x push each other with N = 10 N in a 1 cm^3 cell:
    // sigma_xx = l N / V = 2e-3 * 10 / 1e-6 = 2e4 Pa, every other component zero.
    LoveWeberStress<T> stress;
    const Vector3<T> n = Vector3<T>::UnitX();
    stress.add(T(2e-3) * n, T(10) * n);
    const Matrix3<T> s = stress.tensor(T(1e-6));
    const T tol = T(8) * std::numeric_limits<T>::epsilon() * T(2e4);  // a few roundings of one product
    INFO("sigma = \n" << s);
    REQUIRE(std::abs(s(0, 0) - T(2e4)) <= tol);
    REQUIRE(s.norm() - std::abs(s(0, 0)) <= tol);
    REQUIRE(std::abs(stress.mean_pressure(T(1e-6)) - T(2e4) / T(3)) <= tol);
}

TEMPLATE_TEST_CASE("Love stress of a compressed simple cubic lattice is N / d^2 on the diagonal", "[stress]", float,
                   double) {
    using T = TestType;
    // A simple cubic lattice of spacing d, 4x4x4 particles in a periodic cube of side 4d. Each
    // particle has 6 neighbours, each contact listed once (3 per particle), each pressed with N.
    // Closed form: sigma = N d / d^3 * I = N / d^2 * I (isotropic, compression positive).
    const T d = T(1e-4);
    const T force = T(0.25);
    const int m = 4;
    LoveWeberStress<T> stress;
    for (int p = 0; p < m * m * m; ++p) {
        for (int axis = 0; axis < 3; ++axis) {
            const Vector3<T> n = Vector3<T>::Unit(axis);
            stress.add(d * n, force * n);
        }
    }
    const T volume = std::pow(T(m) * d, 3);
    const Matrix3<T> s = stress.tensor(volume);
    const Matrix3<T> expected = Matrix3<T>::Identity() * (force / (d * d));
    // m^3 * 3 additions of equal terms: rounding grows with the count, 1e3 ulps is generous.
    const T tol = T(1e3) * std::numeric_limits<T>::epsilon() * expected(0, 0);
    INFO("sigma = \n" << s);
    REQUIRE((s - expected).cwiseAbs().maxCoeff() <= tol);
}

TEMPLATE_TEST_CASE("Love stress is symmetric when the particles are in moment equilibrium", "[stress]", float, double) {
    using T = TestType;
    // A particle squeezed between two diametrically opposite contacts that carry equal tangential
    // forces in opposite directions is in moment equilibrium (the two couples cancel); the Eq. 15
    // sum over the pair of contacts is then symmetric. One contact alone with T != 0 is not.
    const Vector3<T> n = Vector3<T>(1, 2, 2).normalized();
    const Vector3<T> t = Vector3<T>(2, -1, 0).normalized();
    const T l = T(3e-4), normal = T(5), tangential = T(0.4);
    LoveWeberStress<T> one;
    one.add(l * n, normal * n + tangential * t);
    const Matrix3<T> s1 = one.tensor(T(1e-9));
    INFO("one contact: \n" << s1);
    REQUIRE((s1 - s1.transpose()).norm() > T(0.1) * tangential * l / T(1e-9));

    // The balanced pair: a second contact on the opposite side of a particle, with the branch
    // vector reversed and the force reversed in its tangential part only relative to the branch.
    LoveWeberStress<T> balanced;
    balanced.add(l * n, normal * n + tangential * t);
    balanced.add(l * t, normal * t + tangential * n);  // the couple l t x (T n) cancels l n x (T t)
    const Matrix3<T> s2 = balanced.tensor(T(1e-9));
    const T tol = T(16) * std::numeric_limits<T>::epsilon() * s2.norm();  // rounding of 2 outer products
    INFO("balanced: \n" << s2);
    REQUIRE((s2 - s2.transpose()).norm() <= tol);
}

TEST_CASE("Love stress refuses a non-positive volume, naming it", "[stress]") {
    LoveWeberStress<double> stress;
    REQUIRE_THROWS_AS(stress.tensor(0.0), invalid_parameter);
    REQUIRE_THROWS_WITH(stress.tensor(-1.0), Catch::Contains("volume") && Catch::Contains("-1") && Catch::Contains("(0, +inf)"));
}
