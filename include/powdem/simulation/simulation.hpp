#pragma once
/// @file
/// The ready-made assembly of powdem's policies (docs/architecture.md "One time step, as data flows"):
/// particles in a deforming periodic cell, a Verlet half list with contact histories kept beside
/// it, any SimulationContactModel, explicit velocity Verlet (integrate/) with mass upscaling and a
/// Damping policy, the Love-Weber stress, and the failure checks. Loading paths drive it from
/// outside (control/). This class orchestrates; each part has its own header in simulation/.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "powdem/cell/affine_deformation.hpp"
#include "powdem/cell/periodic_cell.hpp"
#include "powdem/contact/contact_history.hpp"
#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/species_table.hpp"
#include "powdem/core/error.hpp"
#include "powdem/core/parallel.hpp"
#include "powdem/core/types.hpp"
#include "powdem/integrate/damping.hpp"
#include "powdem/integrate/particles.hpp"
#include "powdem/integrate/velocity_verlet.hpp"
#include "powdem/neighbour/contact_store.hpp"
#include "powdem/neighbour/for_each_pair.hpp"
#include "powdem/neighbour/pair_layout.hpp"
#include "powdem/neighbour/verlet_list.hpp"
#include "powdem/simulation/contact_view.hpp"
#include "powdem/simulation/energy_budget.hpp"
#include "powdem/simulation/energy_ledger.hpp"
#include "powdem/simulation/pair_force_pass.hpp"
#include "powdem/simulation/pair_properties_lookup.hpp"
#include "powdem/simulation/particle_reordering.hpp"
#include "powdem/simulation/particle_setup.hpp"
#include "powdem/simulation/run_checks.hpp"
#include "powdem/simulation/simulation_contact_model.hpp"
#include "powdem/simulation/simulation_failure.hpp"
#include "powdem/simulation/simulation_fingerprint.hpp"
#include "powdem/simulation/simulation_settings.hpp"
#include "powdem/simulation/simulation_state.hpp"
#include "powdem/simulation/time_step_control.hpp"
#include "powdem/stress/love_weber.hpp"

namespace powdem {

/// A DEM run of spheres in a periodic cell deformed by an imposed velocity gradient.
///
/// A step: the half kick, drift and affine motion in one pass (kick_drift_deform); the neighbour
/// list rebuilt when the skin is used up (positions wrapped and, if asked, re-ordered then only, so
/// each listed pair keeps its lattice image between builds); the pair forces (pair_force_pass.hpp)
/// with the second half kick fused into their gather; the checks (run_checks.hpp); now and then
/// the critical step (time_step_control.hpp). Trajectories are bit-identical for any `threads`.
///
/// Rotations: off by default (the paper omits them, docs/theory.md section 4). With Rotations =
/// true each sphere carries an angular velocity, tangential forces exert torques about its centre,
/// and the contact-point velocity includes w x r; with false none of it is stored or computed.
///
/// Energy: with a model wrapped in EnergyTracking (contact/energy_tracking.hpp) the run keeps the
/// energy books of energy_ledger.hpp (energy_ledger()); any other model pays nothing for them.
template <SimulationContactModel Model, Damping<typename Model::scalar_type> D = LocalDamping<typename Model::scalar_type>,
          bool Rotations = false>
class Simulation {
public:
    static constexpr bool rotations = Rotations;          ///< whether angular velocities are integrated
    /// Whether the run keeps energy books: the model is an EnergyTracking one.
    static constexpr bool tracks_energy = model_tracks_energy<Model>;
    using scalar_type = typename Model::scalar_type;      ///< the model's floating-point type
    using T = scalar_type;                                ///< short for scalar_type
    using history_type = typename Model::history_type;    ///< per-contact memory of the model
    using damping_type = D;                               ///< the damping policy
    /// What capture_state returns (io/checkpoint.hpp), a type of its own: its name names the assembly.
    struct State : SimulationState<T, history_type> {};

