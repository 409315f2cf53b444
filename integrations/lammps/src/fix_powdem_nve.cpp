// fix powdem/nve: see fix_powdem_nve.h and integrations/lammps/README.md.

#include "fix_powdem_nve.h"

#include <cstring>

#include "atom.h"
#include "error.h"
#include "force.h"
#include "update.h"
#include "utils.h"

#include "powdem/core/error.hpp"
#include "powdem/integrate/damping.hpp"
#include "powdem/integrate/velocity_verlet.hpp"

using namespace LAMMPS_NS;

FixPowdemNVE::FixPowdemNVE(LAMMPS *lmp, int narg, char **arg) : Fix(lmp, narg, arg)
{
    if (narg != 4 && narg != 6)
        error->all(FLERR, "fix powdem/nve: fix ID group powdem/nve alpha [rotations yes|no]");
    try {
        // LocalDamping checks the range and names it: alpha in [0, 1).
        alpha_ = powdem::LocalDamping<double>(utils::numeric(FLERR, arg[3], false, lmp)).coefficient();
    } catch (const powdem::invalid_parameter &e) {
        error->all(FLERR, "fix powdem/nve: {}", e.what());
    }
    if (narg == 6) {
        if (std::strcmp(arg[4], "rotations") != 0)
            error->all(FLERR, "fix powdem/nve: unknown keyword {} (allowed: rotations)", arg[4]);
        if (std::strcmp(arg[5], "yes") != 0 && std::strcmp(arg[5], "no") != 0)
            error->all(FLERR, "fix powdem/nve: rotations {} is not one of yes, no", arg[5]);
        rotations_ = std::strcmp(arg[5], "yes") == 0;
    }
    if (!atom->rmass_flag || !atom->radius_flag)
        error->all(FLERR, "fix powdem/nve requires atom attributes radius and rmass (atom_style sphere)");
    if (rotations_ && (!atom->omega_flag || !atom->torque_flag))
        error->all(FLERR, "fix powdem/nve rotations yes requires atom attributes omega and torque (atom_style sphere)");
    time_integrate = 1;
}

int FixPowdemNVE::setmask()
{
    return FixConst::INITIAL_INTEGRATE | FixConst::FINAL_INTEGRATE;
}

void FixPowdemNVE::init()
{
    if (!utils::strmatch(update->integrate_style, "^verlet")) error->all(FLERR, "fix powdem/nve supports run_style verlet only");
    if (force->ftm2v != 1.0) error->all(FLERR, "fix powdem/nve requires units si");
}

void FixPowdemNVE::half_kick()
{
    const powdem::LocalDamping<double> damping(alpha_);
    const double half = update->dt / 2;
    double **v = atom->v, **f = atom->f;
    const double *rmass = atom->rmass, *radius = atom->radius;
    const int *mask = atom->mask;
    for (int i = 0; i < atom->nlocal; i++) {
        if (!(mask[i] & groupbit)) continue;
        powdem::Vector3<double> velocity(v[i][0], v[i][1], v[i][2]);
        powdem::damped_half_kick(velocity, powdem::Vector3<double>(f[i][0], f[i][1], f[i][2]), rmass[i], half, damping);
        for (int d = 0; d < 3; d++) v[i][d] = velocity[d];
        if (rotations_) {
            double **omega = atom->omega, **torque = atom->torque;
            powdem::Vector3<double> spin(omega[i][0], omega[i][1], omega[i][2]);
            const double inertia = 0.4 * rmass[i] * radius[i] * radius[i];  // powdem's Particles::moment_of_inertia
            powdem::damped_half_kick(spin, powdem::Vector3<double>(torque[i][0], torque[i][1], torque[i][2]), inertia, half,
                                     damping);
            for (int d = 0; d < 3; d++) omega[i][d] = spin[d];
        }
    }
}

void FixPowdemNVE::initial_integrate(int /*vflag*/)
{
    half_kick();
    double **x = atom->x, **v = atom->v;
    const int *mask = atom->mask;
    const double dt = update->dt;
    for (int i = 0; i < atom->nlocal; i++)
        if (mask[i] & groupbit)
            for (int d = 0; d < 3; d++) x[i][d] += dt * v[i][d];
}

void FixPowdemNVE::final_integrate()
{
    half_kick();
}
