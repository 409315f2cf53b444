// Uses powdem only through powdem::powdem (installed, add_subdirectory or FetchContent): include
// paths, C++20 and the Eigen/Boost dependencies must all arrive through the target. Runs the
// README's contact-law example (the umbrella header, a composed model, Boost.Math's toms748 behind
// the snap) and checks it against the closed form, so a broken package cannot pass by printing a
// version; then a small compaction whose trajectory fingerprint the -march test compares between
// builds, and the thread count the build gives (tests/package/CMakeLists.txt).
//   powdem_package_consumer [--expect-openmp yes|no]
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <numbers>

#include <powdem/powdem.hpp>

namespace {

// 60 spheres of the Fig. 3 powder compacted from D = 0.35 to 0.60 on two threads where OpenMP
// is there: FNV-1a over the bits of every position and velocity. The engine promises the same
// bits at any thread count and, with -ffp-contract=off, any instruction set.
std::uint64_t compaction_fingerprint(int& threads_used) {
    using namespace powdem;
    using Model = ContactModel<ElasticPlasticAdhesive<double>, CoulombFriction<double>>;
    PackingRequest<double> request;
    request.particles = 60;
    request.relative_density = 0.35;
    request.radii = RadiusDistribution<double>::monosize(150e-6);
    const Packing<double> packing = random_loose_packing(request);
    SimulationSettings<double> settings;
    settings.threads = 2;
    Simulation<Model> sim(Model{ElasticPlasticAdhesive<double>{}, CoulombFriction<double>{0.1}},
                          SpeciesTable<double>({fig3_material<double>()}), packing.cell, packing.positions,
                          packing.radii, packing.species, LocalDamping<double>(0.3), settings);
    run(sim, isostatic(-300.0), ReachRelativeDensity<double>(0.60), 10'000'000);
    threads_used = sim.threads();
    std::uint64_t hash = 14695981039346656037ull;
    auto mix = [&hash](double x) {
        const auto bits = std::bit_cast<std::uint64_t>(x);
        for (int byte = 0; byte < 8; ++byte) {
            hash ^= (bits >> (8 * byte)) & 0xffu;
            hash *= 1099511628211ull;
        }
    };
    for (std::size_t i = 0; i < sim.particles().size(); ++i) {
        for (int d = 0; d < 3; ++d) {
            mix(sim.particles().position[i][d]);
            mix(sim.particles().velocity[i][d]);
        }
    }
    return hash;
}

}  // namespace

int main(int argc, char** argv) {
    using namespace powdem;
    std::printf("powdem %d.%d.%d\n", version_major, version_minor, version_patch);
    // --expect-openmp yes|no: whether this build must have OpenMP (the CMake test knows).
    int expect_openmp = -1;
    for (int i = 1; i < argc; i += 2) {
        const bool known = std::strcmp(argv[i], "--expect-openmp") == 0 && i + 1 < argc;
        if (known && std::strcmp(argv[i + 1], "yes") == 0) {
            expect_openmp = 1;
        } else if (known && std::strcmp(argv[i + 1], "no") == 0) {
            expect_openmp = 0;
        } else {
            std::fprintf(stderr, "usage: %s [--expect-openmp yes|no]\n", argv[0]);
            return 2;
        }
    }
    try {
        const PairProperties<double> pair = make_pair_properties(fig3_material<double>(), 150e-6, 150e-6);
        ContactModel<ElasticPlasticAdhesive<double>, CoulombFriction<double>> model{ElasticPlasticAdhesive<double>{},
                                                                                      CoulombFriction<double>{0.1}};
        decltype(model)::history_type history{};
        const double h0 = 0.15 * 150e-6;
        for (const double h : {0.5 * h0, h0, 0.95 * h0}) {
            const ContactKinematics<double> k{h, Vector3<double>::UnitX(), Vector3<double>::Zero()};
            const ContactForce<double> f = model.evaluate(k, pair, history);
            std::printf("h = %.3e m  N = %+.5e N  %s\n", h, f.normal.force, to_string(f.normal.state).data());
        }
        // Eq. 4-5 at h0: N0 = 6 pi c2 Sigma r h0 is the load at the start of unloading; the
        // contact is now unloading with the snap ratio of Eq. 13 fixed.
        const double n0 = 6 * std::numbers::pi * 1.43 * 400e6 * 75e-6 * h0;
        const double x = model.normal().detachment(pair, history.normal).radius_ratio;
        const double c = history.normal.adhesion_parameter;
        const bool snap_ok = std::abs(x * x * x / (1 - x * x) - 9.0 / 4.0 * (std::numbers::pi - 2) * c) < 1e-12;
        ContactKinematics<double> back{h0, Vector3<double>::UnitX(), Vector3<double>::Zero()};
        const double n_at_h0 = model.evaluate(back, pair, history).normal.force;
        if (history.normal.state != NormalState::plastic || std::abs(n_at_h0 - n0) > 1e-9 * n0 || !snap_ok) {
            std::fprintf(stderr, "package consumer: contact law gave N(h0) = %.17g (expected %.17g), snap ok = %d\n",
                         n_at_h0, n0, snap_ok);
            return 1;
        }
        int threads = 0;
        const std::uint64_t fingerprint = compaction_fingerprint(threads);
        std::printf("openmp: %s  threads: %d\n", parallel_available ? "yes" : "no", threads);
        std::printf("compaction fingerprint: %016llx\n", static_cast<unsigned long long>(fingerprint));
        if (expect_openmp >= 0 && (parallel_available != (expect_openmp == 1) || (expect_openmp == 0 && threads != 1))) {
            std::fprintf(stderr, "package consumer: built %s OpenMP on %d threads, expected %s\n",
                         parallel_available ? "with" : "without", threads, expect_openmp == 1 ? "with" : "without (1 thread)");
            return 1;
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "unexpected exception: %s\n", e.what());
        return 1;
    }
    std::printf("package consumer: OK\n");
    return 0;
}
