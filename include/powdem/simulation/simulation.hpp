#pragma once
// The ready-made assembly of powdem's policies (architecture.md "One time step, as data flows"):
// particles in a deforming periodic cell, a Verlet half list with contact histories kept beside
// it, any ContactModel, explicit velocity Verlet with mass upscaling and a damping policy, the
// Love-Weber stress, and the failure checks. Loading paths drive it from outside (control/).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Geometry>  // cross products of the optional rotations

#include "powdem/cell/affine_deformation.hpp"
#include "powdem/cell/periodic_cell.hpp"
#include "powdem/contact/lanes/contact_lanes.hpp"
#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/normal_response.hpp"
#include "powdem/contact/species_table.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/parallel.hpp"
#include "powdem/core/types.hpp"
#include "powdem/integrate/critical_time_step.hpp"
#include "powdem/integrate/damping.hpp"
#include "powdem/integrate/particles.hpp"
#include "powdem/integrate/velocity_verlet.hpp"
#include "powdem/neighbour/contact_store.hpp"
#include "powdem/neighbour/for_each_pair.hpp"
#include "powdem/neighbour/linked_cells.hpp"
#include "powdem/neighbour/pair_layout.hpp"
#include "powdem/neighbour/verlet_list.hpp"
#include "powdem/simulation/simulation_failure.hpp"
#include "powdem/stress/love_weber.hpp"

namespace powdem {

// What a simulation needs of a contact model (ContactModel models it).
template <class M>
concept SimulationContactModel = requires(const M& m, const ContactKinematics<typename M::scalar_type>& k,
                                          const PairProperties<typename M::scalar_type>& pair,
                                          typename M::history_type& h, typename M::scalar_type overlap) {
    { m.evaluate(k, pair, h) } -> std::same_as<ContactForce<typename M::scalar_type>>;
    { m.stiffness(overlap, pair, h) } -> std::convertible_to<typename M::scalar_type>;
    { m.interaction_range(pair) } -> std::convertible_to<typename M::scalar_type>;
    { M::has_tangential } -> std::convertible_to<bool>;
};

namespace detail {
// Models that evaluate lanes of contacts at once (ContactModel of lane-capable laws).
template <class M>
inline constexpr bool has_lane_kernel = lanes_vectorise && requires { requires M::has_lane_kernel; };
}  // namespace detail

template <Real T>
struct SimulationSettings {
    T time_step = T(0);             // s; 0: adaptive, time_step_safety x the critical step
    T time_step_safety = T(0.2);    // fraction of the critical step, (0, 1]
    T mass_scaling = T(1);          // uniform factor on every mass, >= 1
    T skin_ratio = T(0.2);          // Verlet skin over the mean radius (0.2 R = 0.1 d, as the peers)
    T max_overlap_ratio = T(0.5);   // h / min(r_p, r_q) above which the run stops
    T energy_blow_up_factor = T(2); // kinetic energy above this x (work in + initial) stops the run; +inf: off
    std::size_t time_step_update_every = 50;  // steps between critical-step estimates
    DeformationScheme deformation = DeformationScheme::exponential;
    // Threads for the force and integration loops: 1 serial, 0 OpenMP's default, n. The results are
    // the same to the last bit for every count (core/parallel.hpp); without OpenMP always 1.
    int threads = 1;
    // Re-number the particles in linked-cell order at every neighbour rebuild, so that neighbours
    // sit close in memory (large packings run faster). Particle indices then change at rebuilds:
    // original_index() maps them back. Needs a history with swap_roles() (or swap-symmetric).
    bool reorder_particles = false;
};

// One contact as the statistics see it (for_each_contact).
template <class Model>
struct ContactView {
    using T = typename Model::scalar_type;
    std::size_t first, second;
    const PairProperties<T>& pair;
    const typename Model::history_type& history;
    ContactForce<T> force;      // re-evaluated on a copy of the history: the state is not advanced
    Vector3<T> branch;          // minimum image, first to second
    Vector3<T> normal;          // unit, first to second
    T overlap;
};

// How a step runs (the hot path). Positions are wrapped into the primary cell and, if asked,
// re-ordered at neighbour rebuilds only, so each listed pair keeps its lattice image between
// builds (pair_layout.hpp). Pair forces are computed in fixed blocks of entries (in parallel with
// threads > 1), 64 contacts at a time in SIMD lanes where the model has a lane kernel
// (contact_lanes.hpp), the Love-Weber sum and contact counts per block and then in block order.
// One thread adds each force to its two particles at once; several threads write a per-entry
// buffer from which each particle then gathers its force in the order the serial loop added it,
// and is kicked in the same pass. Nothing depends on the thread count, so trajectories are
// bit-identical for any `threads`.
//
// Rotations: off by default (the paper omits them, model.md section 4). With Rotations = true
// each sphere carries an angular velocity, tangential forces exert torques about its centre, and
// the contact-point velocity includes w x r; with false none of it is stored or computed.
template <SimulationContactModel Model, class Damping = LocalDamping<typename Model::scalar_type>,
          bool Rotations = false>
class Simulation {
public:
    static constexpr bool rotations = Rotations;
    using scalar_type = typename Model::scalar_type;
    using T = scalar_type;
    using history_type = typename Model::history_type;

    // masses are computed from the species densities and multiplied by settings.mass_scaling.
    Simulation(Model model, SpeciesTable<T> species, PeriodicCell<T> cell, std::span<const Vector3<T>> positions,
               std::span<const T> radii, std::span<const std::uint32_t> species_of, Damping damping,
               SimulationSettings<T> settings = {})
        : model_(std::move(model)), species_(std::move(species)), cell_(std::move(cell)),
          damping_(std::move(damping)), settings_(validated(settings)),
          list_(settings_.skin_ratio * mean_of(radii), max_interaction_range(species_)) {
        if (positions.size() != radii.size() || positions.size() != species_of.size()) {
            throw invalid_parameter("powdem: positions, radii and species must have the same size (got " +
                                    std::to_string(positions.size()) + ", " + std::to_string(radii.size()) + ", " +
                                    std::to_string(species_of.size()) + ")");
        }
        particles_.reserve(positions.size());
        for (std::size_t i = 0; i < positions.size(); ++i) {
            if (species_of[i] >= species_.size()) {
                throw invalid_parameter("powdem: species of particle " + std::to_string(i) + " = " +
                                        std::to_string(species_of[i]) + " is outside the allowed range [0, " +
                                        std::to_string(species_.size() - 1) + "]");
            }
            const T r = require_positive("radius", radii[i]);
            const T m = species_.material(species_of[i]).mass_density * T(4) / T(3) * std::numbers::pi_v<T> * r * r * r;
            particles_.add(cell_.wrap(positions[i]), r, m * settings_.mass_scaling, species_of[i]);
        }
        if constexpr (Rotations) particles_.enable_rotations();
        cell_.require_cutoff(T(2) * *std::max_element(radii.begin(), radii.end()) + list_.skin() + max_interaction_range(species_),
                             "largest interaction distance");
        if (settings_.reorder_particles && !reorderable) {
            throw invalid_parameter("powdem: reorder_particles = true needs a contact history with swap_roles() or "
                                    "`static constexpr bool swap_symmetric = true`; this model's history has neither");
        }
        original_index_.resize(particles_.size());
        for (std::size_t i = 0; i < particles_.size(); ++i) original_index_[i] = static_cast<std::uint32_t>(i);
        detect_uniform_pairs();
        time_step_ = settings_.time_step;
        update_neighbours(true);
        compute_forces();
        update_time_step();
    }

