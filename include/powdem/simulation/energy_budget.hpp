#pragma once
/// @file
/// The energy bookkeeping behind the blow-up check: the work the boundary does on the packing,
/// the energy it started with and a rounding floor. A passive packing cannot hold more kinetic
/// energy than that budget (run_checks.hpp compares).

#include <algorithm>
#include <cstddef>
#include <span>

#include "powdem/core/types.hpp"

namespace powdem {

/// External work, initial energy and rounding floor of a run (J).
template <Real T>
class EnergyBudget {
public:
    /// Adds one step's stress power -V sigma : L dt (compression positive) from the Love-Weber sum
    /// `virial` (= V sigma = sum b g^T, g the force on a contact's second particle) over the step
    /// and the velocity gradient L held over it: the work -g . L b summed, i.e. -V^T : L dt.
    void add_stress_power(const Matrix3<T>& virial, const Matrix3<T>& velocity_gradient, T dt) noexcept {
        // Plain loops: the one-line Eigen reduction instantiated some forty Eigen functions.
        T power = T(0);
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) power += virial(c, r) * velocity_gradient(r, c);
        }
        external_work_ -= power * dt;
    }

    /// Sets the energy at the start: kinetic plus stored elastic energy (J), and the rounding floor.
    void start(T initial_energy, T floor) noexcept {
        initial_ = initial_energy;
        floor_ = floor;
    }

    /// Restores every field (restart from a checkpoint).
    void restore(T external_work, T initial_energy, T floor) noexcept {
        external_work_ = external_work;
        initial_ = initial_energy;
        floor_ = floor;
    }

    /// The work done on the packing so far (J); negative while the packing does work on the boundary.
    [[nodiscard]] T external_work() const noexcept { return external_work_; }
    /// Kinetic plus stored elastic energy at step 0 (J).
    [[nodiscard]] T initial_energy() const noexcept { return initial_; }
    /// The rounding floor (J): see energy_floor().
    [[nodiscard]] T floor() const noexcept { return floor_; }

    /// The largest kinetic energy the run may hold: factor x (work in + initial) + floor.
    [[nodiscard]] T allowance(T factor) const noexcept {
        return factor * (std::max(external_work_, T(0)) + initial_) + floor_;
    }

private:
    T external_work_ = T(0);
    T initial_ = T(0);
    T floor_ = T(0);
};

/// Rounding floor for the blow-up check: the energy of every particle moving at 1e-6 of its radius
/// per step (far below any physical motion, far above none).
template <Real T>
[[nodiscard]] T energy_floor(std::span<const T> mass, std::span<const T> radius, T time_step) noexcept {
    T floor = T(0);
    for (std::size_t i = 0; i < mass.size(); ++i) {
        const T v = T(1e-6) * radius[i] / time_step;
        floor += mass[i] * v * v / T(2);
    }
    return floor;
}

/// The elastic energy stored in the contacts in touch, estimated as N^2 / (2 k) per contact (5/6
/// of Hertz's (2/5) N h): `for_each_contact(visit)` calls visit(ContactView) for each
/// (Simulation::for_each_contact) and k is the model's stiffness there.
template <class Model, class ForEachContact>
[[nodiscard]] typename Model::scalar_type stored_elastic_energy(const Model& model, ForEachContact&& for_each_contact) {
    using T = typename Model::scalar_type;
    T stored = T(0);
    for_each_contact([&](const auto& c) {
        const T k = model.stiffness(c.overlap, c.pair, c.history);
        if (k > T(0)) stored += c.force.normal.force * c.force.normal.force / (T(2) * k);
    });
    return stored;
}

}  // namespace powdem
