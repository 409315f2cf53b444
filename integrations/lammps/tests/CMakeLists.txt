# The LAMMPS checks of pair_style powdem (label lammps; README.md in this folder). Added when
# powdem's own build is given a LAMMPS build (-DPOWDEM_LAMMPS_PREFIX).
find_package(CLI11 CONFIG REQUIRED)
add_executable(powdem_lammps_check_two_particle check_two_particle.cpp)
target_link_libraries(powdem_lammps_check_two_particle PRIVATE powdem::powdem CLI11::CLI11)
target_compile_options(powdem_lammps_check_two_particle PRIVATE -ffp-contract=off
                       $<$<BOOL:${POWDEM_PLUGIN_ARCH}>:-march=${POWDEM_PLUGIN_ARCH}>)

set(_lmp "${LAMMPS_PREFIX}/bin/lmp")
# Each law through the same path, with and without friction, on 1 and 2 ranks (one atom on each:
# the history crosses ranks at every step), with newton on and off (the two ways LAMMPS's history
# fix exchanges a pair's history).
# law | friction | Tsuji restitution | the branches the path must reach
set(_cases
  "hertz|0.3|none|elastic,sliding"
  "hertz|0.3|0.5|elastic,sliding"
  "elastic_plastic|none|none|plastic,unloading,detached,reformed"
  "adhesive|0.1|none|plastic,unloading,tensile,detached,reformed,sliding"
  "adhesive|0.1|0.7|plastic,unloading,tensile,detached,reformed,sliding"
  "adhesive/consistent|0.1|none|plastic,unloading,tensile,detached,reformed,sliding"
  # a soft atom against a hard one, the pair with its own mu: the materials mixed from pair_coeff
  "adhesive|0.1|none|plastic,unloading,tensile,detached,reformed,sliding|mixed"
  # w = 0, then pair_coeff sets w = 0.5 while the contact unloads: the laws' hook must restart
  # the unloading branch (the reference does, as powdem's Simulation::replace_species)
  "adhesive|0.1|none|plastic,unloading,tensile,detached,reformed,sliding,switched|switch")
foreach(_case IN LISTS _cases)
  string(REPLACE "|" ";" _parts "${_case}")
  list(GET _parts 0 _law)
  list(GET _parts 1 _friction)
  list(GET _parts 2 _restitution)
  list(GET _parts 3 _expect)
  set(_mixed "")
  list(LENGTH _parts _n)
  if(_n GREATER 4)
    list(GET _parts 4 _mixed)
  endif()
  string(REPLACE "/" "_" _name "${_law}")
  if(NOT _restitution STREQUAL "none")
    string(APPEND _name "_tsuji")
  endif()
  if(_mixed STREQUAL "mixed")
    string(APPEND _name "_soft_hard")
  elseif(_mixed STREQUAL "switch")
    string(APPEND _name "_w_switch")
  endif()
  foreach(_ranks IN ITEMS 1 2)
    foreach(_newton IN ITEMS on off)
      set(_test "lammps/two_particle/${_name}/ranks${_ranks}_newton_${_newton}")
      add_test(NAME "${_test}"
               COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/run_two_particle.sh" "${_lmp}" $<TARGET_FILE:powdemplugin>
                       $<TARGET_FILE:powdem_lammps_check_two_particle>
                       "${CMAKE_CURRENT_BINARY_DIR}/two_particle/${_name}_${_ranks}_${_newton}"
                       ${_ranks} ${_newton} ${_law} ${_friction} ${_restitution} ${_expect} ${_mixed})
      set_tests_properties("${_test}" PROPERTIES LABELS lammps PROCESSORS ${_ranks} TIMEOUT 300)
    endforeach()
  endforeach()
endforeach()

# Bad input: LAMMPS stops with a message naming the keyword, the value and the allowed range.
# name | units | pair_style arguments | pair_coeff arguments | the message expected [| fix arguments]
set(_good "1 1 youngs_modulus 1e11 poisson_ratio 0.3")
# (In the messages '.' stands for a bracket, a parenthesis or '+': brackets would split a CMake
# list element and need escaping in a regular expression.)
set(_bad_cases
  "poisson_ratio|si|adhesive|1 1 youngs_modulus 1e11 poisson_ratio 0.7|pair_coeff 1 1: powdem: poisson_ratio = 0.7 is outside the allowed range .-1, 0.5."
  "youngs_modulus|si|hertz|1 1 youngs_modulus -1 poisson_ratio 0.3|pair_coeff 1 1: powdem: youngs_modulus = -1 is outside the allowed range .0, .?inf."
  "yield_stress|si|adhesive|1 1 youngs_modulus 1e11 poisson_ratio 0.3 yield_stress 0|pair_coeff 1 1: powdem: yield_stress = 0 is outside the allowed range .0, .?inf."
  "unknown_keyword|si|hertz|1 1 youngs_modulus 1e11 poisson_ratio 0.3 shear 4|pair_coeff 1 1: unknown keyword shear .allowed: youngs_modulus"
  "friction|si|hertz friction -0.1|${_good}|pair_style powdem: powdem: friction = -0.1 is outside the allowed range .0, .?inf."
  "restitution|si|hertz damping tsuji 1.5|${_good}|pair_style powdem: powdem: restitution = 1.5 is outside the allowed range .0.001, 1."
  "law|si|jkr|${_good}|pair_style powdem: normal law jkr is not one of hertz, elastic_plastic, adhesive, adhesive/consistent"
  "no_friction_law|si|hertz|1 1 youngs_modulus 1e11 poisson_ratio 0.3 friction 0.2|pair_coeff 1 1: friction and stiffness_ratio need a pair_style powdem with friction"
  "hard_adhesive|si|adhesive|1 1 youngs_modulus 1e11 poisson_ratio 0.3 work_of_adhesion 0.5|pair_coeff 1 1: work_of_adhesion = 0.5 of a hard type .yield_stress inf. is outside the allowed range .0, 0."
  "units|metal|hertz|${_good}|pair_style powdem requires units si"
  "fix_damping|si|hertz|${_good}|fix powdem/nve: powdem: local_damping = 1.2 is outside the allowed range .0, 1.|powdem/nve 1.2"
  "fix_keyword|si|hertz|${_good}|fix powdem/nve: unknown keyword spin .allowed: rotations.|powdem/nve 0.3 spin yes")
