// io/lammps_data.hpp: the text of a LAMMPS data file (integrations/lammps's isostatic check reads
// a real packing's file back with LAMMPS's read_data).
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "file_test_support.hpp"
#include "powdem/cell/periodic_cell.hpp"
#include "powdem/integrate/particles.hpp"
#include "powdem/io/lammps_data.hpp"

using namespace powdem;
using powdem::test::lines_of;

namespace {

struct FakeSpecies {
    std::size_t n = 2;
    std::size_t size() const { return n; }
};

// What write_lammps_data reads of a Simulation.
struct FakeSim {
    Particles<double> p;
    PeriodicCell<double> c = PeriodicCell<double>::cube(2.0);
    FakeSpecies s;
    const Particles<double>& particles() const { return p; }
    const PeriodicCell<double>& cell() const { return c; }
    const FakeSpecies& species() const { return s; }
    double time() const { return 0.0; }
};

}  // namespace

TEST_CASE("write_lammps_data: header, box, Atoms # sphere and Velocities", "[io][lammps_data]") {
    FakeSim sim;
    // mass = 4/3 pi r^3 x 8: the density column is 8 to rounding
    const double r0 = 0.25, m0 = 4.0 / 3.0 * std::numbers::pi * r0 * r0 * r0 * 8.0;
    sim.p.add(Vector3<double>(0.5, 1.0, 1.5), r0, m0, 1);
    sim.p.add(Vector3<double>(1.5, 0.25, 0.75), 0.5, 1.0, 0);
    sim.p.image[1] = Eigen::Vector3i(-1, 0, 2);
    sim.p.velocity[0] = Vector3<double>(1.0, -2.0, 0.5);

    SECTION("a cube: no tilt line") {
        std::ostringstream out;
        write_lammps_data(out, sim, "title line");
        const auto lines = lines_of(out.str());
        REQUIRE(lines.size() == 18);
        CHECK(lines[0] == "title line");
        CHECK(lines[2] == "2 atoms");
        CHECK(lines[3] == "2 atom types");
        CHECK(lines[5] == "0 2 xlo xhi");
        CHECK(lines[6] == "0 2 ylo yhi");
        CHECK(lines[7] == "0 2 zlo zhi");
        CHECK(lines[9] == "Atoms # sphere");
        // id type diameter density x y z ix iy iz
        std::istringstream first(lines[11]);
        int id = 0, type = 0;
        double diameter = 0, density = 0;
        first >> id >> type >> diameter >> density;
        CHECK(id == 1);
        CHECK(type == 2);
        CHECK(diameter == 0.5);
        CHECK(density == Approx(8.0).epsilon(1e-15));  // m / (4/3 pi r^3): a few ulps
        CHECK(lines[11].ends_with(" 0.5 1 1.5 0 0 0"));
        CHECK(lines[12].starts_with("2 1 1 "));
        CHECK(lines[12].ends_with(" 1.5 0.25 0.75 -1 0 2"));
        CHECK(lines[14] == "Velocities");
        CHECK(lines[16] == "1 1 -2 0.5 0 0 0");
        CHECK(lines[17] == "2 0 0 0 0 0 0");
    }

    SECTION("a tilted cell: LAMMPS's tilt factors") {
        Matrix3<double> h;
        h << 2.0, -0.5, 0.25, 0.0, 1.5, 0.75, 0.0, 0.0, 1.0;
        sim.c = PeriodicCell<double>(h);
        std::ostringstream out;
        write_lammps_data(out, sim, "t");
        const auto lines = lines_of(out.str());
        CHECK(lines[5] == "0 2 xlo xhi");
        CHECK(lines[6] == "0 1.5 ylo yhi");
        CHECK(lines[7] == "0 1 zlo zhi");
        CHECK(lines[8] == "-0.5 0.25 0.75 xy xz yz");
        CHECK(lines[10] == "Atoms # sphere");
    }
}
