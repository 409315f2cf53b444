// VerletList against the N^2 brute force: fresh builds on every configuration, then many steps of
// random motion and cell deformation during which the skin criterion must never miss an
// interacting pair, and each rebuild must again equal the brute force.

#include <catch2/catch.hpp>

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "powdem/cell/affine_deformation.hpp"
#include "powdem/neighbour/brute_force_pairs.hpp"
#include "powdem/neighbour/for_each_pair.hpp"
#include "powdem/neighbour/verlet_list.hpp"
#include "scenes.hpp"

using powdem::IndexPair;
using powdem::Matrix3;
using powdem::NeighbourStatus;
using powdem::PeriodicCell;
using powdem::Vector3;
using powdem::VerletList;
using powdem_test::Scene;

namespace {

// Pairs of `wanted` missing from `listed` (both sorted).
std::vector<IndexPair> missing(const std::vector<IndexPair>& wanted, const std::vector<IndexPair>& listed) {
    std::vector<IndexPair> out;
    std::set_difference(wanted.begin(), wanted.end(), listed.begin(), listed.end(), std::back_inserter(out));
    return out;
}

std::string describe(const std::vector<IndexPair>& pairs) {
    std::string s;
    for (std::size_t k = 0; k < std::min<std::size_t>(pairs.size(), 5); ++k) {
        s += "(" + std::to_string(pairs[k].first) + "," + std::to_string(pairs[k].second) + ") ";
    }
    return s + (pairs.size() > 5 ? "..." : "");
}

template <class T>
void require_well_formed(const VerletList<T>& list) {
    const auto offsets = list.offsets();
    REQUIRE(offsets.front() == 0);
    REQUIRE(offsets.back() == list.num_pairs());
    for (std::size_t i = 0; i + 1 < offsets.size(); ++i) {
        const auto row = list.neighbours_of(i);
        INFO("row " << i);
        REQUIRE(std::is_sorted(row.begin(), row.end()));
        REQUIRE(std::adjacent_find(row.begin(), row.end()) == row.end());
        REQUIRE(std::all_of(row.begin(), row.end(), [&](auto j) { return j > i; }));
    }
}

}  // namespace

TEMPLATE_TEST_CASE("Verlet list equals brute force right after a build on every configuration", "[neighbour]",
                   float, double) {
    using T = TestType;
    for (const T range : {T(0), T(0.15)}) {
        for (const Scene<T>& scene : powdem_test::standard_scenes<T>()) {
            VerletList<T> list(T(0.2), range);
            const auto update = list.update(scene.cell, scene.x(), scene.r());
            INFO(scene.name << ", interaction_range = " << range << ", bins "
                            << list.bin_counts().transpose());
            REQUIRE(update.status == NeighbourStatus::ok);
            REQUIRE(update.rebuilt);
            require_well_formed(list);
            const auto reference =
                powdem::brute_force_pairs(scene.cell, scene.x(), scene.r(), range + T(0.2));
            const auto listed = powdem::collect_pairs(list);
            INFO("brute force " << reference.size() << " pairs, list " << listed.size() << "; missing "
                                << describe(missing(reference, listed)) << "; extra "
                                << describe(missing(listed, reference)));
            REQUIRE(listed == reference);
            REQUIRE(!reference.empty());
            if (scene.name.starts_with("few bins")) {
                REQUIRE(list.bin_counts() == Eigen::Vector3i(2, 2, 2));
            }
            if (scene.name.starts_with("mixed bins")) {
                REQUIRE(list.bin_counts()[0] == 2);
                REQUIRE(list.bin_counts()[1] >= 3);
            }
        }
    }
}

namespace {

struct Motion {
    const char* name;
    Matrix3<double> velocity_gradient;  // per unit step
    double jitter;                      // random displacement per step and component
};

std::vector<Motion> motions() {
    Matrix3<double> general;
    general << -0.6, 0.3, -0.1, 0.2, 0.4, 0.5, -0.3, 0.1, -0.8;
    Matrix3<double> shear = Matrix3<double>::Zero();
    shear(0, 1) = 4e-3;
    Matrix3<double> pure_shear = Matrix3<double>::Zero();
    pure_shear(0, 0) = 3e-3;
    pure_shear(1, 1) = -3e-3;
    // The last two deform fast with little random motion, so that rebuilds are driven by the cell
    // deformation term of the criterion (dropping that term makes them miss pairs).
    return {
        {"random motion, fixed cell", Matrix3<double>::Zero(), 0.02},
        {"isostatic compaction + random motion", Matrix3<double>::Identity() * -1e-3, 0.01},
        {"simple shear + random motion", shear, 0.01},
        {"general gradient + random motion", general * 2e-3, 0.01},
        {"fast pure shear, little random motion", pure_shear, 0.002},
        {"fast simple shear, little random motion", shear * 2.5, 0.002},
    };
}

}  // namespace