    // ---- state -------------------------------------------------------------------------------
    [[nodiscard]] const Particles<T>& particles() const noexcept { return particles_; }
    [[nodiscard]] const PeriodicCell<T>& cell() const noexcept { return cell_; }
    [[nodiscard]] const Model& model() const noexcept { return model_; }
    [[nodiscard]] const SpeciesTable<T>& species() const noexcept { return species_; }
    [[nodiscard]] const SimulationSettings<T>& settings() const noexcept { return settings_; }
    [[nodiscard]] const VerletList<T>& neighbours() const noexcept { return list_; }
    [[nodiscard]] const ContactStore<history_type>& contacts() const noexcept { return store_; }
    [[nodiscard]] std::uint64_t step_count() const noexcept { return step_; }
    [[nodiscard]] T time() const noexcept { return time_; }
    [[nodiscard]] T time_step() const noexcept { return time_step_; }
    [[nodiscard]] T critical_time_step() const noexcept { return critical_time_step_; }
    [[nodiscard]] const Matrix3<T>& velocity_gradient() const noexcept { return velocity_gradient_; }
    [[nodiscard]] T external_work() const noexcept { return external_work_; }
    // original_index()[i]: the index particle i had when the simulation was built (differs from i
    // only with settings().reorder_particles).
    [[nodiscard]] std::span<const std::uint32_t> original_index() const noexcept { return original_index_; }
    // Threads the force and integration loops use.
    [[nodiscard]] int threads() const noexcept { return threads_; }

    // The imposed velocity gradient L of the cell (held until changed).
    void set_velocity_gradient(const Matrix3<T>& l) {
        if (!l.allFinite()) throw invalid_parameter("powdem: velocity_gradient has a non-finite entry");
        velocity_gradient_ = l;
    }

    // Sets the fluctuating velocity of particle i (about the affine field), e.g. to start a gas.
    void set_velocity(std::size_t i, const Vector3<T>& v) {
        if (i >= particles_.size()) {
            throw invalid_parameter("powdem: particle = " + std::to_string(i) + " is outside the allowed range [0, " +
                                    std::to_string(particles_.size() - 1) + "]");
        }
        if (!v.allFinite()) throw invalid_parameter("powdem: velocity of particle " + std::to_string(i) + " is not finite");
        particles_.velocity[i] = v;
        if (step_ == 0) update_time_step();  // re-evaluates the starting energy
    }

    // All fluctuating velocities at once (one energy/time-step update instead of one per particle).
    void set_velocities(std::span<const Vector3<T>> v) {
        if (v.size() != particles_.size()) {
            throw invalid_parameter("powdem: velocities has " + std::to_string(v.size()) + " entries, allowed exactly " +
                                    std::to_string(particles_.size()));
        }
        for (std::size_t i = 0; i < v.size(); ++i) {
            if (!v[i].allFinite()) throw invalid_parameter("powdem: velocity of particle " + std::to_string(i) + " is not finite");
        }
        std::copy(v.begin(), v.end(), particles_.velocity.begin());
        if (step_ == 0) update_time_step();
    }

    // ---- observables -------------------------------------------------------------------------
    // Eq. 15 with the forces of the last step; compression positive. Not symmetric in general:
    // with friction and without rotations the particles are not in moment equilibrium (0.8 % of
    // the norm at D = 0.70, mu = 0.1); read symmetric_stress() for a continuum stress.
    [[nodiscard]] Matrix3<T> stress() const { return stress_.tensor(cell_.volume()); }
    [[nodiscard]] Matrix3<T> symmetric_stress() const { return stress_.symmetric_part(cell_.volume()); }
    [[nodiscard]] T mean_pressure() const { return stress().trace() / T(3); }
    [[nodiscard]] T relative_density() const noexcept { return particles_.solid_volume() / cell_.volume(); }
    [[nodiscard]] std::size_t contacts_in_touch() const noexcept { return touching_; }
    // Z = 2 contacts / particles.
    [[nodiscard]] T coordination() const noexcept { return T(2) * T(touching_) / T(particles_.size()); }
    [[nodiscard]] T kinetic_energy() const noexcept { return particles_.kinetic_energy(); }

    // Calls visit(ContactView) for every listed pair whose surfaces are in touch.
    template <class Visitor>
    void for_each_contact(Visitor&& visit) const {
        const auto shifts = PairLayout<T>::lattice_shifts(cell_);
        for_each_pair_entry(list_, [&](std::size_t i, std::size_t j, std::size_t p) {
            const Geometry g = geometry(i, j, p, shifts);
            const PairProperties<T> pair = pair_of(i, j);
            auto copy = store_[p];
            ContactKinematics<T> k{g.overlap, g.normal, Vector3<T>::Zero()};
            const ContactForce<T> f = model_.evaluate(k, pair, copy);
            if (!in_contact(f.normal.state)) return;
            visit(ContactView<Model>{i, j, pair, store_[p], f, g.branch, g.normal, g.overlap});
        });
    }

    // Calls visit(i, j, pair, history) for every listed pair, touching or not.
    template <class Visitor>
    void for_each_listed_pair(Visitor&& visit) const {
        for_each_pair_entry(list_, [&](std::size_t i, std::size_t j, std::size_t p) {
            visit(i, j, pair_of(i, j), store_[p]);
        });
    }