foreach(_case IN LISTS _bad_cases)
  string(REPLACE "|" ";" _parts "${_case}")
  list(GET _parts 0 _name)
  list(GET _parts 1 _units)
  list(GET _parts 2 _style)
  list(GET _parts 3 _coeff)
  list(GET _parts 4 _message)
  set(_fix none)
  set(_with_fix 0)
  list(LENGTH _parts _n)
  if(_n GREATER 5)
    list(GET _parts 5 _fix)
    set(_with_fix 1)
  endif()
  add_test(NAME "lammps/bad_input/${_name}"
           COMMAND "${_lmp}" -in "${CMAKE_CURRENT_SOURCE_DIR}/bad_input.in" -log none
                   -var plugin $<TARGET_FILE:powdemplugin> -var units ${_units} -var style "${_style}"
                   -var coeff "${_coeff}" -var with_fix ${_with_fix} -var fix "${_fix}")
  set_tests_properties("lammps/bad_input/${_name}" PROPERTIES LABELS lammps TIMEOUT 60
                       PASS_REGULAR_EXPRESSION "ERROR: ${_message}")
endforeach()

# 1, 2 and 4 ranks on a 216-sphere compaction and unloading give the same state (to rounding).
add_test(NAME lammps/ranks_1_2_4
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/run_ranks.sh" "${_lmp}" $<TARGET_FILE:powdemplugin>
                 "${CMAKE_CURRENT_BINARY_DIR}/ranks")
set_tests_properties(lammps/ranks_1_2_4 PROPERTIES LABELS lammps PROCESSORS 2 TIMEOUT 600)

# Validation (b): the isostatic experiment as a LAMMPS deck (experiments/isostatic.in) against
# powdem-compact from the same packings, within the seed scatter (compare_isostatic.py states the
# criterion). Here at 400 particles and 3 seeds (about a minute); the record in
# experiments/README.md is the same script at 4000 particles and 5 seeds.
if(TARGET powdem-compact AND POWDEM_PYTHON3)
  add_test(NAME lammps/isostatic_vs_powdem_compact
           COMMAND "${POWDEM_PYTHON3}" "${CMAKE_CURRENT_SOURCE_DIR}/../experiments/compare_isostatic.py"
                   --powdem-compact $<TARGET_FILE:powdem-compact> --lmp "${_lmp}" --plugin $<TARGET_FILE:powdemplugin>
                   --particles 400 --seeds 1 2 3 --out "${CMAKE_CURRENT_BINARY_DIR}/isostatic")
  set_tests_properties(lammps/isostatic_vs_powdem_compact PROPERTIES LABELS "lammps;validation" TIMEOUT 900)
endif()

# fix powdem/nve: every step of an off-centre collision (friction, spins) reproduced exactly by
# powdem's damped velocity Verlet (check_nve_damped.py), without and with rotations.
if(POWDEM_PYTHON3)
  foreach(_rotations IN ITEMS no yes)
    set(_dump "${CMAKE_CURRENT_BINARY_DIR}/nve_damped_rotations_${_rotations}.dump")
    add_test(NAME lammps/nve_damped/rotations_${_rotations}
             COMMAND sh -c "\"$0\" -in \"$1\" -log none -screen none -var plugin \"$2\" -var dump \"$3\" -var rotations $4 && \"$5\" \"$6\" --dump \"$3\" --dt 1e-8 --alpha 0.3 --rotations $4"
                     "${_lmp}" "${CMAKE_CURRENT_SOURCE_DIR}/nve_damped.in" $<TARGET_FILE:powdemplugin> "${_dump}"
                     ${_rotations} "${POWDEM_PYTHON3}" "${CMAKE_CURRENT_SOURCE_DIR}/check_nve_damped.py")
    set_tests_properties(lammps/nve_damped/rotations_${_rotations} PROPERTIES LABELS lammps TIMEOUT 120)
  endforeach()
endif()

# The identical scene of benchmarks/peers (issue 13, part 3): LAMMPS's own pair_style granular
# (Hertz, Tsuji, Mindlin, nve/sphere) and powdem_scene_bench from one LAMMPS data file agree in Z,
# P and the kinetic energies after the timed steps to 1 % (identical_scene.py's criterion; they
# agree to 2e-4 here, while powdem's own spin lever arm, shown beside, moves the spin energy by
# 24 %). Small and fast here; benchmarks/peers/RESULTS.md has the 4000-particle run and its cost.
if(TARGET powdem_scene_bench AND POWDEM_PYTHON3)
  add_test(NAME lammps/identical_scene
           COMMAND "${POWDEM_PYTHON3}" "${CMAKE_CURRENT_SOURCE_DIR}/../../../benchmarks/peers/identical_scene.py"
                   --particles 500 --compression 0.1 --steps 500 --warmup 200 --repetitions 1
                   --lammps "native=${_lmp}" --powdem-bench $<TARGET_FILE:powdem_scene_bench>
                   --out "${CMAKE_CURRENT_BINARY_DIR}/identical_scene")
  set_tests_properties(lammps/identical_scene PROPERTIES LABELS lammps TIMEOUT 300)
endif()