TEMPLATE_TEST_CASE("Verlet list never misses an interacting pair across rebuilds, motion and deformation",
                   "[neighbour]", float, double) {
    using T = TestType;
    const T skin = T(0.25);
    const T range = T(0.1);
    const int steps = 50;
    const std::vector<std::string> picked{"random dense", "fcc",      "polydisperse",
                                          "sheared",      "few bins", "mixed bins"};
    // 0.3: one to two hundred particles keep the two brute-force searches per step cheap.
    for (const Scene<T>& scene : powdem_test::standard_scenes<T>(0.3)) {
        if (std::none_of(picked.begin(), picked.end(),
                         [&](const auto& p) { return scene.name.starts_with(p); })) {
            continue;
        }
        for (const Motion& motion : motions()) {
            Scene<T> s = scene;
            VerletList<T> list(skin, range);
            std::mt19937 rng(11);
            std::uniform_real_distribution<double> jitter(-motion.jitter, motion.jitter);
            const Matrix3<T> l = motion.velocity_gradient.cast<T>();
            int rebuilds = 0;
            for (int step = 0; step <= steps; ++step) {
                if (step > 0) {
                    for (auto& x : s.positions)
                        x += Vector3<T>(T(jitter(rng)), T(jitter(rng)), T(jitter(rng)));
                    REQUIRE(powdem::deform(s.cell, std::span<Vector3<T>>(s.positions), l, T(1)) ==
                            powdem::CellStatus::ok);
                    if (step % 10 == 0) {
                        for (auto& x : s.positions) x = s.cell.wrap(x);  // re-imaging is not motion
                    }
                }
                const auto update = list.update(s.cell, s.x(), s.r());
                INFO(scene.name << " / " << motion.name << ", step " << step << ", bins "
                                << list.bin_counts().transpose());
                REQUIRE(update.status == NeighbourStatus::ok);
                const auto listed = powdem::collect_pairs(list);
                if (update.rebuilt) {
                    ++rebuilds;
                    REQUIRE(listed == powdem::brute_force_pairs(s.cell, s.x(), s.r(), range + skin));
                } else {
                    INFO("displacement bound " << list.displacement_bound(s.cell, s.x()) << " <= skin "
                                               << skin);
                    REQUIRE(list.displacement_bound(s.cell, s.x()) <= skin);
                }
                // The safety property: every pair interacting now is listed.
                const auto interacting = powdem::brute_force_pairs(s.cell, s.x(), s.r(), range);
                const auto lost = missing(interacting, listed);
                INFO("interacting pairs missing from the list: " << describe(lost));
                REQUIRE(lost.empty());
            }
            INFO(scene.name << " / " << motion.name << ": " << rebuilds << " builds in " << steps
                            << " steps");
            REQUIRE(rebuilds >= 2);          // the motion is large enough to need rebuilds ...
            REQUIRE(rebuilds <= steps / 3);  // ... but the skin saves most of them
        }
    }
}

TEMPLATE_TEST_CASE("Pure affine compression rebuilds only when the cell strain eats the skin", "[neighbour]",
                   float, double) {
    using T = TestType;
    Scene<T> s = powdem_test::random_scene<T>("dense", 21, 300, 0.9, 1.0, 1.0, powdem_test::cube_shape());
    const T skin = T(0.2);
    VerletList<T> list(skin);
    REQUIRE(list.update(s.cell, s.x(), s.r()).rebuilt);
    const double rate = 1e-3;  // strain per step
    const Matrix3<T> l = Matrix3<T>::Identity() * T(-rate);
    // With u = 0 the bound is (e^(rate k) - 1) c_max: the first rebuild is due at this step.
    const double c_max = 2.0;
    const int predicted = static_cast<int>(std::ceil(std::log(1.0 + double(skin) / c_max) / rate));
    int first_rebuild = -1;
    const Vector3<T> far_corner = s.cell.to_cartesian(Vector3<T>(T(0.99), T(0.99), T(0.99)));
    for (int step = 1; step <= predicted + 5 && first_rebuild < 0; ++step) {
        REQUIRE(powdem::deform(s.cell, std::span<Vector3<T>>(s.positions), l, T(1)) ==
                powdem::CellStatus::ok);
        const auto update = list.update(s.cell, s.x(), s.r());
        REQUIRE(update.status == NeighbourStatus::ok);
        if (update.rebuilt) first_rebuild = step;
        const auto lost =
            missing(powdem::brute_force_pairs(s.cell, s.x(), s.r(), T(0)), powdem::collect_pairs(list));
        INFO("step " << step << ": missing " << describe(lost));
        REQUIRE(lost.empty());
    }
    // A Cartesian displacement criterion would have rebuilt long before: the far corner of the
    // cell moves by rate * |x| ~ 0.02 per step, more than skin/2 within 10 steps.
    INFO("corner moves " << rate * far_corner.norm() << " per step; predicted first rebuild at step "
                         << predicted << ", observed " << first_rebuild);
    REQUIRE(rate * far_corner.norm() * 10 > skin / 2);
    // One step either way: the rounding allowance and float accumulation of the strain.
    REQUIRE(std::abs(first_rebuild - predicted) <= 1);
}

