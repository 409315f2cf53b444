#pragma once
// Mesarovic-Johnson elastic unloading of a plastically flattened contact, with adhesion
// (docs/theory.md section 3, Eq. 6 and 9-13, and Eq. 20).
//
// x = a / a0 is the current contact radius over the radius at the end of loading. The functions
// of x and c alone are free functions; ElasticUnloading carries the dimensions of one contact.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <boost/math/tools/toms748_solve.hpp>

#include "powdem/contact/adhesion_regime.hpp"
#include "powdem/contact/detail/circular_segment.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

namespace detail {

template <Real T>
inline constexpr T pi_v = std::numbers::pi_v<T>;

// The root in (0, 1) of x^3 / (1 - x^2) = k, k > 0, written x^3 + k x^2 - k = 0 so that nothing
// cancels: F(0) = -k < 0 < F(1) = 1 brackets it for every k.
// k = 0 gives 0; a NaN or negative k gives NaN (propagated, never a plausible number).
template <Real T>
T cube_ratio_root(T k) {
    if (k == T(0)) return T(0);
    if (!(k > T(0)) || !std::isfinite(k)) return std::numeric_limits<T>::quiet_NaN();
    auto f = [k](T x) { return x * x * (x + k) - k; };
    std::uintmax_t iterations = 200;
    const auto tolerance = boost::math::tools::eps_tolerance<T>(std::numeric_limits<T>::digits - 2);
    const auto [lo, hi] = boost::math::tools::toms748_solve(f, T(0), T(1), -k, T(1), tolerance, iterations);
    return lo + (hi - lo) / T(2);
}

}  // namespace detail

// Eq. 6: c = pi w E_pq / ((2 pi - 4) p0^2 a0)
template <Real T>
[[nodiscard]] T adhesion_parameter(T work_of_adhesion, T effective_modulus, T contact_pressure,
                                   T plastic_contact_radius) noexcept {
    using detail::pi_v;
    return pi_v<T> * work_of_adhesion * effective_modulus /
           ((T(2) * pi_v<T> - T(4)) * contact_pressure * contact_pressure * plastic_contact_radius);
}

// Eq. 12: N_u / N0 = (2/pi)[asin x - x sqrt(1-x^2)] - 4 sqrt((1 - 2/pi) c / pi) x^(3/2)
template <Real T>
[[nodiscard]] T normalised_unloading_load(T x, T c) noexcept {
    using detail::pi_v;
    return T(2) / pi_v<T> * detail::circular_segment(x) -
           T(4) * std::sqrt((T(1) - T(2) / pi_v<T>) * c / pi_v<T>) * x * std::sqrt(x);
}

// Eq. 13, exact: the snap radius ratio, root of x^3 / (1 - x^2) = (9/4)(pi - 2) c (toms748).
// Throws invalid_parameter for c outside [0, +inf).
template <Real T>
[[nodiscard]] T snap_radius_ratio(T c) {
    require_non_negative("adhesion_parameter", c);
    return detail::cube_ratio_root(T(9) / T(4) * (detail::pi_v<T> - T(2)) * c);
}

// Eq. 13, small-c approximation: x_snap = (9 (pi - 2) / 4)^(1/3) c^(1/3).
template <Real T>
[[nodiscard]] T snap_radius_ratio_approx(T c) noexcept {
    return std::cbrt(T(9) * (detail::pi_v<T> - T(2)) / T(4) * c);
}

// The small-c limit of the pull-off load (JKR pull-off of the crown): N_min / N0 -> -(3/pi)(pi-2) c.
template <Real T>
[[nodiscard]] T pull_off_load_ratio_asymptote(T c) noexcept {
    return -T(3) / detail::pi_v<T> * (detail::pi_v<T> - T(2)) * c;
}

// Displacement-consistent variant (docs/theory.md section 3 (i)): with the adhesive punch displacement
// added to Eq. 10, a displacement-controlled contact fails where dh/da = 0,
// x^3 / (1 - x^2) = (pi - 2) c / 4.
template <Real T>
[[nodiscard]] T consistent_failure_radius_ratio(T c) {
    require_non_negative("adhesion_parameter", c);
    return detail::cube_ratio_root((detail::pi_v<T> - T(2)) / T(4) * c);
}