    // ---- time stepping -----------------------------------------------------------------------
    // One velocity Verlet step with the affine deformation of the cell. Throws SimulationFailure.
    void step() {
        const T dt = time_step_;
        const Matrix3<T> increment = displacement_gradient_increment(velocity_gradient_, dt, settings_.deformation);
        // Stress power -V sigma:L, compression positive, with the stress of the last forces.
        external_work_ -= (stress_.virial().cwiseProduct(velocity_gradient_)).sum() * dt;
        // The cell is checked before the particles move: a failure leaves them where they were.
        PeriodicCell<T> moved = cell_;
        if (moved.apply_displacement_gradient(increment) != CellStatus::ok) {
            fail(FailureCause::cell_failure, SimulationFailure::nowhere, SimulationFailure::nowhere,
                 "the velocity gradient would invert the cell or make it non-finite");
        }
        cell_ = moved;
        kick_drift_deform(dt, increment);
        update_neighbours(false);
        const T kinetic = compute_forces(dt);
        ++step_;
        time_ += dt;
        check_state(kinetic);
        if (step_ % settings_.time_step_update_every == 0) update_time_step();
    }

    /// Replaces the species table mid-run: e.g. the work of adhesion switched on at D0 without
    /// rebuilding the simulation. The neighbour list is rebuilt first (as capture_state does, so a
    /// checkpoint taken here and this run continue alike), masses follow the new densities, and
    /// the model's hook `pair_properties_changed(pair, history)` adapts each listed history (the
    /// adhesive law restarts its unloading branches with the new w). The forces of the last step
    /// are kept: evaluating the laws again would advance every history a second time, so the new
    /// properties act from the next step. The new table must cover every particle's species and
    /// need no longer interaction range than the list was built for.
    void replace_species(SpeciesTable<T> species) {
        for (std::size_t i = 0; i < particles_.size(); ++i) {
            if (particles_.species[i] >= species.size()) {
                throw invalid_parameter("powdem: replace_species: particle " + std::to_string(i) + " has species " +
                                        std::to_string(particles_.species[i]) + ", outside the new table's [0, " +
                                        std::to_string(species.size() - 1) + "]");
            }
        }
        const T range = max_interaction_range(species);
        if (range > list_.interaction_range()) {
            throw invalid_parameter("powdem: replace_species: the new species need an interaction range of " +
                                    detail::format_value(range) + " m, above the " +
                                    detail::format_value(list_.interaction_range()) + " m the neighbour list was built for");
        }
        update_neighbours(true);
        species_ = std::move(species);
        for (std::size_t i = 0; i < particles_.size(); ++i) {
            const T r = particles_.radius[i];
            const T m = species_.material(particles_.species[i]).mass_density * T(4) / T(3) * std::numbers::pi_v<T> * r * r * r;
            particles_.mass[i] = m * settings_.mass_scaling;
        }
        detect_uniform_pairs();
        for_each_pair_entry(list_, [&](std::size_t i, std::size_t j, std::size_t p) {
            model_.pair_properties_changed(pair_of(i, j), store_[p]);
        });
    }

    // Rebuilds the neighbour list now (re-numbering the particles if settings().reorder_particles),
    // e.g. after restoring a state written in another order. Rebuilds keep every contact history.
    void rebuild_neighbours() { update_neighbours(true); }

    // Runs n steps.
    void advance(std::uint64_t n) {
        for (std::uint64_t s = 0; s < n; ++s) step();
    }

    // ---- restart support ---------------------------------------------------------------------
    // Everything that defines the state, for io/checkpoint.hpp.
    struct State {
        Particles<T> particles;
        Matrix3<T> cell_matrix;
        Matrix3<T> velocity_gradient;
        std::uint64_t step;
        T time, time_step, external_work, initial_kinetic_energy;
        std::vector<IndexPair> pairs;
        std::vector<history_type> histories;
        // Results of the last force evaluation. A restore cannot recompute them: evaluating the
        // laws again would advance every history a second time (the spring by v dt).
        Matrix3<T> virial;  // Love-Weber sum (stress x volume): the next step's work, stress controllers
        std::uint64_t contacts_in_touch;
        T critical_time_step, energy_floor;
    };

    // The state, after a forced neighbour rebuild so that a resumed run (which rebuilds on
    // restore) continues exactly as this one does.
    [[nodiscard]] State capture_state() {
        update_neighbours(true);
        State s{particles_, cell_.matrix(), velocity_gradient_, step_, time_, time_step_, external_work_,
                initial_kinetic_energy_, collect_pairs(list_), {}, stress_.virial(), touching_,
                critical_time_step_, energy_floor_};
        s.histories.reserve(s.pairs.size());
        for (std::size_t p = 0; p < s.pairs.size(); ++p) s.histories.push_back(store_[p]);
        return s;
    }

    void restore_state(const State& s) {
        if (s.particles.size() != particles_.size()) {
            throw invalid_parameter("powdem: checkpoint holds " + std::to_string(s.particles.size()) +
                                    " particles, the simulation " + std::to_string(particles_.size()));
        }
        for (std::size_t i = 0; i < s.particles.size(); ++i) {
            const bool finite = s.particles.position[i].allFinite() && s.particles.velocity[i].allFinite() &&
                                s.particles.force[i].allFinite();
            if (!finite) throw invalid_parameter("powdem: checkpoint particle " + std::to_string(i) + " has a non-finite state");
            if (s.particles.species[i] >= species_.size() || !(s.particles.radius[i] > T(0)) || !(s.particles.mass[i] > T(0))) {
                throw invalid_parameter("powdem: checkpoint particle " + std::to_string(i) +
                                        " has a species outside [0, " + std::to_string(species_.size() - 1) +
                                        "] or a non-positive radius or mass");
            }
        }
        if (s.particles.has_rotations() != Rotations) {
            throw invalid_parameter("powdem: checkpoint rotational state does not match the simulation's Rotations");
        }
        particles_ = s.particles;
        if (cell_.set_matrix(s.cell_matrix) != CellStatus::ok) throw invalid_parameter("powdem: checkpoint cell matrix is invalid");
        // States captured by this class are wrapped already (capture_state rebuilds); this is a
        // no-op for them and keeps the image bound of pair_layout.hpp for any other.
        wrap_positions();
        for (std::size_t i = 0; i < particles_.size(); ++i) original_index_[i] = static_cast<std::uint32_t>(i);
        detect_uniform_pairs();
        velocity_gradient_ = s.velocity_gradient;
        step_ = s.step;
        time_ = s.time;
        time_step_ = s.time_step;
        external_work_ = s.external_work;
        initial_kinetic_energy_ = s.initial_kinetic_energy;
        // Not update_neighbours(): what sync() carries over or drops are the histories of the
        // state being replaced (all overwritten below), so a drop is no "contact history lost".
        const NeighbourUpdate u = list_.build(cell_, particles_.position, particles_.radius);
        if (u.status != NeighbourStatus::ok) {
            throw invalid_parameter("powdem: checkpoint positions: " + std::string(to_string(u.status)));
        }
        (void)store_.sync(list_);
        // The rebuilt list holds the same pairs in the same order as the one captured.
        const std::vector<IndexPair> pairs = collect_pairs(list_);
        if (pairs.size() != s.pairs.size() || !std::equal(pairs.begin(), pairs.end(), s.pairs.begin())) {
            throw invalid_parameter("powdem: checkpoint contact list does not match the restored positions");
        }
        for (std::size_t p = 0; p < pairs.size(); ++p) store_[p] = s.histories[p];
        rebuild_layout();
        // Forces and torques are the state's own (particles_). The Love-Weber sum is rebuilt
        // exactly: each add() puts one row of the virial into a zero matrix (1 x v and 0 x v are
        // exact; a sum that starts from +0 is never -0, so no sign of zero is lost).
        stress_.clear();
        for (int k = 0; k < 3; ++k) stress_.add(Vector3<T>::Unit(k), s.virial.row(k).transpose());
        touching_ = static_cast<std::size_t>(s.contacts_in_touch);
        critical_time_step_ = s.critical_time_step;
        energy_floor_ = s.energy_floor;
    }

private:
    struct Geometry {
        Vector3<T> branch;
        Vector3<T> normal;
        T distance;
        T overlap;
    };