TEMPLATE_TEST_CASE("Displacement bound: two largest displacements, lattice shifts ignored", "[neighbour]",
                   float, double) {
    using T = TestType;
    Scene<T> s =
        powdem_test::random_scene<T>("dilute", 31, 300, 0.4, 1.0, 1.0, powdem_test::triclinic_shape());
    const T skin = T(0.2);
    VerletList<T> list(skin);
    REQUIRE(list.update(s.cell, s.x(), s.r()).rebuilt);
    // Bound values are sums of O(0.1) displacements in a cell of size ~14: rounding is ~eps * 14.
    const T tol = T(64) * std::numeric_limits<T>::epsilon() * T(14);

    SECTION("moving every particle by lattice vectors changes nothing") {
        std::mt19937 rng(2);
        std::uniform_int_distribution<int> n(-2, 2);
        for (auto& x : s.positions) x += s.cell.lattice_vector(Eigen::Vector3i(n(rng), n(rng), n(rng)));
        INFO("bound " << list.displacement_bound(s.cell, s.x()));
        REQUIRE(list.displacement_bound(s.cell, s.x()) <= tol * 4);
        REQUIRE_FALSE(list.update(s.cell, s.x(), s.r()).rebuilt);
    }
    SECTION("one particle alone may use almost the whole skin") {
        s.positions[7] += Vector3<T>(T(0.19), T(0), T(0));
        REQUIRE(list.displacement_bound(s.cell, s.x()) == Approx(0.19).margin(tol));
        REQUIRE_FALSE(list.update(s.cell, s.x(), s.r()).rebuilt);
    }
    SECTION("two particles moving 0.11 each exceed the skin together") {
        s.positions[3] += Vector3<T>(T(0), T(0.11), T(0));
        s.positions[9] += Vector3<T>(T(0), T(0), T(-0.11));
        REQUIRE(list.displacement_bound(s.cell, s.x()) == Approx(0.22).margin(tol));
        REQUIRE(list.update(s.cell, s.x(), s.r()).rebuilt);
    }
}

