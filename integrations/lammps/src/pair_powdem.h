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

private:
    void allocate();
    template <class Model>
    void compute_model(const Model &model, int eflag, int vflag);

    std::unique_ptr<powdem_plugin::ModelSet> models_;
    class FixNeighHistory *fix_history_ = nullptr;
    std::vector<double> max_radius_;  // per type: the largest radius, for the cutoff
    int history_words_ = 0;           // doubles per pair in the history fix (0: the model keeps none)
};

}  // namespace LAMMPS_NS

#endif
#endif