    static const SimulationSettings<T>& validated(const SimulationSettings<T>& s) {
        require_non_negative("time_step", s.time_step);
        require_in_range("time_step_safety", s.time_step_safety, T(0), Bound::open, T(1), Bound::closed);
        require_in_range("mass_scaling", s.mass_scaling, T(1), Bound::closed, std::numeric_limits<T>::infinity(), Bound::open);
        require_non_negative("skin_ratio", s.skin_ratio);
        require_positive("max_overlap_ratio", s.max_overlap_ratio);
        require_in_range("energy_blow_up_factor", s.energy_blow_up_factor, T(1), Bound::open, std::numeric_limits<T>::infinity(), Bound::closed);
        require_in_range("threads", T(s.threads), T(0), Bound::closed, T(1024), Bound::closed);
        if (s.time_step_update_every == 0) throw invalid_parameter("powdem: time_step_update_every = 0 is outside the allowed range [1, +inf)");
        return s;
    }

    static T mean_of(std::span<const T> v) {
        if (v.empty()) throw invalid_parameter("powdem: a simulation needs at least one particle (got 0)");
        T s = T(0);
        for (const T x : v) s += x;
        return s / T(v.size());
    }

    T max_interaction_range(const SpeciesTable<T>& species) const {
        T range = T(0);
        for (std::size_t p = 0; p < species.size(); ++p)
            for (std::size_t q = 0; q < species.size(); ++q)
                range = std::max(range, model_.interaction_range(species.pair(p, q, T(1), T(1))));
        return range;
    }

    PairProperties<T> pair_of(std::size_t i, std::size_t j) const noexcept {
        return species_.pair(particles_.species[i], particles_.species[j], particles_.radius[i], particles_.radius[j]);
    }

    // The pair of entry p through the image fixed at the last build (shifts: lattice_shifts(cell_)).
    Geometry geometry(std::size_t i, std::size_t j, std::size_t p, const std::array<Vector3<T>, 27>& shifts) const noexcept {
        Geometry g;
        g.branch = (particles_.position[j] - particles_.position[i]) + shifts[layout_.image()[p]];
        g.distance = g.branch.norm();
        // As the force loop computes it, so that a ContactView shows the forces the step used.
        g.normal = g.distance > T(0) ? Vector3<T>(g.branch * (T(1) / g.distance)) : Vector3<T>(Vector3<T>::UnitX());
        g.overlap = particles_.radius[i] + particles_.radius[j] - g.distance;
        return g;
    }

    static constexpr bool reorderable = history_is_reorderable<history_type>;
    // Entries per block of the pair loop and particles per block of the particle loops: large
    // enough that a block amortises its partial sums, small enough to share 32000 particles well.
    static constexpr std::size_t pair_block = 2048;
    static constexpr std::size_t particle_block = 512;

    // Monosize, single-species packings (the common case) use one PairProperties for every pair.
    void detect_uniform_pairs() {
        uniform_pairs_ = true;
        for (std::size_t i = 1; i < particles_.size() && uniform_pairs_; ++i) {
            uniform_pairs_ = particles_.radius[i] == particles_.radius[0] && particles_.species[i] == particles_.species[0];
        }
        if (!particles_.size()) return;
        uniform_pair_ = pair_of(0, 0);
    }

    // First half of a step, per particle: v += (dt/2) F/m (damped), x += dt v, x += E x: what
    // half_kick, drift and apply_affine_motion do, in one pass.
    void kick_drift_deform(T dt, const Matrix3<T>& increment) noexcept {
        const T half = dt / T(2);
        Vector3<T>* x = particles_.position.data();
        Vector3<T>* v = particles_.velocity.data();
        const Vector3<T>* f = particles_.force.data();
        const T* m = particles_.mass.data();
        parallel_blocks(particles_.size(), particle_block, threads_, [&](std::size_t, std::size_t begin, std::size_t end) {
            for (std::size_t i = begin; i < end; ++i) {
                v[i] += half / m[i] * damping_(f[i], v[i], m[i]);
                if constexpr (Rotations) {
                    const T inertia = particles_.moment_of_inertia(i);
                    particles_.angular_velocity[i] +=
                        half / inertia * damping_(particles_.torque[i], particles_.angular_velocity[i], inertia);
                }
                x[i] += dt * v[i];
                x[i] += increment * x[i];
            }
        });
    }

    // Particles whose fractional coordinates left [0, 1) move back by a lattice vector (the
    // others are not touched): pair images then stay within {-1, 0, 1}^3 (pair_layout.hpp).
    void wrap_positions() noexcept {
        for (Vector3<T>& x : particles_.position) {
            const Vector3<T> s = cell_.to_fractional(x);
            if (!s.allFinite()) continue;  // the list build reports it
            const Vector3<T> n(std::floor(s[0]), std::floor(s[1]), std::floor(s[2]));
            if (n.isZero()) continue;
            x -= cell_.matrix() * n;
        }
    }

