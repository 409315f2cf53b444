#pragma once
// Where an adhesion parameter c (Eq. 6) stands against the limits of the model (docs/theory.md section 3).

#include <cstdint>
#include <numbers>
#include <string_view>

#include "powdem/core/types.hpp"

namespace powdem {

/// Where the adhesion parameter c (Eq. 6) of a contact stands against the model's limits.
enum class AdhesionRegime : std::uint8_t {
    none,                   ///< c = 0: no adhesion
    asymptotic,             ///< c < 0.0085: the small-c (JKR crown) asymptotics hold
    elastic_unloading,      ///< c <= 0.1: predominantly elastic unloading, the model's range
    beyond_model,           ///< 0.1 < c <= 0.540: outside the elastic-unloading regime (reported)
    tensile_at_onset,       ///< 0.540 < c <= 2: Eq. 20 has no root, tensile already at a = a0
    plastic_separation,     ///< c > 2: separation by bulk plastic flow, outside the model
};

/// Below this c the small-c (JKR crown) asymptotics hold.
template <Real T>
inline constexpr T asymptotic_adhesion_limit = T(0.0085);
/// Up to this c unloading is predominantly elastic: the model's stated range.
template <Real T>
inline constexpr T elastic_unloading_adhesion_limit = T(0.1);
/// pi^2 / (16 (pi - 2)): above it asin(x) - x sqrt(1-x^2) = sqrt(2c(2pi-4)) x^(3/2) has no root in (0, 1].
template <Real T>
inline constexpr T zero_load_root_adhesion_limit =
    std::numbers::pi_v<T> * std::numbers::pi_v<T> / (T(16) * (std::numbers::pi_v<T> - T(2)));
/// Above this c the contact separates by bulk plastic flow, outside the model.
template <Real T>
inline constexpr T plastic_separation_adhesion_limit = T(2);

/// The regime of adhesion parameter c (NaN and c <= 0: none).
template <Real T>
[[nodiscard]] constexpr AdhesionRegime classify_adhesion(T c) noexcept {
    if (!(c > T(0))) return AdhesionRegime::none;
    if (c < asymptotic_adhesion_limit<T>) return AdhesionRegime::asymptotic;
    if (c <= elastic_unloading_adhesion_limit<T>) return AdhesionRegime::elastic_unloading;
    if (c <= zero_load_root_adhesion_limit<T>) return AdhesionRegime::beyond_model;
    if (c <= plastic_separation_adhesion_limit<T>) return AdhesionRegime::tensile_at_onset;
    return AdhesionRegime::plastic_separation;
}

/// True when the contact lies outside the model's stated validity (c > 0.1).
[[nodiscard]] constexpr bool outside_model(AdhesionRegime r) noexcept {
    return r == AdhesionRegime::beyond_model || r == AdhesionRegime::tensile_at_onset ||
           r == AdhesionRegime::plastic_separation;
}

/// A readable name of the regime, with its range of c.
[[nodiscard]] constexpr std::string_view to_string(AdhesionRegime r) noexcept {
    switch (r) {
        case AdhesionRegime::none: return "none";
        case AdhesionRegime::asymptotic: return "asymptotic (c < 0.0085)";
        case AdhesionRegime::elastic_unloading: return "elastic unloading (c <= 0.1)";
        case AdhesionRegime::beyond_model: return "beyond the model (0.1 < c <= 0.540)";
        case AdhesionRegime::tensile_at_onset: return "tensile at onset, Eq. 20 has no root (0.540 < c <= 2)";
        case AdhesionRegime::plastic_separation: return "separation by bulk plastic flow (c > 2)";
    }
    return "unknown";
}

}  // namespace powdem
