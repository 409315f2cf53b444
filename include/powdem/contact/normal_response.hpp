#pragma once
// What a normal contact law returns, and the states a contact passes through (docs/theory.md sections 2-3).

#include <cstdint>
#include <string_view>

#include "powdem/core/types.hpp"

namespace powdem {

/// The branch of the normal law a contact is on.
enum class NormalState : std::uint8_t {
    separated,  ///< not touching, never loaded past yield (or no plastic history)
    elastic,    ///< Hertz loading or unloading below h_y (reversible, no adhesion)
    plastic,    ///< plastic similarity loading, h = h0 (Eq. 4-5)
    unloading,  ///< Mesarovic-Johnson elastic unloading with adhesion, h < h0 (Eq. 9-11)
    detached,   ///< snapped (Eq. 13) or unloaded to zero; no load until the surfaces touch again
    reformed,   ///< re-formed contact on the elastic unloading curve without adhesion, h < h0
};

/// A readable name of the state.
[[nodiscard]] constexpr std::string_view to_string(NormalState s) noexcept {
    switch (s) {
        case NormalState::separated: return "separated";
        case NormalState::elastic: return "elastic";
        case NormalState::plastic: return "plastic";
        case NormalState::unloading: return "unloading";
        case NormalState::detached: return "detached";
        case NormalState::reformed: return "reformed";
    }
    return "unknown";
}

/// True while the surfaces are in contact (a force may act).
[[nodiscard]] constexpr bool in_contact(NormalState s) noexcept {
    return s != NormalState::separated && s != NormalState::detached;
}

/// What a normal law returns for one contact and step.
template <Real T>
struct NormalResponse {
    T force{};           ///< N: compressive positive, tensile (adhesive) negative
    T contact_radius{};  ///< a
    NormalState state = NormalState::separated;
};

}  // namespace powdem
