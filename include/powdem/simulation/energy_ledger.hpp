#pragma once
/// @file
/// The energy balance of a run with EnergyTracking (docs/theory.md section 10): the work of the
/// cell, the kinetic energy, the energy the contacts store by law, and what damping, friction, the
/// normal law's hysteresis, snaps and re-touches dissipated, each accumulated since the books
/// opened. Two sides are measured apart and must agree: the particles' side (the work of the
/// contact forces in the kicks) and the contacts' side (the work done on each contact, per contact
/// and step). Their sum is the cell's work, up to the integrator's error (O(dt^2) per unit time).

#include "powdem/contact/contact_model.hpp"
#include "powdem/core/types.hpp"

namespace powdem {

/// What has been dissipated since the books opened (J), by mechanism.
template <Real T>
struct EnergyDissipation {
    T damping{};     ///< by the Damping policy: the contact forces' work on the particles less their kinetic energy gain
    T friction{};    ///< tangential work not stored in the sticking springs
    T plasticity{};  ///< normal work not stored, away from snaps and re-touches (plastic flow; a normal dashpot's too)
    T snaps{};       ///< the stored energy lost when contacts come apart (a snap; ~0 for a Hertz separation)
    T retouches{};   ///< the same when contacts form; negative where a law's force jumps up at re-touch
    /// The sum of all five.
    [[nodiscard]] T total() const noexcept { return damping + friction + plasticity + snaps + retouches; }
};

/// The energy books of a Simulation with EnergyTracking (Simulation::energy_ledger), in J.
template <Real T>
struct EnergyLedger {
    T cell_work{};              ///< work of the cell on the packing, -V sigma : L dt by the trapezoid rule
    T kinetic{};                ///< now: (1/2) sum m v^2 of the fluctuating velocities (+ rotations)
    T kinetic_start{};          ///< when the books opened
    ContactEnergy<T> stored{};  ///< now: what the contacts store, by law
    ContactEnergy<T> stored_start{};  ///< when the books opened
    T kick_work{};              ///< work of the contact forces on the particles: (F0 + F1) / 2 . v_mid dt per step
    T contact_work{};           ///< work done on the contacts, summed contact by contact
    /// Energy given between steps without work: velocities set (Simulation::set_velocity), masses
    /// and pair properties changed (Simulation::replace_species).
    T imposed_change{};
    EnergyDissipation<T> dissipated{};  ///< since the books opened

    /// Stored now, both laws.
    [[nodiscard]] T stored_total() const noexcept { return stored.normal + stored.tangential; }
    /// What the balance leaves unexplained: cell work + imposed changes - change of kinetic and
    /// stored energy - dissipation. It equals cell_work - kick_work - contact_work (the two measured
    /// sides), and goes to 0 with the time step.
    [[nodiscard]] T residual() const noexcept {
        const T stored_change = stored_total() - (stored_start.normal + stored_start.tangential);
        return cell_work + imposed_change - (kinetic - kinetic_start) - stored_change - dissipated.total();
    }
};

}  // namespace powdem
