// The plugin's entry point: `plugin load powdemplugin.so` registers pair_style powdem, fix
// powdem/nve and compute powdem/contacts.

#include <string>

#include "lammpsplugin.h"
#include "version.h"

#include "compute_powdem_contacts.h"
#include "fix_powdem_nve.h"
#include "pair_powdem.h"
#include "powdem/core/version.hpp"

using namespace LAMMPS_NS;

namespace {
Pair *make_pair_powdem(LAMMPS *lmp)
{
    return new PairPowdem(lmp);
}
Fix *make_fix_powdem_nve(LAMMPS *lmp, int narg, char **arg)
{
    return new FixPowdemNVE(lmp, narg, arg);
}
Compute *make_compute_powdem_contacts(LAMMPS *lmp, int narg, char **arg)
{
    return new ComputePowdemContacts(lmp, narg, arg);
}
}  // namespace

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
    auto register_plugin = reinterpret_cast<lammpsplugin_regfunc>(regfunc);
    lammpsplugin_t plugin;
    // LAMMPS refuses a plugin built against another version's headers (version.h).
    plugin.version = LAMMPS_VERSION;
    plugin.style = "pair";
    plugin.name = "powdem";
    static const std::string version = "powdem " + std::to_string(powdem::version_major) + "." +
                                       std::to_string(powdem::version_minor) + "." + std::to_string(powdem::version_patch);
    static const std::string pair_info = version + " contact laws: Hertz, Storakers plastic loading, Mesarovic-Johnson "
                                                   "adhesive unloading, Coulomb friction";
    static const std::string fix_info = version + " velocity Verlet with Cundall local damping at each half kick";
    static const std::string compute_info = version + " contact statistics: Z, contacts, elastic fraction, a/a0";
    plugin.info = pair_info.c_str();
    plugin.author = "The powdem developers";
    plugin.creator.v1 = reinterpret_cast<lammpsplugin_factory1 *>(&make_pair_powdem);
    plugin.handle = handle;
    register_plugin(&plugin, lmp);

    plugin.style = "fix";
    plugin.name = "powdem/nve";
    plugin.info = fix_info.c_str();
    plugin.creator.v2 = reinterpret_cast<lammpsplugin_factory2 *>(&make_fix_powdem_nve);
    register_plugin(&plugin, lmp);

    plugin.style = "compute";
    plugin.name = "powdem/contacts";
    plugin.info = compute_info.c_str();
    plugin.creator.v2 = reinterpret_cast<lammpsplugin_factory2 *>(&make_compute_powdem_contacts);
    register_plugin(&plugin, lmp);
}
