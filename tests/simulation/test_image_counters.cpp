// Image counters (Particles::image): the lattice translations the engine's wrapping removes, so
// that position + H image is the unwrapped trajectory (io/lammps_dump.hpp writes them as ix iy iz).
// The reference is independent of the wrapping: each step's change of a sphere's fractional
// coordinates, reduced to the nearest image (a step moves a sphere by far less than half a cell)
// and summed.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/io/checkpoint.hpp"
#include "powdem/simulation/simulation.hpp"

using namespace powdem;

namespace {

using Model = ContactModel<Hertz<double>>;
using Sim = Simulation<Model, NoDamping<double>>;

// Eight spheres far apart in a 4 mm sheared cell, flying at 8-26 m/s, the cell deforming.
Sim flying_spheres(bool reorder) {
    const double r = 100e-6;
    Matrix3<double> h = Matrix3<double>::Identity() * 4e-3;
    h(0, 1) = 0.5e-3;
    std::vector<Vector3<double>> x;
    for (int i = 0; i < 8; ++i) x.emplace_back(0.5e-3 * (i % 2) + 1e-3 * i, 2e-3 * (i % 3 == 0), 0.4e-3 * i);
    // One sphere given outside the cell: its counter starts at the translation that brought it in.
    x[3] += h * Vector3<double>(2, -1, 0);
    SimulationSettings<double> settings;
    settings.reorder_particles = reorder;
    Sim sim(Model{Hertz<double>{}}, SpeciesTable<double>({fig3_material<double>()}), PeriodicCell<double>(h), x,
            std::vector<double>(8, r), std::vector<std::uint32_t>(8, 0), NoDamping<double>{}, settings);
    std::vector<Vector3<double>> v;
    for (int i = 0; i < 8; ++i) v.emplace_back(8.0 + 1.6 * i, -12.0 + 2.8 * i, 20.0 - 4.4 * i);
    sim.set_velocities(v);
    Matrix3<double> l = Matrix3<double>::Zero();
    l(0, 2) = 30.0;
    l(1, 1) = -10.0;
    sim.set_velocity_gradient(l);
    return sim;
}

// The fractional coordinates of the sphere whose original index is k.
Vector3<double> fractional(const Sim& sim, std::size_t k) {
    for (std::size_t i = 0; i < sim.particles().size(); ++i) {
        if (sim.original_index()[i] == k) return sim.cell().to_fractional(sim.particles().position[i]);
    }
    FAIL("original index not found");
    return {};
}

Eigen::Vector3i image_of(const Sim& sim, std::size_t k) {
    for (std::size_t i = 0; i < sim.particles().size(); ++i) {
        if (sim.original_index()[i] == k) return sim.particles().image[i];
    }
    FAIL("original index not found");
    return {};
}

}  // namespace

TEST_CASE("Image counters follow the spheres through wrapping and re-ordering", "[simulation][image]") {
    const bool reorder = GENERATE(false, true);
    Sim sim = flying_spheres(reorder);
    CHECK(image_of(sim, 3) == Eigen::Vector3i(2, -1, 0));
    std::vector<Vector3<double>> last(8), unwrapped(8);
    std::vector<Eigen::Vector3i> start(8);
    for (std::size_t k = 0; k < 8; ++k) {
        last[k] = unwrapped[k] = fractional(sim, k);
        start[k] = image_of(sim, k);
    }
    int crossings = 0;
    for (int s = 0; s < 20000; ++s) {  // 3.5e-4 s at dt = 1.7e-8 s: about two cells per sphere
        sim.step();
        for (std::size_t k = 0; k < 8; ++k) {
            const Vector3<double> now = fractional(sim, k);
            Vector3<double> d = now - last[k];
            for (int c = 0; c < 3; ++c) d[c] -= std::round(d[c]);
            unwrapped[k] += d;
            last[k] = now;
        }
    }
    for (std::size_t k = 0; k < 8; ++k) {
        Eigen::Vector3i expected = start[k];
        for (int c = 0; c < 3; ++c) expected[c] += static_cast<int>(std::lround(unwrapped[k][c] - last[k][c]));
        INFO("sphere " << k << " reorder " << reorder);
        CHECK(image_of(sim, k) == expected);
        crossings += (expected - start[k]).cwiseAbs().sum();
    }
    INFO("face crossings: " << crossings << " in " << sim.time() << " s");
    CHECK(crossings >= 8);  // the run must exercise the wrapping (about 2 cells per sphere)
}

TEST_CASE("Image counters survive a checkpoint, and a version-2 state reads them as zero", "[simulation][image][checkpoint]") {
    Sim sim = flying_spheres(false);
    for (int s = 0; s < 3000; ++s) sim.step();
    const auto images = sim.particles().image;
    const std::string bytes = detail::encode_checkpoint(sim.capture_state(), CheckpointSections{});
    Sim other = flying_spheres(false);
    other.restore_state(detail::decode_checkpoint<Sim::State>(bytes, "test").state);
    CHECK(other.particles().image == images);

    // A state whose counters are absent (built by hand, or from a version-2 file) restores as zero.
    Sim::State state = sim.capture_state();
    state.particles.image.clear();
    other.restore_state(state);
    CHECK(other.particles().image == std::vector<Eigen::Vector3i>(8, Eigen::Vector3i::Zero()));
    state.particles.image.resize(3);
    CHECK_THROWS_WITH(other.restore_state(state), Catch::Contains("3 image counters for 8 particles"));
}