    /// Builds the run: masses from the species densities times settings.mass_scaling, the
    /// neighbour list, the first forces and time step. Throws invalid_parameter for bad inputs.
    Simulation(Model model, SpeciesTable<T> species, PeriodicCell<T> cell, std::span<const Vector3<T>> positions,
               std::span<const T> radii, std::span<const std::uint32_t> species_of, D damping,
               SimulationSettings<T> settings = {})
        : model_(std::move(model)), species_(std::move(species)), cell_(std::move(cell)), damping_(std::move(damping)),
          settings_(validated_settings(settings)),
          list_(settings_.skin_ratio * smallest_radius(radii), max_interaction_range(model_, species_)),
          particles_(make_particles(species_, cell_, positions, radii, species_of, settings_.mass_scaling)) {
        if constexpr (Rotations) particles_.enable_rotations();
        const T largest_distance = T(2) * *std::max_element(radii.begin(), radii.end()) + list_.skin() + list_.interaction_range();
        cell_.require_cutoff(largest_distance, "largest interaction distance");
        require_reorderable_history<history_type>(settings_.reorder_particles);
        reset_original_index();
        uniform_.detect(species_, particles_);
        time_step_ = settings_.time_step;
        update_neighbours(true);
        compute_forces();
        update_time_step();
        if constexpr (tracks_energy) open_energy_books();
    }

    // ---- state -------------------------------------------------------------------------------
    /// The particles (positions wrapped at rebuilds, fluctuating velocities, last forces).
    [[nodiscard]] const Particles<T>& particles() const noexcept { return particles_; }
    [[nodiscard]] const PeriodicCell<T>& cell() const noexcept { return cell_; }  ///< The periodic cell as deformed so far.
    [[nodiscard]] const Model& model() const noexcept { return model_; }  ///< The contact model.
    [[nodiscard]] const SpeciesTable<T>& species() const noexcept { return species_; }  ///< The species table.
    [[nodiscard]] const SimulationSettings<T>& settings() const noexcept { return settings_; }  ///< The validated settings.
    [[nodiscard]] const VerletList<T>& neighbours() const noexcept { return list_; }  ///< The neighbour list.
    [[nodiscard]] const ContactStore<history_type>& contacts() const noexcept { return store_; }  ///< One history per listed pair.
    /// The force loop's layout and its split among threads (which particles gather their forces).
    [[nodiscard]] const PairForcePass<Model, Rotations>& pair_forces() const noexcept { return forces_; }
    [[nodiscard]] std::uint64_t step_count() const noexcept { return step_; }  ///< Steps taken.
    [[nodiscard]] T time() const noexcept { return time_; }  ///< Simulated time (s).
    [[nodiscard]] T time_step() const noexcept { return time_step_; }  ///< The step the next step() takes (s).
    [[nodiscard]] T critical_time_step() const noexcept { return critical_time_step_; }  ///< The last critical-step estimate (s).
    [[nodiscard]] const Matrix3<T>& velocity_gradient() const noexcept { return velocity_gradient_; }  ///< The imposed L.
    [[nodiscard]] T external_work() const noexcept { return energy_.external_work(); }  ///< Work done on the packing (J).
    /// original_index()[i]: the index particle i had when the simulation was built (differs from
    /// i only with settings().reorder_particles).
    [[nodiscard]] std::span<const std::uint32_t> original_index() const noexcept { return original_index_; }
    [[nodiscard]] int threads() const noexcept { return threads_; }  ///< Threads the force and integration loops use.

    /// Sets the imposed velocity gradient L of the cell (held until changed).
    void set_velocity_gradient(const Matrix3<T>& l) {
        if (!l.allFinite()) throw invalid_parameter("powdem: velocity_gradient has a non-finite entry");
        velocity_gradient_ = l;
    }

