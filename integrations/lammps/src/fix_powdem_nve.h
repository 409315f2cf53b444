/// @file
/// `fix ID group powdem/nve alpha [rotations yes|no]`: powdem's integrator in LAMMPS, velocity
/// Verlet with Cundall's local damping applied at each half kick, as powdem's engine does
/// (integrate/velocity_verlet.hpp's damped_half_kick with LocalDamping, integrate/damping.hpp):
///   v += dt/2 m^-1 (F - alpha |F_k| sgn(v_k)) with the velocity of that moment, then x += dt v.
/// Local damping removes a fixed fraction of the oscillation energy per cycle whatever the
/// frequency, and vanishes at equilibrium, so a quasi-static run keeps its static answer.
/// Translations only by default, as powdem-compact (the paper omits rotations); `rotations yes`
/// integrates the angular velocities too (I = 2/5 m r^2, torques damped alike), as powdem's
/// Simulation with Rotations. Needs atom_style sphere. Part of the powdem plugin (MIT licence).

#ifdef FIX_CLASS
// clang-format off
FixStyle(powdem/nve, FixPowdemNVE);
// clang-format on
#else

#ifndef POWDEM_LAMMPS_FIX_POWDEM_NVE_H
#define POWDEM_LAMMPS_FIX_POWDEM_NVE_H

#include "fix.h"

namespace LAMMPS_NS {

class FixPowdemNVE : public Fix {
public:
    FixPowdemNVE(class LAMMPS *lmp, int narg, char **arg);

    int setmask() override;
    void init() override;
    void initial_integrate(int vflag) override;
    void final_integrate() override;

private:
    void half_kick();
    double alpha_ = 0.0;
    bool rotations_ = false;
};

}  // namespace LAMMPS_NS

#endif
#endif
