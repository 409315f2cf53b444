// PeriodicCell: validation, volume, fractional coordinates, wrapping, minimum image (against an
// explicit search over lattice images) and the cutoff a cell can host.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <Eigen/Geometry>

#include "powdem/cell/periodic_cell.hpp"

using powdem::Matrix3;
using powdem::PeriodicCell;
using powdem::Vector3;

namespace {

// Columns are the edge vectors.
template <class T>
Matrix3<T> make_matrix(std::initializer_list<std::initializer_list<double>> rows) {
    Matrix3<T> h;
    int r = 0;
    for (const auto& row : rows) {
        int c = 0;
        for (const double v : row) h(r, c++) = static_cast<T>(v);
        ++r;
    }
    return h;
}

// A cube, a simple-shear cell, a general triclinic cell and a strongly skewed one whose edges are
// far from orthogonal (the case where naive rounding is not the minimum image).
template <class T>
std::vector<Matrix3<T>> test_cells() {
    return {
        make_matrix<T>({{2, 0, 0}, {0, 2, 0}, {0, 0, 2}}),
        make_matrix<T>({{3, 1.8, 0}, {0, 3, 0}, {0, 0, 3}}),
        make_matrix<T>({{2.0, 0.6, 0.4}, {0.1, 2.5, 0.5}, {-0.2, 0.3, 3.0}}),
        make_matrix<T>({{1, 2.7, 2.4}, {0, 1, 2.6}, {0, 0, 1}}),
    };
}

// Shortest dx + H n by enumeration of n in [-reach, reach]^3, independent of the class's search.
template <class T>
Vector3<T> enumerated_minimum_image(const Matrix3<T>& h, const Vector3<T>& dx, int reach) {
    Vector3<T> best = dx;
    for (int a = -reach; a <= reach; ++a)
        for (int b = -reach; b <= reach; ++b)
            for (int c = -reach; c <= reach; ++c) {
                const Vector3<T> v = dx + h * Vector3<T>(T(a), T(b), T(c));
                if (v.squaredNorm() < best.squaredNorm()) best = v;
            }
    return best;
}

template <class T>
bool is_integer_vector(const Vector3<T>& v, T tolerance) {
    for (int k = 0; k < 3; ++k) {
        if (std::abs(v[k] - std::round(v[k])) > tolerance) return false;
    }
    return true;
}

}  // namespace

TEST_CASE("PeriodicCell rejects a non-finite or non-right-handed cell matrix with a message", "[cell]") {
    Matrix3<double> left_handed = Matrix3<double>::Identity();
    left_handed(2, 2) = -1.0;
    try {
        PeriodicCell<double> cell(left_handed);
        FAIL("a left-handed cell was accepted");
    } catch (const powdem::invalid_parameter& e) {
        const std::string message = e.what();
        INFO(message);
        REQUIRE(message.find("det(cell_matrix) = -1") != std::string::npos);
        REQUIRE(message.find("(0, +inf)") != std::string::npos);
    }

    Matrix3<double> singular = Matrix3<double>::Identity();
    singular.col(2) = singular.col(0);
    REQUIRE_THROWS_AS(PeriodicCell<double>(singular), powdem::invalid_parameter);

    Matrix3<double> not_finite = Matrix3<double>::Identity();
    not_finite(0, 1) = std::numeric_limits<double>::quiet_NaN();
    try {
        PeriodicCell<double> cell(not_finite);
        FAIL("a NaN entry was accepted");
    } catch (const powdem::invalid_parameter& e) {
        const std::string message = e.what();
        INFO(message);
        REQUIRE(message.find("cell_matrix(0,1) = nan") != std::string::npos);
    }

    REQUIRE_THROWS_WITH(PeriodicCell<double>::cuboid(1.0, -2.0, 1.0),
                        Catch::Contains("length_y = -2") && Catch::Contains("(0, +inf)"));

    SECTION("set_matrix reports instead of throwing and leaves the cell unchanged") {
        auto cell = PeriodicCell<double>::cube(2.0);
        REQUIRE(cell.set_matrix(left_handed) == powdem::CellStatus::non_positive_volume);
        REQUIRE(cell.set_matrix(not_finite) == powdem::CellStatus::non_finite);
        REQUIRE(cell.volume() == 8.0);
    }
}

