#pragma once
// Statistics of the contacts of a packing (docs/theory.md sections 3, 7, 8): coordination, the share of
// contacts never loaded plastically, detached (snapped) pairs, the mean a/a0 and c-bar over
// soft-soft contacts, and the elastic energy estimate used by the quasi-static indicators.
// Works on any simulation that offers for_each_contact / for_each_listed_pair (Simulation does);
// the plastic-history entries need a normal history with max_indentation (ElasticPlasticHistory).

#include <cmath>
#include <cstddef>

#include "powdem/contact/adhesion_regime.hpp"
#include "powdem/contact/mesarovic_johnson.hpp"
#include "powdem/contact/normal_response.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

template <Real T>
struct PackingStatistics {
    std::size_t particles = 0;
    std::size_t contacts = 0;             // pairs whose surfaces touch
    std::size_t elastic_contacts = 0;     // touching, never loaded past h_y (Hertz state)
    std::size_t detached_pairs = 0;       // listed pairs that snapped or unloaded to zero and have not re-touched
    std::size_t soft_contacts = 0;        // touching soft-soft pairs with a plastic history
    std::size_t outside_model = 0;        // of those, c > 0.1 (docs/theory.md section 3)
    T coordination = T(0);                // 2 contacts / particles
    T elastic_contact_fraction = T(0);    // elastic_contacts / contacts
    T mean_contact_force = T(0);          // mean |N n + T t| over touching contacts
    T elastic_energy = T(0);              // sum N^2 / (2 k_n): exact for linear springs, 5/6 of Hertz's
    T mean_radius_ratio = T(0);           // mean a/a0 over soft-soft contacts with plastic history
    T mean_adhesion_parameter = T(0);     // c-bar: mean c (Eq. 6) over the same contacts
};

template <class Sim>
[[nodiscard]] PackingStatistics<typename Sim::scalar_type> packing_statistics(const Sim& sim) {
    using T = typename Sim::scalar_type;
    PackingStatistics<T> s;
    s.particles = sim.particles().size();
    T force_sum = T(0), ratio_sum = T(0), c_sum = T(0);
    sim.for_each_contact([&](const auto& c) {
        ++s.contacts;
        if (c.force.normal.state == NormalState::elastic) ++s.elastic_contacts;
        force_sum += std::sqrt(c.force.normal.force * c.force.normal.force + c.force.tangential.squaredNorm());
        const T k = sim.model().normal().stiffness(c.overlap, c.pair, c.history.normal);
        if (k > T(0)) s.elastic_energy += c.force.normal.force * c.force.normal.force / (T(2) * k);
        if constexpr (requires { c.history.normal.max_indentation; }) {
            const auto& species = sim.species();
            const bool soft = !species.material(sim.particles().species[c.first]).is_elastic() &&
                              !species.material(sim.particles().species[c.second]).is_elastic();
            if (soft && c.history.normal.max_indentation > T(0)) {
                const T a0 = sim.model().normal().plastic_contact_radius(c.pair, c.history.normal);
                const T cc = adhesion_parameter(c.pair.work_of_adhesion, c.pair.effective_modulus,
                                                c.pair.contact_pressure(), a0);
                ++s.soft_contacts;
                if (outside_model(classify_adhesion(cc))) ++s.outside_model;
                ratio_sum += c.force.normal.contact_radius / a0;
                c_sum += cc;
            }
        }
    });
    sim.for_each_listed_pair([&](std::size_t, std::size_t, const auto&, const auto& history) {
        if constexpr (requires { history.normal.state; }) {
            if (history.normal.state == NormalState::detached) ++s.detached_pairs;
        }
    });
    if (s.particles > 0) s.coordination = T(2) * T(s.contacts) / T(s.particles);
    if (s.contacts > 0) {
        s.elastic_contact_fraction = T(s.elastic_contacts) / T(s.contacts);
        s.mean_contact_force = force_sum / T(s.contacts);
    }
    if (s.soft_contacts > 0) {
        s.mean_radius_ratio = ratio_sum / T(s.soft_contacts);
        s.mean_adhesion_parameter = c_sum / T(s.soft_contacts);
    }
    return s;
}

}  // namespace powdem
