/// @file
/// `compute ID all powdem/contacts`: the contact statistics of powdem's packing analysis
/// (analysis/packing_statistics.hpp) from `pair_style powdem`, as a global vector of 5:
///   1 coordination Z = 2 contacts / atoms   2 contacts (pairs whose surfaces touch, adhesive
///   necks included)   3 fraction of contacts never loaded past yield   4 soft-soft contacts with
///   a plastic history   5 their mean a / a0 (a0: the plastic contact radius of the largest
///   indentation; 0 without such contacts).
/// Each pair counts once whatever the ranks and `newton`. The laws are evaluated on copies of the
/// histories, nothing advances. Part of the powdem plugin (MIT licence).

#ifdef COMPUTE_CLASS
// clang-format off
ComputeStyle(powdem/contacts, ComputePowdemContacts);
// clang-format on
#else

#ifndef POWDEM_LAMMPS_COMPUTE_POWDEM_CONTACTS_H
#define POWDEM_LAMMPS_COMPUTE_POWDEM_CONTACTS_H

#include "compute.h"

namespace LAMMPS_NS {

class ComputePowdemContacts : public Compute {
public:
    ComputePowdemContacts(class LAMMPS *lmp, int narg, char **arg);
    ~ComputePowdemContacts() override;

    void init() override;
    void compute_vector() override;

private:
    class PairPowdem *pair_ = nullptr;
};

}  // namespace LAMMPS_NS

#endif
#endif
