// Homogeneous deformation of the cell by a velocity gradient and the affine motion of particles.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "powdem/cell/affine_deformation.hpp"
#include "powdem/cell/periodic_cell.hpp"

using powdem::DeformationScheme;
using powdem::Matrix3;
using powdem::PeriodicCell;
using powdem::Vector3;

namespace {

template <class T>
Matrix3<T> triclinic_cell() {
    Matrix3<T> h;
    h << T(3.0), T(0.6), T(0.4), T(0.1), T(2.5), T(0.5), T(-0.2), T(0.3), T(2.8);
    return h;
}

template <class T>
Matrix3<T> general_gradient() {
    Matrix3<T> l;
    l << T(-0.8), T(0.3), T(-0.1), T(0.2), T(0.5), T(0.4), T(-0.3), T(0.1), T(-0.9);
    return l;
}

}  // namespace

TEMPLATE_TEST_CASE("Diagonal velocity gradient: exact exponential edges and d ln V / dt = tr L", "[cell]",
                   float, double) {
    using T = TestType;
    const Matrix3<T> l = Vector3<T>(T(-0.3), T(0.1), T(-0.05)).asDiagonal();  // closed-die-like mixture
    const T dt = T(0.1);
    auto cell = PeriodicCell<T>::cuboid(T(2), T(3), T(4));
    REQUIRE(cell.apply_displacement_gradient(powdem::displacement_gradient_increment(l, dt)) ==
            powdem::CellStatus::ok);
    // expm1/exp of O(0.03) arguments are correctly rounded to ~1 ulp; the products add a few.
    const T tol = T(16) * std::numeric_limits<T>::epsilon();
    INFO("cell after one step\n" << cell.matrix());
    REQUIRE(cell.matrix()(0, 0) == Approx(T(2) * std::exp(T(-0.3) * dt)).epsilon(tol));
    REQUIRE(cell.matrix()(1, 1) == Approx(T(3) * std::exp(T(0.1) * dt)).epsilon(tol));
    REQUIRE(cell.matrix()(2, 2) == Approx(T(4) * std::exp(T(-0.05) * dt)).epsilon(tol));
    REQUIRE(cell.matrix()(0, 1) == T(0));  // a diagonal gradient keeps a cuboid a cuboid
    // ln(V1/V0) = tr(L) dt exactly for the exponential scheme; the computed ratio is within a few
    // ulps of 1, which ln passes on as a few eps absolute.
    REQUIRE(std::abs(std::log(cell.volume() / T(24)) - l.trace() * dt) <= tol);

    SECTION("forward Euler converges to the same volume rate at first order") {
        // Error of (V1/V0 - 1)/dt against tr L is O(dt): halving dt halves it (ratio 2 within the
        // next-order term, 10% at these step sizes).
        auto error = [&](T step) {
            auto c = PeriodicCell<double>::cuboid(2, 3, 4);
            const Matrix3<double> ld = l.template cast<double>();
            c.apply_displacement_gradient(
                powdem::displacement_gradient_increment(ld, double(step), DeformationScheme::forward_euler));
            return (c.volume() / 24.0 - 1.0) / double(step) - ld.trace();
        };
        const double e1 = error(T(0.02));
        const double e2 = error(T(0.01));
        INFO("errors " << e1 << ", " << e2);
        REQUIRE(std::abs(e1 / e2) == Approx(2.0).epsilon(0.1));
    }
}

