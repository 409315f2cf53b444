#pragma once
// A harness that drives any normal or tangential law (powdem's or a user's) through a prescribed
// path and checks the properties every physically sound law must have:
//   - force continuity across regime switches, except at jumps the law documents (snap, onset of
//     adhesive unloading, re-touch);
//   - passivity: no work created over a closed cycle of overlaps;
//   - reversibility of elastic branches: retracing a path retraces the forces;
//   - the Coulomb bound of a tangential law.
// It knows nothing of powdem's laws beyond the NormalLaw / TangentialLaw concepts.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <string>
#include <span>
#include <vector>

#include "powdem/contact/concepts.hpp"
#include "powdem/contact/normal_response.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem::harness {

/// law's response at overlap h with the contact at rest: a law that sees the motion (a dashpot)
/// is driven quasi-statically, dh/dt = 0.
template <NormalLaw Law>
[[nodiscard]] NormalResponse<typename Law::scalar_type> at_rest(const Law& law, typename Law::scalar_type h,
                                                                const PairProperties<typename Law::scalar_type>& pair,
                                                                typename Law::history_type& history) noexcept {
    ContactKinematics<typename Law::scalar_type> k;
    k.overlap = h;
    return evaluate_normal_law(law, k, pair, history);
}

template <Real T>
struct LawSample {
    T overlap{};
    T force{};
    T contact_radius{};
    T stiffness{};  // the law's published bound after this point
    NormalState state = NormalState::separated;
};

// Overlaps along straight segments through the waypoints, points_per_segment steps per segment
// (the first waypoint included once).
template <Real T>
[[nodiscard]] std::vector<T> piecewise_linear_path(std::span<const T> waypoints, int points_per_segment) {
    if (waypoints.size() < 2) throw invalid_parameter("powdem: waypoints needs at least 2 points (got " + std::to_string(waypoints.size()) + ")");
    if (points_per_segment < 1) throw invalid_parameter("powdem: points_per_segment = " + std::to_string(points_per_segment) + " is outside the allowed range [1, +inf)");
    for (const T w : waypoints) {
        if (!std::isfinite(w)) throw invalid_parameter("powdem: waypoint = " + detail::format_value(w) + " is outside the allowed range (-inf, +inf)");
    }
    std::vector<T> path{waypoints.front()};
    for (std::size_t s = 0; s + 1 < waypoints.size(); ++s) {
        for (int i = 1; i <= points_per_segment; ++i) {
            path.push_back(waypoints[s] + (waypoints[s + 1] - waypoints[s]) * T(i) / T(points_per_segment));
        }
    }
    return path;
}

/// Overlaps of one straight path segment, ordered from h_begin (excluded) to h_end (included):
/// `points` uniform steps plus every overlap of `extra` within the segment (e.g. where a law
/// changes branch, from the law's own queries), dropping any within `resolution` of h_begin or of
/// the overlap before it. The last overlap is h_end exactly; h_begin == h_end gives none.
/// Throws invalid_parameter for points < 1 or a resolution outside [0, +inf).
template <Real T>
[[nodiscard]] std::vector<T> segment_overlaps(T h_begin, T h_end, int points, std::span<const T> extra, T resolution) {
    if (points < 1) throw invalid_parameter("powdem: points = " + std::to_string(points) + " is outside the allowed range [1, +inf)");
    require_non_negative("resolution", resolution);
    if (h_begin == h_end) return {};
    const T lo = std::min(h_begin, h_end);
    const T hi = std::max(h_begin, h_end);
    std::vector<T> h;
    for (int i = 1; i <= points; ++i) h.push_back(std::lerp(h_begin, h_end, T(i) / T(points)));
    for (const T v : extra) {
        if (v >= lo && v <= hi) h.push_back(v);
    }
    if (h_end > h_begin) {
        std::sort(h.begin(), h.end());
    } else {
        std::sort(h.begin(), h.end(), std::greater<>());
    }
    std::vector<T> out;
    for (const T v : h) {
        if (std::abs(v - h_begin) <= resolution) continue;
        if (!out.empty() && std::abs(v - out.back()) <= resolution) continue;
        out.push_back(v);
    }
    // A near-duplicate of h_end may have taken its place: put h_end itself there.
    if (out.empty() || out.back() != h_end) {
        if (!out.empty() && std::abs(out.back() - h_end) <= resolution) {
            out.back() = h_end;
        } else {
            out.push_back(h_end);
        }
    }
    return out;
}

/// Drives the law along the path from `history` and leaves in it the state reached, so that a
/// path can be driven piece by piece, each piece chosen from where the last one left the contact.
template <NormalLaw Law>
[[nodiscard]] std::vector<LawSample<typename Law::scalar_type>> drive_from(
    const Law& law, const PairProperties<typename Law::scalar_type>& pair,
    std::span<const typename Law::scalar_type> path, typename Law::history_type& history) {
    std::vector<LawSample<typename Law::scalar_type>> samples;
    samples.reserve(path.size());
    for (const auto h : path) {
        const auto r = at_rest(law, h, pair, history);
        samples.push_back({h, r.force, r.contact_radius, law.stiffness(h, pair, history), r.state});
    }
    return samples;
}

