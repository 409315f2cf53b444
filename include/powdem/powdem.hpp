#pragma once
// Umbrella header: everything public in powdem.

#include "powdem/core/error.hpp"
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

#include "powdem/analysis/springback.hpp"
