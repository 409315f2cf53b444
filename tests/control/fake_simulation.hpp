#pragma once
// A stand-in for Simulation in the control tests: controllers, stop criteria and run() are
// duck-typed, so a few members with set values (or a simple elastic response) are enough to test
// their logic exactly, without dynamics.

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "powdem/core/types.hpp"

namespace powdem_control_test {

using powdem::Matrix3;
using powdem::Vector3;

struct FakeSimulation {
    using scalar_type = double;

    Matrix3<double> sigma = Matrix3<double>::Zero();  // Pa, compression positive
    double density = 0.5;
    double z = 6.0;
    std::uint64_t steps = 0;
    Matrix3<double> gradient = Matrix3<double>::Zero();
    std::vector<Matrix3<double>> gradients_used;  // L in force during each step

    // Optional elastic response: each step, sigma_ii -= modulus * L_ii * dt (expansion relieves
    // compression), density *= exp(-tr(L) dt).
    double modulus = 0.0;
    double dt = 1.0;
    std::uint64_t throw_at_step = 0;  // > 0: step() throws when reaching it

    [[nodiscard]] Matrix3<double> stress() const { return sigma; }
    [[nodiscard]] double mean_pressure() const { return sigma.trace() / 3.0; }
    [[nodiscard]] double relative_density() const { return density; }
    [[nodiscard]] double coordination() const { return z; }
    [[nodiscard]] std::uint64_t step_count() const { return steps; }
    [[nodiscard]] double time_step() const { return dt; }
    // The cell, for criteria that read its volume: volume = solid volume / density (solid 1 m^3).
    struct Cell {
        double v;
        [[nodiscard]] double volume() const { return v; }
    };
    [[nodiscard]] Cell cell() const { return {1.0 / density}; }
    void set_velocity_gradient(const Matrix3<double>& l) { gradient = l; }
    void step() {
        if (throw_at_step > 0 && steps + 1 == throw_at_step) throw std::runtime_error("fake failure");
        gradients_used.push_back(gradient);
        for (int i = 0; i < 3; ++i) sigma(i, i) -= modulus * gradient(i, i) * dt;
        density *= std::exp(-gradient.trace() * dt);
        ++steps;
    }
};

inline Matrix3<double> diagonal(double a, double b, double c) { return Vector3<double>(a, b, c).asDiagonal(); }

}  // namespace powdem_control_test
