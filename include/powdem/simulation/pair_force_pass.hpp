#pragma once
/// @file
/// The force evaluation of a step: every listed pair through the lane stages (pair_force_stages.hpp)
/// in fixed blocks of entries (in parallel with threads > 1), the block sums reduced in block order,
/// then each particle's force from its pairs and, fused into the same pass, the second half kick.
/// One thread adds each pair force straight to its two particles (the direct scatter); several
/// write a per-entry buffer from which each particle gathers its force in the order the serial loop
/// added it. Nothing depends on the thread count: the same bits for any `threads`.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "powdem/cell/periodic_cell.hpp"
#include "powdem/contact/contact_history.hpp"
#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/species_table.hpp"
#include "powdem/core/parallel.hpp"
#include "powdem/core/types.hpp"
#include "powdem/integrate/damping.hpp"
#include "powdem/integrate/particles.hpp"
#include "powdem/integrate/velocity_verlet.hpp"
#include "powdem/neighbour/contact_store.hpp"
#include "powdem/neighbour/pair_layout.hpp"
#include "powdem/neighbour/verlet_list.hpp"
#include "powdem/simulation/pair_force_stages.hpp"
#include "powdem/simulation/pair_properties_lookup.hpp"
#include "powdem/simulation/simulation_contact_model.hpp"

namespace powdem {

/// What one force evaluation reads and writes (references valid for the call).
template <SimulationContactModel Model>
struct PairForceInputs {
    using T = typename Model::scalar_type;  ///< the model's scalar
    const Model& model;                     ///< the contact model
    ContactStore<typename Model::history_type>& store;  ///< one history per listed entry, advanced
    const SpeciesTable<T>& species;         ///< pair properties of non-uniform pairs
    const UniformPairs<T>& uniform;         ///< the one PairProperties of uniform packings
    Particles<T>& particles;                ///< read: kinematics; written: force (and torque)
    const VerletList<T>& list;              ///< the listed pairs
    const PeriodicCell<T>& cell;            ///< current lattice vectors (images of the pairs)
    const Matrix3<T>& velocity_gradient;    ///< L: the affine velocity across a branch
    T time_step;                            ///< dt of the tangential increments
    /// Rotations: the spin's lever arm is r - this x h (1/2 or 0, SimulationSettings::spin_lever_arm).
    T spin_arm_overlap_share = T(0.5);
};

/// The buffers and loops of the force evaluation for one Simulation<Model, Damping, Rotations>.
template <SimulationContactModel Model, bool Rotations>
class PairForcePass {
public:
    using T = typename Model::scalar_type;            ///< the model's scalar
    using history_type = typename Model::history_type;  ///< the model's per-contact memory

    /// Entries per block of the pair loop and particles per block of the particle loops: large
    /// enough that a block amortises its partial sums, small enough to share 32000 particles well.
    static constexpr std::size_t pair_block = 2048;
    static constexpr std::size_t particle_block = 512;  ///< see pair_block

    /// One thread adds each pair force (and torque) straight to its particles; several write
    /// per-entry forces and torques and gather them. Both add in the same order. The direct form
    /// saves the buffers' writes and scattered reads (1.2-1.6x at N = 32000), and needs neither the
    /// buffers nor the layout's incidence lists. "One thread" is what the pair loop really uses
    /// (loop_threads, core/parallel.hpp): a small list runs serially whatever `threads` allows.
    [[nodiscard]] static constexpr bool direct_scatter(int threads, std::size_t pairs) noexcept {
        return loop_threads(threads, block_count(pairs, pair_block)) == 1;
    }

    /// Rebuilds the per-entry layout and buffers after a neighbour build. Returns
    /// PairLayout::no_entry, or an entry whose image is not one of the 27 nearest.
    std::size_t rebuild(const VerletList<T>& list, const PeriodicCell<T>& cell, const Particles<T>& particles,
                        int threads) {
        const std::size_t pairs = list.num_pairs();
        const bool gathered = !direct_scatter(threads, pairs);
        const std::size_t bad = layout_.build(list, cell, particles.position, gathered);
        if (gathered) pair_force_.resize(pairs);
        if constexpr (Rotations) {
            if (gathered) {
                pair_torque_first_.resize(pairs);
                pair_torque_second_.resize(pairs);
            }
        }
        pair_blocks_.resize(std::max<std::size_t>(1, block_count(pairs, pair_block)));
        particle_energy_.resize(std::max<std::size_t>(1, block_count(particles.size(), particle_block)));
        return bad;
    }

