#pragma once
// Flat per-entry arrays derived from a CSR half list, for force loops that run over pair entries
// rather than rows, in parallel, and then gather each particle's force in a fixed order.
//
//   first()[p]      the first particle of entry p (the row it sits in); neighbours()[p] is the second
//   image()[p]      which lattice image of the second particle the pair uses, fixed when the list is
//                   built: code (n0 + 1) 9 + (n1 + 1) 3 + (n2 + 1) of the shift n in {-1, 0, 1}^3 that
//                   rounded_image adds. The branch vector is then x_j - x_i + H n, with H n from
//                   lattice_shifts(cell) of the current cell: the same arithmetic as
//                   rounded_image, so the same bits, without a matrix-vector product and rounding
//                   per pair and step. Between builds the image of an interacting pair cannot change
//                   (verlet_list.hpp: d = F d0 + u_j - u_i holds image by image), provided positions
//                   are not re-wrapped between builds.
//   incidence       CSR over particles: incidence_offsets()[j] .. [j+1] index incidence(), the
//                   entries p in which j is the second particle, ascending. Entries of j's own row
//                   all come after them (rows are ordered by their first index and j's partners there
//                   are larger), so "incidence first, then row" is the order in which a serial loop
//                   over entries reaches particle j.
// Shifts outside {-1, 0, 1}^3 need wrapped positions (fractional coordinates within [0, 1], to
// rounding): build() reports which pair breaks that instead of storing a wrong image.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>
#include <vector>

#include "powdem/cell/periodic_cell.hpp"
#include "powdem/core/types.hpp"
#include "powdem/neighbour/for_each_pair.hpp"

namespace powdem {

template <Real T>
class PairLayout {
public:
    static constexpr std::size_t no_entry = static_cast<std::size_t>(-1);

    // Returns no_entry, or the first entry whose image is not one of the 27 nearest. Without
    // with_incidence the incidence lists are left empty (a loop that never gathers).
    template <CsrHalfList List>
    std::size_t build(const List& list, const PeriodicCell<T>& cell,
                      std::type_identity_t<std::span<const Vector3<T>>> positions, bool with_incidence = true) {
        const std::span<const std::size_t> offsets = list.offsets();
        const std::span<const std::uint32_t> second = list.neighbours();
        const std::size_t n = offsets.empty() ? 0 : offsets.size() - 1;
        first_.resize(second.size());
        image_.resize(second.size());
        incidence_offsets_.assign(with_incidence ? n + 1 : 0, 0);
        std::size_t bad = no_entry;
        for (std::size_t i = 0; i < n; ++i) {
            for (std::size_t p = offsets[i]; p < offsets[i + 1]; ++p) {
                const std::uint32_t j = second[p];
                first_[p] = static_cast<std::uint32_t>(i);
                const Vector3<T> shift = cell.rounded_shift(positions[j] - positions[i]);
                int code = 0;
                for (int k = 0; k < 3; ++k) {
                    if (!(shift[k] >= T(-1) && shift[k] <= T(1)) && bad == no_entry) bad = p;
                    code = 3 * code + (shift[k] < T(0) ? 0 : (shift[k] > T(0) ? 2 : 1));
                }
                image_[p] = static_cast<std::uint8_t>(code);
                if (with_incidence) ++incidence_offsets_[j + 1];
            }
        }
        if (!with_incidence) {
            incidence_.clear();
            return bad;
        }
        for (std::size_t j = 0; j < n; ++j) incidence_offsets_[j + 1] += incidence_offsets_[j];
        incidence_.resize(second.size());
        cursor_.assign(incidence_offsets_.begin(), incidence_offsets_.end() - 1);
        for (std::size_t p = 0; p < second.size(); ++p) incidence_[cursor_[second[p]]++] = static_cast<std::uint32_t>(p);
        return bad;
    }

    // H n for the 27 image codes, in code order.
    [[nodiscard]] static std::array<Vector3<T>, 27> lattice_shifts(const PeriodicCell<T>& cell) noexcept {
        std::array<Vector3<T>, 27> out;
        for (int code = 0; code < 27; ++code) {
            const Vector3<T> n(T(code / 9 - 1), T(code / 3 % 3 - 1), T(code % 3 - 1));
            out[static_cast<std::size_t>(code)] = cell.matrix() * n;
        }
        return out;
    }

    [[nodiscard]] std::span<const std::uint32_t> first() const noexcept { return first_; }
    [[nodiscard]] std::span<const std::uint8_t> image() const noexcept { return image_; }
    [[nodiscard]] std::span<const std::size_t> incidence_offsets() const noexcept { return incidence_offsets_; }
    [[nodiscard]] std::span<const std::uint32_t> incidence() const noexcept { return incidence_; }

private:
    std::vector<std::uint32_t> first_;
    std::vector<std::uint8_t> image_;
    std::vector<std::size_t> incidence_offsets_;
    std::vector<std::uint32_t> incidence_;
    std::vector<std::size_t> cursor_;
};

}  // namespace powdem
