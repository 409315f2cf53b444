// benchmarks/compile_time: one Simulation (the README's small simulation: the adhesive law with
// friction, compacted isostatically and unloaded), including only the headers it uses.
#include <cmath>
#include <cstdio>

#include <powdem/contact/coulomb_friction.hpp>
#include <powdem/contact/elastic_plastic_adhesive.hpp>
#include <powdem/control/run.hpp>
#include <powdem/control/stop_criteria.hpp>
#include <powdem/control/strain_rate_control.hpp>
#include <powdem/packing/random_packing.hpp>
#include <powdem/simulation/simulation.hpp>

#include "one_simulation_main.inc"
