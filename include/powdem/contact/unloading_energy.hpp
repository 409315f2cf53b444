#pragma once
/// @file
/// The elastic energy along a Mesarovic-Johnson unloading branch (docs/theory.md section 10): the
/// work W(x) = integral of N dh from a = 0 to a = x a0 along Eq. 9-11, in closed form for the
/// paper's geometry and with one quadrature for the displacement-consistent variant. The stored
/// energy of a contact on the branch is W(x) - W(x_ref), x_ref the zero-load ratio (Eq. 20).

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <boost/math/quadrature/gauss.hpp>

#include "powdem/contact/detail/circular_segment.hpp"
#include "powdem/contact/mesarovic_johnson.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

namespace detail {

/// I(x) = integral of t^(5/2) / sqrt(1 - t^2) from 0 to x = B(x^2; 7/4, 1/2) / 2: below x = 1/2 its
/// series sum c_n x^(2n+7/2) / (2n + 7/2), c_n = binom(2n, n) / 4^n (to eps, ratio <= 1/4); above,
/// the complete B(7/4, 1/2) / 2 (from std::tgamma, once) less the integral of cos(p)^(5/2) from 0 to
/// acos(x) (t = cos p), by Gauss-Legendre: cos^(5/2) is analytic there, its nearest singularity
/// p = pi/2 half an interval beyond acos(1/2), so 15 points reach eps (Boost's incomplete beta
/// takes 2 us, the quadrature 0.05-0.2).
template <Real T>
[[nodiscard]] T adhesive_work_integral(T x) {
    if (x < circular_segment_series_limit<T>) {
        const T x2 = x * x;
        T c = T(1);
        T power = x2 * x * std::sqrt(x);  // x^(7/2)
        T sum = power / T(3.5);
        for (int n = 1; n < 200; ++n) {
            c *= T(2 * n - 1) / T(2 * n);
            power *= x2;
            const T term = c * power / (T(2 * n) + T(3.5));
            sum += term;
            if (term <= std::numeric_limits<T>::epsilon() * sum) break;
        }
        return sum;
    }
    // B(7/4, 1/2) / 2 = Gamma(7/4) Gamma(1/2) / (2 Gamma(9/4))
    static const T whole = std::tgamma(T(7) / T(4)) * std::sqrt(pi_v<T>) / (T(2) * std::tgamma(T(9) / T(4)));
    if (x >= T(1)) return whole;
    auto integrand = [](T p) {
        const T c = std::cos(p);
        return c * c * std::sqrt(c);
    };
    // Fewer points on a shorter interval, whose ellipse of analyticity is wider: 5 points reach
    // eps up to acos(x) = 0.2 (x > 0.98, most unloading contacts), 10 up to 0.6.
    const T p = std::acos(x);
    if (p < T(0.2)) return whole - boost::math::quadrature::gauss<T, 5>::integrate(integrand, T(0), p);
    if (p < T(0.6)) return whole - boost::math::quadrature::gauss<T, 10>::integrate(integrand, T(0), p);
    return whole - boost::math::quadrature::gauss<T, 15>::integrate(integrand, T(0), p);
}

}  // namespace detail

/// W(x) = integral of N_u dh from a = 0 to a = x a0 along Eq. 9-11: N_u = A f(x) - K x^(3/2)
/// (A = 2 p0 a0^2, K = 2 sqrt(2 pi w E_pq) a0^(3/2)) and dh = H x / sqrt(1 - x^2) dx (H = h_u(0)).
/// With x = sin(t), the first term integrates to A H [x - sqrt(1 - x^2) asin(x) - x^3 / 3]; the
/// adhesive one to -K H I(x), I(x) = B(x^2; 7/4, 1/2) / 2 with B the incomplete beta function
/// (detail::adhesive_work_integral). x in [0, 1].
template <Real T>
[[nodiscard]] T unloading_work(const ElasticUnloading<T>& u, T x) {
    const T a0 = u.plastic_contact_radius();
    const T area_term = T(2) * u.contact_pressure() * a0 * a0;  // A
    const T h = u.full_recovery();                               // H
    const T s = std::sqrt((T(1) - x) * (T(1) + x));
    // g = x - s asin(x) - x^3/3 = sum over n >= 1 of c_n x^(2n+3) / (2n+3), c_n = c_(n-1) 2n / (2n+1)
    // (the series of x asin(x) / sqrt(1 - x^2) - x^2, integrated): below x = 1/2 the series, since
    // the closed form cancels to eps / x^4 there.
    T g = T(0);
    if (x < detail::circular_segment_series_limit<T>) {
        const T x2 = x * x;
        T c = T(1);
        T power = x2 * x;  // x^(2n+3) for n = 0
        for (int n = 1; n < 200; ++n) {
            c *= T(2 * n) / T(2 * n + 1);
            power *= x2;
            const T term = c * power / T(2 * n + 3);
            g += term;
            if (term <= std::numeric_limits<T>::epsilon() * g) break;
        }
    } else {
        g = x - s * std::acos(s) - x * x * x / T(3);
    }
    T work = area_term * h * g;
    if (u.work_of_adhesion() > T(0) && x > T(0)) {
        const T k = -u.adhesion_load(T(1));  // K = 2 sqrt(2 pi w E_pq) a0^(3/2), Eq. 11's adhesive term at a = a0
        work -= k * h * detail::adhesive_work_integral(x);
    }
    return work;
}