    /// Sets the fluctuating velocity of particle i (about the affine field), e.g. to start a gas.
    void set_velocity(std::size_t i, const Vector3<T>& v) {
        require_particle_index(i, particles_.size());
        require_finite_velocities<T>(std::span<const Vector3<T>>(&v, 1), 1, i);
        const T kinetic_before = tracks_energy ? particles_.kinetic_energy() : T(0);  // O(N): books only
        particles_.velocity[i] = v;
        if (step_ == 0) update_time_step();  // re-evaluates the starting energy
        if constexpr (tracks_energy) book_imposed_velocities(kinetic_before);
    }

    /// All fluctuating velocities at once (one energy/time-step update instead of one per particle).
    void set_velocities(std::span<const Vector3<T>> v) {
        require_finite_velocities(v, particles_.size());
        const T kinetic_before = tracks_energy ? particles_.kinetic_energy() : T(0);  // O(N): books only
        std::copy(v.begin(), v.end(), particles_.velocity.begin());
        if (step_ == 0) update_time_step();
        if constexpr (tracks_energy) book_imposed_velocities(kinetic_before);
    }

    /// All angular velocities at once (rad/s), e.g. to continue another code's run; only with
    /// Rotations = true. The energy books count the change as imposed, as for set_velocities.
    void set_angular_velocities(std::span<const Vector3<T>> w)
        requires Rotations
    {
        require_finite_velocities(w, particles_.size(), 0, "angular_velocities");
        const T kinetic_before = tracks_energy ? particles_.kinetic_energy() : T(0);  // O(N): books only
        std::copy(w.begin(), w.end(), particles_.angular_velocity.begin());
        if (step_ == 0) update_time_step();
        if constexpr (tracks_energy) book_imposed_velocities(kinetic_before);
    }

    // ---- observables -------------------------------------------------------------------------
    /// Eq. 15 with the forces of the last step; compression positive. Not symmetric in general:
    /// with friction and without rotations the particles are not in moment equilibrium (0.8 % of
    /// the norm at D = 0.70, mu = 0.1); read symmetric_stress() for a continuum stress.
    [[nodiscard]] Matrix3<T> stress() const { return stress_.tensor(cell_.volume()); }
    [[nodiscard]] Matrix3<T> symmetric_stress() const { return stress_.symmetric_part(cell_.volume()); }  ///< sym(stress()).
    [[nodiscard]] T mean_pressure() const { return stress().trace() / T(3); }  ///< tr(stress()) / 3, compression positive.
    [[nodiscard]] T relative_density() const noexcept { return particles_.solid_volume() / cell_.volume(); }  ///< Solid over cell volume.
    [[nodiscard]] std::size_t contacts_in_touch() const noexcept { return touching_; }  ///< At the last forces.
    [[nodiscard]] T coordination() const noexcept { return T(2) * T(touching_) / T(particles_.size()); }  ///< Z = 2 contacts / N.
    /// (1/2) sum m v^2 of the fluctuating velocities (+ rotations), scaled masses.
    [[nodiscard]] T kinetic_energy() const noexcept { return particles_.kinetic_energy(); }
    /// (1/2) sum m |v + L x|^2 (+ rotations): with the affine velocity of the wrapped positions,
    /// as the dump and VTK writers give it (Particles::full_velocity).
    [[nodiscard]] T full_kinetic_energy() const noexcept { return particles_.full_kinetic_energy(velocity_gradient_); }
    /// The energy books since construction (or the last restore_state): cell work, kinetic and
    /// stored energy, and each dissipation (energy_ledger.hpp). For EnergyTracking models only.
    [[nodiscard]] const EnergyLedger<T>& energy_ledger() const noexcept
        requires tracks_energy
    {
        return ledger_;
    }

