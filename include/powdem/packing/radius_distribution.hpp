#pragma once
/// \file
/// The radii of a packing: monosize, uniform, log-normal (truncated) or a given list, drawn
/// reproducibly from a seeded generator; and the statistics of the radii a packing realised.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// The law radii are drawn from.
enum class RadiusLaw : std::uint8_t {
    uniform,     ///< uniform in [min_radius, max_radius] (min == max: monosize)
    log_normal,  ///< ln r normal with median `median` and standard deviation `log_sigma`, truncated to [min_radius, max_radius]
    list,        ///< the radii of `values`, in order, repeated to make up the count
};

/// A radius distribution. Build it with the factories; `min_radius` and `max_radius` bound every
/// radius it can draw (the largest sets the linked-cell bins, the smallest the neighbour skin).
template <Real T>
struct RadiusDistribution {
    T min_radius{};  ///< smallest radius it can draw (m)
    T max_radius{};  ///< largest radius it can draw (m)
    RadiusLaw law = RadiusLaw::uniform;
    T median{};      ///< log-normal: exp(mean of ln r) (m)
    T log_sigma{};   ///< log-normal: standard deviation of ln r
    std::vector<T> values{};  ///< list: the radii (m)

    /// Every radius r.
    static RadiusDistribution monosize(T r) { return {r, r, RadiusLaw::uniform, T{}, T{}, {}}; }
    /// Uniform in [lo, hi].
    static RadiusDistribution uniform(T lo, T hi) { return {lo, hi, RadiusLaw::uniform, T{}, T{}, {}}; }
    /// Log-normal with the given median and standard deviation of ln r, truncated to [lo, hi]
    /// (drawn by rejection: the truncation must keep a fair share of the mass, checked by validate()).
    static RadiusDistribution log_normal(T median, T log_sigma, T lo, T hi) {
        return {lo, hi, RadiusLaw::log_normal, median, log_sigma, {}};
    }
    /// Log-normal truncated at `width` standard deviations either side of the median.
    static RadiusDistribution log_normal(T median, T log_sigma) {
        const T width = T(3);
        return log_normal(median, log_sigma, median * std::exp(-width * log_sigma), median * std::exp(width * log_sigma));
    }
    /// The given radii in order, repeated to make up the count (n of them: exactly these).
    static RadiusDistribution list(std::vector<T> radii) {
        RadiusDistribution d{};
        d.law = RadiusLaw::list;
        d.values = std::move(radii);
        if (!d.values.empty()) {
            d.min_radius = *std::min_element(d.values.begin(), d.values.end());
            d.max_radius = *std::max_element(d.values.begin(), d.values.end());
        }
        return d;
    }

    /// Throws invalid_parameter naming `what` (e.g. "radii") and the bad member unless the
    /// distribution is well formed.
    void validate(const std::string& what = "radii") const {
        if (law == RadiusLaw::list) {  // first: the bounds come from the values
            if (values.empty()) throw invalid_parameter("powdem: " + what + ": a list distribution needs at least one radius (got 0)");
            for (std::size_t i = 0; i < values.size(); ++i) require_positive(what + ".values[" + std::to_string(i) + "]", values[i]);
        }
        require_positive(what + ".min_radius", min_radius);
        require_in_range(what + ".max_radius", max_radius, min_radius, Bound::closed, std::numeric_limits<T>::infinity(),
                         Bound::open);
        if (law == RadiusLaw::log_normal) {
            require_positive(what + ".median", median);
            require_in_range(what + ".log_sigma", log_sigma, T(0), Bound::open, T(2), Bound::closed);
            // Rejection sampling must accept a fair share: at least 1 % of the mass in [lo, hi].
            const T kept = mass_between(std::log(min_radius), std::log(max_radius), T(0));
            if (!(kept >= T(0.01))) {
                throw invalid_parameter("powdem: " + what + ": [min_radius, max_radius] = [" +
                                        detail::format_value(min_radius) + ", " + detail::format_value(max_radius) +
                                        "] keeps " + detail::format_value(kept) +
                                        " of the log-normal's mass; the allowed range is [0.01, 1]");
            }
        }
    }