    /// The per-entry layout of the last rebuild (first particles, images, incidence).
    [[nodiscard]] const PairLayout<T>& layout() const noexcept { return layout_; }

    /// Evaluates every listed pair: forces into particles.force (direct) or the per-entry buffer,
    /// torques into theirs. Returns the Love-Weber sum, the contact count and the worst overlap
    /// ratio above max_overlap_ratio, reduced in block order. gather_and_kick() completes it.
    PairBlockSums<T> evaluate(const PairForceInputs<Model>& in, T max_overlap_ratio, int threads) {
        const std::size_t pairs = in.list.num_pairs();
        const bool direct = direct_scatter(threads, pairs);
        if (direct) {
            std::fill(in.particles.force.begin(), in.particles.force.end(), Vector3<T>::Zero());
            if constexpr (Rotations) std::fill(in.particles.torque.begin(), in.particles.torque.end(), Vector3<T>::Zero());
        }
        parallel_blocks(pairs, pair_block, direct ? 1 : threads, [&](std::size_t b, std::size_t begin, std::size_t end) {
            pair_blocks_[b] = block_forces(in, begin, end, direct, max_overlap_ratio);
        });
        PairBlockSums<T> total;
        for (std::size_t b = 0; b < block_count(pairs, pair_block); ++b) {
            const PairBlockSums<T>& block = pair_blocks_[b];
            total.stress.add(block.stress);
            total.touching += block.touching;
            if (block.worst_ratio > total.worst_ratio) {
                total.worst_ratio = block.worst_ratio;
                total.bad_i = block.bad_i;
                total.bad_j = block.bad_j;
            }
        }
        return total;
    }

    /// Each particle's force (and torque) from the entries it takes part in: as second particle
    /// (incidence, ascending) then as first (its row), the order of a serial loop over entries;
    /// with the direct scatter the forces are in place already. With kick_dt > 0 the same pass
    /// does the second half kick (damped_half_kick, integrate/velocity_verlet.hpp) and returns the
    /// kinetic energy (1/2) sum m v^2 (+ I w^2); kick_dt = 0: no kick, 0.
    template <Damping<T> D>
    T gather_and_kick(const VerletList<T>& list, Particles<T>& particles, T kick_dt, const D& damping, int threads) noexcept {
        const bool gather = !direct_scatter(threads, list.num_pairs());
        const T half = kick_dt / T(2);
        const std::size_t* rows = list.offsets().data();
        const std::size_t* inc_offsets = layout_.incidence_offsets().data();
        const std::uint32_t* inc = layout_.incidence().data();
        const Vector3<T>* pf = pair_force_.data();
        Vector3<T>* force = particles.force.data();
        Vector3<T>* v = particles.velocity.data();
        const T* m = particles.mass.data();
        const std::size_t n = particles.size();
        parallel_blocks(n, particle_block, threads, [&](std::size_t b, std::size_t begin, std::size_t end) {
            T energy = T(0);
            for (std::size_t i = begin; i < end; ++i) {
                if (gather) {
                    Vector3<T> sum = Vector3<T>::Zero();
                    for (std::size_t q = inc_offsets[i]; q < inc_offsets[i + 1]; ++q) sum -= pf[inc[q]];
                    for (std::size_t p = rows[i]; p < rows[i + 1]; ++p) sum += pf[p];
                    force[i] = sum;
                }
                const Vector3<T> f = force[i];
                if constexpr (Rotations) {
                    if (gather) {
                        Vector3<T> t = Vector3<T>::Zero();
                        for (std::size_t q = inc_offsets[i]; q < inc_offsets[i + 1]; ++q) t += pair_torque_second_[inc[q]];
                        for (std::size_t p = rows[i]; p < rows[i + 1]; ++p) t += pair_torque_first_[p];
                        particles.torque[i] = t;
                    }
                }
                if (kick_dt > T(0)) {
                    damped_half_kick(v[i], f, m[i], half, damping);
                    energy += m[i] * v[i].squaredNorm();
                    if constexpr (Rotations) {
                        const T inertia = particles.moment_of_inertia(i);
                        Vector3<T>& w = particles.angular_velocity[i];
                        damped_half_kick(w, particles.torque[i], inertia, half, damping);
                        energy += inertia * w.squaredNorm();
                    }
                }
            }
            particle_energy_[b] = energy;
        });
        T kinetic = T(0);
        for (std::size_t b = 0; b < block_count(n, particle_block); ++b) kinetic += particle_energy_[b];
        return kinetic / T(2);
    }

private:
    using Stage = PairLanes<T>;
    using SpinStage = std::conditional_t<Rotations, SpinLanes<T>, NoSpinLanes>;  // radii, spins, torques
    static constexpr int lane_width = Stage::width;