TEMPLATE_TEST_CASE("Displacement bound: the two largest of every particle's displacement, any block or tail",
                   "[neighbour]", float, double) {
    using T = TestType;
    // 2501 particles: two full blocks of 1024, a last one whose batches of eight end in a tail of 5.
    Scene<T> s = powdem_test::random_scene<T>("dilute", 37, 2501, 0.3, 1.0, 1.0, powdem_test::triclinic_shape());
    VerletList<T> list(T(0.2));
    REQUIRE(list.update(s.cell, s.x(), s.r()).rebuilt);
    const std::vector<Vector3<T>> built = s.positions;
    std::mt19937 rng(5);
    std::uniform_real_distribution<T> step(T(-0.02), T(0.02));
    std::uniform_int_distribution<int> shift(-1, 1);
    for (auto& x : s.positions) {
        x += Vector3<T>(step(rng), step(rng), step(rng)) + s.cell.lattice_vector(Eigen::Vector3i(shift(rng), shift(rng), shift(rng)));
    }
    // The reference: each particle's displacement from its built position, to its nearest lattice
    // image by an explicit search over the 27 shifts, then the two largest (the cell did not deform).
    std::vector<T> u;
    for (std::size_t i = 0; i < s.positions.size(); ++i) {
        T best = std::numeric_limits<T>::infinity();
        for (int a = -2; a <= 2; ++a)
            for (int b = -2; b <= 2; ++b)
                for (int c = -2; c <= 2; ++c)
                    best = std::min(best, (s.positions[i] - built[i] - s.cell.lattice_vector(Eigen::Vector3i(a, b, c))).norm());
        u.push_back(best);
    }
    for (const std::size_t moved : {std::size_t(1500), std::size_t(2499)}) {  // the largest, in a batch and in the tail
        s.positions[moved] += Vector3<T>(T(0.05), T(0), T(0));
        u[moved] = (s.positions[moved] - built[moved]).norm();
        for (int a = -1; a <= 1; ++a)
            for (int b = -1; b <= 1; ++b)
                for (int c = -1; c <= 1; ++c)
                    u[moved] = std::min(u[moved], (s.positions[moved] - built[moved] - s.cell.lattice_vector(Eigen::Vector3i(a, b, c))).norm());
    }
    std::sort(u.begin(), u.end(), std::greater<T>());
    // Displacements of ~0.05 in a cell of edge ~33, reached through reduced coordinates: a few
    // ulps of the cell size per coordinate, with room.
    const T tol = T(256) * std::numeric_limits<T>::epsilon() * T(40);
    INFO("reference " << u[0] << " + " << u[1] << ", bound " << list.displacement_bound(s.cell, s.x()));
    REQUIRE(list.displacement_bound(s.cell, s.x()) == Approx(u[0] + u[1]).margin(tol));
    REQUIRE(list.displacement_bound(s.cell, s.x(), 2) == list.displacement_bound(s.cell, s.x()));

    SECTION("a non-finite position in a batch or in the tail makes the bound NaN") {
        for (const std::size_t bad : {std::size_t(17), std::size_t(2500)}) {
            for (const T value : {std::numeric_limits<T>::quiet_NaN(), std::numeric_limits<T>::infinity()}) {
                Scene<T> broken = s;
                broken.positions[bad][1] = value;
                INFO("particle " << bad << " at " << value);
                REQUIRE(std::isnan(list.displacement_bound(broken.cell, broken.x())));
                const auto update = list.update(broken.cell, broken.x(), broken.r());
                REQUIRE(update.status == NeighbourStatus::non_finite_position);
                REQUIRE(update.particle == bad);
            }
        }
    }
}

TEST_CASE("Verlet list reports bad input through a status and keeps its previous state", "[neighbour]") {
    auto scene =
        powdem_test::random_scene<double>("dilute", 41, 100, 0.3, 1.0, 1.0, powdem_test::cube_shape());
    VerletList<double> list(0.2);
    REQUIRE(list.update(scene.cell, scene.x(), scene.r()).rebuilt);
    const std::size_t pairs = list.num_pairs();
    const auto builds = list.build_count();

    SECTION("non-finite position names the particle") {
        scene.positions[42][1] = std::numeric_limits<double>::quiet_NaN();
        const auto update = list.update(scene.cell, scene.x(), scene.r());
        REQUIRE(update.status == NeighbourStatus::non_finite_position);
        REQUIRE(update.particle == 42);
        REQUIRE(list.build(scene.cell, scene.x(), scene.r()).particle == 42);
    }
    SECTION("negative radius names the particle") {
        scene.radii[17] = -1.0;
        const auto update = list.build(scene.cell, scene.x(), scene.r());
        REQUIRE(update.status == NeighbourStatus::invalid_radius);
        REQUIRE(update.particle == 17);
    }
    SECTION("sizes must agree") {
        scene.radii.pop_back();
        REQUIRE(list.update(scene.cell, scene.x(), scene.r()).status == NeighbourStatus::size_mismatch);
    }
    SECTION("a cell squeezed below twice the cutoff is refused") {
        // Compress until 2 r + skin = 2.2 no longer fits in half the width.
        const double width = scene.cell.min_perpendicular_width();
        const double factor = 4.3 / width;
        REQUIRE(scene.cell.apply_displacement_gradient(Matrix3<double>::Identity() * (factor - 1.0)) ==
                powdem::CellStatus::ok);
        const auto update = list.update(scene.cell, scene.x(), scene.r());
        REQUIRE(update.status == NeighbourStatus::cell_too_small);
        REQUIRE(std::string(powdem::to_string(update.status)).find("cell") != std::string::npos);
    }
    REQUIRE(list.num_pairs() == pairs);
    REQUIRE(list.build_count() == builds);
}

TEST_CASE("Verlet list validates skin and interaction range at construction", "[neighbour]") {
    REQUIRE_THROWS_WITH(VerletList<double>(-0.1),
                        Catch::Contains("skin = -0.1") && Catch::Contains("[0, +inf)"));
    REQUIRE_THROWS_WITH(VerletList<double>(0.1, std::numeric_limits<double>::quiet_NaN()),
                        Catch::Contains("interaction_range = nan"));
    REQUIRE_NOTHROW(VerletList<float>(0.0f));
}