    // Linked-cell order: particles of one bin together, bins in grid order. Returns old_to_new.
    void reorder_in_cell_order() {
        const std::size_t n = particles_.size();
        sort_bins_.build(cell_, particles_.position, list_.list_cutoff());
        new_to_old_.clear();
        for (std::size_t b = 0; b < sort_bins_.num_bins(); ++b) {
            for (const auto i : sort_bins_.particles_in(b)) new_to_old_.push_back(i);
        }
        old_to_new_.resize(n);
        for (std::size_t k = 0; k < n; ++k) old_to_new_[new_to_old_[k]] = static_cast<std::uint32_t>(k);
        auto permute = [&](auto& v) {
            if (v.empty()) return;
            auto copy = v;
            for (std::size_t k = 0; k < n; ++k) v[k] = copy[new_to_old_[k]];
        };
        permute(particles_.position);
        permute(particles_.velocity);
        permute(particles_.force);
        permute(particles_.radius);
        permute(particles_.mass);
        permute(particles_.species);
        permute(particles_.angular_velocity);
        permute(particles_.torque);
        permute(original_index_);
    }

    void update_neighbours(bool force_rebuild) {
        if (!force_rebuild) {
            if (!cell_.fits(list_.list_cutoff())) {
                fail(FailureCause::neighbour_failure, SimulationFailure::nowhere, SimulationFailure::nowhere,
                     std::string(to_string(NeighbourStatus::cell_too_small)));
            }
            if (!list_.needs_rebuild(cell_, particles_.position, threads_)) return;  // also true for a NaN position
        }
        wrap_positions();
        const bool reorder = settings_.reorder_particles && list_.build_count() > 0;
        if (reorder) reorder_in_cell_order();
        const NeighbourUpdate u = list_.build(cell_, particles_.position, particles_.radius);
        if (u.status != NeighbourStatus::ok) {
            // A NaN position is found first by the neighbour update: report it as what it is.
            const FailureCause cause = u.status == NeighbourStatus::non_finite_position ? FailureCause::non_finite_state
                                                                                      : FailureCause::neighbour_failure;
            fail(cause, u.particle, SimulationFailure::nowhere, std::string(to_string(u.status)));
        }
        // Before anything can fail below: the per-entry arrays must match the list a caught
        // failure leaves behind (for_each_contact reads them).
        rebuild_layout();
        ContactSyncReport report;
        if constexpr (reorderable) {
            report = reorder ? store_.sync(list_, old_to_new_) : store_.sync(list_);
        } else {
            report = store_.sync(list_);
        }
        if (report.status != ContactSyncStatus::ok) {
            fail(FailureCause::contact_history_lost, SimulationFailure::nowhere, SimulationFailure::nowhere,
                 std::string(to_string(report.status)));
        }
        if (report.dropped_active > 0) {
            fail(FailureCause::contact_history_lost, SimulationFailure::nowhere, SimulationFailure::nowhere,
                 std::to_string(report.dropped_active) +
                     " touching contacts left the neighbour list: the law's interaction range is too short");
        }
    }

    // One thread adds each pair force straight to its particles; several write per-entry forces
    // and gather them (gather_forces). Both add in the same order: the same bits for any count.
    // The serial form saves the buffer's write and scattered read (1.2-1.6x at N = 32000), and
    // needs neither the buffer nor the layout's incidence lists.
    [[nodiscard]] bool direct_scatter() const noexcept { return threads_ == 1 && !Rotations; }

    void rebuild_layout() {
        const bool gathered = !direct_scatter();
        const std::size_t bad = layout_.build(list_, cell_, particles_.position, gathered);
        const std::size_t pairs = list_.num_pairs();
        if (gathered) pair_force_.resize(pairs);
        if constexpr (Rotations) {
            pair_torque_first_.resize(pairs);
            pair_torque_second_.resize(pairs);
        }
        pair_blocks_.resize(std::max<std::size_t>(1, block_count(pairs, pair_block)));
        particle_energy_.resize(std::max<std::size_t>(1, block_count(particles_.size(), particle_block)));
        if (bad != PairLayout<T>::no_entry) {
            fail(FailureCause::neighbour_failure, layout_.first()[bad], list_.neighbours()[bad],
                 "a listed pair is more than one cell apart (positions not wrapped)");
        }
    }

    struct PairBlock {
        LoveWeberStress<T> stress;
        std::size_t touching = 0;
        T worst_ratio = T(0);  // largest h / min(r) above max_overlap_ratio (0: none)
        std::size_t bad_i = SimulationFailure::nowhere, bad_j = SimulationFailure::nowhere;
    };

    using Lanes = ContactLanes<T>;
    using Column = typename Lanes::Column;
    static constexpr int lane_width = Lanes::width;

    // Stage 2 of pair_forces_of_block: |branch|^2, the unit normal and the overlap of every lane.
    static void lane_normals(const Column& bx, const Column& by, const Column& bz, const Column& radius_sum, Lanes& c,
                             Column& distance2) noexcept {
        for (int k = 0; k < lane_width; ++k) distance2[k] = bx[k] * bx[k] + by[k] * by[k] + bz[k] * bz[k];
        Column distance = distance2;
        sqrt_lanes<T>(distance);
        for (int k = 0; k < lane_width; ++k) {
            const bool apart = distance[k] > T(0);
            const T inverse = T(1) / distance[k];
            const T ux = bx[k] * inverse, uy = by[k] * inverse, uz = bz[k] * inverse;
            c.normal_x[k] = lane_select(apart, ux, T(1));
            c.normal_y[k] = lane_select(apart, uy, T(0));
            c.normal_z[k] = lane_select(apart, uz, T(0));
            c.overlap[k] = radius_sum[k] - distance[k];
        }
    }

    // Stage 4: the force on the first particle of every lane (0 out of touch) and h / min(r).
    static void lane_forces(const Lanes& c, const Column& radius_min, Column& fx, Column& fy, Column& fz,
                            Column& ratio) noexcept {
        for (int k = 0; k < lane_width; ++k) {
            const bool touching = c.touching[k] > T(0);
            const T gx = -c.normal_force[k] * c.normal_x[k] + c.tangential_x[k];
            const T gy = -c.normal_force[k] * c.normal_y[k] + c.tangential_y[k];
            const T gz = -c.normal_force[k] * c.normal_z[k] + c.tangential_z[k];
            const T q = c.overlap[k] / radius_min[k];
            fx[k] = lane_select(touching, gx, T(0));
            fy[k] = lane_select(touching, gy, T(0));
            fz[k] = lane_select(touching, gz, T(0));
            ratio[k] = lane_select(touching, q, T(0));
        }
    }

