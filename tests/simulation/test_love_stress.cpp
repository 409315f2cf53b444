// The Love-Weber stress (Eq. 15) as the Simulation computes it, against closed forms.

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/contact/plastic_similarity.hpp"
#include "powdem/control/run.hpp"
#include "powdem/control/stop_criteria.hpp"
#include "powdem/control/strain_rate_control.hpp"
#include "simulation_scenes.hpp"

using namespace powdem_sim_test;

namespace {

constexpr double radius = 1e-3;

// Largest |entry| of a matrix.
double max_abs(const Matrix3<double>& m) { return m.cwiseAbs().maxCoeff(); }

}  // namespace

TEST_CASE("Love stress of a compressed simple cubic lattice is N(h) / d^2 on the diagonal", "[simulation][stress]") {
    // Proves: Eq. 15 summed over the 3 n^3 contacts of an n^3 simple cubic lattice of spacing d in
    // a periodic cube of side n d (branch d along an axis, force N(h), h = 2R - d) gives
    // sigma = (1/(n d)^3) n^3 d N I = N / d^2 I, with minimum-image branches across the faces.
    // Exact up to rounding: h = 2R - |branch| carries a few ulps of the cell size, i.e. a relative
    // error ~1e-13 in h and 1.5x that in N; 1e-11 leaves a margin of 50.
    const int n = 4;
    const Material<double> material = soft_elastic();
    const PairProperties<double> pair = make_pair_properties(material, radius, radius);

    SECTION("Hertz (elastic)") {
        for (const double overlap_ratio : {1e-3, 1e-2, 5e-2}) {
            const double h = overlap_ratio * radius;
            const double d = 2 * radius - h;
            auto sim = make_simulation(HertzModel{}, material, simple_cubic(n, d, radius), NoDamping<double>{});
            const Matrix3<double> sigma = sim.stress();
            const double expected = Hertz<double>::force(h, pair) / (d * d);
            INFO("h/R = " << overlap_ratio << ": sigma = \n" << sigma << "\nexpected diagonal " << expected);
            REQUIRE(sim.contacts_in_touch() == std::size_t(3 * n * n * n));
            for (int i = 0; i < 3; ++i) REQUIRE(sigma(i, i) == Approx(expected).epsilon(1e-11));
            // Axis-aligned branches have exactly zero transverse components.
            REQUIRE(max_abs(sigma - Matrix3<double>(sigma.diagonal().asDiagonal())) == 0.0);
            REQUIRE(sim.mean_pressure() == Approx(expected).epsilon(1e-11));
        }
    }

    SECTION("plastic similarity (Eq. 4-5): N = 6 pi c2 Sigma r h") {
        // fig3 material: h_y = 0.0071 R, so h = 0.02 R is on the plastic branch at construction.
        const Material<double> soft = fig3_material<double>();
        const PairProperties<double> soft_pair = make_pair_properties(soft, radius, radius);
        const double h = 0.02 * radius;
        const double d = 2 * radius - h;
        REQUIRE(h > PlasticSimilarity<double>{}.yield_indentation(soft_pair));
        using Model = ContactModel<ElasticPlasticAdhesive<double>>;
        auto sim = make_simulation(Model{}, soft, simple_cubic(n, d, radius), NoDamping<double>{});
        const double expected = 6 * std::numbers::pi * PlasticSimilarity<double>::default_similarity_constant *
                                soft_pair.yield_stress * soft_pair.effective_radius * h / (d * d);
        INFO("sigma = \n" << sim.stress() << "\nexpected diagonal " << expected);
        for (int i = 0; i < 3; ++i) REQUIRE(sim.stress()(i, i) == Approx(expected).epsilon(1e-11));
    }
}

TEST_CASE("Love stress of two overlapping spheres, by hand, also across a periodic face", "[simulation][stress]") {
    // Proves: one contact with branch l n (n an arbitrary unit vector, l = 2R - h) and a Hertz
    // force N contributes sigma = l N n n^T / V, whether the pair sits inside the cell or its
    // minimum image crosses a face (the branch is the minimum image, not x_j - x_i). Tolerance:
    // rounding of the branch (relative ~1e-13 in h, see the lattice test).
    const double side = 10 * radius;
    const double h = 0.02 * radius;
    const double l = 2 * radius - h;
    const Vector3<double> n = Vector3<double>(1, 2, -2) / 3.0;
    const Material<double> material = soft_elastic();
    const double force = Hertz<double>::force(h, make_pair_properties(material, radius, radius));
    const Matrix3<double> expected = l * force * n * n.transpose() / (side * side * side);

    for (const bool across_face : {false, true}) {
        // Inside: first sphere at the centre. Across: near the x = 0 face, so that the second sphere
        // (at x0 + l n, partly outside) is wrapped to the far side and only its image touches.
        const Vector3<double> x0 = across_face ? Vector3<double>(0.05 * side, 0.3 * side, 0.9 * side)
                                               : Vector3<double>(0.5 * side, 0.5 * side, 0.5 * side);
        Lattice scene{PeriodicCell<double>::cube(side), {x0, Vector3<double>(x0 - l * n)}, {radius, radius}, {0, 0}};
        auto sim = make_simulation(HertzModel{}, material, scene, NoDamping<double>{});
        const Matrix3<double> sigma = sim.stress();
        INFO((across_face ? "across a face" : "inside the cell") << ": sigma = \n" << sigma << "\nexpected\n" << expected);
        REQUIRE(sim.contacts_in_touch() == 1);
        REQUIRE(max_abs(sigma - expected) <= 1e-11 * max_abs(expected));
        REQUIRE(sigma.isApprox(sigma.transpose(), 1e-15));
    }
}