    /// Calls visit(ContactView) for every listed pair whose surfaces are in touch. Its force is the
    /// model's at the current positions and, for a law that sees the motion (a dashpot), the
    /// current velocities: the full force, dashpot included.
    template <class Visitor>
    void for_each_contact(Visitor&& visit) const {
        for_each_listed_geometry([&](std::size_t i, std::size_t j, std::size_t p, const PairGeometry<T>& g) {
            const PairProperties<T> pair = pair_of(i, j);
            auto copy = store_[p];
            ContactKinematics<T> k{g.overlap, g.normal, Vector3<T>::Zero()};
            if constexpr (model_sees_motion<Model>) {
                const auto& v = particles_.velocity;
                const auto& m = particles_.mass;
                k.overlap_rate = g.normal.dot(v[i] - v[j] - velocity_gradient_ * g.branch);
                k.effective_mass = m[i] * m[j] / (m[i] + m[j]);
                k.time_step = time_step_;
            }
            const ContactForce<T> f = model_.evaluate(k, pair, copy);
            if (!in_contact(f.normal.state)) return;
            visit(ContactView<Model>{i, j, pair, store_[p], f, g.branch, g.normal, g.overlap});
        });
    }

    /// Calls visit(i, j, pair, history) for every listed pair, touching or not.
    template <class Visitor>
    void for_each_listed_pair(Visitor&& visit) const {
        for_each_pair_entry(list_, [&](std::size_t i, std::size_t j, std::size_t p) { visit(i, j, pair_of(i, j), store_[p]); });
    }

    // ---- time stepping -----------------------------------------------------------------------
    /// One velocity Verlet step with the affine deformation of the cell. Throws SimulationFailure.
    void step() {
        const T dt = time_step_;
        const Matrix3<T> increment = displacement_gradient_increment(velocity_gradient_, dt, settings_.deformation);
        const Matrix3<T> virial_before = stress_.virial();
        // The cell is checked before the particles move: a failure leaves them where they were.
        PeriodicCell<T> moved = cell_;
        if (moved.apply_displacement_gradient(increment) != CellStatus::ok) {
            fail({FailureCause::cell_failure, FailureReport::nowhere, FailureReport::nowhere,
                  "the velocity gradient would invert the cell or make it non-finite"});
        }
        cell_ = moved;
        first_half_step(dt, increment);
        update_neighbours(false);  // may re-number the particles: the mid-step state is saved after
        if constexpr (tracks_energy) save_mid_step();
        const T kinetic = compute_forces(dt);
        // The stress power over the step by the trapezoid rule, from the stresses of its two ends.
        const Matrix3<T> mean_virial = (virial_before + stress_.virial()) / T(2);
        energy_.add_stress_power(mean_virial, velocity_gradient_, dt);
        if constexpr (tracks_energy) {
            book_cell_work(virial_before, increment, dt);
            book_particles(dt, kinetic);
            ledger_.stored = read_contact_books(true);
        }
        ++step_;
        time_ += dt;
        raise(check_finite_state(particles_, kinetic));
        raise(check_energy_budget(kinetic, energy_, settings_.energy_blow_up_factor));
        if (step_ % settings_.time_step_update_every == 0) update_time_step();
    }

    /// Runs n steps.
    void advance(std::uint64_t n) { for (std::uint64_t s = 0; s < n; ++s) step(); }

