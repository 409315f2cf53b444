#pragma once
// Per-contact histories stored flat, parallel to the pair entries of a half list.
//
// Storage. One contiguous std::vector<History>: history p belongs to pair entry p of the list
// (for_each_pair_entry passes p), i.e. to the pair (i, j), i < j, with particle i first: a history
// that holds a vector in the i -> j orientation (the tangential spring of docs/theory.md section 4)
// holds it for the normal pointing from i to j. History must be trivially copyable (carried by
// plain copies, restartable byte-for-byte) and default constructible. Eigen vectors are not
// trivially copyable: store std::array<T, 3> in a history. An empty History (NoHistory) stores
// nothing at all: no vector, no per-pair bytes, and sync() only records the list's build count.
//
// Life cycle.
//   * created: a pair that enters the list gets History{} ("first touch"); the law sees the
//     default state and writes what it needs;
//   * carried: after every rebuild, sync() copies the history of each pair still listed to its
//     new entry: both lists are sorted by (i, j), so this is one merge pass, O(old + new pairs);
//   * removed: a pair no longer listed loses its history.
// The list holds every pair within r_i + r_j + interaction_range (+ skin at build time) at every
// step, so a pair that still interacts is never dropped, provided interaction_range covers every
// distance at which a law acts or needs its memory. A law whose history must outlive geometric
// contact (an adhesive neck stretched until it snaps, a plastic contact that must remember h0 for
// re-contact, docs/theory.md section 3) must declare that reach as its interaction range. To catch a
// range that is too short, sync() counts dropped_active: histories that were active (see
// history_is_active) when their pair left the list. A driver should treat a non-zero count as an
// error or at least report it.
//
// Re-indexing. If particles are re-ordered (e.g. sorted for cache locality), rebuild the list
// (VerletList::build) and call sync(list, old_to_new), old_to_new[old index] = new index or
// ContactStore::removed. Pairs are re-keyed, re-sorted by a counting sort on the new first index
// (O(pairs + particles)) and merged. When a pair's first and second particle exchange, the
// history's swap_roles() is called (negate i -> j vectors there); a History without swap_roles()
// must declare `static constexpr bool swap_symmetric = true` (scalars only), otherwise the
// permuted sync does not compile. Without a map, indices are taken as stable particle identities,
// also when the particle count changes.

#include <algorithm>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string_view>
#include <type_traits>
#include <vector>

#include "powdem/contact/contact_history.hpp"
#include "powdem/core/types.hpp"
#include "powdem/neighbour/for_each_pair.hpp"

namespace powdem {

// A half list that keeps the arrays of its previous build and counts its builds (VerletList).
template <class List>
concept RebuildingHalfList = CsrHalfList<List> && requires(const List& list) {
    { list.previous_offsets() } -> std::convertible_to<std::span<const std::size_t>>;
    { list.previous_neighbours() } -> std::convertible_to<std::span<const std::uint32_t>>;
    { list.build_count() } -> std::convertible_to<std::uint64_t>;
};

enum class ContactSyncStatus {
    ok,
    missed_rebuild,  // the list was rebuilt more than once since the last sync: histories lost
    not_rebuilt,     // a particle map was given but the list was not rebuilt with the new indices
    invalid_map,     // old_to_new has the wrong size, an index out of range or a duplicate
};

constexpr std::string_view to_string(ContactSyncStatus status) noexcept {
    switch (status) {
        case ContactSyncStatus::ok: return "ok";
        case ContactSyncStatus::missed_rebuild:
            return "the neighbour list was rebuilt more than once since the contact store was "
                   "synchronised; contact histories were reset";
        case ContactSyncStatus::not_rebuilt:
            return "a particle map was given but the neighbour list was not rebuilt with the new "
                   "indices; contact histories were reset";
        case ContactSyncStatus::invalid_map:
            return "the old-to-new particle map has the wrong size, an index out of range or a "
                   "duplicate";
    }
    return "unknown contact sync status";
}

// What sync() did. The counts are filled only when histories are stored (not for NoHistory).
struct ContactSyncReport {
    ContactSyncStatus status = ContactSyncStatus::ok;
    bool merged = false;  // a rebuild was processed
    std::size_t carried = 0;
    std::size_t created = 0;
    std::size_t dropped = 0;
    std::size_t dropped_active = 0;
};

template <class History>
class ContactStore {
    static_assert(std::is_trivially_copyable_v<History>,
                  "ContactStore: History must be trivially copyable (use std::array, not Eigen "
                  "vectors, inside it)");
    static_assert(std::is_default_constructible_v<History>, "ContactStore: History needs a default state");

public:
    using history_type = History;
    static constexpr bool stores_histories = !std::is_empty_v<History>;
    static constexpr std::uint32_t removed = std::numeric_limits<std::uint32_t>::max();

