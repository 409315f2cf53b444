#pragma once
/// @file
/// The PairProperties of a pair of particles from the species table, with the common case
/// (monosize, one species: one PairProperties for every pair) detected once.

#include <algorithm>
#include <cstddef>

#include "powdem/contact/pair_properties.hpp"
#include "powdem/contact/species_table.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/types.hpp"
#include "powdem/integrate/particles.hpp"

namespace powdem {

/// The properties of the pair (i, j): their species' materials combined at their radii (Eq. 1-3).
template <Real T>
[[nodiscard]] PairProperties<T> pair_properties_of(const SpeciesTable<T>& species, const Particles<T>& particles,
                                                   std::size_t i, std::size_t j) noexcept {
    return species.pair(particles.species[i], particles.species[j], particles.radius[i], particles.radius[j]);
}

/// Whether every pair has the same properties (all radii and species equal), and those properties.
template <Real T>
class UniformPairs {
public:
    /// Looks again (after the species, radii or numbering changed).
    void detect(const SpeciesTable<T>& species, const Particles<T>& particles) noexcept {
        uniform_ = true;
        for (std::size_t i = 1; i < particles.size() && uniform_; ++i) {
            uniform_ = particles.radius[i] == particles.radius[0] && particles.species[i] == particles.species[0];
        }
        if (!particles.size()) return;
        pair_ = pair_properties_of(species, particles, 0, 0);
    }
    /// True when every pair has pair().
    [[nodiscard]] bool uniform() const noexcept { return uniform_; }
    /// The properties of every pair, when uniform().
    [[nodiscard]] const PairProperties<T>& pair() const noexcept { return pair_; }

private:
    bool uniform_ = false;
    PairProperties<T> pair_{};
};

/// The largest interaction range (m) of the model over every species pair of the table (at unit
/// radii: the paper's laws act only in contact, and a user law's range is its own).
template <class Model>
[[nodiscard]] typename Model::scalar_type max_interaction_range(const Model& model,
                                                                const SpeciesTable<typename Model::scalar_type>& species) {
    using T = typename Model::scalar_type;
    T range = T(0);
    for (std::size_t p = 0; p < species.size(); ++p)
        for (std::size_t q = 0; q < species.size(); ++q) range = std::max(range, model.interaction_range(species.pair(p, q, T(1), T(1))));
    return range;
}

/// Throws invalid_parameter when a replacement species table needs a longer interaction range than
/// the neighbour list was built for (list_range): its contacts could act beyond the listed pairs.
template <class Model>
void require_range_within(const Model& model, const SpeciesTable<typename Model::scalar_type>& species,
                          typename Model::scalar_type list_range) {
    const auto range = max_interaction_range(model, species);
    if (range > list_range) {
        throw invalid_parameter("powdem: replace_species: the new species need an interaction range of " +
                                detail::format_value(range) + " m, above the " + detail::format_value(list_range) +
                                " m the neighbour list was built for");
    }
}

}  // namespace powdem