/// Drives the law along the path, starting from the given history (default: a fresh contact).
template <NormalLaw Law>
[[nodiscard]] std::vector<LawSample<typename Law::scalar_type>> drive(
    const Law& law, const PairProperties<typename Law::scalar_type>& pair,
    std::span<const typename Law::scalar_type> path, typename Law::history_type history = {}) {
    return drive_from(law, pair, path, history);
}

template <Real T>
struct Discontinuity {
    std::size_t index{};  // between samples index-1 and index
    T overlap{};
    T jump{};             // force change beyond what the stiffness bound allows
    NormalState from{}, to{};
};

// Force steps larger than the law's own stiffness bound allows over the overlap step:
//   |N_i - N_{i-1}| > (1 + relative_tolerance) max(k_{i-1}, k_i) |h_i - h_{i-1}| + absolute_tolerance.
// A continuous law whose stiffness bound is honest reports none; every entry is a jump the law
// must document. allowed(from, to) filters documented jumps out.
template <Real T>
[[nodiscard]] std::vector<Discontinuity<T>> force_discontinuities(
    std::span<const LawSample<T>> samples, T relative_tolerance, T absolute_tolerance,
    const std::function<bool(NormalState, NormalState)>& allowed = {}) {
    require_non_negative("relative_tolerance", relative_tolerance);  // NaN would let every jump pass
    require_non_negative("absolute_tolerance", absolute_tolerance);
    std::vector<Discontinuity<T>> out;
    for (std::size_t i = 1; i < samples.size(); ++i) {
        const auto& p = samples[i - 1];
        const auto& q = samples[i];
        const T bound = (T(1) + relative_tolerance) * std::max(p.stiffness, q.stiffness) * std::abs(q.overlap - p.overlap) +
                        absolute_tolerance;
        const T step = std::abs(q.force - p.force);
        if (step > bound && !(allowed && allowed(p.state, q.state))) {
            out.push_back({i, q.overlap, step - bound, p.state, q.state});
        }
    }
    return out;
}

// Work done on the contact along the path, W = integral N dh (trapezoids). Over a closed path
// (first overlap == last) a passive law gives W >= 0: what it does not store it dissipates.
template <Real T>
[[nodiscard]] T work_done_on_contact(std::span<const LawSample<T>> samples) {
    T work = T(0);
    for (std::size_t i = 1; i < samples.size(); ++i) {
        work += (samples[i].force + samples[i - 1].force) / T(2) * (samples[i].overlap - samples[i - 1].overlap);
    }
    return work;
}

// The trapezoid error of work_done_on_contact: a force jump J within a step dh misplaces at most
// J dh / 2 of work. Use it as the tolerance of a passivity check.
template <Real T>
[[nodiscard]] T work_quadrature_bound(std::span<const LawSample<T>> samples) {
    T bound = T(0);
    for (std::size_t i = 1; i < samples.size(); ++i) {
        bound += std::abs(samples[i].force - samples[i - 1].force) * std::abs(samples[i].overlap - samples[i - 1].overlap) / T(2);
    }
    return bound;
}

// Drives the path, then the same path backwards from the state reached, and returns the largest
// |N_forward(h) - N_backward(h)| at equal overlaps. Zero (to rounding) on a reversible branch.
template <NormalLaw Law>
[[nodiscard]] typename Law::scalar_type retrace_mismatch(const Law& law,
                                                         const PairProperties<typename Law::scalar_type>& pair,
                                                         std::span<const typename Law::scalar_type> path,
                                                         typename Law::history_type history = {}) {
    using T = typename Law::scalar_type;
    std::vector<T> forward;
    forward.reserve(path.size());
    for (const T h : path) forward.push_back(at_rest(law, h, pair, history).force);
    T worst = T(0);
    for (std::size_t i = path.size(); i-- > 0;) {
        worst = std::max(worst, std::abs(at_rest(law, path[i], pair, history).force - forward[i]));
    }
    return worst;
}

// One step of a tangential test path: the normal response and the relative displacement increment.
template <Real T>
struct TangentialStep {
    NormalResponse<T> normal;
    Vector3<T> increment = Vector3<T>::Zero();
};

// Drives a tangential law with a fixed unit normal and returns, per step, |T| / limit where limit
// is law.sliding_limit(N) (laws with a Coulomb-type bound). A value above 1 breaks the bound.
template <TangentialLaw Law>
    requires requires(const Law& law, typename Law::scalar_type n) { law.sliding_limit(n); }
[[nodiscard]] std::vector<typename Law::scalar_type> coulomb_ratios(
    const Law& law, const PairProperties<typename Law::scalar_type>& pair, const Vector3<typename Law::scalar_type>& normal,
    std::span<const TangentialStep<typename Law::scalar_type>> steps, typename Law::history_type history = {}) {
    using T = typename Law::scalar_type;
    std::vector<T> ratios;
    ratios.reserve(steps.size());
    for (const auto& s : steps) {
        const Vector3<T> force = law.evaluate(normal, s.increment, s.normal, pair, history);
        const T limit = law.sliding_limit(s.normal.force);
        const T magnitude = force.norm();
        ratios.push_back(limit > T(0) ? magnitude / limit : (magnitude > T(0) ? std::numeric_limits<T>::infinity() : T(0)));
    }
    return ratios;
}

}  // namespace powdem::harness
