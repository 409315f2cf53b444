/// @file
/// `pair_style powdem`: powdem's contact laws as a LAMMPS pair style, loaded at run time with
/// `plugin load powdemplugin.so` (integrations/lammps/README.md gives the commands and keywords).
///
/// The style evaluates one powdem ContactModel per listed pair, from the pair's geometry and
/// motion as LAMMPS holds them, and keeps each contact's powdem history in LAMMPS's own
/// neighbour-history fix (FixNeighHistory), which carries it across re-neighbouring and MPI ranks.
/// Part of the powdem plugin (MIT licence, see the plugin's README for the combination with
/// LAMMPS, GPL-2.0).

#ifdef PAIR_CLASS
// clang-format off
PairStyle(powdem, PairPowdem);
// clang-format on
#else

#ifndef POWDEM_LAMMPS_PAIR_POWDEM_H
#define POWDEM_LAMMPS_PAIR_POWDEM_H

#include <memory>
#include <string>
#include <vector>

#include "pair.h"

namespace LAMMPS_NS {

namespace powdem_plugin {
class ModelSet;
}

class PairPowdem : public Pair {
public:
    explicit PairPowdem(class LAMMPS *lmp);
    ~PairPowdem() override;

    void compute(int eflag, int vflag) override;
    void settings(int narg, char **arg) override;
    void coeff(int narg, char **arg) override;
    void init_style() override;
    double init_one(int i, int j) override;
    /// Exchanging the pair's first and second atom: the powdem history's own swap_roles, not
    /// LAMMPS's default negation of every value.
    void transfer_history(double *source, double *target) override;

    /// This rank's share of the contacts (each pair counted once over the ranks): touching pairs,
    /// those never loaded past yield, soft-soft pairs with a plastic history and their sum of
    /// a / a0 (a0 the plastic contact radius of the largest indentation). Evaluates the laws
    /// without advancing any history; needs current ghosts and lists (a compute at a step's end).
    struct ContactTally {
        double contacts = 0, elastic_contacts = 0, soft_contacts = 0, radius_ratio_sum = 0;
    };
    ContactTally contact_tally();

private:
    void allocate();
    template <class Model>
    void compute_model(const Model &model, int eflag, int vflag);
    // visit(i, j, branch, kinematics, pair, history, force) for every listed pair the law is asked
    // about; histories are written back when `advance`.
    template <class Model, class Visit>
    void for_each_evaluated_pair(const Model &model, bool advance, double dt, Visit &&visit);

    std::unique_ptr<powdem_plugin::ModelSet> models_;
    class FixNeighHistory *fix_history_ = nullptr;
    std::vector<double> max_radius_;  // per type: the largest radius, for the cutoff
    int history_words_ = 0;           // doubles per pair in the history fix (0: the model keeps none)
    bool properties_changed_ = false; // pair_coeff after a run: the next evaluation calls the laws' hook
};

}  // namespace LAMMPS_NS

#endif
#endif
