// benchmarks/compile_time: one Simulation (the README's small simulation) through the umbrella
// header, as the README's snippet is written.
#include <cmath>
#include <cstdio>

#include <powdem/powdem.hpp>

#include "one_simulation_main.inc"