    // Entries [begin, end): their forces (direct: onto particles.force, serial only; else into
    // pair_force_), torques, stress sum, contact count and worst overlap.
    PairBlockSums<T> block_forces(const PairForceInputs<Model>& in, std::size_t begin, std::size_t end, bool direct,
                                  T max_overlap_ratio) {
        const std::uint32_t* first = layout_.first().data();
        const std::uint32_t* second = in.list.neighbours().data();
        const bool uniform = in.uniform.uniform();
        const auto shifts = PairLayout<T>::lattice_shifts(in.cell);
        PairBlockSums<T> block;
        Stage s;
        SpinStage spin;
        if (uniform) {
            s.law.effective_radius.fill(in.uniform.pair().effective_radius);
            s.law.effective_modulus.fill(in.uniform.pair().effective_modulus);
            if constexpr (Model::has_tangential) {
                s.law.friction_coefficient.fill(in.uniform.pair().friction_coefficient);
                s.law.tangential_stiffness_ratio.fill(in.uniform.pair().tangential_stiffness_ratio);
            }
        }
        for (std::size_t start = begin; start < end; start += lane_width) {
            const int n = static_cast<int>(std::min<std::size_t>(lane_width, end - start));
            s.law.size = n;
            gather_lanes(in, s, spin, shifts, start, n);
            lane_normals(s);
            if constexpr (Rotations && Model::has_tangential) lane_add_spin(s, spin, in.spin_arm_overlap_share);
            if constexpr (Model::has_tangential) lane_increments(s, in.time_step);
            if constexpr (model_sees_motion<Model>) lane_overlap_rates(s, in.time_step);
            evaluate_law(in, s, start, n);
            lane_forces(s);
            if (direct) {
                // Serial: each force straight onto its two particles, entries in order. Entries where a
                // particle is second lie in earlier rows than its own (second > first), so this adds
                // in the order gather_and_kick does: the same bits, without the per-entry buffer.
                Vector3<T>* force = in.particles.force.data();
                for (int k = 0; k < n; ++k) {
                    const std::size_t p = start + static_cast<std::size_t>(k);
                    const Vector3<T> f(s.fx[k], s.fy[k], s.fz[k]);
                    force[first[p]] += f;
                    force[second[p]] -= f;
                }
            } else {
                Vector3<T>* out = pair_force_.data();
                for (int k = 0; k < n; ++k) out[start + static_cast<std::size_t>(k)] = Vector3<T>(s.fx[k], s.fy[k], s.fz[k]);
            }
            if constexpr (Rotations) store_torques(in, s, spin, start, n, direct);
            // Love-Weber (Eq. 15): branch times the force on the second particle, -f.
            block.stress.add_sum(lane_virial(s));
            block.touching += lane_count(s);
            const T largest = lane_max<T>(s.ratio);
            if (largest > max_overlap_ratio && largest > block.worst_ratio) {
                const int worst = static_cast<int>(std::find(s.ratio.begin(), s.ratio.end(), largest) - s.ratio.begin());
                const std::size_t p = start + static_cast<std::size_t>(worst);
                block.worst_ratio = largest;
                block.bad_i = first[p];
                block.bad_j = second[p];
            }
        }
        return block;
    }

