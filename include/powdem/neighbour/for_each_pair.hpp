#pragma once
// Pair traversal as an algorithm separate from the list (Cabana's neighbor_parallel_for): the
// kernel sees particle indices, never the list type, so the same kernel runs over a Verlet list,
// a user's own list or a reference list in a test.

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "powdem/neighbour/index_pair.hpp"

namespace powdem {

// A half list in CSR form: row i holds the pair entries offsets()[i] .. offsets()[i+1]-1 and
// neighbours()[p] is the partner of entry p (VerletList models it).
template <class List>
concept CsrHalfList = requires(const List& list) {
    { list.offsets() } -> std::convertible_to<std::span<const std::size_t>>;
    { list.neighbours() } -> std::convertible_to<std::span<const std::uint32_t>>;
};

// Calls kernel(i, j) once per listed pair, in entry order ((i, j) ascending for a VerletList).
template <CsrHalfList List, class Kernel>
requires std::invocable<Kernel&, std::size_t, std::size_t>
void for_each_pair(const List& list, Kernel&& kernel) {
    const std::span<const std::size_t> offsets = list.offsets();
    const std::span<const std::uint32_t> neighbours = list.neighbours();
    for (std::size_t i = 0; i + 1 < offsets.size(); ++i) {
        for (std::size_t p = offsets[i]; p < offsets[i + 1]; ++p)
            kernel(i, static_cast<std::size_t>(neighbours[p]));
    }
}

// Calls kernel(i, j, entry): entry indexes anything stored parallel to the pair entries, such as
// the histories of a ContactStore.
template <CsrHalfList List, class Kernel>
requires std::invocable<Kernel&, std::size_t, std::size_t, std::size_t>
void for_each_pair_entry(const List& list, Kernel&& kernel) {
    const std::span<const std::size_t> offsets = list.offsets();
    const std::span<const std::uint32_t> neighbours = list.neighbours();
    for (std::size_t i = 0; i + 1 < offsets.size(); ++i) {
        for (std::size_t p = offsets[i]; p < offsets[i + 1]; ++p) {
            kernel(i, static_cast<std::size_t>(neighbours[p]), p);
        }
    }
}

// The listed pairs as a flat vector, in entry order (handy to compare lists).
template <CsrHalfList List>
std::vector<IndexPair> collect_pairs(const List& list) {
    std::vector<IndexPair> pairs;
    pairs.reserve(list.neighbours().size());
    for_each_pair(list, [&](std::size_t i, std::size_t j) {
        pairs.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
    });
    return pairs;
}

}  // namespace powdem