    /// n radii, reproducible from rng.
    [[nodiscard]] std::vector<T> draw(std::size_t n, std::mt19937_64& rng) const {
        std::vector<T> out(n);
        if (law == RadiusLaw::list) {
            for (std::size_t i = 0; i < n; ++i) out[i] = values[i % values.size()];
        } else if (law == RadiusLaw::log_normal) {
            std::normal_distribution<T> normal(std::log(median), log_sigma);
            for (T& r : out) {
                do {
                    r = std::exp(normal(rng));
                } while (!(r >= min_radius && r <= max_radius));
            }
        } else {
            std::uniform_real_distribution<T> unit(T(0), T(1));
            for (T& r : out) r = min_radius + (max_radius - min_radius) * unit(rng);
        }
        return out;
    }

    /// E[r^3], in closed form: what sets how many particles of this distribution make a given
    /// solid volume (per-species distributions, random_packing.hpp).
    [[nodiscard]] T mean_cube() const {
        switch (law) {
            case RadiusLaw::list: {
                T s = T(0);
                for (const T r : values) s += r * r * r;
                return s / T(values.size());
            }
            case RadiusLaw::log_normal:
                // E[r^3 | lo < r < hi] = m^3 exp(9 s^2 / 2) P(shifted by 3 s^2) / P.
                return median * median * median * std::exp(T(4.5) * log_sigma * log_sigma) *
                       mass_between(std::log(min_radius), std::log(max_radius), T(3) * log_sigma * log_sigma) /
                       mass_between(std::log(min_radius), std::log(max_radius), T(0));
            case RadiusLaw::uniform:
            default:
                if (max_radius == min_radius) return min_radius * min_radius * min_radius;
                return (std::pow(max_radius, 4) - std::pow(min_radius, 4)) / (T(4) * (max_radius - min_radius));
        }
    }

private:
    // The normal mass of ln r in [a, b] with its mean moved up by `shift`.
    [[nodiscard]] T mass_between(T a, T b, T shift) const {
        const T mu = std::log(median) + shift;
        const auto cdf = [&](T x) { return T(0.5) * std::erfc(-(x - mu) / (log_sigma * std::numbers::sqrt2_v<T>)); };
        return cdf(b) - cdf(a);
    }
};

/// The statistics of the radii a packing realised (number-weighted, and the volume-weighted
/// median, the d50,3 of sieve analyses, as a radius).
template <Real T>
struct RadiusStatistics {
    std::size_t count = 0;
    T min{}, max{}, mean{}, standard_deviation{};
    T r10{}, r50{}, r90{};   ///< radii below which 10, 50, 90 % of the particles lie (by number)
    T r50_volume{};          ///< the radius below which half the solid volume lies
};

/// The statistics of `radii` (at least one). Quantiles: the nearest-rank definition.
template <Real T>
[[nodiscard]] RadiusStatistics<T> radius_statistics(std::vector<T> radii) {
    if (radii.empty()) throw invalid_parameter("powdem: radius_statistics needs at least one radius (got 0)");
    std::sort(radii.begin(), radii.end());
    RadiusStatistics<T> s;
    s.count = radii.size();
    s.min = radii.front();
    s.max = radii.back();
    T sum = T(0), sum_cube = T(0);
    for (const T r : radii) {
        sum += r;
        sum_cube += r * r * r;
    }
    s.mean = sum / T(s.count);
    T var = T(0);
    for (const T r : radii) var += (r - s.mean) * (r - s.mean);
    s.standard_deviation = std::sqrt(var / T(s.count));
    const auto rank = [&](T q) {
        const auto k = static_cast<std::size_t>(std::ceil(q * T(s.count)));
        return radii[std::clamp<std::size_t>(k, 1, s.count) - 1];
    };
    s.r10 = rank(T(0.1));
    s.r50 = rank(T(0.5));
    s.r90 = rank(T(0.9));
    T below = T(0);
    for (const T r : radii) {
        below += r * r * r;
        if (below >= T(0.5) * sum_cube) {
            s.r50_volume = r;
            break;
        }
    }
    return s;
}

}  // namespace powdem