    /// Replaces the species table mid-run: e.g. the work of adhesion switched on at D0 without
    /// rebuilding the simulation. The neighbour list is rebuilt first (as capture_state does, so a
    /// checkpoint taken here and this run continue alike), masses follow the new densities, and
    /// the model's optional hook `pair_properties_changed(pair, history)` adapts each listed
    /// history (the adhesive law restarts its unloading branches with the new w). The forces of
    /// the last step are kept: evaluating the laws again would advance every history a second
    /// time, so the new properties act from the next step. The new table must cover every
    /// particle's species and need no longer interaction range than the list was built for;
    /// otherwise invalid_parameter is thrown and the run is unchanged.
    void replace_species(SpeciesTable<T> species) {
        require_species_cover(particles_, species);
        require_range_within(model_, species, list_.interaction_range());
        update_neighbours(true);
        species_ = std::move(species);
        const T kinetic_before = tracks_energy ? particles_.kinetic_energy() : T(0);  // O(N): books only
        recompute_masses(particles_, species_, settings_.mass_scaling);
        uniform_.detect(species_, particles_);
        if constexpr (model_has_pair_properties_hook<Model>) {
            for_each_pair_entry(list_, [&](std::size_t i, std::size_t j, std::size_t p) {
                model_.pair_properties_changed(pair_of(i, j), store_[p]);
            });
        }
        if constexpr (tracks_energy) {
            // New masses and pair properties change the kinetic and stored energy without work.
            const ContactEnergy<T> before = ledger_.stored;
            ledger_.kinetic = particles_.kinetic_energy();
            ledger_.stored = read_contact_books(false);  // between steps: no books are pending
            ledger_.imposed_change += ledger_.kinetic - kinetic_before + (ledger_.stored.normal - before.normal) +
                                       (ledger_.stored.tangential - before.tangential);
        }
    }

    /// Rebuilds the neighbour list now (re-numbering the particles if settings().reorder_particles),
    /// e.g. after restoring a state written in another order. Rebuilds keep every contact history.
    void rebuild_neighbours() { update_neighbours(true); }

    // ---- restart support ---------------------------------------------------------------------
    /// The state, after a forced neighbour rebuild so that a resumed run (which rebuilds on
    /// restore) continues exactly as this one does.
    [[nodiscard]] State capture_state() {
        update_neighbours(true);
        State s{{particles_, cell_.matrix(), velocity_gradient_, step_, time_, time_step_, energy_.external_work(),
                 energy_.initial_energy(), collect_pairs(list_), {}, stress_.virial(), touching_, critical_time_step_,
                 energy_.floor(), parameter_fingerprint()}};
        s.histories.reserve(s.pairs.size());
        for (std::size_t p = 0; p < s.pairs.size(); ++p) s.histories.push_back(store_[p]);
        return s;
    }

    /// The model's, species', settings' and damping's parameters as named values
    /// (simulation_fingerprint): what capture_state records and restore_state compares.
    [[nodiscard]] ParameterFingerprint parameter_fingerprint() const {
        return simulation_fingerprint(model_, species_, settings_, damping_);
    }

    /// Continues from a captured state of a simulation built from the same inputs. Throws
    /// invalid_parameter if the state does not fit this simulation, or if it was captured with
    /// other parameters (s.parameters != parameter_fingerprint(), the message names the first
    /// difference) unless options.accept_different_parameters.
    void restore_state(const State& s, const RestoreOptions& options = {}) {
        require_same_parameters(s.parameters, parameter_fingerprint(), options);
        require_restorable_particles(s.particles, particles_.size(), species_.size(), Rotations);
        particles_ = s.particles;
        if (particles_.image.empty()) particles_.image.assign(particles_.size(), Eigen::Vector3i::Zero());
        if (cell_.set_matrix(s.cell_matrix) != CellStatus::ok) throw invalid_parameter("powdem: checkpoint cell matrix is invalid");
        // States captured by this class are wrapped already (capture_state rebuilds); this is a
        // no-op for them and keeps the image bound of pair_layout.hpp for any other.
        wrap_into_cell<T>(cell_, particles_.position, particles_.image);
        reset_original_index();
        uniform_.detect(species_, particles_);
        velocity_gradient_ = s.velocity_gradient;
        step_ = s.step;
        time_ = s.time;
        time_step_ = s.time_step;
        energy_.restore(s.external_work, s.initial_kinetic_energy, s.energy_floor);
        // Not update_neighbours(): what sync() carries over or drops are the histories of the
        // state being replaced (all overwritten below), so a drop is no "contact history lost".
        const NeighbourUpdate u = list_.build(cell_, particles_.position, particles_.radius);
        if (u.status != NeighbourStatus::ok) throw invalid_parameter("powdem: checkpoint positions: " + std::string(to_string(u.status)));
        (void)store_.sync(list_);
        require_same_pairs(collect_pairs(list_), s.pairs);
        for (std::size_t p = 0; p < s.pairs.size(); ++p) store_[p] = s.histories[p];
        rebuild_layout();
        stress_ = love_weber_from_virial(s.virial);  // forces and torques are the state's own
        touching_ = static_cast<std::size_t>(s.contacts_in_touch);
        critical_time_step_ = s.critical_time_step;
        if constexpr (tracks_energy) open_energy_books();  // the books restart from the restored state
    }

private:
    static constexpr std::size_t particle_block = PairForcePass<Model, Rotations>::particle_block;

