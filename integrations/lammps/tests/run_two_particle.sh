#!/usr/bin/env bash
# One two-particle validation: runs two_particle.in in LAMMPS with pair_style powdem on 1 or 2 MPI
# ranks, then check_two_particle on its dump (README.md in this folder).
# usage: run_two_particle.sh LMP PLUGIN CHECKER WORKDIR RANKS NEWTON LAW FRICTION RESTITUTION EXPECT [MIXED]
#   FRICTION: a coefficient, or "none"; RESTITUTION: Tsuji's dashpot at this e, or "none";
#   EXPECT: the branches the path must visit (comma-separated); MIXED = mixed: atom 2 is a hard
#   type (E = 400 GPa, nu = 0.25, elastic) and the pair has its own mu = 0.2; MIXED = switch: w = 0
#   until 100 steps into the retreat (leg 2, the contact unloading), then pair_coeff sets w = 0.5
set -euo pipefail
lmp=$1 plugin=$2 checker=$3 work=$4 ranks=$5 newton=$6 law=$7 friction=$8 restitution=$9 expect=${10} mixed=${11:-}
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
# The Fig. 3 material of the paper, at R = 150 um (docs/theory.md section 8).
E=1.2e11 NU=0.34 SIGMA=4e8 W=0.5 R=150e-6 DT=1e-8 STEPS=1000
material="youngs_modulus $E poisson_ratio $NU yield_stress $SIGMA work_of_adhesion $W"
check_args=(--law "$law" --youngs-modulus "$E" --poisson-ratio "$NU" --yield-stress "$SIGMA" --work-of-adhesion "$W")
style="$law"
if [[ "$restitution" != none ]]; then
  style="$style damping tsuji $restitution"
  check_args+=(--restitution "$restitution")
fi
if [[ "$friction" != none ]]; then
  style="$style friction $friction"
  check_args+=(--friction "$friction")
fi
lmp_vars=()
if [[ "$mixed" == mixed ]]; then
  lmp_vars+=(-var types 2 -var material2 "youngs_modulus 4e11 poisson_ratio 0.25 yield_stress inf" -var pair12 "friction 0.2")
  check_args+=(--second-youngs-modulus 4e11 --second-poisson-ratio 0.25 --pair-friction 0.2)
fi
if [[ "$mixed" == switch ]]; then
  # The paper's protocol in small: w switched on while the contact unloads (after step 1100).
  material="youngs_modulus $E poisson_ratio $NU yield_stress $SIGMA work_of_adhesion 0"
  lmp_vars+=(-var switch_steps 100 -var switch_material "youngs_modulus $E poisson_ratio $NU yield_stress $SIGMA work_of_adhesion $W")
  check_args=(--law "$law" --youngs-modulus "$E" --poisson-ratio "$NU" --yield-stress "$SIGMA" --work-of-adhesion 0
              --switch-step $((STEPS + 100)) --switch-work-of-adhesion "$W" "${check_args[@]:10}")
fi
mkdir -p "$work"
cd "$work"
rm -f two.dump
# Open MPI refuses to start as root unless told that it is meant.
if [[ "$(id -u)" == 0 ]]; then export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; fi
launch=("$lmp")
if ((ranks > 1)); then launch=(mpirun -np "$ranks" --oversubscribe "$lmp"); fi
"${launch[@]}" -in "$here/two_particle.in" -log lammps.log -screen none \
  -var plugin "$plugin" -var law "$style" -var material "$material" -var dump two.dump \
  -var radius "$R" -var steps "$STEPS" -var dt "$DT" -var newton "$newton" -var split "$ranks" "${lmp_vars[@]}"
"$checker" --dump two.dump --radius "$R" --dt "$DT" --expect "$expect" "${check_args[@]}"
