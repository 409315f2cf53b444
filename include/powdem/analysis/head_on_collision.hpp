#pragma once
/// @file
/// The head-on collision of two spheres under a contact model: the unit-level validation of DEM
/// contact laws (docs/theory.md section 9). The relative motion along the line of centres is
/// integrated with the engine's velocity Verlet (kick, drift, force with the half-step velocity,
/// kick), so a law sees the same kinematics as in Simulation. Hertz's closed forms of the
/// impact are here too.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

#include <boost/math/special_functions/beta.hpp>

#include "powdem/contact/contact_kinematics.hpp"
#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/normal_response.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// Hertz's largest overlap of an impact at relative speed v: (15 m_pq v^2 / (16 E_pq sqrt(r_pq)))^(2/5).
template <Real T>
[[nodiscard]] T hertz_impact_max_overlap(const PairProperties<T>& pair, T reduced_mass, T speed) {
    return std::pow(T(15) * reduced_mass * speed * speed / (T(16) * pair.effective_modulus * std::sqrt(pair.effective_radius)),
                    T(0.4));
}

/// Hertz's contact time of an impact at relative speed v: (h_max / v) 2 int_0^1 dx / sqrt(1 - x^(5/2))
/// = (h_max / v) (4/5) B(2/5, 1/2) = 2.9432 h_max / v.
template <Real T>
[[nodiscard]] T hertz_impact_duration(const PairProperties<T>& pair, T reduced_mass, T speed) {
    const T factor = T(0.8) * boost::math::beta(T(0.4), T(0.5));
    return factor * hertz_impact_max_overlap(pair, reduced_mass, speed) / speed;
}

/// Thornton's (1997) restitution of an elastic-perfectly plastic sphere impact, the published
/// analysis the elastic-plastic laws are compared with (docs/theory.md section 9): 1 up to his
/// yield speed V_y, above it
///     e = sqrt(6 sqrt(3) / 5) sqrt(1 - (V_y/V)^2 / 6) [ (V_y/V) / (V_y/V + 2 sqrt(6/5 - (V_y/V)^2 / 5)) ]^(1/4),
/// tending to 1.185 (V_y/V)^(1/4) as in Johnson's Contact Mechanics (ch. 11).
/// \param speed_over_yield_speed V / V_y (> 0), each speed in that model's own terms
template <Real T>
[[nodiscard]] T thornton_restitution(T speed_over_yield_speed) {
    require_positive("speed_over_yield_speed", speed_over_yield_speed);
    if (speed_over_yield_speed <= T(1)) return T(1);
    const T q = T(1) / speed_over_yield_speed;
    return std::sqrt(T(6) * std::sqrt(T(3)) / T(5)) * std::sqrt(T(1) - q * q / T(6)) *
           std::pow(q / (q + T(2) * std::sqrt(T(6) / T(5) - q * q / T(5))), T(0.25));
}

/// How finely a collision is integrated and how long it may last.
template <Real T>
struct CollisionSettings {
    /// Steps per Hertz contact time at the impact speed (hertz_impact_duration): the step is the
    /// same fraction of the impact at every speed. The restitution's error falls as 1/steps^2.
    int steps_per_contact = 4000;
    /// The pair counts as captured (restitution 0) if still in contact after this many Hertz
    /// contact times (an adhesive neck that the rebound cannot break).
    T longest_contact = T(100);
};

/// What one collision gives.
template <Real T>
struct CollisionResult {
    T impact_speed{};        ///< relative approach speed before contact (m/s)
    T restitution{};         ///< rebound speed / impact speed; 0 when captured
    T contact_time{};        ///< from first touch to the end of contact (s): the step where the law reports it open
    T max_overlap{};         ///< largest overlap (m)
    T max_force{};           ///< largest compressive normal force (N)
    T separation_overlap{};  ///< the overlap where the contact opened (m): < 0 past an adhesive neck, > 0 with a plastic dent
    bool captured = false;   ///< still in contact after CollisionSettings::longest_contact
    std::size_t steps = 0;   ///< time steps taken
};

/// Two spheres of reduced mass m_pq meeting head on at relative speed v (> 0), surfaces touching at
/// t = 0, under model (a ContactModel or any type with its evaluate; only the normal force acts,
/// the motion being along the line of centres). Throws invalid_parameter on a non-positive mass,
/// speed or step count.
/// \param observe called as observe(t, h, dh/dt, NormalResponse) after every step (optional)
template <class Model, class Observer>
[[nodiscard]] CollisionResult<typename Model::scalar_type> head_on_collision(
    const Model& model, const PairProperties<typename Model::scalar_type>& pair, typename Model::scalar_type reduced_mass,
    typename Model::scalar_type impact_speed, const CollisionSettings<typename Model::scalar_type>& settings,
    Observer&& observe) {
    using T = typename Model::scalar_type;
    require_positive("reduced_mass", reduced_mass);
    require_positive("impact_speed", impact_speed);
    require_in_range("steps_per_contact", T(settings.steps_per_contact), T(10), Bound::closed,
                     std::numeric_limits<T>::infinity(), Bound::open);
    require_positive("longest_contact", settings.longest_contact);
    const T duration = hertz_impact_duration(pair, reduced_mass, impact_speed);
    const T dt = duration / T(settings.steps_per_contact);
    const auto most_steps = static_cast<std::size_t>(std::ceil(settings.longest_contact * T(settings.steps_per_contact)));

    CollisionResult<T> out;
    out.impact_speed = impact_speed;
    typename Model::history_type history{};
    ContactKinematics<T> k;
    k.effective_mass = reduced_mass;
    k.time_step = dt;
    T h = T(0), rate = impact_speed;
    T acceleration = T(0);  // no force at first touch
    bool touched = false;
    for (std::size_t step = 1; step <= most_steps; ++step) {
        const T half = rate + T(0.5) * dt * acceleration;
        h += dt * half;
        k.overlap = h;
        k.overlap_rate = half;
        const NormalResponse<T> r = model.evaluate(k, pair, history).normal;
        acceleration = -r.force / reduced_mass;
        rate = half + T(0.5) * dt * acceleration;
        out.steps = step;
        observe(T(step) * dt, h, rate, r);
        if (!(std::isfinite(h) && std::isfinite(rate))) {
            throw numerical_failure("head_on_collision: the motion is not finite at step " + std::to_string(step));
        }
        const bool open = !in_contact(r.state);
        if (!open) {
            touched = true;
            out.max_overlap = std::max(out.max_overlap, h);
            out.max_force = std::max(out.max_force, r.force);
            continue;
        }
        if (touched || h < T(0)) {  // the contact has opened (or never closed: a law with no force at touch)
            out.contact_time = T(step) * dt;
            out.separation_overlap = h;
            out.restitution = std::max(T(0), -rate / impact_speed);
            return out;
        }
    }
    out.captured = true;
    out.contact_time = T(most_steps) * dt;
    out.restitution = T(0);
    return out;
}

/// head_on_collision without an observer.
template <class Model>
[[nodiscard]] CollisionResult<typename Model::scalar_type> head_on_collision(
    const Model& model, const PairProperties<typename Model::scalar_type>& pair, typename Model::scalar_type reduced_mass,
    typename Model::scalar_type impact_speed, const CollisionSettings<typename Model::scalar_type>& settings = {}) {
    return head_on_collision(model, pair, reduced_mass, impact_speed, settings, [](auto&&...) {});
}

}  // namespace powdem