    PairProperties<T> pair_of(std::size_t i, std::size_t j) const noexcept { return pair_properties_of(species_, particles_, i, j); }

    void reset_original_index() {
        original_index_.resize(particles_.size());
        for (std::size_t i = 0; i < particles_.size(); ++i) original_index_[i] = static_cast<std::uint32_t>(i);
    }

    // f(i, j, p, geometry) for every listed entry, through the images fixed at the last build.
    template <class F>
    void for_each_listed_geometry(F&& f) const {
        const auto shifts = PairLayout<T>::lattice_shifts(cell_);
        const auto image = forces_.layout().image();
        for_each_pair_entry(list_, [&](std::size_t i, std::size_t j, std::size_t p) {
            f(i, j, p, pair_geometry<T>(particles_.position, particles_.radius, i, j, shifts[image[p]]));
        });
    }

    // The first half of a step, per particle block: kick_drift_deform (integrate/velocity_verlet.hpp)
    // and, with rotations, the angular half kick.
    void first_half_step(T dt, const Matrix3<T>& increment) noexcept {
        const std::span<Vector3<T>> x(particles_.position), v(particles_.velocity);
        const std::span<const Vector3<T>> f(particles_.force);
        const std::span<const T> m(particles_.mass);
        parallel_blocks(particles_.size(), particle_block, threads_, [&](std::size_t, std::size_t begin, std::size_t end) {
            const std::size_t n = end - begin;
            kick_drift_deform<T>(x.subspan(begin, n), v.subspan(begin, n), f.subspan(begin, n), m.subspan(begin, n), dt,
                                 increment, damping_);
            if constexpr (Rotations) {
                for (std::size_t i = begin; i < end; ++i) {
                    damped_half_kick(particles_.angular_velocity[i], particles_.torque[i], particles_.moment_of_inertia(i),
                                     dt / T(2), damping_);
                }
            }
        });
    }

    void update_neighbours(bool force_rebuild) {
        if (!force_rebuild) {
            if (!cell_.fits(list_.list_cutoff())) {
                fail({FailureCause::neighbour_failure, FailureReport::nowhere, FailureReport::nowhere,
                      std::string(to_string(NeighbourStatus::cell_too_small))});
            }
            if (!list_.needs_rebuild(cell_, particles_.position, threads_)) return;  // also true for a NaN position
        }
        wrap_into_cell<T>(cell_, particles_.position, particles_.image);
        const bool reorder = settings_.reorder_particles && list_.build_count() > 0;
        if (reorder) reordering_.reorder(cell_, list_.list_cutoff(), particles_, original_index_);
        raise(check_neighbour_update(list_.build(cell_, particles_.position, particles_.radius)));
        // Before anything can fail below: the per-entry arrays must match the list a caught
        // failure leaves behind (for_each_contact reads them).
        rebuild_layout();
        ContactSyncReport report;
        if constexpr (history_is_reorderable<history_type>) {
            report = reorder ? store_.sync(list_, reordering_.old_to_new()) : store_.sync(list_);
        } else {
            report = store_.sync(list_);
        }
        raise(check_contact_sync(report));
    }