TEST_CASE("Love stress with a tangential force is l (N n + T t)^T / V and not symmetric", "[simulation][stress]") {
    // Proves: the tangential term of Eq. 15 enters as l n_i t_j T (first index: branch, second:
    // force), so a lone frictional contact, whose spheres are not in moment equilibrium, gives an
    // asymmetric stress whose skew part has Frobenius norm sqrt(2) l |T| / V. The tangential force
    // comes from one step with the first sphere sliding tangentially; tolerance 1e-12 relative:
    // for_each_contact re-evaluates the same spring on the same geometry, so only the final
    // products round differently.
    const double side = 10 * radius;
    const double h = 0.02 * radius;
    const Vector3<double> n = Vector3<double>(2, -1, 2) / 3.0;
    const Vector3<double> t = Vector3<double>(1, 2, 0).normalized();  // n . t = 0
    const Vector3<double> x0(0.5 * side, 0.5 * side, 0.5 * side);
    Lattice scene{PeriodicCell<double>::cube(side), {x0, Vector3<double>(x0 + (2 * radius - h) * n)}, {radius, radius}, {0, 0}};
    using Model = ContactModel<Hertz<double>, CoulombFriction<double>>;
    auto sim = make_simulation(Model{Hertz<double>{}, CoulombFriction<double>(0.5)}, soft_elastic(), scene, NoDamping<double>{});
    sim.set_velocity(0, 1e-3 * t);
    sim.step();

    int seen = 0;
    sim.for_each_contact([&](const auto& c) {
        ++seen;
        const Vector3<double> normal = c.branch.normalized();
        const Vector3<double> on_second = -c.force.on_first(normal);
        const Matrix3<double> expected = c.branch * on_second.transpose() / sim.cell().volume();
        const Matrix3<double> sigma = sim.stress();
        const double tangential = c.force.tangential.norm();
        INFO("N = " << c.force.normal.force << " N, |T| = " << tangential << " N\nsigma = \n" << sigma << "\nexpected\n" << expected);
        REQUIRE(tangential > 1e-6 * c.force.normal.force);  // the spring was really loaded
        REQUIRE(max_abs(sigma - expected) <= 1e-12 * max_abs(expected));
        const double skew = (sigma - sigma.transpose()).norm();
        REQUIRE(skew == Approx(std::sqrt(2.0) * c.branch.norm() * tangential / sim.cell().volume()).epsilon(1e-9));
    });
    REQUIRE(seen == 1);
}

TEST_CASE("Love stress of a frictionless random packing is symmetric", "[simulation][stress]") {
    // Proves: with normal forces only, each contact adds l N n n^T, symmetric, so the tensor is
    // symmetric whatever the state of equilibrium (moment equilibrium holds trivially: the forces
    // pass through the centres). A 125-sphere Hertz packing compacted past jamming to D = 0.68.
    // Tolerance 1e-13 relative: the two off-diagonal halves may round differently (b_i (N b_j / l)
    // against b_j (N b_i / l)), a few ulps per contact (measured: exactly 0).
    const Packing<double> p = monosize_packing(125, 0.35, radius, 5);
    auto sim = make_simulation(HertzModel{}, soft_elastic(), p, LocalDamping<double>(0.3));
    run(sim, isostatic(-50.0), ReachRelativeDensity<double>(0.68), 200000);
    const Matrix3<double> sigma = sim.stress();
    INFO("D = " << sim.relative_density() << ", contacts = " << sim.contacts_in_touch() << "\nsigma = \n" << sigma);
    REQUIRE(sim.contacts_in_touch() > 200);  // past jamming: Z > 3
    REQUIRE(sim.mean_pressure() > 0.0);
    REQUIRE(max_abs(sigma - sigma.transpose()) <= 1e-13 * max_abs(sigma));
}
