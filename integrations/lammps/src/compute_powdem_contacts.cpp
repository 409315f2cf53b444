// compute powdem/contacts: see compute_powdem_contacts.h and integrations/lammps/README.md.

#include "compute_powdem_contacts.h"

#include "atom.h"
#include "error.h"
#include "force.h"
#include "group.h"
#include "update.h"

#include "pair_powdem.h"

using namespace LAMMPS_NS;

namespace {
constexpr int values = 5;
}

ComputePowdemContacts::ComputePowdemContacts(LAMMPS *lmp, int narg, char **arg) : Compute(lmp, narg, arg)
{
    if (narg != 3) error->all(FLERR, "compute powdem/contacts takes no arguments (compute ID all powdem/contacts)");
    if (igroup != group->find("all"))
        error->all(FLERR, "compute powdem/contacts: group {} is not all (the statistics are of the whole packing)", arg[1]);
    vector_flag = 1;
    size_vector = values;
    extvector = 0;
    vector = new double[values];
}

ComputePowdemContacts::~ComputePowdemContacts()
{
    delete[] vector;
}

void ComputePowdemContacts::init()
{
    pair_ = dynamic_cast<PairPowdem *>(force->pair_match("powdem", 1));
    if (pair_ == nullptr) error->all(FLERR, "compute powdem/contacts needs pair_style powdem");
}

void ComputePowdemContacts::compute_vector()
{
    invoked_vector = update->ntimestep;
    const PairPowdem::ContactTally local = pair_->contact_tally();
    double sums[4] = {local.contacts, local.elastic_contacts, local.soft_contacts, local.radius_ratio_sum};
    double total[4];
    MPI_Allreduce(sums, total, 4, MPI_DOUBLE, MPI_SUM, world);
    const double atoms = static_cast<double>(atom->natoms);
    vector[0] = atoms > 0 ? 2.0 * total[0] / atoms : 0.0;
    vector[1] = total[0];
    vector[2] = total[0] > 0 ? total[1] / total[0] : 0.0;
    vector[3] = total[2];
    vector[4] = total[2] > 0 ? total[3] / total[2] : 0.0;
}