TEMPLATE_TEST_CASE("PeriodicCell volume, perpendicular widths and fractional round trip", "[cell]", float,
                   double) {
    using T = TestType;
    // A few ulps of the O(1) entries: each quantity is a short chain of products and sums.
    const T tol = T(64) * std::numeric_limits<T>::epsilon();
    for (const Matrix3<T>& h : test_cells<T>()) {
        const PeriodicCell<T> cell(h);
        const Vector3<T> a = h.col(0), b = h.col(1), c = h.col(2);
        const T triple = a.dot(b.cross(c));
        INFO("cell matrix\n" << h);
        REQUIRE(cell.volume() == Approx(triple).epsilon(tol));
        // Width across the faces spanned by the other two edges: V / |area|.
        REQUIRE(cell.perpendicular_widths()[0] == Approx(triple / b.cross(c).norm()).epsilon(tol));
        REQUIRE(cell.perpendicular_widths()[1] == Approx(triple / c.cross(a).norm()).epsilon(tol));
        REQUIRE(cell.perpendicular_widths()[2] == Approx(triple / a.cross(b).norm()).epsilon(tol));
        REQUIRE(cell.max_cutoff() == Approx(cell.perpendicular_widths().minCoeff() / 2).epsilon(tol));

        const Vector3<T> x(T(0.3), T(-1.7), T(2.9));
        const Vector3<T> back = cell.to_cartesian(cell.to_fractional(x));
        REQUIRE((back - x).norm() <= tol * T(10));  // |x| ~ 3.4, relative tol
        REQUIRE((cell.to_cartesian(Vector3<T>::UnitY()) - b).norm() == T(0));
    }
    auto box = PeriodicCell<T>::cuboid(T(2), T(3), T(5));
    REQUIRE(box.volume() == T(30));  // exact in binary floating point
    // 1 / |1/3| need not round back to 3 exactly.
    REQUIRE((box.perpendicular_widths() - Vector3<T>(T(2), T(3), T(5))).norm() <= tol * T(5));
}

TEMPLATE_TEST_CASE("PeriodicCell wrap maps a point into the primary cell by a lattice vector", "[cell]",
                   float, double) {
    using T = TestType;
    std::mt19937 rng(12);
    std::uniform_real_distribution<double> far(-20.0, 20.0);
    for (const Matrix3<T>& h : test_cells<T>()) {
        const PeriodicCell<T> cell(h);
        for (int trial = 0; trial < 500; ++trial) {
            const Vector3<T> x(T(far(rng)), T(far(rng)), T(far(rng)));
            const Vector3<T> s = cell.wrapped_fractional(x);
            INFO("x = " << x.transpose() << ", wrapped fractional = " << s.transpose());
            REQUIRE((s.array() >= T(0)).all());
            REQUIRE((s.array() < T(1)).all());
            // The shift must be an integer combination of the edges, to the rounding of fractional
            // coordinates as large as |n| (up to ~100 in the skewed cell): a few ulps of |n|.
            const Vector3<T> n = cell.to_fractional(x - cell.wrap(x));
            const T magnitude = T(1) + n.cwiseAbs().maxCoeff();
            REQUIRE(is_integer_vector(n, magnitude * T(64) * std::numeric_limits<T>::epsilon()));
        }
    }
    SECTION("a point a hair below a face wraps to the far side, not to 1") {
        const auto cell = PeriodicCell<T>::cube(T(1));
        const Vector3<T> s =
            cell.wrapped_fractional(Vector3<T>(-std::numeric_limits<T>::denorm_min(), T(0), T(0)));
        INFO("s = " << s.transpose());
        REQUIRE(s[0] < T(1));
    }
}

TEMPLATE_TEST_CASE("PeriodicCell minimum_image is the shortest of all lattice images", "[cell]", float,
                   double) {
    using T = TestType;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> spread(-6.0, 6.0);
    for (const Matrix3<T>& h : test_cells<T>()) {
        const PeriodicCell<T> cell(h);
        // reach 8 covers every image that can be shorter for these cells (edges <= 4, |dx| <= 11).
        const int reach = 8;
        for (int trial = 0; trial < 300; ++trial) {
            const Vector3<T> dx(T(spread(rng)), T(spread(rng)), T(spread(rng)));
            const Vector3<T> image = cell.minimum_image(dx);
            const Vector3<T> reference = enumerated_minimum_image(h, dx, reach);
            INFO("cell\n"
                 << h << "\ndx = " << dx.transpose() << "\nminimum_image = " << image.transpose()
                 << "\nenumerated = " << reference.transpose());
            // Lengths agree to rounding of the O(10) inputs; the vectors may differ on exact ties.
            REQUIRE(image.norm() <= reference.norm() + T(10) * T(64) * std::numeric_limits<T>::epsilon());
            const Vector3<T> shift = image - dx;
            REQUIRE(is_integer_vector(cell.to_fractional(shift),
                                      T(10) * T(64) * std::numeric_limits<T>::epsilon()));
            const Eigen::Vector3i n = cell.minimum_image_shift(dx);
            REQUIRE((dx + cell.lattice_vector(n) - image).norm() == T(0));
        }
    }
}