// Eq. 20: the radius ratio x0 = (a/a0)_0 at which the unloading load is zero,
//   asin(x) - x sqrt(1-x^2) = sqrt(2 c (2 pi - 4)) x^(3/2).
// c = 0 gives x0 = 0 (cohesionless unloading ends at a = 0). No root for c > pi^2/(16(pi-2)) =
// 0.540 (the contact is tensile already at a = a0): returns nullopt.
template <Real T>
[[nodiscard]] std::optional<T> zero_load_radius_ratio(T c) {
    require_non_negative("adhesion_parameter", c);
    if (c == T(0)) return T(0);
    const T s = std::sqrt(T(2) * c * (T(2) * detail::pi_v<T> - T(4)));
    // g(x) = f(x) / x^(3/2) - s rises from -s at 0 to pi/2 - s at 1; f/x^(3/2) = x^(3/2) f/x^3
    // evaluated through the series so that small roots (small c) keep full precision.
    auto g = [s](T x) { return x * std::sqrt(x) * detail::circular_segment_over_cube(x) - s; };
    const T g1 = detail::pi_v<T> / T(2) - s;
    if (!(g1 > T(0))) return std::nullopt;
    std::uintmax_t iterations = 200;
    const auto tolerance = boost::math::tools::eps_tolerance<T>(std::numeric_limits<T>::digits - 2);
    const auto [lo, hi] = boost::math::tools::toms748_solve(g, T(0), T(1), -s, g1, tolerance, iterations);
    return lo + (hi - lo) / T(2);
}

/// One point of the normalised unloading curve of Eq. 12 (the paper's Fig. 2).
template <Real T>
struct NormalisedUnloadingPoint {
    T radius_ratio;     ///< x = a / a0
    T recovered_ratio;  ///< h_u / h_u(0) = sqrt(1 - x^2) (Eq. 10)
    T load_ratio;       ///< N_u / N0 (Eq. 12)
};

/// The paper's Fig. 2 for the adhesion parameter c: Eq. 12 against Eq. 10, x falling from 1 to
/// the snap (Eq. 13; to 0 for c = 0), at points + 1 radius ratios uniform in x and, for c > 0, as
/// many again over the tensile part, from 5 % above x0 of Eq. 20 (from 1 if it has no root) down
/// to the snap, which it can otherwise miss (a few 1e-3 of x wide for small c); no repeats. The
/// last point is the snap. Throws invalid_parameter for c outside [0, +inf) or points < 1.
template <Real T>
[[nodiscard]] std::vector<NormalisedUnloadingPoint<T>> normalised_unloading_curve(T c, int points) {
    require_non_negative("adhesion_parameter", c);
    if (points < 1) throw invalid_parameter("powdem: points = " + std::to_string(points) + " is outside the allowed range [1, +inf)");
    const T x_snap = c > T(0) ? snap_radius_ratio(c) : T(0);
    std::vector<T> xs;
    for (int i = 0; i <= points; ++i) xs.push_back(std::lerp(x_snap, T(1), T(i) / T(points)));
    if (c > T(0)) {
        const auto x_zero = zero_load_radius_ratio(c);
        const T top = x_zero ? std::min(T(1), *x_zero * T(1.05)) : T(1);
        for (int i = 0; i <= points; ++i) xs.push_back(std::lerp(x_snap, top, T(i) / T(points)));
    }
    std::sort(xs.begin(), xs.end(), std::greater<>());
    xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
    std::vector<NormalisedUnloadingPoint<T>> curve;
    for (const T x : xs) curve.push_back({x, std::sqrt((T(1) - x) * (T(1) + x)), normalised_unloading_load(x, c)});
    return curve;
}

// One plastically loaded contact unloading elastically: p0 = 3 Sigma_pq, a0 the contact radius
// at the end of loading, E_pq and w.
template <Real T>
class ElasticUnloading {
public:
    ElasticUnloading(T contact_pressure, T plastic_contact_radius, T effective_modulus, T work_of_adhesion)
        : p0_(require_positive("contact_pressure", contact_pressure)),
          a0_(require_positive("plastic_contact_radius", plastic_contact_radius)),
          e_(require_positive("effective_modulus", effective_modulus)),
          w_(require_non_negative("work_of_adhesion", work_of_adhesion)) {}

    // For laws that build one per evaluation from pair properties already validated.
    struct unchecked_tag {};
    ElasticUnloading(unchecked_tag, T contact_pressure, T plastic_contact_radius, T effective_modulus,
                     T work_of_adhesion) noexcept
        : p0_(contact_pressure), a0_(plastic_contact_radius), e_(effective_modulus), w_(work_of_adhesion) {}

    [[nodiscard]] T contact_pressure() const noexcept { return p0_; }
    [[nodiscard]] T plastic_contact_radius() const noexcept { return a0_; }
    [[nodiscard]] T effective_modulus() const noexcept { return e_; }
    [[nodiscard]] T work_of_adhesion() const noexcept { return w_; }

    // N0 = pi p0 a0^2, the load at the start of unloading.
    [[nodiscard]] T initial_load() const noexcept { return detail::pi_v<T> * p0_ * a0_ * a0_; }

    // Eq. 6
    [[nodiscard]] T adhesion_parameter() const noexcept { return powdem::adhesion_parameter(w_, e_, p0_, a0_); }
    [[nodiscard]] AdhesionRegime adhesion_regime() const noexcept { return classify_adhesion(adhesion_parameter()); }