TEMPLATE_TEST_CASE("Simple shear: both schemes give I + L dt, the volume is unchanged", "[cell]", float,
                   double) {
    using T = TestType;
    Matrix3<T> l = Matrix3<T>::Zero();
    l(0, 1) = T(0.7);  // v_x = gamma_dot y
    const T dt = T(0.25);
    const Matrix3<T> e_exp = powdem::displacement_gradient_increment(l, dt);
    const Matrix3<T> e_euler =
        powdem::displacement_gradient_increment(l, dt, DeformationScheme::forward_euler);
    INFO("exp increment\n" << e_exp);
    REQUIRE(e_exp == e_euler);  // L^2 = 0, the series stops after one term, exactly
    auto cell = PeriodicCell<T>::cube(T(2));
    const T v0 = cell.volume();
    REQUIRE(cell.apply_displacement_gradient(e_exp) == powdem::CellStatus::ok);
    REQUIRE(cell.matrix()(0, 1) == Approx(T(2) * T(0.7) * dt));  // shear strain gamma_dot dt
    REQUIRE(cell.volume() == Approx(v0).epsilon(T(8) * std::numeric_limits<T>::epsilon()));
}

TEMPLATE_TEST_CASE("General velocity gradient: exponential increment has det exp(tr L dt) and composes",
                   "[cell]", float, double) {
    using T = TestType;
    const Matrix3<T> l = general_gradient<T>();
    const T dt = T(0.5);
    const Matrix3<T> f = powdem::deformation_increment(l, dt);
    const Matrix3<T> f_half = powdem::deformation_increment(l, dt / 2);
    // exp(A) exp(-A) = I and exp(A) = exp(A/2)^2: a few ulps times the O(1) norm of F (several
    // squarings amplify rounding mildly).
    const T tol = T(64) * std::numeric_limits<T>::epsilon();
    INFO("F =\n" << f);
    REQUIRE((f * powdem::deformation_increment(l, -dt) - Matrix3<T>::Identity()).norm() <= tol);
    REQUIRE((f_half * f_half - f).norm() <= tol);
    REQUIRE(f.determinant() == Approx(std::exp(l.trace() * dt)).epsilon(tol));

    SECTION("agrees with many forward Euler steps in the limit") {
        // (I + A/n)^n -> exp(A) with error ~ |A|^2 / (2n): n = 4096 gives ~1e-4.
        Matrix3<double> product = Matrix3<double>::Identity();
        const Matrix3<double> a = (l * dt).template cast<double>();
        for (int k = 0; k < 4096; ++k) product = product + (a / 4096.0) * product;
        const Matrix3<double> fd =
            powdem::deformation_increment(Matrix3<double>(l.template cast<double>()), double(dt));
        REQUIRE((product - fd).norm() <= 2e-4);
    }
    SECTION("tiny increments are not rounded away against the identity") {
        // L dt = 1e-12 relative: 1 + 1e-12 keeps only 4 digits of the increment in double, while
        // E = expm1 keeps all of them.
        const Matrix3<double> tiny = general_gradient<double>() * 1e-12;
        const Matrix3<double> e = powdem::displacement_gradient_increment(tiny, 1.0);
        REQUIRE((e - tiny).norm() <= 1e-12 * 1e-10);  // second-order term ~1e-24 plus rounding
    }
}