    // Brings the histories in line with the list after list.update()/build(). Cheap when nothing
    // was rebuilt. Particle indices are taken as stable identities.
    template <RebuildingHalfList List>
    ContactSyncReport sync(const List& list) {
        const std::uint64_t builds = list.build_count();
        if (builds == synced_builds_) return {};
        ContactSyncReport report;
        report.merged = true;
        if constexpr (stores_histories) {
            if (builds != synced_builds_ + 1) {
                report = reset_to(list);
            } else {
                merge_identity(list, report);
            }
        } else if (builds != synced_builds_ + 1) {
            report.status = ContactSyncStatus::missed_rebuild;
        }
        synced_builds_ = builds;
        pairs_ = list.neighbours().size();
        return report;
    }

    // As sync(list), after the particles were re-indexed: old_to_new[old] = new index or removed.
    // The list must have been rebuilt exactly once, with the new indices, since the last sync.
    template <RebuildingHalfList List>
    ContactSyncReport sync(const List& list, std::span<const std::uint32_t> old_to_new) {
        const std::uint64_t builds = list.build_count();
        ContactSyncReport report;
        report.merged = true;
        const std::size_t old_particles =
            list.previous_offsets().empty() ? 0 : list.previous_offsets().size() - 1;
        const std::size_t new_particles = list.offsets().empty() ? 0 : list.offsets().size() - 1;
        if (builds == synced_builds_) {
            report.status = ContactSyncStatus::not_rebuilt;
        } else if (builds != synced_builds_ + 1) {
            report.status = ContactSyncStatus::missed_rebuild;
        } else if (!valid_map(old_to_new, old_particles, new_particles)) {
            report.status = ContactSyncStatus::invalid_map;
        }
        if constexpr (stores_histories) {
            static_assert(history_is_reorderable<History>,
                          "ContactStore::sync with a particle map: History must define swap_roles() "
                          "or `static constexpr bool swap_symmetric = true`");
            if (report.status != ContactSyncStatus::ok) {
                const ContactSyncStatus status = report.status;
                report = reset_to(list);
                report.status = status;
            } else {
                merge_mapped(list, old_to_new, report);
            }
        }
        synced_builds_ = builds;
        pairs_ = list.neighbours().size();
        return report;
    }

    // Number of pair entries covered (the list's num_pairs() after a sync).
    std::size_t size() const noexcept { return pairs_; }

    History& operator[](std::size_t entry) noexcept {
        if constexpr (stores_histories) {
            return histories_[entry];
        } else {
            return empty_;  // all entries share the one empty object: there is nothing to hold
        }
    }
    const History& operator[](std::size_t entry) const noexcept {
        if constexpr (stores_histories) {
            return histories_[entry];
        } else {
            return empty_;
        }
    }

    std::span<History> histories() noexcept requires stores_histories { return histories_; }
    std::span<const History> histories() const noexcept requires stores_histories { return histories_; }

    bool is_active(std::size_t entry) const { return history_is_active((*this)[entry]); }

    std::size_t count_active() const {
        if constexpr (stores_histories) {
            return static_cast<std::size_t>(std::count_if(
                histories_.begin(), histories_.end(), [](const History& h) { return history_is_active(h); }));
        } else {
            return 0;
        }
    }

    // Heap bytes reserved for histories (both buffers); 0 for an empty History.
    std::size_t storage_bytes() const noexcept {
        if constexpr (stores_histories) {
            return (histories_.capacity() + scratch_.capacity()) * sizeof(History);
        } else {
            return 0;
        }
    }

    // The list build this store last synchronised with.
    std::uint64_t synced_build_count() const noexcept { return synced_builds_; }

private:
    struct Empty {};
    struct MappedEntry {
        std::uint32_t second;
        bool swapped;
        std::size_t source;
    };
    using Buffer = std::conditional_t<stores_histories, std::vector<History>, Empty>;

    static bool valid_map(std::span<const std::uint32_t> old_to_new, std::size_t old_particles,
                          std::size_t new_particles) {
        if (old_to_new.size() != old_particles) return false;
        std::vector<bool> seen(new_particles, false);
        for (const std::uint32_t target : old_to_new) {
            if (target == removed) continue;
            if (target >= new_particles || seen[target]) return false;
            seen[target] = true;
        }
        return true;
    }

    // Every history back to default (after a missed rebuild or a bad map).
    template <class List>
    ContactSyncReport reset_to(const List& list) requires stores_histories {
        ContactSyncReport report;
        report.merged = true;
        report.status = ContactSyncStatus::missed_rebuild;
        report.dropped = histories_.size();
        report.dropped_active = count_active();
        histories_.assign(list.neighbours().size(), History{});
        report.created = histories_.size();
        return report;
    }