    // h_u(0) = 2 p0 a0 / E_pq: the indentation recovered by a full unloading.
    [[nodiscard]] T full_recovery() const noexcept { return T(2) * p0_ * a0_ / e_; }

    // Eq. 10: h_u(x) = (2 p0 a0 / E_pq) sqrt(1 - x^2)
    [[nodiscard]] T recovered_indentation(T x) const noexcept {
        return full_recovery() * std::sqrt((T(1) - x) * (T(1) + x));
    }

    // s = h_u / h_u(0), the fraction of the full recovery, as h_u E_pq / (2 p0 a0): one division
    // (the lane kernel of the unloading law computes it the same way).
    [[nodiscard]] T recovery_fraction(T recovered) const noexcept { return recovered * e_ / (T(2) * p0_ * a0_); }

    // Inverse of Eq. 10: x = sqrt(1 - s^2), s = h_u / h_u(0), clamped to [0, 1]; NaN propagates.
    // The factored form (1 - s)(1 + s) avoids rounding s^2 near x = 0 (s -> 1); there the problem
    // itself loses (s/x)^2 of relative precision.
    [[nodiscard]] T radius_ratio(T recovered) const noexcept { return radius_ratio_of_fraction(recovery_fraction(recovered)); }

    // First term of Eq. 11: 2 p0 a0^2 [asin x - x sqrt(1-x^2)], the load without adhesion.
    [[nodiscard]] T load_without_adhesion(T x) const noexcept {
        return T(2) * p0_ * a0_ * a0_ * detail::circular_segment(x);
    }

    // Second term of Eq. 11: -2 sqrt(2 pi w E_pq) a^(3/2) (tensile), as -2 sqrt(2 pi w E_pq a) a:
    // one square root.
    [[nodiscard]] T adhesion_load(T x) const noexcept {
        const T a = x * a0_;
        return -T(2) * std::sqrt(T(2) * detail::pi_v<T> * w_ * e_ * a) * a;
    }

    // Eq. 11
    [[nodiscard]] T load(T x) const noexcept { return load_without_adhesion(x) + adhesion_load(x); }

    // Eq. 11 at the recovered indentation h_u itself: s = sqrt(1 - x^2) = h_u / h_u(0) is exact
    // there, so near x = 1 (just below h0) the load keeps the precision of the overlap instead of
    // losing ~sqrt(eps) through the rounded x. Returns x and the load without adhesion; add
    // adhesion_load(x) for Eq. 11 in full.
    struct LoadAtRecovery {
        T radius_ratio;
        T load_without_adhesion;
    };
    [[nodiscard]] LoadAtRecovery load_at_recovery(T recovered) const noexcept {
        const T fraction = recovery_fraction(recovered);
        const T x = radius_ratio_of_fraction(fraction);
        const T s = std::clamp(fraction, T(0), T(1));
        return {x, T(2) * p0_ * a0_ * a0_ * detail::circular_segment(x, s)};
    }

    // The same given x and its complement s = sqrt(1 - x^2) computed elsewhere.
    [[nodiscard]] T load_without_adhesion(T x, T s) const noexcept {
        return T(2) * p0_ * a0_ * a0_ * detail::circular_segment(x, s);
    }

    // Eq. 13 (exact root) and the pull-off load N_u(x_snap).
    [[nodiscard]] T snap_radius_ratio() const { return powdem::snap_radius_ratio(adhesion_parameter()); }
    [[nodiscard]] T snap_load() const { return load(snap_radius_ratio()); }

    // delta_c = (2 pi - 4) p0 a0 / (pi E_pq): height of the crown u(0, a0) - u(a0, a0). c = w / (p0 delta_c).
    [[nodiscard]] T crown_height() const noexcept {
        return (T(2) * detail::pi_v<T> - T(4)) * p0_ * a0_ / (detail::pi_v<T> * e_);
    }

    // Displacement-consistent variant (section 3 (i)): the adhesive punch's own displacement
    // sqrt(2 pi w a / E_pq), added to h_u.
    [[nodiscard]] T punch_displacement(T x) const noexcept {
        return std::sqrt(T(2) * detail::pi_v<T> * w_ * x * a0_ / e_);
    }
    [[nodiscard]] T consistent_recovered_indentation(T x) const noexcept {
        return recovered_indentation(x) + punch_displacement(x);
    }
    [[nodiscard]] T consistent_failure_radius_ratio() const {
        return powdem::consistent_failure_radius_ratio(adhesion_parameter());
    }

private:
    // x = sqrt(1 - s^2) of the fraction s = h_u / h_u(0), clamped as radius_ratio() describes.
    [[nodiscard]] static T radius_ratio_of_fraction(T s) noexcept {
        if (std::isnan(s)) return s;
        if (s <= T(0)) return T(1);
        if (s >= T(1)) return T(0);
        return std::sqrt((T(1) - s) * (T(1) + s));
    }

    T p0_, a0_, e_, w_;
};

}  // namespace powdem