TEMPLATE_TEST_CASE("PeriodicCell rounded_image is exact below half the smallest width and can fail above it",
                   "[cell]", float, double) {
    using T = TestType;
    std::mt19937 rng(3);
    const PeriodicCell<T> skewed(test_cells<T>()[3]);
    const T half_width = skewed.max_cutoff();
    INFO("perpendicular widths " << skewed.perpendicular_widths().transpose());

    // The guarantee: a separation shorter than w_min / 2, disguised by a lattice vector, is
    // recovered by rounding alone.
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    std::uniform_int_distribution<int> shift(-3, 3);
    for (int trial = 0; trial < 2000; ++trial) {
        Vector3<T> r(T(unit(rng)), T(unit(rng)), T(unit(rng)));
        r *= T(0.999) * half_width / std::max(r.norm(), T(1));
        const Eigen::Vector3i n(shift(rng), shift(rng), shift(rng));
        const Vector3<T> dx = r + skewed.lattice_vector(n);
        INFO("r = " << r.transpose() << ", n = " << n.transpose());
        // dx ~ 20 carries float rounding of ~1e-6 into the recovered r.
        REQUIRE((skewed.rounded_image(dx) - r).norm() <= T(20) * T(16) * std::numeric_limits<T>::epsilon());
    }

    // The pitfall: for longer separations naive rounding is often not the minimum image here.
    std::uniform_real_distribution<double> spread(-5.0, 5.0);
    int rounded_not_shortest = 0;
    const int trials = 2000;
    for (int trial = 0; trial < trials; ++trial) {
        const Vector3<T> dx(T(spread(rng)), T(spread(rng)), T(spread(rng)));
        // Longer by more than rounding (a relative 1e-3 is far above float precision).
        if (skewed.rounded_image(dx).norm() > skewed.minimum_image(dx).norm() * T(1.001))
            ++rounded_not_shortest;
    }
    INFO("rounded image longer than the minimum image in " << rounded_not_shortest << " of " << trials);
    REQUIRE(rounded_not_shortest > trials / 10);
}

TEMPLATE_TEST_CASE("PeriodicCell rejects a cutoff too large for the cell, naming values and widths", "[cell]",
                   float, double) {
    using T = TestType;
    const auto cell = PeriodicCell<T>::cuboid(T(4), T(6), T(8));  // w_min / 2 = 2
    REQUIRE(cell.fits(T(1.99)));
    REQUIRE_FALSE(cell.fits(T(2)));  // strict: two images would be at the cutoff
    REQUIRE_FALSE(cell.fits(T(-1)));
    REQUIRE_FALSE(cell.fits(std::numeric_limits<T>::quiet_NaN()));
    REQUIRE_NOTHROW(cell.require_cutoff(T(1.5)));
    try {
        cell.require_cutoff(T(2.5), "interaction_cutoff");
        FAIL("a cutoff of 2.5 was accepted in a cell of smallest width 4");
    } catch (const powdem::invalid_parameter& e) {
        const std::string message = e.what();
        INFO(message);
        REQUIRE(message.find("interaction_cutoff = 2.5") != std::string::npos);
        REQUIRE(message.find("[0, 2)") != std::string::npos);
        REQUIRE(message.find("widths = 4, 6, 8") != std::string::npos);
    }
    SECTION("a sheared cell is narrower than its edges") {
        Matrix3<T> h = Matrix3<T>::Identity() * T(4);
        h(0, 1) = T(4);  // shear strain 1: the faces spanned by edges 1 and 2 come to 4 / sqrt(2)
        const PeriodicCell<T> sheared(h);
        INFO("widths " << sheared.perpendicular_widths().transpose());
        REQUIRE(sheared.fits(T(1.4)));
        REQUIRE_FALSE(sheared.fits(T(1.42)));  // 2 / sqrt(2) = 1.414
    }
}

TEMPLATE_TEST_CASE("round_to_integer is nearbyint in the default rounding mode", "[cell]", float, double) {
    using T = TestType;
    using powdem::detail::round_to_integer;
    std::mt19937 rng(17);
    std::uniform_real_distribution<T> wide(T(-1e6), T(1e6));
    std::uniform_real_distribution<T> narrow(T(-3), T(3));
    for (int k = 0; k < 20000; ++k) {
        const T s = (k % 2 == 0) ? wide(rng) : narrow(rng);
        INFO("s = " << s);
        REQUIRE(round_to_integer(s) == std::nearbyint(s));
    }
    // Ties go to even, as nearbyint's default mode; signed zeros keep no sign (either is an integer).
    for (const T s : {T(0.5), T(1.5), T(2.5), T(-0.5), T(-1.5), T(-2.5), T(0), T(-0.0)}) {
        INFO("s = " << s);
        REQUIRE(round_to_integer(s) == std::nearbyint(s));
    }
    // The largest values rounded, and beyond them the value itself (integral there, or within 1/2).
    const T edge = std::ldexp(T(1), std::numeric_limits<T>::digits - 2);
    REQUIRE(round_to_integer(std::nextafter(edge, T(0))) == std::nearbyint(std::nextafter(edge, T(0))));
    REQUIRE(round_to_integer(-std::nextafter(edge, T(0))) == std::nearbyint(-std::nextafter(edge, T(0))));
    REQUIRE(round_to_integer(T(4) * edge + T(4)) == T(4) * edge + T(4));
    REQUIRE(round_to_integer(std::numeric_limits<T>::infinity()) == std::numeric_limits<T>::infinity());
    REQUIRE(std::isnan(round_to_integer(std::numeric_limits<T>::quiet_NaN())));
}
