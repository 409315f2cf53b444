#pragma once
/// @file
/// The stages of the pair loop over a lane of ContactLanes<T>::width listed pairs (docs/architecture.md
/// "One time step, as data flows"): (1) branch vectors, radii and relative velocities, gathered per
/// entry; (2) the unit normal and overlap of all lanes at once; (3) the law, all lanes at once
/// where the model has a lane kernel, else entry by entry; (4) the force on the first particle,
/// the Love-Weber sum (Eq. 15), the contact count and the overlap check of all lanes at once.
/// Apart from the gathers nothing branches per contact, so successive contacts overlap in the core
/// instead of queueing behind one another's square roots. pair_force_pass.hpp runs them per block.

#include <cstddef>

#include "powdem/contact/lanes/contact_lanes.hpp"
#include "powdem/core/types.hpp"
#include "powdem/simulation/simulation_failure.hpp"
#include "powdem/stress/love_weber.hpp"

namespace powdem {

/// The columns of one lane of pairs beside the law's ContactLanes: the gathered geometry and
/// kinematics, and the results of stage 4.
template <Real T>
struct PairLanes {
    using Lanes = ContactLanes<T>;            ///< what the law reads and writes
    using Column = typename Lanes::Column;    ///< one value per lane
    static constexpr int width = Lanes::width;  ///< pairs per lane

