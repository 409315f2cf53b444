#pragma once
// Coulomb friction with a sticking spring (Eq. 14, model.md section 4).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "powdem/contact/lanes/contact_lanes.hpp"
#include "powdem/contact/normal_response.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

// The elastic tangential spring of a contact: the elongation xi, kept in the contact plane.
// Plain array storage keeps the history trivially copyable (flat stores, binary checkpoints).
template <Real T>
struct TangentialSpring {
    std::array<T, 3> elongation{};

    // The spring is stored for the first particle; exchanging the roles reverses it.
    void swap_roles() noexcept {
        for (T& e : elongation) e = -e;
    }
    [[nodiscard]] bool active() const noexcept { return elongation != std::array<T, 3>{}; }

    [[nodiscard]] Eigen::Map<Vector3<T>> vector() noexcept { return Eigen::Map<Vector3<T>>(elongation.data()); }
    [[nodiscard]] Eigen::Map<const Vector3<T>> vector() const noexcept {
        return Eigen::Map<const Vector3<T>>(elongation.data());
    }
};

// What limits sliding when the normal load is tensile (adhesive, N < 0). The paper writes
// T = -mu N t for compressive N only.
enum class TensileSliding : std::uint8_t {
    absolute_load,  // |T| <= mu |N|: an adhered contact in tension still resists sliding (default)
    free,           // |T| <= mu max(N, 0): no tangential resistance in tension
};

// Sticking: T = -k_t xi with k_t = stiffness_ratio * 2 E_pq a, a multiple of the elastic normal
// stiffness at the current contact radius (2 E_pq a is dN/dh of Hertz and of elastic unloading).
// Sliding (Eq. 14): when |k_t xi| exceeds mu N_limit the force is mu N_limit along -xi, and the
// spring is shortened to match, so that |T| never exceeds the Coulomb bound. Each step the spring
// is first rotated into the current contact plane (keeping its length), then the tangential part
// of the relative displacement increment is added. A contact out of touch (a = 0) resets it.
template <Real T>
class CoulombFriction {
public:
    using scalar_type = T;
    using history_type = TangentialSpring<T>;

    explicit CoulombFriction(T friction_coefficient, T stiffness_ratio = T(1),
                             TensileSliding tensile = TensileSliding::absolute_load)
        : mu_(require_non_negative("friction_coefficient", friction_coefficient)),
          ratio_(require_positive("stiffness_ratio", stiffness_ratio)),
          tensile_(tensile) {}

    [[nodiscard]] T friction_coefficient() const noexcept { return mu_; }
    [[nodiscard]] T stiffness_ratio() const noexcept { return ratio_; }
    [[nodiscard]] TensileSliding tensile_sliding() const noexcept { return tensile_; }

    // The largest tangential force the contact can carry under normal load N.
    [[nodiscard]] T sliding_limit(T normal_force) const noexcept {
        return mu_ * (tensile_ == TensileSliding::absolute_load ? std::abs(normal_force) : std::max(normal_force, T(0)));
    }

    [[nodiscard]] T stiffness(const NormalResponse<T>& normal, const PairProperties<T>& pair) const noexcept {
        return ratio_ * T(2) * pair.effective_modulus * normal.contact_radius;
    }

    // Tangential force on the first particle; n is the unit normal from the first to the second,
    // increment the relative displacement of the first particle's contact point over the step.
    [[nodiscard]] Vector3<T> evaluate(const Vector3<T>& n, const Vector3<T>& increment, const NormalResponse<T>& normal,
                                      const PairProperties<T>& pair, history_type& history) const noexcept {
        Eigen::Map<Vector3<T>> xi = history.vector();
        if (!in_contact(normal.state) || !(normal.contact_radius > T(0))) {
            xi.setZero();
            return Vector3<T>::Zero();
        }
        // Squared lengths, and one square root per step while sticking: the force loop's cost
        // is in its square roots and divisions.
        const T length2 = xi.squaredNorm();
        const T out_of_plane = n.dot(xi);
        xi -= out_of_plane * n;  // rotate into the current plane, keeping the length
        // The length is restored by sqrt(length2 / projected2) = 1 / sqrt(1 - d^2 / length2),
        // d = n.xi. For d^2 <= eps/2 length2 that factor rounds to 1: skip it. A slowly turning
        // contact (any quasi-static run) is always there.
        if (out_of_plane * out_of_plane > T(0.5) * std::numeric_limits<T>::epsilon() * length2) {
            const T projected2 = xi.squaredNorm();
            if (projected2 > T(0)) xi *= std::sqrt(length2 / projected2);
        }
        xi += increment - n.dot(increment) * n;
        const T k = stiffness(normal, pair);
        Vector3<T> force = -k * xi;
        const T limit = sliding_limit(normal.force);
        const T magnitude2 = force.squaredNorm();
        if (magnitude2 > limit * limit) {
            force *= limit / std::sqrt(magnitude2);
            xi = -force / k;
        }
        return force;
    }