    // Stage 1, per entry: branch vector through the image fixed at the build, and the relative
    // velocity of the first particle's contact point, fluctuations plus the affine field across
    // the branch (the image of j moves with L (x_i + branch)). Unused lanes: a pair far apart, at rest.
    // Rotations with a tangential law: also both radii and spins (SpinLanes).
    void gather_lanes(const PairForceInputs<Model>& in, Stage& s, SpinStage& spin, const std::array<Vector3<T>, 27>& shifts,
                      std::size_t start, int n) const noexcept {
        const Vector3<T>* x = in.particles.position.data();
        const Vector3<T>* v = in.particles.velocity.data();
        const T* r = in.particles.radius.data();
        const T* m = in.particles.mass.data();
        const std::uint32_t* first = layout_.first().data();
        const std::uint32_t* second = in.list.neighbours().data();
        const std::uint8_t* image = layout_.image().data();
        const Matrix3<T> l = in.velocity_gradient;
        const bool uniform = in.uniform.uniform();
        for (int k = 0; k < n; ++k) {
            const std::size_t p = start + static_cast<std::size_t>(k);
            const std::size_t i = first[p], j = second[p];
            const Vector3<T> branch = (x[j] - x[i]) + shifts[image[p]];
            s.bx[k] = branch[0];
            s.by[k] = branch[1];
            s.bz[k] = branch[2];
            s.radius_sum[k] = r[i] + r[j];
            s.radius_min[k] = std::min(r[i], r[j]);
            if constexpr (Model::has_tangential || model_sees_motion<Model>) {
                const Vector3<T> relative = v[i] - v[j] - l * branch;
                s.relative_x[k] = relative[0];
                s.relative_y[k] = relative[1];
                s.relative_z[k] = relative[2];
            }
            if constexpr (model_sees_motion<Model>) s.law.effective_mass[k] = m[i] * m[j] / (m[i] + m[j]);
            if constexpr (Rotations && Model::has_tangential) {
                const Vector3<T>* w = in.particles.angular_velocity.data();
                spin.radius_first[k] = r[i];
                spin.radius_second[k] = r[j];
                spin.wx_first[k] = w[i][0];
                spin.wy_first[k] = w[i][1];
                spin.wz_first[k] = w[i][2];
                spin.wx_second[k] = w[j][0];
                spin.wy_second[k] = w[j][1];
                spin.wz_second[k] = w[j][2];
            }
            if (!uniform) {
                const PairProperties<T> pair = pair_properties_of(in.species, in.particles, i, j);
                s.law.effective_radius[k] = pair.effective_radius;
                s.law.effective_modulus[k] = pair.effective_modulus;
                if constexpr (Model::has_tangential) {
                    s.law.friction_coefficient[k] = pair.friction_coefficient;
                    s.law.tangential_stiffness_ratio[k] = pair.tangential_stiffness_ratio;
                }
            }
        }
        for (int k = n; k < lane_width; ++k) {
            s.bx[k] = s.by[k] = s.bz[k] = T(0);
            s.radius_sum[k] = T(-1);
            s.radius_min[k] = T(1);
            s.relative_x[k] = s.relative_y[k] = s.relative_z[k] = T(0);
            if constexpr (model_sees_motion<Model>) s.law.effective_mass[k] = T(1);
            if constexpr (Rotations && Model::has_tangential) {
                spin.radius_first[k] = spin.radius_second[k] = T(1);
                spin.wx_first[k] = spin.wy_first[k] = spin.wz_first[k] = T(0);
                spin.wx_second[k] = spin.wy_second[k] = spin.wz_second[k] = T(0);
            }
            if (!uniform) s.law.effective_radius[k] = s.law.effective_modulus[k] = T(1);
        }
    }