    void rebuild_layout() {
        const std::size_t bad = forces_.rebuild(list_, cell_, particles_, threads_);
        if (bad != PairLayout<T>::no_entry) {
            fail({FailureCause::neighbour_failure, forces_.layout().first()[bad], list_.neighbours()[bad],
                  "a listed pair is more than one cell apart (positions not wrapped)"});
        }
    }

    // The pair forces onto the particles, the Love-Weber sum and the contact count. With dt > 0
    // the gather pass also does the second half kick and returns the kinetic energy (else 0).
    T compute_forces(T kick_dt = T(0)) {
        const PairForceInputs<Model> in{model_, store_, species_, uniform_, particles_, list_, cell_, velocity_gradient_, time_step_,
                                        settings_.spin_lever_arm == SpinLeverArm::radius ? T(0) : T(0.5)};
        const PairBlockSums<T> sums = forces_.evaluate(in, settings_.max_overlap_ratio, threads_);
        stress_ = sums.stress;
        touching_ = sums.touching;
        const T kinetic = forces_.gather_and_kick(list_, particles_, kick_dt, damping_, threads_);
        raise(check_overlap(sums.worst_ratio, sums.bad_i, sums.bad_j, settings_.max_overlap_ratio));
        return kinetic;
    }

    // The critical step of the listed contacts, capped before the first contact; the step chosen
    // from it; at step 0 the energy the packing starts with: kinetic plus stored elastic.
    void update_time_step() {
        const T contacts = contact_critical_time_step(model_, std::span<const T>(particles_.mass), list_.interaction_range(),
                                                      [&](auto&& visit) {
            for_each_listed_geometry([&](std::size_t i, std::size_t j, std::size_t p, const PairGeometry<T>& g) {
                visit(i, j, g.overlap, store_[p], [&] { return pair_of(i, j); });
            });
        });
        critical_time_step_ = std::min(contacts, first_contact_time_step(model_, species_, particles_));
        raise(choose_time_step(settings_.time_step, settings_.time_step_safety, critical_time_step_, time_step_));
        if (step_ == 0) {
            const T stored = stored_elastic_energy(model_, [&](auto&& visit) { for_each_contact(visit); });
            energy_.start(particles_.kinetic_energy() + stored, energy_floor<T>(particles_.mass, particles_.radius, time_step_));
        }
    }

    // ---- energy books (EnergyTracking models) -------------------------------------------------
    // Opens the books at the current state: what the first evaluation booked (the overlaps the
    // run starts with are not work of this run) is cleared.
    void open_energy_books() {
        const ContactEnergy<T> stored = read_contact_books(false);
        ledger_ = EnergyLedger<T>{};
        ledger_.kinetic = ledger_.kinetic_start = particles_.kinetic_energy();
        ledger_.stored = ledger_.stored_start = stored;
    }

    // The mid-step velocities (after the first half kick and the drift) and the forces of the
    // step's start, for book_particles.
    void save_mid_step() {
        mid_velocity_ = particles_.velocity;
        start_force_ = particles_.force;
        if constexpr (Rotations) {
            mid_spin_ = particles_.angular_velocity;
            start_torque_ = particles_.torque;
        }
    }

    // The particles' side of the step: the work of the contact forces over the drift,
    // (F0 + F1) / 2 . v_mid dt (and the torques' over the rotation), and the damping's dissipation,
    // that work less the change of the kinetic energy.
    void book_particles(T dt, T kinetic) {
        T work = T(0);
        for (std::size_t i = 0; i < particles_.size(); ++i) {
            work += (start_force_[i] + particles_.force[i]).dot(mid_velocity_[i]) * dt / T(2);
        }
        if constexpr (Rotations) {
            for (std::size_t i = 0; i < particles_.size(); ++i) {
                work += (start_torque_[i] + particles_.torque[i]).dot(mid_spin_[i]) * dt / T(2);
            }
        }
        ledger_.kick_work += work;
        ledger_.dissipated.damping += work - (kinetic - ledger_.kinetic);
        ledger_.kinetic = kinetic;
    }

