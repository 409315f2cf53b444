#pragma once
/// @file
/// The force evaluation of a step: every listed pair through the lane stages (pair_force_stages.hpp)
/// in fixed blocks of entries (in parallel with threads > 1), the block sums reduced in block order,
/// then each particle's force from its pairs and, fused into the same pass, the second half kick.
/// One thread adds each pair force straight to its two particles (the direct scatter). Several
/// threads each take a contiguous chunk of the blocks: a particle whose entries all lie in one
/// chunk gets its forces added straight, by that chunk's thread, in entry order. A particle with
/// entries in two chunks (a shared particle, near a chunk's edge) gets those of its first chunk so,
/// and the later chunks' from a per-entry buffer after the loop, in the order the serial loop
/// adds them. Nothing depends on the thread count: the same bits for any `threads`.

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

    /// Entries per block of the pair loop: the unit of its partial sums (reduced in block order)
    /// and of its split among threads, small so that two threads get equal shares (at N = 4000,
    /// blocks of 2048 entries split 5 : 4).
    static constexpr std::size_t pair_block = 256;
    /// The pair loop uses a thread per two of these (loop_threads): below, starting threads costs
    /// more than they save.
    static constexpr std::size_t pair_grain = 2048;
    /// Particles per block of the particle loops: large enough that a block amortises its partial
    /// sums, small enough to share 32000 particles well.
    static constexpr std::size_t particle_block = 512;

    /// One thread adds each pair force (and torque) straight to its particles; with several, the
    /// shared particles gather theirs from per-entry buffers. Both add in the same order. The direct
    /// form saves the buffers' writes and scattered reads (1.2-1.6x at N = 32000), and needs neither
    /// the buffers nor the layout's incidence lists. "One thread" is what the pair loop really uses
    /// (loop_threads, core/parallel.hpp): a small list runs serially whatever `threads` allows.
    [[nodiscard]] static constexpr bool direct_scatter(int threads, std::size_t pairs) noexcept {
        return pair_loop_threads(threads, pairs) == 1;
    }

    /// The threads the pair loop uses for `pairs` entries when `threads` are allowed.
    [[nodiscard]] static constexpr int pair_loop_threads(int threads, std::size_t pairs) noexcept {
        return loop_threads(threads, block_count(pairs, pair_grain));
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
        if (gathered) {
            assign_chunks(list, pair_loop_threads(threads, pairs));
        } else {
            chunks_ = 1;
            shared_count_ = 0;
        }
        pair_blocks_.resize(std::max<std::size_t>(1, block_count(pairs, pair_block)));
        particle_energy_.resize(std::max<std::size_t>(1, block_count(particles.size(), particle_block)));
        return bad;
    }

    /// The per-entry layout of the last rebuild (first particles, images, incidence).
    [[nodiscard]] const PairLayout<T>& layout() const noexcept { return layout_; }

    /// Threads > 1: the chunks the pair loop is cut into (one per thread it uses) and how many
    /// particles have entries in more than one of them (their forces go through the buffer);
    /// 1 and 0 after a rebuild for one thread.
    [[nodiscard]] int chunks() const noexcept { return chunks_; }
    [[nodiscard]] std::size_t shared_particles() const noexcept { return shared_count_; }  ///< see chunks()

    /// Evaluates every listed pair: forces and torques into particles.force and .torque, those of
    /// shared particles into the per-entry buffers. Returns the Love-Weber sum, the contact count
    /// and the worst overlap ratio above max_overlap_ratio, reduced in block order.
    /// gather_and_kick() completes it.
    PairBlockSums<T> evaluate(const PairForceInputs<Model>& in, T max_overlap_ratio, int threads) {
        const std::size_t pairs = in.list.num_pairs();
        const std::size_t blocks = block_count(pairs, pair_block);
        // The chunks rebuild() assigned for these threads; other threads than the rebuild's run
        // serially (the same bits either way).
        const int chunks = pair_loop_threads(threads, pairs) == chunks_ ? chunks_ : 1;
        gathered_ = chunks > 1;
        const std::uint16_t* shared = gathered_ ? shared_.data() : nullptr;
        Vector3<T>* force = in.particles.force.data();
        Vector3<T>* torque = in.particles.torque.data();
        const std::size_t n = in.particles.size();
        parallel_chunks(
            chunks,
            [&](int t, int team) {  // zero every force (and torque) before any chunk adds to one
                const std::size_t begin = n * static_cast<std::size_t>(t) / static_cast<std::size_t>(team);
                const std::size_t end = n * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(team);
                std::fill(force + begin, force + end, Vector3<T>::Zero());
                if constexpr (Rotations) std::fill(torque + begin, torque + end, Vector3<T>::Zero());
            },
            [&](int c) {
                const BlockRange range = chunk_blocks(blocks, static_cast<std::size_t>(chunks), static_cast<std::size_t>(c));
                chunk_forces(in, range, c, shared, max_overlap_ratio);
            });
        PairBlockSums<T> total;
        for (std::size_t b = 0; b < blocks; ++b) {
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

    /// Each shared particle's force (and torque) completed: its first chunk's thread added that
    /// chunk's entries straight; the entries after that chunk follow from the per-entry buffers,
    /// as second particle (incidence, ascending) then as first (its row), the order of a serial
    /// loop over entries. The others' forces are in place already. With kick_dt > 0 the same pass
    /// does the second half kick (damped_half_kick, integrate/velocity_verlet.hpp) and returns the
    /// kinetic energy (1/2) sum m v^2 (+ I w^2); kick_dt = 0: no kick, 0.
    template <Damping<T> D>
    T gather_and_kick(const VerletList<T>& list, Particles<T>& particles, T kick_dt, const D& damping, int threads) noexcept {
        const bool gathered = gathered_;  // the last evaluate() ran in chunks
        const std::uint16_t* shared = shared_.data();
        const std::size_t* chunk_end = chunk_end_.data();
        const T half = kick_dt / T(2);
        const std::size_t* rows = list.offsets().data();
        const std::size_t* inc_offsets = layout_.incidence_offsets().data();
        const std::uint32_t* inc = layout_.incidence().data();
        const Vector3<T>* pf = pair_force_.data();
        Vector3<T>* force = particles.force.data();
        Vector3<T>* v = particles.velocity.data();
        const T* m = particles.mass.data();
        const std::size_t n = particles.size();
        // Shared particle i's sum from `later` on, in entry order: on_second(e) of its entries as
        // second particle (incidence, ascending), then on_first(e) of its row.
        const auto complete = [&](std::size_t i, std::size_t later, Vector3<T> sum, auto&& on_second, auto&& on_first) {
            for (std::size_t q = inc_offsets[i]; q < inc_offsets[i + 1]; ++q) {
                if (inc[q] >= later) sum += on_second(inc[q]);
            }
            for (std::size_t p = std::max(rows[i], later); p < rows[i + 1]; ++p) sum += on_first(p);
            return sum;
        };
        parallel_blocks(n, particle_block, threads, [&](std::size_t b, std::size_t begin, std::size_t end) {
            T energy = T(0);
            for (std::size_t i = begin; i < end; ++i) {
                if (gathered && shared[i] != 0) {
                    const std::size_t later = chunk_end[shared[i] - 1];  // entries from here on are buffered
                    force[i] = complete(i, later, force[i], [&](std::size_t e) -> Vector3<T> { return -pf[e]; },
                                        [&](std::size_t e) -> Vector3<T> { return pf[e]; });
                    if constexpr (Rotations) {
                        particles.torque[i] = complete(
                            i, later, particles.torque[i], [&](std::size_t e) -> Vector3<T> { return pair_torque_second_[e]; },
                            [&](std::size_t e) -> Vector3<T> { return pair_torque_first_[e]; });
                    }
                }
                const Vector3<T> f = force[i];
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

    // The entries of blocks [range.first, range.last): their forces and torques, and per block into
    // pair_blocks_ the stress sum, contact count and worst overlap. shared == nullptr (serial):
    // every force onto particles.force. Else, in chunk `chunk`, each force onto those of its
    // particles that are not shared or whose first chunk this is, and into pair_force_ if either is
    // neither.
    void chunk_forces(const PairForceInputs<Model>& in, BlockRange range, int chunk, const std::uint16_t* shared,
                      T max_overlap_ratio) {
        const std::uint32_t* first = layout_.first().data();
        const std::uint32_t* second = in.list.neighbours().data();
        const bool uniform = in.uniform.uniform();
        const auto shifts = PairLayout<T>::lattice_shifts(in.cell);
        const std::size_t pairs = in.list.num_pairs();
        Stage s;
        SpinStage spin;
        if (uniform) s.law.fill_pair(in.uniform.pair());
        for (std::size_t b = range.first; b < range.last; ++b) {
            const std::size_t begin = b * pair_block, end = std::min(pairs, begin + pair_block);
            // Most blocks touch no shared particle: they scatter as the serial loop does.
            const std::uint16_t* shared_here = shared != nullptr && block_shared_[b] != 0 ? shared : nullptr;
            const auto own = static_cast<std::uint16_t>(chunk + 1);  // shared_ of a particle whose first chunk this is
            PairBlockSums<T> block;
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
                // Each force straight onto its two particles, entries in order. Entries where a particle
                // is second lie in earlier rows than its own (second > first), so this adds in the order
                // gather_and_kick does: the same bits, without the per-entry buffer. With chunks, a
                // particle not shared has all its entries in this chunk, which one thread runs in order;
                // a shared one gets those of its first chunk so, before any other chunk's.
                if constexpr (Rotations && Model::has_tangential) lane_torques(s, spin);
                Vector3<T>* force = in.particles.force.data();
                if (shared_here == nullptr) {
                    if constexpr (Rotations && Model::has_tangential) {
                        scatter_with_torques(in, s, spin, start, n);
                    } else {
                        for (int k = 0; k < n; ++k) {
                            const std::size_t p = start + static_cast<std::size_t>(k);
                            const Vector3<T> f(s.fx[k], s.fy[k], s.fz[k]);
                            force[first[p]] += f;
                            force[second[p]] -= f;
                        }
                    }
                } else {
                    // A shared particle's force and torque from a later chunk go to the per-entry
                    // buffers for gather_and_kick (with rotations but no tangential law, torques 0).
                    Vector3<T>* out = pair_force_.data();
                    Vector3<T>* torque = in.particles.torque.data();
                    for (int k = 0; k < n; ++k) {
                        const std::size_t p = start + static_cast<std::size_t>(k);
                        const std::size_t i = first[p], j = second[p];
                        const Vector3<T> f(s.fx[k], s.fy[k], s.fz[k]);
                        const bool straight_i = shared_here[i] == 0 || shared_here[i] == own;
                        const bool straight_j = shared_here[j] == 0 || shared_here[j] == own;
                        if (straight_i) force[i] += f;
                        if (straight_j) force[j] -= f;
                        if (!(straight_i && straight_j)) out[p] = f;
                        if constexpr (Rotations) {
                            Vector3<T> on_first = Vector3<T>::Zero(), on_second = Vector3<T>::Zero();
                            if constexpr (Model::has_tangential) {
                                on_first = Vector3<T>(spin.tx_first[k], spin.ty_first[k], spin.tz_first[k]);
                                on_second = Vector3<T>(spin.tx_second[k], spin.ty_second[k], spin.tz_second[k]);
                            }
                            if (straight_i) {
                                torque[i] += on_first;
                            } else {
                                pair_torque_first_[p] = on_first;
                            }
                            if (straight_j) {
                                torque[j] += on_second;
                            } else {
                                pair_torque_second_[p] = on_second;
                            }
                        }
                    }
                }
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
            pair_blocks_[b] = block;
        }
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
            if (!uniform) s.law.set_pair(k, pair_properties_of(in.species, in.particles, i, j));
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

    // Rotations with a tangential law, serial or a block without shared particles: each entry's
    // force and torques (stage 4b, lane_torques) straight onto its two particles, entries in order.
    // A row's first particle keeps its force and torque sums in registers until its row ends: the
    // same additions in the same order as adding to memory entry by entry, without two chains of
    // loads that wait on the previous entry's stores (5.7 % of the identical scene's step at
    // N = 4000). Forces alone gain nothing from it: the branch at each row's end mispredicts.
    void scatter_with_torques(const PairForceInputs<Model>& in, const Stage& s, const SpinStage& spin,
                              std::size_t start, int n) noexcept {
        const std::uint32_t* first = layout_.first().data();
        const std::uint32_t* second = in.list.neighbours().data();
        Vector3<T>* force = in.particles.force.data();
        Vector3<T>* torque = in.particles.torque.data();
        std::size_t row = first[start];  // second > first: no entry of this row writes row's sums
        Vector3<T> row_force = force[row], row_torque = torque[row];
        for (int k = 0; k < n; ++k) {
            const std::size_t p = start + static_cast<std::size_t>(k);
            const std::size_t i = first[p], j = second[p];
            if (i != row) {
                force[row] = row_force;
                torque[row] = row_torque;
                row_force = force[i];
                row_torque = torque[i];
                row = i;
            }
            const Vector3<T> f(s.fx[k], s.fy[k], s.fz[k]);
            row_force += f;
            force[j] -= f;
            row_torque += Vector3<T>(spin.tx_first[k], spin.ty_first[k], spin.tz_first[k]);
            torque[j] += Vector3<T>(spin.tx_second[k], spin.ty_second[k], spin.tz_second[k]);
        }
        force[row] = row_force;
        torque[row] = row_torque;
    }

    // Cuts the blocks into `chunks` contiguous chunks (chunk_blocks, one per thread) and marks
    // shared every particle whose entries (its incidence, ascending, then its row: ascending
    // entries) start and end in different chunks, with 1 + the chunk of its first entry; and every
    // block with an entry of a shared particle. A particle without entries keeps the force 0 that
    // evaluate() starts from.
    void assign_chunks(const VerletList<T>& list, int chunks) {
        const std::size_t pairs = list.num_pairs();
        const std::size_t blocks = block_count(pairs, pair_block);
        std::vector<std::size_t>& ends = chunk_end_;  // past-the-end entry of each chunk
        ends.resize(static_cast<std::size_t>(chunks));
        for (std::size_t c = 0; c < ends.size(); ++c) {
            ends[c] = std::min(pairs, chunk_blocks(blocks, ends.size(), c).last * pair_block);
        }
        const auto chunk_of = [&](std::size_t p) {
            return static_cast<std::size_t>(std::upper_bound(ends.begin(), ends.end(), p) - ends.begin());
        };
        const std::size_t* rows = list.offsets().data();
        const std::size_t* inc_offsets = layout_.incidence_offsets().data();
        const std::uint32_t* inc = layout_.incidence().data();
        const std::size_t n = list.num_particles();
        shared_.assign(n, 0);
        shared_count_ = 0;
        for (std::size_t i = 0; i < n; ++i) {
            const bool as_second = inc_offsets[i + 1] > inc_offsets[i];
            const bool as_first = rows[i + 1] > rows[i];
            if (as_second || as_first) {
                const std::size_t lo = as_second ? inc[inc_offsets[i]] : rows[i];
                const std::size_t hi = as_first ? rows[i + 1] - 1 : inc[inc_offsets[i + 1] - 1];
                const std::size_t first_chunk = chunk_of(lo);
                if (first_chunk != chunk_of(hi)) shared_[i] = static_cast<std::uint16_t>(first_chunk + 1);
            }
            shared_count_ += shared_[i] != 0 ? 1 : 0;
        }
        const std::uint32_t* first = layout_.first().data();
        const std::uint32_t* second = list.neighbours().data();
        block_shared_.assign(blocks, 0);
        for (std::size_t p = 0; p < pairs; ++p) {
            if ((shared_[first[p]] | shared_[second[p]]) != 0) block_shared_[p / pair_block] = 1;
        }
        chunks_ = chunks;
    }

    PairLayout<T> layout_;
    std::vector<std::uint16_t> shared_;          // per particle, chunks_ > 1: 0, or 1 + its first chunk (its force is completed in gather_and_kick)
    std::vector<std::size_t> chunk_end_;         // chunks_ > 1: past-the-end entry of each chunk
    std::vector<std::uint8_t> block_shared_;     // per pair block, chunks_ > 1: 1 if an entry has a shared particle
    int chunks_ = 1;
    bool gathered_ = false;                      // the last evaluate() left shared particles to gather
    std::size_t shared_count_ = 0;
    std::vector<Vector3<T>> pair_force_;         // per entry: force on the first particle
    std::vector<Vector3<T>> pair_torque_first_;  // per entry, rotations only: torques on each particle
    std::vector<Vector3<T>> pair_torque_second_;
    std::vector<PairBlockSums<T>> pair_blocks_;
    std::vector<T> particle_energy_;             // per particle block: sum m v^2 (+ I w^2)
};

}  // namespace powdem
