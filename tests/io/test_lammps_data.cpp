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

TEST_CASE("read_lammps_data: write_lammps_data's file back, to the bit", "[io][lammps_data]") {
    FakeSim sim;
    Matrix3<double> h;
    h << 2.0, -0.5, 0.25, 0.0, 1.5, 0.75, 0.0, 0.0, 1.0;
    sim.c = PeriodicCell<double>(h);
    sim.p.add(Vector3<double>(0.5, 1.0, 0.5), 0.25, 0.3, 1);
    sim.p.add(Vector3<double>(1.5, 0.25, 0.75), 0.125, 1.0 / 3.0, 0);
    sim.p.image[1] = Eigen::Vector3i(-1, 0, 2);
    sim.p.velocity[0] = Vector3<double>(0.1, -2.0 / 3.0, 0.5);
    std::ostringstream out;
    write_lammps_data(out, sim, "round trip");
    std::istringstream in(out.str());
    const LammpsData d = read_lammps_data(in, "round.data");
    CHECK(d.cell == h);  // max_digits10 digits: every double comes back as it was written
    CHECK(d.origin == Vector3<double>::Zero());
    CHECK(d.atom_types == 2);
    REQUIRE(d.id.size() == 2);
    CHECK(d.type == std::vector<int>{2, 1});
    CHECK(d.radius == std::vector<double>{0.25, 0.125});
    CHECK(d.position[0] == sim.p.position[0]);
    CHECK(d.position[1] == sim.p.position[1]);
    CHECK(d.image[1] == Eigen::Vector3i(-1, 0, 2));
    CHECK(d.velocity[0] == sim.p.velocity[0]);
    // density x 4/3 pi r^3 is the mass to rounding (a division and a product: a few ulps)
    CHECK(d.density[1] * 4.0 / 3.0 * std::numbers::pi * 0.125 * 0.125 * 0.125 == Approx(1.0 / 3.0).epsilon(1e-15));
}

TEST_CASE("read_lammps_data: LAMMPS's own layout, ids out of order, an origin off zero", "[io][lammps_data]") {
    // What LAMMPS's write_data writes for atom_style sphere (the comments, the style after '#').
    const std::string text = "LAMMPS data file via write_data, version 7 Jan 2022, timestep = 100\n\n"
                             "3 atoms\n1 atom types\n\n"
                             "-1.0 1.0 xlo xhi\n0 2 ylo yhi\n0.5 2.5 zlo zhi\n\n"
                             "Atoms # sphere\n\n"
                             "3 1 0.2 7800 0.0 1.0 1.5 0 0 0\n"
                             "1 1 0.2 7800 -0.5 0.5 1.0 1 0 -1\n"
                             "2 1 0.4 7800 0.5 1.5 2.0 0 0 0\n\n"
                             "Velocities\n\n"
                             "2 1 2 3 4 5 6\n1 0 0 0 0 0 0\n3 -1 -2 -3 0 0 0\n";
    std::istringstream in(text);
    const LammpsData d = read_lammps_data(in, "lammps.data");
    CHECK(d.id == std::vector<long long>{1, 2, 3});
    CHECK(d.cell.diagonal() == Vector3<double>(2.0, 2.0, 2.0));
    CHECK(d.origin == Vector3<double>(-1.0, 0.0, 0.5));
    CHECK(d.position[0] == Vector3<double>(0.5, 0.5, 0.5));  // x - origin
    CHECK(d.image[0] == Eigen::Vector3i(1, 0, -1));
    CHECK(d.radius[1] == 0.2);
    CHECK(d.velocity[1] == Vector3<double>(1, 2, 3));
    CHECK(d.angular_velocity[1] == Vector3<double>(4, 5, 6));
    CHECK(d.velocity[2] == Vector3<double>(-1, -2, -3));
}

TEST_CASE("read_lammps_data: bad files name the line and what is wrong", "[io][lammps_data]") {
    const std::string head = "t\n\n2 atoms\n1 atom types\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\nAtoms # sphere\n\n";
    const auto message = [](const std::string& text) {
        std::istringstream in(text);
        try {
            (void)read_lammps_data(in, "bad.data");
        } catch (const invalid_parameter& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    CHECK_THAT(message(head + "1 1 0.2 7800 0 0 0\n1 1 0.2 7800 0.5 0.5 0.5\n"),
               Catch::Contains("bad.data:12: atom id 1 appears twice"));
    CHECK_THAT(message(head + "1 1 0.2 7800 0 0\n"), Catch::Contains("bad.data:11: 6 columns"));
    CHECK_THAT(message(head + "1 2 0.2 7800 0 0 0\n"), Catch::Contains("atom type 2 is outside the allowed range [1, 1]"));
    CHECK_THAT(message(head + "1 1 -0.2 7800 0 0 0\n"), Catch::Contains("diameter -0.2 is outside the allowed range (0, inf)"));
    CHECK_THAT(message(head + "1 1 0.2 7800 0 0 x\n"), Catch::Contains("'x' is not a finite number"));
    CHECK_THAT(message(head + "1 1 0.2 7800 0 0 0\n"), Catch::Contains("1 atom lines, the header says 2"));
    CHECK_THAT(message("t\n\n2 atoms\n1 atom types\n0 1 xlo xhi\n\nAtoms # sphere\n\n1 1 0.2 1 0 0 0\n2 1 0.2 1 0 0 0\n"),
               Catch::Contains("box bounds"));
    CHECK_THAT(message("t\n\n2 atoms\n1 atom types\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\nAtoms # atomic\n"),
               Catch::Contains("bad.data:9: Atoms # atomic: only atom_style sphere is read"));
    CHECK_THAT(message("t\n\n2 atoms\n1 atom types\n3 bonds\n"), Catch::Contains("bad.data:5: '3 bonds' is not a header line"));
    CHECK_THAT(message(head + "1 1 0.2 7800 0 0 0\n2 1 0.2 7800 0 0 0\n\nMasses\n\n1 1.0\n"),
               Catch::Contains("'Masses' is not a header line or section"));
}