    // Sum over the lanes of branch x (-force), Eq. 15's sum for these contacts.
    static Matrix3<T> lane_virial(const Column& bx, const Column& by, const Column& bz, const Column& fx, const Column& fy,
                                  const Column& fz) noexcept {
        const Column* branch[3] = {&bx, &by, &bz};
        const Column* force[3] = {&fx, &fy, &fz};
        Matrix3<T> m;
        for (int a = 0; a < 3; ++a)
            for (int e = 0; e < 3; ++e) m(a, e) = -lane_dot<T>(*branch[a], *force[e]);
        return m;
    }

    static std::size_t lane_count(const Column& touching) noexcept {
        std::size_t n = 0;
        for (int k = 0; k < lane_width; ++k) n += static_cast<std::size_t>(touching[k] > T(0));
        return n;
    }

    // Entries [begin, end) of the list: pair forces into pair_force_ (and torques), their stress
    // sum, contact count and worst overlap.
    // direct: add the forces to particles_.force (zeroed before) instead of pair_force_; serial only.
    PairBlock pair_forces_of_block(std::size_t begin, std::size_t end, bool direct) {
        const T range = list_.interaction_range();
        const T dt = time_step_;
        const auto shifts = PairLayout<T>::lattice_shifts(cell_);
        const Vector3<T>* x = particles_.position.data();
        const Vector3<T>* v = particles_.velocity.data();
        const T* r = particles_.radius.data();
        const std::uint32_t* first = layout_.first().data();
        const std::uint32_t* second = list_.neighbours().data();
        const std::uint8_t* image = layout_.image().data();
        Vector3<T>* out = pair_force_.data();
        const Matrix3<T> l = velocity_gradient_;

        PairBlock block;
        Lanes c;
        Column bx, by, bz, radius_sum, radius_min, relative_x, relative_y, relative_z;
        if (uniform_pairs_) {
            c.effective_radius.fill(uniform_pair_.effective_radius);
            c.effective_modulus.fill(uniform_pair_.effective_modulus);
        }
        for (std::size_t start = begin; start < end; start += lane_width) {
            const int n = static_cast<int>(std::min<std::size_t>(lane_width, end - start));
            c.size = n;
            // Stage 1, per entry: branch vector through the image fixed at the build, and the
            // relative velocity of the first particle's contact point, fluctuations plus the affine
            // field across the branch (the image of j moves with L (x_i + branch)).
            for (int k = 0; k < n; ++k) {
                const std::size_t p = start + static_cast<std::size_t>(k);
                const std::size_t i = first[p], j = second[p];
                const Vector3<T> branch = (x[j] - x[i]) + shifts[image[p]];
                bx[k] = branch[0];
                by[k] = branch[1];
                bz[k] = branch[2];
                radius_sum[k] = r[i] + r[j];
                radius_min[k] = std::min(r[i], r[j]);
                if constexpr (Model::has_tangential) {
                    const Vector3<T> relative = v[i] - v[j] - l * branch;
                    relative_x[k] = relative[0];
                    relative_y[k] = relative[1];
                    relative_z[k] = relative[2];
                }
                if (!uniform_pairs_) {
                    const PairProperties<T> pair = pair_of(i, j);
                    c.effective_radius[k] = pair.effective_radius;
                    c.effective_modulus[k] = pair.effective_modulus;
                }
            }
            for (int k = n; k < lane_width; ++k) {  // unused lanes: a pair far apart, at rest
                bx[k] = by[k] = bz[k] = T(0);
                radius_sum[k] = T(-1);
                radius_min[k] = T(1);
                relative_x[k] = relative_y[k] = relative_z[k] = T(0);
                if (!uniform_pairs_) c.effective_radius[k] = c.effective_modulus[k] = T(1);
            }
            // Stage 2, all lanes: unit normal and overlap.
            Column distance2;
            lane_normals(bx, by, bz, radius_sum, c, distance2);
            if constexpr (Rotations && Model::has_tangential) {
                // Contact point at the middle of the overlap: lever arms r - h/2 from each centre.
                for (int k = 0; k < n; ++k) {
                    const std::size_t p = start + static_cast<std::size_t>(k);
                    const std::size_t i = first[p], j = second[p];
                    const Vector3<T> normal(c.normal_x[k], c.normal_y[k], c.normal_z[k]);
                    const T arm_i = r[i] - c.overlap[k] / T(2);
                    const T arm_j = r[j] - c.overlap[k] / T(2);
                    const Vector3<T> spin = (arm_i * particles_.angular_velocity[i] + arm_j * particles_.angular_velocity[j]).cross(normal);
                    relative_x[k] += spin[0];
                    relative_y[k] += spin[1];
                    relative_z[k] += spin[2];
                }
            }
            if constexpr (Model::has_tangential) {
                for (int k = 0; k < lane_width; ++k) {
                    c.increment_x[k] = relative_x[k] * dt;
                    c.increment_y[k] = relative_y[k] * dt;
                    c.increment_z[k] = relative_z[k] * dt;
                }
            }
            // Stage 3: the law.
            if constexpr (detail::has_lane_kernel<Model>) {
                model_.evaluate_lanes(
                    c, [&](int k) -> history_type& { return store_[start + static_cast<std::size_t>(k)]; },
                    [&](int k) {
                        const std::size_t p = start + static_cast<std::size_t>(k);
                        return uniform_pairs_ ? uniform_pair_ : pair_of(first[p], second[p]);
                    });
            } else {
                c.touching.fill(T(0));
                c.normal_force.fill(T(0));
                c.tangential_x.fill(T(0));
                c.tangential_y.fill(T(0));
                c.tangential_z.fill(T(0));
                for (int k = 0; k < n; ++k) {
                    const std::size_t p = start + static_cast<std::size_t>(k);
                    history_type& history = store_[p];
                    if (!pair_needs_evaluation(c.overlap[k], range, history)) continue;  // out of range: no law call
                    ContactKinematics<T> kin{c.overlap[k], Vector3<T>(c.normal_x[k], c.normal_y[k], c.normal_z[k]),
                                             Vector3<T>::Zero()};
                    if constexpr (Model::has_tangential) {
                        kin.tangential_increment = Vector3<T>(c.increment_x[k], c.increment_y[k], c.increment_z[k]);
                    }
                    const ContactForce<T> f =
                        model_.evaluate(kin, uniform_pairs_ ? uniform_pair_ : pair_of(first[p], second[p]), history);
                    if (!in_contact(f.normal.state)) continue;
                    c.touching[k] = T(1);
                    c.normal_force[k] = f.normal.force;
                    c.tangential_x[k] = f.tangential[0];
                    c.tangential_y[k] = f.tangential[1];
                    c.tangential_z[k] = f.tangential[2];
                }
            }
            // Stage 4, all lanes: force on the first particle, its stress sum, the checks.
            Column fx, fy, fz, ratio;
            lane_forces(c, radius_min, fx, fy, fz, ratio);
            if (direct) {
                // Serial: each force straight onto its two particles, entries in order. Entries where a
                // particle is second lie in earlier rows than its own (second > first), so this adds
                // in the order gather_forces does: the same bits, without the per-entry buffer.
                Vector3<T>* force = particles_.force.data();
                for (int k = 0; k < n; ++k) {
                    const std::size_t p = start + static_cast<std::size_t>(k);
                    const Vector3<T> f(fx[k], fy[k], fz[k]);
                    force[first[p]] += f;
                    force[second[p]] -= f;
                }
            } else {
                for (int k = 0; k < n; ++k) out[start + static_cast<std::size_t>(k)] = Vector3<T>(fx[k], fy[k], fz[k]);
            }
            if constexpr (Rotations) {
                for (int k = 0; k < n; ++k) {
                    const std::size_t p = start + static_cast<std::size_t>(k);
                    if constexpr (Model::has_tangential) {
                        // Torques of the tangential force about each centre (the normal force passes through it).
                        const Vector3<T> normal(c.normal_x[k], c.normal_y[k], c.normal_z[k]);
                        const Vector3<T> moment =
                            normal.cross(Vector3<T>(c.tangential_x[k], c.tangential_y[k], c.tangential_z[k]));
                        const T keep = c.touching[k] > T(0) ? T(1) : T(0);
                        pair_torque_first_[p] = keep * (r[first[p]] - c.overlap[k] / T(2)) * moment;
                        pair_torque_second_[p] = keep * (r[second[p]] - c.overlap[k] / T(2)) * moment;
                    } else {
                        pair_torque_first_[p].setZero();
                        pair_torque_second_[p].setZero();
                    }
                }
            }
            // Love-Weber (Eq. 15): branch times the force on the second particle, -f.
            block.stress.add_sum(lane_virial(bx, by, bz, fx, fy, fz));
            block.touching += lane_count(c.touching);
            const T largest = lane_max<T>(ratio);
            if (largest > settings_.max_overlap_ratio && largest > block.worst_ratio) {
                const int worst = static_cast<int>(std::find(ratio.begin(), ratio.end(), largest) - ratio.begin());
                const std::size_t p = start + static_cast<std::size_t>(worst);
                block.worst_ratio = largest;
                block.bad_i = first[p];
                block.bad_j = second[p];
            }
        }
        return block;
    }