    // Stage 3: the law, in lanes where the model has a kernel, else entry by entry, skipping pairs
    // the evaluation gate turns away (pair_needs_evaluation, contact/contact_history.hpp).
    void evaluate_law(const PairForceInputs<Model>& in, Stage& s, std::size_t start, int n) const noexcept {
        const std::uint32_t* first = layout_.first().data();
        const std::uint32_t* second = in.list.neighbours().data();
        const bool uniform = in.uniform.uniform();
        auto& c = s.law;
        auto pair_of = [&](std::size_t p) {
            return uniform ? in.uniform.pair() : pair_properties_of(in.species, in.particles, first[p], second[p]);
        };
        if constexpr (model_uses_lanes<Model>) {
            in.model.evaluate_lanes(
                c, [&](int k) -> history_type& { return in.store[start + static_cast<std::size_t>(k)]; },
                [&](int k) { return pair_of(start + static_cast<std::size_t>(k)); });
        } else {
            const T range = in.list.interaction_range();
            c.touching.fill(T(0));
            c.normal_force.fill(T(0));
            c.tangential_x.fill(T(0));
            c.tangential_y.fill(T(0));
            c.tangential_z.fill(T(0));
            for (int k = 0; k < n; ++k) {
                const std::size_t p = start + static_cast<std::size_t>(k);
                history_type& history = in.store[p];
                if (!pair_needs_evaluation(c.overlap[k], range, history)) continue;  // out of range: no law call
                ContactKinematics<T> kin{c.overlap[k], Vector3<T>(c.normal_x[k], c.normal_y[k], c.normal_z[k]),
                                         Vector3<T>::Zero()};
                if constexpr (Model::has_tangential) {
                    kin.tangential_increment = Vector3<T>(c.increment_x[k], c.increment_y[k], c.increment_z[k]);
                }
                if constexpr (model_sees_motion<Model>) {
                    kin.overlap_rate = c.overlap_rate[k];
                    kin.effective_mass = c.effective_mass[k];
                    kin.time_step = c.time_step;
                }
                const ContactForce<T> f = in.model.evaluate(kin, pair_of(p), history);
                if (!in_contact(f.normal.state)) continue;
                c.touching[k] = T(1);
                c.normal_force[k] = f.normal.force;
                c.tangential_x[k] = f.tangential[0];
                c.tangential_y[k] = f.tangential[1];
                c.tangential_z[k] = f.tangential[2];
            }
        }
    }

    // Rotations: the torques of the tangential force (stage 4b, lane_torques), added straight to
    // the particles (direct, serial; in the gather's order, as the forces) or stored per entry for
    // gather_and_kick. Without a tangential law there are none.
    void store_torques(const PairForceInputs<Model>& in, const Stage& s, SpinStage& spin, std::size_t start, int n,
                       bool direct) noexcept {
        if constexpr (Model::has_tangential) lane_torques(s, spin);
        const std::uint32_t* first = layout_.first().data();
        const std::uint32_t* second = in.list.neighbours().data();
        Vector3<T>* torque = in.particles.torque.data();
        for (int k = 0; k < n; ++k) {
            const std::size_t p = start + static_cast<std::size_t>(k);
            Vector3<T> on_first = Vector3<T>::Zero(), on_second = Vector3<T>::Zero();
            if constexpr (Model::has_tangential) {
                on_first = Vector3<T>(spin.tx_first[k], spin.ty_first[k], spin.tz_first[k]);
                on_second = Vector3<T>(spin.tx_second[k], spin.ty_second[k], spin.tz_second[k]);
            }
            if (direct) {
                torque[first[p]] += on_first;
                torque[second[p]] += on_second;
            } else {
                pair_torque_first_[p] = on_first;
                pair_torque_second_[p] = on_second;
            }
        }
    }

    PairLayout<T> layout_;
    std::vector<Vector3<T>> pair_force_;         // per entry: force on the first particle
    std::vector<Vector3<T>> pair_torque_first_;  // per entry, rotations only: torques on each particle
    std::vector<Vector3<T>> pair_torque_second_;
    std::vector<PairBlockSums<T>> pair_blocks_;
    std::vector<T> particle_energy_;             // per particle block: sum m v^2 (+ I w^2)
};

}  // namespace powdem
