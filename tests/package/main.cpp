// Uses powdem only through the installed package: include paths, C++20 and the Eigen/Boost
// dependencies must all arrive through powdem::powdem. Runs the README's contact-law example
// (the umbrella header, a composed model, Boost.Math's toms748 behind the snap) and checks the
// result against the closed form, so a broken install cannot pass by printing a version.
#include <cmath>
#include <cstdio>
#include <exception>
#include <numbers>

#include <powdem/powdem.hpp>

int main() {
    using namespace powdem;
    std::printf("powdem %d.%d.%d\n", version_major, version_minor, version_patch);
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
    } catch (const std::exception& e) {
        std::fprintf(stderr, "unexpected exception: %s\n", e.what());
        return 1;
    }
    std::printf("package consumer: OK\n");
    return 0;
}