TEST_CASE("A Verlet list with zero skin rebuilds whenever anything moves", "[neighbour]") {
    auto scene =
        powdem_test::random_scene<double>("dilute", 51, 100, 0.3, 1.0, 1.0, powdem_test::cube_shape());
    VerletList<double> list(0.0);
    REQUIRE(list.update(scene.cell, scene.x(), scene.r()).rebuilt);
    scene.positions[0][0] += 1e-9;
    REQUIRE(list.update(scene.cell, scene.x(), scene.r()).rebuilt);
    REQUIRE(powdem::collect_pairs(list) == powdem::brute_force_pairs(scene.cell, scene.x(), scene.r(), 0.0));
}

TEMPLATE_TEST_CASE("for_each_pair and for_each_pair_entry visit every listed pair once, in entry order",
                   "[neighbour]", float, double) {
    using T = TestType;
    const auto scene = powdem_test::standard_scenes<T>()[3];  // polydisperse
    VerletList<T> list(T(0.2));
    REQUIRE(list.update(scene.cell, scene.x(), scene.r()).status == NeighbourStatus::ok);
    const auto pairs = powdem::collect_pairs(list);
    std::size_t expected_entry = 0;
    bool in_order = true;
    powdem::for_each_pair_entry(list, [&](std::size_t i, std::size_t j, std::size_t entry) {
        in_order = in_order && entry == expected_entry && pairs[entry].first == i && pairs[entry].second == j;
        ++expected_entry;
    });
    REQUIRE(in_order);
    REQUIRE(expected_entry == list.num_pairs());

    // The kernel sees indices only, so it runs unchanged over a hand-made CSR list.
    struct TinyList {
        std::vector<std::size_t> o{0, 2, 3, 3};
        std::vector<std::uint32_t> n{1, 2, 2};
        std::span<const std::size_t> offsets() const { return o; }
        std::span<const std::uint32_t> neighbours() const { return n; }
    };
    std::vector<IndexPair> seen;
    powdem::for_each_pair(TinyList{}, [&](std::size_t i, std::size_t j) {
        seen.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
    });
    REQUIRE(seen == std::vector<IndexPair>{{0, 1}, {0, 2}, {1, 2}});
}

TEMPLATE_TEST_CASE("Under affine shear the rebuild bound lies between the exact spectral norm and twice its excess",
                   "[neighbour]", float, double) {
    // displacement_bound with u = 0 is (g - 1) c_max, g an upper bound of ||F^-1||_2. Its
    // reference here is ||F^-1||_2 from a singular value decomposition; the list's own bound is
    // exact for stretches along the axes and at most doubles g - 1 in shear (verlet_list.hpp).
    using T = TestType;
    Scene<T> s = powdem_test::random_scene<T>("dense", 23, 200, 0.6, 1.0, 1.0, powdem_test::cube_shape());
    const T skin = T(0.2);
    const T range = T(0.1);
    VerletList<T> list(skin, range);
    REQUIRE(list.update(s.cell, s.x(), s.r()).rebuilt);
    const Matrix3<T> reference_cell = s.cell.matrix();
    const T c_max = T(2) * T(1) + range;  // 2 r_max + interaction range (monosize r = 1)
    Matrix3<T> shear = Matrix3<T>::Zero();
    shear(0, 1) = T(1e-3);  // simple shear, strain 1e-3 per step
    Matrix3<T> stretch = Matrix3<T>::Zero();
    stretch.diagonal() << T(-1e-3), T(5e-4), T(2e-4);
    for (const auto& [name, l] : {std::pair{"shear", shear}, std::pair{"stretch", stretch}}) {
        Scene<T> moved = s;
        for (int step = 1; step <= 20; ++step) {
            REQUIRE(powdem::deform(moved.cell, std::span<Vector3<T>>(moved.positions), l, T(1)) ==
                    powdem::CellStatus::ok);
            const Matrix3<T> g = reference_cell * moved.cell.inverse_matrix();
            const T exact = (std::max(T(1), Eigen::JacobiSVD<Matrix3<T>>(g).singularValues()[0]) - T(1)) * c_max;
            const T bound = list.displacement_bound(moved.cell, moved.x());
            // Rounding: the affine motion leaves u of a few ulps of the cell size (~10) per
            // particle, and g is a product of rounded matrices.
            const T tol = T(256) * std::numeric_limits<T>::epsilon() * T(10);
            INFO(name << ", step " << step << ": bound " << bound << ", exact " << exact);
            REQUIRE(bound >= exact - tol);
            if (std::string(name) == "stretch") {
                REQUIRE(bound <= exact + tol);
            } else {
                REQUIRE(bound <= T(2) * exact + tol);
                REQUIRE(bound > T(1.5) * exact);  // in shear the bound is the looser one
            }
        }
    }
}
