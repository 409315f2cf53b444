// io/lammps_dump.hpp: the frame LAMMPS's box needs, and the text of one snapshot (tests/readers
// reads a real run's dump back with ASE).
#include <catch2/catch.hpp>

#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "file_test_support.hpp"
#include "powdem/cell/periodic_cell.hpp"
#include "powdem/integrate/particles.hpp"
#include "powdem/io/lammps_dump.hpp"

using namespace powdem;
using powdem::test::lines_of;

namespace {

// What write_lammps_dump reads of a Simulation.
struct FakeSim {
    Particles<double> p;
    PeriodicCell<double> c = PeriodicCell<double>::cube(2.0);
    Matrix3<double> l = Matrix3<double>::Zero();
    std::vector<std::uint32_t> original;
    const Particles<double>& particles() const { return p; }
    const PeriodicCell<double>& cell() const { return c; }
    const Matrix3<double>& velocity_gradient() const { return l; }
    std::uint64_t step_count() const { return 77; }
    double time() const { return 0.0; }
    std::span<const std::uint32_t> original_index() const { return original; }
};

}  // namespace

TEST_CASE("lammps_frame: H = Q R with Q a rotation and R LAMMPS's upper triangular box", "[io][lammps_dump]") {
    Matrix3<double> upper;
    upper << 2.0, 0.3, -0.1, 0.0, 1.5, 0.2, 0.0, 0.0, 1.8;
    const LammpsFrame<double> same = lammps_frame<double>(upper);
    CHECK(same.rotation == Matrix3<double>::Identity());  // exactly: written as it is
    CHECK(same.box == upper);

    const Matrix3<double> rotation = Eigen::AngleAxisd(1.1, Vector3<double>(-1, 0.5, 2).normalized()).toRotationMatrix();
    const Matrix3<double> h = rotation * upper;
    const LammpsFrame<double> f = lammps_frame<double>(h);
    // Rounding: Gram-Schmidt on entries of order 1, a few ulps.
    CHECK((f.rotation.transpose() * f.rotation - Matrix3<double>::Identity()).cwiseAbs().maxCoeff() < 1e-14);
    CHECK(f.rotation.determinant() == Approx(1.0).margin(1e-14));
    CHECK((f.rotation * f.box - h).cwiseAbs().maxCoeff() < 1e-14);
    CHECK(f.box(1, 0) == 0.0);
    CHECK(f.box(2, 0) == 0.0);
    CHECK(f.box(2, 1) == 0.0);
    // R is unique (positive diagonal): it is the box we started from.
    CHECK((f.box - upper).cwiseAbs().maxCoeff() < 1e-14);
}

TEST_CASE("write_lammps_dump: header, box bounds and columns", "[io][lammps_dump]") {
    FakeSim sim;
    sim.p.add(Vector3<double>(0.5, 1.0, 1.5), 0.1, 2.0, 1);
    sim.p.add(Vector3<double>(1.5, 0.25, 0.75), 0.2, 3.0, 0);
    sim.p.image[1] = Eigen::Vector3i(-1, 0, 2);
    sim.p.velocity[0] = Vector3<double>(1.0, -2.0, 0.5);
    sim.p.force[1] = Vector3<double>(0.0, 4.0, -8.0);
    sim.original = {5, 2};
    sim.l(0, 1) = 10.0;  // the affine velocity of the first sphere: (10 * 1.0, 0, 0)

    SECTION("a cube: the orthogonal box") {
        std::ostringstream out;
        write_lammps_dump(out, sim);
        const auto lines = lines_of(out.str());
        REQUIRE(lines.size() == 9 + 2);
        CHECK(lines[0] == "ITEM: TIMESTEP");
        CHECK(lines[1] == "77");
        CHECK(lines[2] == "ITEM: NUMBER OF ATOMS");
        CHECK(lines[3] == "2");
        CHECK(lines[4] == "ITEM: BOX BOUNDS pp pp pp");
        CHECK(lines[5] == "0 2");
        CHECK(lines[8] == "ITEM: ATOMS id type radius mass x y z ix iy iz vx vy vz fluct_vx fluct_vy fluct_vz fx fy fz");
        CHECK(lines[9] == "6 2 0.10000000000000001 2 0.5 1 1.5 0 0 0 11 -2 0.5 1 -2 0.5 0 0 0");
        CHECK(lines[10] == "3 1 0.20000000000000001 3 1.5 0.25 0.75 -1 0 2 2.5 0 0 0 0 0 0 4 -8");
    }

    SECTION("a tilted cell: LAMMPS's bounding box and tilt factors") {
        Matrix3<double> h;
        h << 2.0, -0.5, 0.25, 0.0, 1.5, 0.75, 0.0, 0.0, 1.0;
        sim.c = PeriodicCell<double>(h);
        std::ostringstream out;
        write_lammps_dump(out, sim);
        const auto lines = lines_of(out.str());
        CHECK(lines[4] == "ITEM: BOX BOUNDS xy xz yz pp pp pp");
        // xlo_bound = min(0, xy, xz, xy + xz) = -0.5, xhi_bound = 2 + max(...) = 2.25
        CHECK(lines[5] == "-0.5 2.25 -0.5");
        CHECK(lines[6] == "0 2.25 0.25");  // ylo_bound = min(0, yz), yhi_bound = 1.5 + max(0, yz); xz
        CHECK(lines[7] == "0 1 0.75");     // z bounds; yz
    }
}