TEMPLATE_TEST_CASE("Affine motion keeps fractional coordinates fixed and moves images with L H n", "[cell]",
                   float, double) {
    using T = TestType;
    for (const auto scheme : {DeformationScheme::exponential, DeformationScheme::forward_euler}) {
        PeriodicCell<T> cell(triclinic_cell<T>());
        std::mt19937 rng(5);
        std::uniform_real_distribution<double> unit(0.0, 1.0);
        std::vector<Vector3<T>> x(200);
        std::vector<Vector3<T>> s0(x.size());
        for (std::size_t i = 0; i < x.size(); ++i) {
            x[i] = cell.to_cartesian(Vector3<T>(T(unit(rng)), T(unit(rng)), T(unit(rng))));
            s0[i] = cell.to_fractional(x[i]);
        }
        const Matrix3<T> l = general_gradient<T>();
        const T dt = T(0.01);
        for (int step = 0; step < 50; ++step) {
            REQUIRE(powdem::deform(cell, std::span<Vector3<T>>(x), l, dt, scheme) == powdem::CellStatus::ok);
        }
        // 50 steps, each a couple of roundings of O(1) fractional coordinates.
        const T tol = T(50) * T(16) * std::numeric_limits<T>::epsilon();
        for (std::size_t i = 0; i < x.size(); ++i) {
            INFO("particle " << i << " scheme " << static_cast<int>(scheme));
            REQUIRE((cell.to_fractional(x[i]) - s0[i]).cwiseAbs().maxCoeff() <= tol);
        }
    }

    SECTION("an image shifted by H n moves with the extra velocity L H n") {
        PeriodicCell<T> cell(triclinic_cell<T>());
        const Matrix3<T> l = general_gradient<T>();
        const Vector3<T> x(T(0.4), T(1.1), T(2.0));
        const Eigen::Vector3i n(1, -1, 2);
        const Vector3<T> image = x + cell.lattice_vector(n);
        const T dt = T(1e-3);
        std::vector<Vector3<T>> moved{x};
        REQUIRE(powdem::deform(cell, std::span<Vector3<T>>(moved), l, dt) == powdem::CellStatus::ok);
        const Vector3<T> image_after = moved[0] + cell.lattice_vector(n);
        const Vector3<T> velocity = (image_after - image) / dt;
        const Vector3<T> expected =
            powdem::affine_velocity(l, x) + powdem::image_velocity(l, (image - x).eval());
        INFO("finite-difference velocity " << velocity.transpose() << ", expected " << expected.transpose());
        // The finite difference carries the second-order term |L| dt / 2 ~ 1e-3 relative, plus the
        // rounding of positions of magnitude ~10 (a few eps each) divided by dt.
        const T tol = T(2e-3) * expected.norm() + T(4) * std::numeric_limits<T>::epsilon() * T(10) / dt;
        REQUIRE((velocity - expected).norm() <= tol);
    }
}

TEMPLATE_TEST_CASE("A failed deformation reports a status and changes neither cell nor particles", "[cell]",
                   float, double) {
    using T = TestType;
    auto cell = PeriodicCell<T>::cube(T(2));
    std::vector<Vector3<T>> x{Vector3<T>(T(1), T(1), T(1))};
    Matrix3<T> bad = Matrix3<T>::Zero();
    bad(1, 2) = std::numeric_limits<T>::infinity();
    REQUIRE(powdem::deform(cell, std::span<Vector3<T>>(x), bad, T(1)) == powdem::CellStatus::non_finite);
    Matrix3<T> not_a_number = Matrix3<T>::Zero();  // NaN off the diagonal: the exponential's norm sees it
    not_a_number(2, 0) = std::numeric_limits<T>::quiet_NaN();
    REQUIRE(std::isnan(powdem::detail::max_abs_row_sum(not_a_number)));
    REQUIRE(powdem::deform(cell, std::span<Vector3<T>>(x), not_a_number, T(1)) == powdem::CellStatus::non_finite);
    // Forward Euler with L dt = -2 I inverts the cell: det(I - 2 I) = -1.
    const Matrix3<T> crush = Matrix3<T>::Identity() * T(-2);
    REQUIRE(powdem::deform(cell, std::span<Vector3<T>>(x), crush, T(1), DeformationScheme::forward_euler) ==
            powdem::CellStatus::non_positive_volume);
    REQUIRE(cell.volume() == T(8));
    REQUIRE(x[0] == Vector3<T>(T(1), T(1), T(1)));
    // The exponential scheme cannot invert a cell: the same gradient shrinks it by e^-6.
    REQUIRE(powdem::deform(cell, std::span<Vector3<T>>(x), crush, T(1)) == powdem::CellStatus::ok);
    REQUIRE(cell.volume() == Approx(T(8) * std::exp(T(-6))));
    REQUIRE(std::string(powdem::to_string(powdem::CellStatus::non_finite)).find("finite") !=
            std::string::npos);
}
