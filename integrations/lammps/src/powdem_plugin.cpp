// The plugin's entry point: `plugin load powdemplugin.so` registers pair_style powdem.

#include <string>

#include "lammpsplugin.h"
#include "version.h"

#include "pair_powdem.h"
#include "powdem/core/version.hpp"

using namespace LAMMPS_NS;

namespace {
Pair *make_pair_powdem(LAMMPS *lmp)
{
    return new PairPowdem(lmp);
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
    static const std::string info = "powdem " + std::to_string(powdem::version_major) + "." +
                                    std::to_string(powdem::version_minor) + "." + std::to_string(powdem::version_patch) +
                                    " contact laws: Hertz, Storakers plastic loading, Mesarovic-Johnson adhesive "
                                    "unloading, Coulomb friction";
    plugin.info = info.c_str();
    plugin.author = "The powdem developers";
    plugin.creator.v1 = reinterpret_cast<lammpsplugin_factory1 *>(&make_pair_powdem);
    plugin.handle = handle;
    register_plugin(&plugin, lmp);
}