    // The cell's work over the step as the integrator moves the particles: each contact's branch
    // goes from b0 (the step's start) by the drift to b0 + dv dt, then by the affine map E to b1, and
    // the cell does -(g0 + g1) / 2 . E (b0 + dv dt) on it (g: the force on its second particle).
    // Summed over contacts: V0^T : E + dt E : sum_i F0_i v_mid_i^T (the drift, through the
    // particles' own forces) + V1^T : E (I + E)^-1, V = sum b g^T the Love-Weber sums. The
    // trapezoid rule of the stress power misses the drift term, an O(dt) error where L v is large.
    void book_cell_work(const Matrix3<T>& virial_before, const Matrix3<T>& increment, T dt) {
        Matrix3<T> drift = Matrix3<T>::Zero();
        for (std::size_t i = 0; i < particles_.size(); ++i) drift += start_force_[i] * mid_velocity_[i].transpose();
        const Matrix3<T> back = increment * (Matrix3<T>::Identity() + increment).inverse();
        const T work = virial_before.transpose().cwiseProduct(increment).sum() + dt * increment.cwiseProduct(drift).sum() +
                       stress_.virial().transpose().cwiseProduct(back).sum();
        ledger_.cell_work -= work / T(2);
    }

    // Velocities set between steps: kinetic energy given without work.
    void book_imposed_velocities(T kinetic_before) {
        ledger_.kinetic = particles_.kinetic_energy();
        ledger_.imposed_change += ledger_.kinetic - kinetic_before;
    }

    // One pass over the contacts: each one's books of this step into the ledger (into_ledger;
    // opening the books only clears them), read once, then cleared; returns what they store.
    ContactEnergy<T> read_contact_books(bool into_ledger) {
        EnergyLedger<T>& l = ledger_;
        ContactEnergy<T> stored;
        for (std::size_t p = 0; p < store_.size(); ++p) {
            history_type& h = store_[p];
            stored.normal += h.stored.normal;
            stored.tangential += h.stored.tangential;
            if (!h.evaluated) continue;
            h.evaluated = false;
            if (!into_ledger) continue;
            l.contact_work += h.step.normal_work + h.step.tangential_work;
            l.dissipated.friction += h.step.friction;
            l.dissipated.plasticity += h.step.normal_loss;
            l.dissipated.snaps += h.step.snap;
            l.dissipated.retouches += h.step.retouch;
        }
        return stored;
    }

    [[noreturn]] void fail(const FailureReport& report) const { throw SimulationFailure(report, step_); }
    void raise(const std::optional<FailureReport>& report) const { if (report) fail(*report); }

    Model model_;
    SpeciesTable<T> species_;
    PeriodicCell<T> cell_;
    D damping_;
    SimulationSettings<T> settings_;
    VerletList<T> list_;
    Particles<T> particles_;
    ContactStore<history_type> store_;
    LoveWeberStress<T> stress_;
    Matrix3<T> velocity_gradient_ = Matrix3<T>::Zero();
    std::uint64_t step_ = 0;
    T time_ = T(0);
    T time_step_ = T(0);
    T critical_time_step_ = std::numeric_limits<T>::infinity();
    EnergyBudget<T> energy_;
    EnergyLedger<T> ledger_;                 // EnergyTracking models only
    std::vector<Vector3<T>> mid_velocity_, start_force_;  // save_mid_step (tracking only)
    std::vector<Vector3<T>> mid_spin_, start_torque_;     // the same, rotations
    std::size_t touching_ = 0;
    int threads_ = resolve_threads(settings_.threads);
    UniformPairs<T> uniform_;
    PairForcePass<Model, Rotations> forces_;
    std::vector<std::uint32_t> original_index_;
    ParticleReordering<T> reordering_;
};

}  // namespace powdem