    // Both lists sorted by (i, j): walk each row of the new list beside the same row of the old.
    template <class List>
    void merge_identity(const List& list, ContactSyncReport& report) requires stores_histories {
        const std::span<const std::size_t> old_offsets = list.previous_offsets();
        const std::span<const std::uint32_t> old_neighbours = list.previous_neighbours();
        const std::span<const std::size_t> new_offsets = list.offsets();
        const std::span<const std::uint32_t> new_neighbours = list.neighbours();
        const std::size_t old_rows = old_offsets.empty() ? 0 : old_offsets.size() - 1;
        const std::size_t new_rows = new_offsets.empty() ? 0 : new_offsets.size() - 1;

        scratch_.resize(new_neighbours.size());
        for (std::size_t i = 0; i < new_rows; ++i) {
            std::size_t p = i < old_rows ? old_offsets[i] : 0;
            const std::size_t p_end = i < old_rows ? old_offsets[i + 1] : 0;
            for (std::size_t q = new_offsets[i]; q < new_offsets[i + 1]; ++q) {
                const std::uint32_t j = new_neighbours[q];
                for (; p < p_end && old_neighbours[p] < j; ++p) drop(histories_[p], report);
                if (p < p_end && old_neighbours[p] == j) {
                    scratch_[q] = histories_[p++];
                    ++report.carried;
                } else {
                    scratch_[q] = History{};
                    ++report.created;
                }
            }
            for (; p < p_end; ++p) drop(histories_[p], report);
        }
        for (std::size_t i = new_rows; i < old_rows; ++i) {
            for (std::size_t p = old_offsets[i]; p < old_offsets[i + 1]; ++p) drop(histories_[p], report);
        }
        histories_.swap(scratch_);
    }

    template <class List>
    void merge_mapped(const List& list, std::span<const std::uint32_t> old_to_new,
                      ContactSyncReport& report) requires stores_histories {
        const std::span<const std::size_t> old_offsets = list.previous_offsets();
        const std::span<const std::uint32_t> old_neighbours = list.previous_neighbours();
        const std::span<const std::size_t> new_offsets = list.offsets();
        const std::span<const std::uint32_t> new_neighbours = list.neighbours();
        const std::size_t old_rows = old_offsets.empty() ? 0 : old_offsets.size() - 1;
        const std::size_t new_rows = new_offsets.empty() ? 0 : new_offsets.size() - 1;

        // Re-key the old entries and bucket them by their new first index (counting sort).
        row_start_.assign(new_rows + 1, 0);
        for (std::size_t i = 0; i < old_rows; ++i) {
            for (std::size_t p = old_offsets[i]; p < old_offsets[i + 1]; ++p) {
                const std::uint32_t a = old_to_new[i];
                const std::uint32_t b = old_to_new[old_neighbours[p]];
                if (a == removed || b == removed) continue;
                ++row_start_[std::min(a, b) + 1];
            }
        }
        for (std::size_t r = 0; r < new_rows; ++r) row_start_[r + 1] += row_start_[r];
        mapped_.resize(row_start_[new_rows]);
        cursor_.assign(row_start_.begin(), row_start_.end() - 1);
        for (std::size_t i = 0; i < old_rows; ++i) {
            for (std::size_t p = old_offsets[i]; p < old_offsets[i + 1]; ++p) {
                const std::uint32_t a = old_to_new[i];
                const std::uint32_t b = old_to_new[old_neighbours[p]];
                if (a == removed || b == removed) {
                    drop(histories_[p], report);
                    continue;
                }
                const std::uint32_t first = std::min(a, b);
                mapped_[cursor_[first]++] = MappedEntry{std::max(a, b), b < a, p};
            }
        }

        scratch_.resize(new_neighbours.size());
        for (std::size_t r = 0; r < new_rows; ++r) {
            const auto row_begin = mapped_.begin() + static_cast<std::ptrdiff_t>(row_start_[r]);
            const auto row_end = mapped_.begin() + static_cast<std::ptrdiff_t>(row_start_[r + 1]);
            // Rows are short (the coordination number plus the skin shell).
            std::sort(row_begin, row_end,
                      [](const MappedEntry& x, const MappedEntry& y) { return x.second < y.second; });
            auto it = row_begin;
            for (std::size_t q = new_offsets[r]; q < new_offsets[r + 1]; ++q) {
                const std::uint32_t j = new_neighbours[q];
                for (; it != row_end && it->second < j; ++it) drop(histories_[it->source], report);
                if (it != row_end && it->second == j) {
                    History carried = histories_[it->source];
                    if (it->swapped) {
                        swap_history_roles(carried);
                    }
                    scratch_[q] = carried;
                    ++report.carried;
                    ++it;
                } else {
                    scratch_[q] = History{};
                    ++report.created;
                }
            }
            for (; it != row_end; ++it) drop(histories_[it->source], report);
        }
        histories_.swap(scratch_);
    }

    static void drop(const History& history, ContactSyncReport& report) {
        ++report.dropped;
        if (history_is_active(history)) ++report.dropped_active;
    }

    [[no_unique_address]] Buffer histories_{};
    [[no_unique_address]] Buffer scratch_{};
    [[no_unique_address]] History empty_{};
    std::uint64_t synced_builds_ = 0;
    std::size_t pairs_ = 0;
    // Scratch of the re-indexing merge, kept to avoid reallocating.
    std::vector<std::size_t> row_start_;
    std::vector<std::size_t> cursor_;
    std::vector<MappedEntry> mapped_;
};

}  // namespace powdem
