#pragma once
// Umbrella header: everything public in powdem, layer by layer (docs/architecture.md).

#include "powdem/core/error.hpp"
#include "powdem/core/parallel.hpp"
#include "powdem/core/parameter_fingerprint.hpp"
#include "powdem/core/types.hpp"
#include "powdem/core/version.hpp"

#include "powdem/contact/adhesion_regime.hpp"
#include "powdem/contact/concepts.hpp"
#include "powdem/contact/contact_model.hpp"
#include "powdem/contact/coulomb_friction.hpp"
#include "powdem/contact/crown_profile.hpp"
#include "powdem/contact/elastic_plastic_adhesive.hpp"
#include "powdem/contact/hertz.hpp"
#include "powdem/contact/law_test_harness.hpp"
#include "powdem/contact/material.hpp"
#include "powdem/contact/mesarovic_johnson.hpp"
#include "powdem/contact/no_law.hpp"
#include "powdem/contact/normal_response.hpp"
#include "powdem/contact/pair_properties.hpp"
#include "powdem/contact/plastic_similarity.hpp"
#include "powdem/contact/species_table.hpp"

#include "powdem/analysis/hencky_strain.hpp"
#include "powdem/analysis/observation.hpp"
#include "powdem/analysis/packing_snapshot.hpp"
#include "powdem/analysis/packing_statistics.hpp"
#include "powdem/analysis/quasi_static_extrema.hpp"
#include "powdem/analysis/quasi_static_indicators.hpp"
#include "powdem/analysis/simulation_view.hpp"
#include "powdem/analysis/springback.hpp"

#include "powdem/cell/affine_deformation.hpp"
#include "powdem/cell/periodic_cell.hpp"

#include "powdem/neighbour/brute_force_pairs.hpp"
#include "powdem/neighbour/contact_store.hpp"
#include "powdem/neighbour/for_each_pair.hpp"
#include "powdem/neighbour/index_pair.hpp"
#include "powdem/neighbour/linked_cells.hpp"
#include "powdem/neighbour/pair_layout.hpp"
#include "powdem/neighbour/verlet_list.hpp"

#include "powdem/integrate/critical_time_step.hpp"
#include "powdem/integrate/damping.hpp"
#include "powdem/integrate/mass_scaling.hpp"
#include "powdem/integrate/particles.hpp"
#include "powdem/integrate/velocity_verlet.hpp"

#include "powdem/stress/love_weber.hpp"

#include "powdem/control/compaction_protocol.hpp"
#include "powdem/control/controlled_simulation.hpp"
#include "powdem/control/controller.hpp"
#include "powdem/control/observer.hpp"
#include "powdem/control/run.hpp"
#include "powdem/control/settle_hold.hpp"
#include "powdem/control/stage.hpp"
#include "powdem/control/stop_criteria.hpp"
#include "powdem/control/stop_criterion.hpp"
#include "powdem/control/strain_rate_control.hpp"
#include "powdem/control/tapered_rate.hpp"
#include "powdem/control/tensile_failure.hpp"

#include "powdem/packing/random_packing.hpp"

#include "powdem/io/atomic_file.hpp"
#include "powdem/io/checkpoint.hpp"
#include "powdem/io/checkpoint_sections.hpp"
#include "powdem/io/history_csv.hpp"
#include "powdem/io/output_folder.hpp"
#include "powdem/io/vtk_snapshot.hpp"

#include "powdem/simulation/simulation.hpp"
#include "powdem/simulation/simulation_failure.hpp"
#include "powdem/simulation/simulation_fingerprint.hpp"

// tools/: scene_file.hpp (toml++) and command_line.hpp (CLI11) are left out, so that this header
// needs only Eigen and Boost; include them directly.
#include "powdem/tools/parameter_table.hpp"
#include "powdem/tools/plot_script.hpp"
#include "powdem/tools/strict_number.hpp"