    // Forces of every listed pair onto the particles (directly on one thread, through pair_force_
    // and a gather on several), the Love-Weber sum and the contact count. With dt > 0 the particle
    // pass also does the second half kick and returns the kinetic energy (dt = 0: no kick, 0).
    //
    // Pairs go through in lanes of ContactLanes::width entries, in stages: branch vectors and
    // relative velocities (gathered per entry), the normal and overlap of all lanes at once, the
    // law (all lanes at once where the model has a lane kernel, else entry by entry, skipping
    // pairs out of range), and the forces, stress sums and checks of all lanes at once. Apart
    // from the gathers nothing branches per contact, so successive contacts overlap in the core
    // instead of queueing behind one another's square roots.
    T compute_forces(T kick_dt = T(0)) {
        const std::size_t pairs = list_.num_pairs();
        const bool direct = direct_scatter();
        if (direct) std::fill(particles_.force.begin(), particles_.force.end(), Vector3<T>::Zero());
        parallel_blocks(pairs, pair_block, direct ? 1 : threads_, [&](std::size_t b, std::size_t begin, std::size_t end) {
            pair_blocks_[b] = pair_forces_of_block(begin, end, direct);
        });

        stress_.clear();
        touching_ = 0;
        T worst_ratio = T(0);
        std::size_t bad_i = SimulationFailure::nowhere, bad_j = SimulationFailure::nowhere;
        for (std::size_t b = 0; b < block_count(pairs, pair_block); ++b) {
            const PairBlock& block = pair_blocks_[b];
            stress_.add(block.stress);
            touching_ += block.touching;
            if (block.worst_ratio > worst_ratio) {
                worst_ratio = block.worst_ratio;
                bad_i = block.bad_i;
                bad_j = block.bad_j;
            }
        }
        const T kinetic = gather_forces(kick_dt, !direct);
        if (worst_ratio > settings_.max_overlap_ratio) {
            fail(FailureCause::runaway_overlap, bad_i, bad_j,
                 "h / min(r) = " + detail::format_value(worst_ratio) + " above max_overlap_ratio = " +
                     detail::format_value(settings_.max_overlap_ratio));
        }
        return kinetic;
    }