/// W(x) along the displacement-consistent variant (docs/theory.md section 3 (i)), whose overlap
/// also loses the punch displacement P sqrt(x) (P = sqrt(2 pi w a0 / E_pq)): W(x) = unloading_work
/// - (A P / 2) J(x) + K P x^2 / 4, with J(x) = integral of f(t) t^(-1/2) from 0 to x by 20-point
/// Gauss-Legendre in asin(t), where the integrand is smooth but for a t^(5/2) start.
template <Real T>
[[nodiscard]] T consistent_unloading_work(const ElasticUnloading<T>& u, T x) {
    T work = unloading_work(u, x);
    if (!(u.work_of_adhesion() > T(0)) || !(x > T(0))) return work;
    const T a0 = u.plastic_contact_radius();
    const T area_term = T(2) * u.contact_pressure() * a0 * a0;
    const T k = -u.adhesion_load(T(1));  // K, as in unloading_work
    const T p = u.punch_displacement(T(1));
    auto integrand = [](T theta) {
        const T st = std::sin(theta);
        const T ct = std::cos(theta);
        return (theta - st * ct) / std::sqrt(st) * ct;
    };
    const T j = boost::math::quadrature::gauss<T, 20>::integrate(integrand, T(0), std::asin(std::min(x, T(1))));
    return work - area_term * p / T(2) * j + k * p * x * x / T(4);
}

/// The radius ratio the stored energy of a branch is measured from: the zero load of Eq. 20, or
/// x = 1 when the whole branch is tensile (c > 0.540, no zero). The stored energy is then never
/// negative: it is the work the contact gives back before its load vanishes (or, on a tensile
/// branch, that a neck holds once stretched). Found to 1e-10 by Newton on x^(3/2) f(x)/x^3 = s
/// from the small-c root (3 s / 2)^(2/3), where two or three steps reach it; by the bracketed root
/// (zero_load_radius_ratio) beyond x = 0.3, or where Newton has not settled. An error dx in the
/// reference moves the energy by W''(x_ref) dx^2 / 2 only: W is stationary there.
template <Real T>
[[nodiscard]] T energy_reference_radius_ratio(T c) {
    if (!(c > T(0))) return T(0);
    const T s = std::sqrt(T(2) * c * (T(2) * detail::pi_v<T> - T(4)));
    T x = std::cbrt(T(1.5) * s * T(1.5) * s);
    if (x < T(0.3)) {
        for (int i = 0; i < 6; ++i) {
            const T root_x = std::sqrt(x);
            const T q = x * root_x * detail::circular_segment_over_cube(x);  // f(x) / x^(3/2)
            const T dq = T(2) * root_x / std::sqrt((T(1) - x) * (T(1) + x)) - T(1.5) * q / x;
            const T step = (q - s) / dq;
            x -= step;
            // 1e-10 of x is enough (the error moves the energy by ~1e-20 of it); float stops at its eps.
            if (std::abs(step) <= std::max(T(1e-10), T(64) * std::numeric_limits<T>::epsilon()) * x) return x;
        }
    }
    return zero_load_radius_ratio(c).value_or(T(1));
}


/// The functions above for ElasticPlasticAdhesive::potential, which names this class only (declared
/// in elastic_plastic_adhesive.hpp, defined here) so that the law's header does not pull in the
/// quadrature for every user: calling potential() needs this header (energy_tracking.hpp includes it).
template <Real T>
struct UnloadingEnergy {
    [[nodiscard]] static T work(const ElasticUnloading<T>& u, T x) { return unloading_work(u, x); }
    [[nodiscard]] static T consistent_work(const ElasticUnloading<T>& u, T x) { return consistent_unloading_work(u, x); }
    [[nodiscard]] static T reference_radius_ratio(T c) { return energy_reference_radius_ratio(c); }
};

}  // namespace powdem
