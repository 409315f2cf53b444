#pragma once
// A pair of particle indices, first < second in every list powdem builds (the first particle is
// the one the contact normal points away from).

#include <compare>
#include <cstdint>

namespace powdem {

struct IndexPair {
    std::uint32_t first = 0;
    std::uint32_t second = 0;
    friend constexpr auto operator<=>(const IndexPair&, const IndexPair&) = default;
};

}  // namespace powdem