    // Each particle's force (and torque) from the entries it takes part in: as second particle
    // (incidence, ascending) then as first (its row), the order of a serial loop over entries.
    // gather = false: the forces are in place already (the serial direct path); only the kick.
    T gather_forces(T kick_dt, bool gather) noexcept {
        const T half = kick_dt / T(2);
        const std::size_t* rows = list_.offsets().data();
        const std::size_t* inc_offsets = layout_.incidence_offsets().data();
        const std::uint32_t* inc = layout_.incidence().data();
        const Vector3<T>* pf = pair_force_.data();
        Vector3<T>* force = particles_.force.data();
        Vector3<T>* v = particles_.velocity.data();
        const T* m = particles_.mass.data();
        const std::size_t n = particles_.size();
        parallel_blocks(n, particle_block, threads_, [&](std::size_t b, std::size_t begin, std::size_t end) {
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
                    Vector3<T> t = Vector3<T>::Zero();
                    for (std::size_t q = inc_offsets[i]; q < inc_offsets[i + 1]; ++q) t += pair_torque_second_[inc[q]];
                    for (std::size_t p = rows[i]; p < rows[i + 1]; ++p) t += pair_torque_first_[p];
                    particles_.torque[i] = t;
                }
                if (kick_dt > T(0)) {
                    v[i] += half / m[i] * damping_(f, v[i], m[i]);
                    energy += m[i] * v[i].squaredNorm();
                    if constexpr (Rotations) {
                        const T inertia = particles_.moment_of_inertia(i);
                        Vector3<T>& w = particles_.angular_velocity[i];
                        w += half / inertia * damping_(particles_.torque[i], w, inertia);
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

    // A finite kinetic energy means every velocity is finite, hence every force (a NaN or infinite
    // force makes the kicked velocity NaN or infinite) and every position (moved by finite
    // velocities): only a non-finite sum needs the particle-by-particle search.
    void check_state(T kinetic) {
        if (!std::isfinite(kinetic)) {
            for (std::size_t i = 0; i < particles_.size(); ++i) {
                bool finite = particles_.position[i].allFinite() && particles_.velocity[i].allFinite() &&
                              particles_.force[i].allFinite();
                if constexpr (Rotations) finite = finite && particles_.angular_velocity[i].allFinite();
                if (!finite) {
                    fail(FailureCause::non_finite_state, i, SimulationFailure::nowhere, "position, velocity or force is NaN or inf");
                }
            }
        }
        // A passive packing cannot hold more kinetic energy than the boundary put in. Laws that
        // release stored attraction (a cohesive user law with interaction_range > 0) break that
        // premise: set energy_blow_up_factor = +inf to turn the check off for them.
        if (std::isinf(settings_.energy_blow_up_factor)) return;
        const T budget = settings_.energy_blow_up_factor * (std::max(external_work_, T(0)) + initial_kinetic_energy_) +
                         energy_floor_;
        if (kinetic > budget) {
            fail(FailureCause::energy_blow_up, SimulationFailure::nowhere, SimulationFailure::nowhere,
                 "kinetic energy " + detail::format_value(kinetic) + " J above " +
                     detail::format_value(settings_.energy_blow_up_factor) + " x the work done on the packing " +
                     detail::format_value(external_work_) + " J");
        }
    }

    // Gershgorin bound over the touching contacts (critical_time_step.hpp). Before any contact
    // the cap is the step of the stiffest species pair at an overlap of 5 % of its radius.
    void update_time_step() {
        CriticalTimeStep<T> bound(particles_.mass);
        const auto shifts = PairLayout<T>::lattice_shifts(cell_);
        for_each_pair_entry(list_, [&](std::size_t i, std::size_t j, std::size_t p) {
            const Geometry g = geometry(i, j, p, shifts);
            const history_type& history = store_[p];
            // Pairs act from a gap of interaction_range on (0 for the paper's laws): count them
            // from there, and never hand a negative overlap to a law that acts only in contact.
            const T range = list_.interaction_range();
            if (!pair_needs_evaluation(g.overlap, range, history)) return;
            const T overlap = range > T(0) ? g.overlap : std::max(g.overlap, T(0));
            const T k = model_.stiffness(overlap, pair_of(i, j), history);
            if (k > T(0)) bound.add_contact(i, j, k);
        });
        critical_time_step_ = std::min(bound.value(), first_contact_time_step());
        if (settings_.time_step == T(0)) {
            time_step_ = settings_.time_step_safety * critical_time_step_;
        } else if (time_step_ > critical_time_step_) {
            fail(FailureCause::time_step_above_critical, SimulationFailure::nowhere, SimulationFailure::nowhere,
                 "dt = " + detail::format_value(time_step_) + " s above the critical step " +
                     detail::format_value(critical_time_step_) + " s of the current contacts");
        }
        if (step_ == 0) {
            // The energy the packing starts with: kinetic plus the elastic energy already stored
            // in overlapping contacts (estimated as N^2 / (2 k), 5/6 of Hertz's (2/5) N h).
            T stored = T(0);
            for_each_contact([&](const auto& c) {
                const T k = model_.stiffness(c.overlap, c.pair, c.history);
                if (k > T(0)) stored += c.force.normal.force * c.force.normal.force / (T(2) * k);
            });
            initial_kinetic_energy_ = particles_.kinetic_energy() + stored;
            // Rounding floor for the blow-up check: the energy of every particle moving at 1e-6 of
            // its radius per step (far below any physical motion, far above none).
            T floor = T(0);
            for (std::size_t i = 0; i < particles_.size(); ++i) {
                const T v = T(1e-6) * particles_.radius[i] / time_step_;
                floor += particles_.mass[i] * v * v / T(2);
            }
            energy_floor_ = floor;
        }
    }

    T first_contact_time_step() const {
        T best = std::numeric_limits<T>::infinity();
        const auto rmax = std::max_element(particles_.radius.begin(), particles_.radius.end());
        const T m = *std::min_element(particles_.mass.begin(), particles_.mass.end());
        for (std::size_t p = 0; p < species_.size(); ++p) {
            for (std::size_t q = 0; q < species_.size(); ++q) {
                const PairProperties<T> pair = species_.pair(p, q, *rmax, *rmax);
                history_type fresh{};
                const T k = model_.stiffness(T(0.05) * *rmax, pair, fresh);
                if (k > T(0)) best = std::min(best, two_body_critical_time_step(m, m, k) / T(2));
            }
        }
        return best;
    }

    [[noreturn]] void fail(FailureCause cause, std::size_t i, std::size_t j, const std::string& detail) const {
        throw SimulationFailure(cause, step_, i, j, detail);
    }

    Model model_;
    SpeciesTable<T> species_;
    PeriodicCell<T> cell_;
    Damping damping_;
    SimulationSettings<T> settings_;
    Particles<T> particles_;
    VerletList<T> list_;
    ContactStore<history_type> store_;
    LoveWeberStress<T> stress_;
    Matrix3<T> velocity_gradient_ = Matrix3<T>::Zero();
    std::uint64_t step_ = 0;
    T time_ = T(0);
    T time_step_ = T(0);
    T critical_time_step_ = std::numeric_limits<T>::infinity();
    T external_work_ = T(0);
    T initial_kinetic_energy_ = T(0);  // kinetic + stored elastic energy at step 0 (energy budget)
    T energy_floor_ = T(0);
    std::size_t touching_ = 0;
    int threads_ = resolve_threads(settings_.threads);
    bool uniform_pairs_ = false;
    PairProperties<T> uniform_pair_{};
    PairLayout<T> layout_;
    std::vector<Vector3<T>> pair_force_;          // per entry: force on the first particle
    std::vector<Vector3<T>> pair_torque_first_;   // per entry, rotations only: torques on each particle
    std::vector<Vector3<T>> pair_torque_second_;
    std::vector<PairBlock> pair_blocks_;
    std::vector<T> particle_energy_;              // per particle block: sum m v^2 (+ I w^2)
    std::vector<std::uint32_t> original_index_;
    LinkedCells<T> sort_bins_;
    std::vector<std::uint32_t> new_to_old_, old_to_new_;
};

}  // namespace powdem