    // evaluate() for every lane at once (contact_lanes.hpp), the branches taken as selects: the
    // same operations per lane, so the same forces and springs to rounding. history(k) is lane k's
    // spring; lanes at and beyond c.size are neither read nor written.
    template <class SpringOf>
    void evaluate_lanes(ContactLanes<T>& c, SpringOf&& history) const noexcept {
        using Column = typename ContactLanes<T>::Column;
        constexpr int w = ContactLanes<T>::width;
        constexpr T round_off = T(0.5) * std::numeric_limits<T>::epsilon();
        const bool absolute = tensile_ == TensileSliding::absolute_load;
        Column sx{}, sy{}, sz{};
        for (int k = 0; k < c.size; ++k) {
            const auto& e = history(k).elongation;
            sx[k] = e[0];
            sy[k] = e[1];
            sz[k] = e[2];
        }
        // Rotate into the current plane (see evaluate): the length-restoring factor where needed.
        Column factor;
        for (int k = 0; k < w; ++k) {
            const T length2 = sx[k] * sx[k] + sy[k] * sy[k] + sz[k] * sz[k];
            const T out_of_plane = c.normal_x[k] * sx[k] + c.normal_y[k] * sy[k] + c.normal_z[k] * sz[k];
            sx[k] -= out_of_plane * c.normal_x[k];
            sy[k] -= out_of_plane * c.normal_y[k];
            sz[k] -= out_of_plane * c.normal_z[k];
            const T projected2 = sx[k] * sx[k] + sy[k] * sy[k] + sz[k] * sz[k];
            const bool restore = (out_of_plane * out_of_plane > round_off * length2) & (projected2 > T(0));
            const T restored2 = length2 / projected2;  // NaN for 0/0: not selected
            factor[k] = lane_select(restore, restored2, T(1));
        }
        sqrt_lanes<T>(factor);
        Column magnitude2, k_t, fx, fy, fz, limit;
        for (int k = 0; k < w; ++k) {
            sx[k] *= factor[k];
            sy[k] *= factor[k];
            sz[k] *= factor[k];
            const T along = c.normal_x[k] * c.increment_x[k] + c.normal_y[k] * c.increment_y[k] + c.normal_z[k] * c.increment_z[k];
            sx[k] += c.increment_x[k] - along * c.normal_x[k];
            sy[k] += c.increment_y[k] - along * c.normal_y[k];
            sz[k] += c.increment_z[k] - along * c.normal_z[k];
            k_t[k] = ratio_ * T(2) * c.effective_modulus[k] * c.contact_radius[k];
            fx[k] = -k_t[k] * sx[k];
            fy[k] = -k_t[k] * sy[k];
            fz[k] = -k_t[k] * sz[k];
            const T n = c.normal_force[k];
            const T magnitude = lane_select(n < T(0), -n, n), compressive = lane_select(n > T(0), n, T(0));
            limit[k] = mu_ * lane_select(absolute, magnitude, compressive);
            magnitude2[k] = fx[k] * fx[k] + fy[k] * fy[k] + fz[k] * fz[k];
        }
        Column root = magnitude2;
        sqrt_lanes<T>(root);
        for (int k = 0; k < w; ++k) {
            const bool sliding = magnitude2[k] > limit[k] * limit[k];
            const T shrink = limit[k] / root[k];
            const T scale = lane_select(sliding, shrink, T(1));
            fx[k] *= scale;
            fy[k] *= scale;
            fz[k] *= scale;
            const T slid_x = -fx[k] / k_t[k], slid_y = -fy[k] / k_t[k], slid_z = -fz[k] / k_t[k];
            // Out of touch (or a = 0): no force, and the spring is reset.
            const bool held = (c.touching[k] > T(0)) & (c.contact_radius[k] > T(0));
            sx[k] = lane_select(held, lane_select(sliding, slid_x, sx[k]), T(0));
            sy[k] = lane_select(held, lane_select(sliding, slid_y, sy[k]), T(0));
            sz[k] = lane_select(held, lane_select(sliding, slid_z, sz[k]), T(0));
            c.tangential_x[k] = lane_select(held, fx[k], T(0));
            c.tangential_y[k] = lane_select(held, fy[k], T(0));
            c.tangential_z[k] = lane_select(held, fz[k], T(0));
        }
        for (int k = 0; k < c.size; ++k) {
            auto& e = history(k).elongation;
            e[0] = sx[k];
            e[1] = sy[k];
            e[2] = sz[k];
        }
    }

private:
    T mu_;
    T ratio_;
    TensileSliding tensile_;
};

}  // namespace powdem
