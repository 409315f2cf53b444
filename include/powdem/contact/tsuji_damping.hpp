#pragma once
/// @file
/// The coefficient of restitution of a Hertz contact with Tsuji's dashpot (docs/theory.md
/// section 9), and its inverse: the damping factor alpha that gives a set restitution e.
///
/// With N = K h^(3/2) + alpha sqrt(m K) h^(1/4) dh/dt (K = (4/3) E_pq sqrt(r_pq), m = m_pq), the
/// scalings h = L x, t = sqrt(m / (K sqrt(L))) tau turn the impact into
///     x'' = -x^(3/2) - alpha x^(1/4) x',   x(0) = 0, x'(0) = 1,
/// whatever the speed, mass and stiffness: e = -x'(tau_end) at the return to x = 0 depends on alpha
/// alone. It is integrated here (Dormand-Prince 5(4) with dense output, Boost.Odeint) and the
/// return located on the dense output, to ~1e-10; the inverse is a bracketed root (TOMS 748).
/// The usual polynomial fit of alpha(e) is given for comparison only (tsuji_polynomial_factor).

#include <array>
#include <cmath>
#include <cstdint>

#include <boost/math/tools/roots.hpp>
#include <boost/numeric/odeint/stepper/generation.hpp>
#include <boost/numeric/odeint/stepper/runge_kutta_dopri5.hpp>

#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// The smallest restitution tsuji_damping_factor accepts: below it alpha is within 1e-3 of the
/// factor at which the contact no longer returns (e = 0), where e(alpha) is too steep to invert.
inline constexpr double tsuji_smallest_restitution = 1e-3;

/// e(alpha): the restitution of a Hertz impact with Tsuji's dashpot of factor alpha (>= 0): 1 at
/// alpha = 0, 0 when the contact does not return to h = 0 within 200 scaled times (the overdamped
/// limit, alpha above ~2.1). Relative accuracy ~1e-10 (the integration tolerance; tested).
/// (A template so that only a translation unit that calls it instantiates the integrator.)
template <Real T = double>
[[nodiscard]] T tsuji_restitution(T alpha) {
    require_non_negative("alpha", alpha);
    namespace ode = boost::numeric::odeint;
    using State = std::array<T, 2>;
    auto rhs = [alpha](const State& s, State& d, T) {
        const T x = s[0] > T(0) ? s[0] : T(0);  // past the return the contact is open
        d[0] = s[1];
        d[1] = -x * std::sqrt(x) - alpha * std::sqrt(std::sqrt(x)) * s[1];
    };
    const T tolerance = T(1e-12);  // absolute and relative per step: e to ~1e-10 (tested against an independent RK4)
    const T longest = T(200);      // scaled times: the undamped contact lasts 3.2
    auto stepper = ode::make_dense_output(tolerance, tolerance, ode::runge_kutta_dopri5<State, T, State, T>());
    stepper.initialize(State{T(0), T(1)}, T(0), T(1e-4));
    while (stepper.current_time() < longest) {
        const auto [t0, t1] = stepper.do_step(rhs);
        if (!(stepper.current_state()[0] < T(0))) continue;
        State s{};
        auto gap = [&](T t) {
            stepper.calc_state(t, s);
            return s[0];
        };
        std::uintmax_t iterations = 100;
        const auto root = boost::math::tools::toms748_solve(gap, t0, t1, boost::math::tools::eps_tolerance<T>(48), iterations);
        stepper.calc_state(T(0.5) * (root.first + root.second), s);
        return -s[1];
    }
    return T(0);
}

/// alpha(e): the factor of Tsuji's dashpot whose Hertz impact has restitution e, in
/// [tsuji_smallest_restitution, 1] (1: no dashpot, alpha = 0). Throws invalid_parameter outside.
template <Real T = double>
[[nodiscard]] T tsuji_damping_factor(T restitution) {
    require_in_range("restitution", restitution, T(tsuji_smallest_restitution), Bound::closed, T(1), Bound::closed);
    if (restitution == T(1)) return T(0);
    auto excess = [restitution](T alpha) { return tsuji_restitution(alpha) - restitution; };
    std::uintmax_t iterations = 200;
    // e(0) = 1 and e(3) = 0 bracket every allowed e; e falls monotonically in between.
    const auto root = boost::math::tools::toms748_solve(excess, T(0), T(3), boost::math::tools::eps_tolerance<T>(40), iterations);
    return T(0.5) * (root.first + root.second);
}

/// The polynomial fit of alpha(e) that LAMMPS's `damping tsuji` and other codes use, for
/// comparison with tsuji_damping_factor only: with the damping written as here it misses the set e
/// (docs/theory.md section 9 gives by how much).
[[nodiscard]] inline double tsuji_polynomial_factor(double e) noexcept {
    return 1.2728 + e * (-4.2783 + e * (11.087 + e * (-22.348 + e * (27.467 + e * (-18.022 + e * 4.8218)))));
}

}  // namespace powdem