    Lanes law;                                 ///< normals, overlaps, increments in; forces out
    Column bx, by, bz;                         ///< branch vector, first to second (m)
    Column radius_sum, radius_min;             ///< r_i + r_j, min(r_i, r_j)
    Column relative_x, relative_y, relative_z; ///< velocity of the first's contact point relative to the second's
    Column distance2;                          ///< |branch|^2
    Column fx, fy, fz;                         ///< stage 4: force on the first particle (0 out of touch)
    Column ratio;                              ///< stage 4: h / min(r) (0 out of touch)
};

/// Rotations: the radii and spins of each lane's two particles (gathered with the kinematics) and
/// the torques on them (stage 4b). Lanes past the block's entries hold radius 1, no spin.
template <Real T>
struct SpinLanes {
    using Column = typename PairLanes<T>::Column;  ///< one value per lane
    Column radius_first, radius_second;            ///< r_i, r_j
    Column wx_first, wy_first, wz_first;           ///< w_i (rad/s)
    Column wx_second, wy_second, wz_second;        ///< w_j
    Column tx_first, ty_first, tz_first;           ///< stage 4b: torque on the first particle
    Column tx_second, ty_second, tz_second;        ///< stage 4b: torque on the second particle
};

/// The stand-in for SpinLanes in a run without rotations: nothing stored, nothing gathered.
struct NoSpinLanes {};

/// Partial results of one block of entries: its Love-Weber sum, contacts in touch and the worst
/// overlap ratio above the threshold (0: none) with its pair.
template <Real T>
struct PairBlockSums {
    LoveWeberStress<T> stress;  ///< sum of branch x force on the second particle
    std::size_t touching = 0;   ///< contacts in touch
    T worst_ratio = T(0);       ///< largest h / min(r) above max_overlap_ratio (0: none)
    std::size_t bad_i = SimulationFailure::nowhere;  ///< first particle of that pair
    std::size_t bad_j = SimulationFailure::nowhere;  ///< second particle of that pair
};

/// Stage 2, all lanes: |branch|^2, the unit normal (+x for coincident centres) and the overlap.
template <Real T>
inline void lane_normals(PairLanes<T>& s) noexcept {
    constexpr int w = PairLanes<T>::width;
    auto& c = s.law;
    for (int k = 0; k < w; ++k) s.distance2[k] = s.bx[k] * s.bx[k] + s.by[k] * s.by[k] + s.bz[k] * s.bz[k];
    typename PairLanes<T>::Column distance = s.distance2;
    sqrt_lanes<T>(distance);
    for (int k = 0; k < w; ++k) {
        const bool apart = distance[k] > T(0);
        const T inverse = T(1) / distance[k];
        const T ux = s.bx[k] * inverse, uy = s.by[k] * inverse, uz = s.bz[k] * inverse;
        c.normal_x[k] = lane_select(apart, ux, T(1));
        c.normal_y[k] = lane_select(apart, uy, T(0));
        c.normal_z[k] = lane_select(apart, uz, T(0));
        c.overlap[k] = s.radius_sum[k] - distance[k];
    }
}

/// Stage 2a, rotations, all lanes: lever arms r - share h from each centre (share 1/2: the contact
/// point at the middle of the overlap, SimulationSettings::spin_lever_arm) add
/// (arm_i w_i + arm_j w_j) x n to the relative velocity. The arithmetic of Eigen's expression and
/// of cross(), component by component: the same bits, without a 3-vector temporary per entry.
template <Real T>
inline void lane_add_spin(PairLanes<T>& s, const SpinLanes<T>& w, T share) noexcept {
    const auto& c = s.law;
    for (int k = 0; k < PairLanes<T>::width; ++k) {
        const T arm_i = w.radius_first[k] - share * c.overlap[k];
        const T arm_j = w.radius_second[k] - share * c.overlap[k];
        const T ux = arm_i * w.wx_first[k] + arm_j * w.wx_second[k];
        const T uy = arm_i * w.wy_first[k] + arm_j * w.wy_second[k];
        const T uz = arm_i * w.wz_first[k] + arm_j * w.wz_second[k];
        s.relative_x[k] += uy * c.normal_z[k] - uz * c.normal_y[k];
        s.relative_y[k] += uz * c.normal_x[k] - ux * c.normal_z[k];
        s.relative_z[k] += ux * c.normal_y[k] - uy * c.normal_x[k];
    }
}

/// Stage 4b, rotations, all lanes: the torques of the tangential force about each centre, arm
/// r - h/2 times n x t (the normal force passes through the centres), 0 out of touch.
template <Real T>
inline void lane_torques(const PairLanes<T>& s, SpinLanes<T>& w) noexcept {
    const auto& c = s.law;
    for (int k = 0; k < PairLanes<T>::width; ++k) {
        const T mx = c.normal_y[k] * c.tangential_z[k] - c.normal_z[k] * c.tangential_y[k];
        const T my = c.normal_z[k] * c.tangential_x[k] - c.normal_x[k] * c.tangential_z[k];
        const T mz = c.normal_x[k] * c.tangential_y[k] - c.normal_y[k] * c.tangential_x[k];
        const T keep = lane_select(c.touching[k] > T(0), T(1), T(0));
        const T on_first = keep * (w.radius_first[k] - c.overlap[k] / T(2));
        const T on_second = keep * (w.radius_second[k] - c.overlap[k] / T(2));
        w.tx_first[k] = on_first * mx;
        w.ty_first[k] = on_first * my;
        w.tz_first[k] = on_first * mz;
        w.tx_second[k] = on_second * mx;
        w.ty_second[k] = on_second * my;
        w.tz_second[k] = on_second * mz;
    }
}

/// Stage 2b, all lanes: the tangential displacement increments, relative velocity x dt.
template <Real T>
inline void lane_increments(PairLanes<T>& s, T dt) noexcept {
    for (int k = 0; k < PairLanes<T>::width; ++k) {
        s.law.increment_x[k] = s.relative_x[k] * dt;
        s.law.increment_y[k] = s.relative_y[k] * dt;
        s.law.increment_z[k] = s.relative_z[k] * dt;
    }
}

/// Stage 2c, all lanes, for a normal law that sees the motion: dh/dt = n . (v_first - v_second)
/// (the spin adds nothing along n) and the step.
template <Real T>
inline void lane_overlap_rates(PairLanes<T>& s, T dt) noexcept {
    auto& c = s.law;
    for (int k = 0; k < PairLanes<T>::width; ++k) {
        c.overlap_rate[k] = c.normal_x[k] * s.relative_x[k] + c.normal_y[k] * s.relative_y[k] + c.normal_z[k] * s.relative_z[k];
    }
    c.time_step = dt;
}

/// Stage 4, all lanes: the force on the first particle, -N n + T (0 out of touch), and h / min(r).
template <Real T>
inline void lane_forces(PairLanes<T>& s) noexcept {
    const auto& c = s.law;
    for (int k = 0; k < PairLanes<T>::width; ++k) {
        const bool touching = c.touching[k] > T(0);
        const T gx = -c.normal_force[k] * c.normal_x[k] + c.tangential_x[k];
        const T gy = -c.normal_force[k] * c.normal_y[k] + c.tangential_y[k];
        const T gz = -c.normal_force[k] * c.normal_z[k] + c.tangential_z[k];
        const T q = c.overlap[k] / s.radius_min[k];
        s.fx[k] = lane_select(touching, gx, T(0));
        s.fy[k] = lane_select(touching, gy, T(0));
        s.fz[k] = lane_select(touching, gz, T(0));
        s.ratio[k] = lane_select(touching, q, T(0));
    }
}

/// The sum over the lanes of branch x (-force on the first): Eq. 15's sum for these contacts.
template <Real T>
[[nodiscard]] inline Matrix3<T> lane_virial(const PairLanes<T>& s) noexcept {
    const typename PairLanes<T>::Column* branch[3] = {&s.bx, &s.by, &s.bz};
    const typename PairLanes<T>::Column* force[3] = {&s.fx, &s.fy, &s.fz};
    Matrix3<T> m;
    for (int a = 0; a < 3; ++a)
        for (int e = 0; e < 3; ++e) m(a, e) = -lane_dot<T>(*branch[a], *force[e]);
    return m;
}

/// The lanes in touch.
template <Real T>
[[nodiscard]] inline std::size_t lane_count(const PairLanes<T>& s) noexcept {
    std::size_t n = 0;
    for (int k = 0; k < PairLanes<T>::width; ++k) n += static_cast<std::size_t>(s.law.touching[k] > T(0));
    return n;
}

}  // namespace powdem
