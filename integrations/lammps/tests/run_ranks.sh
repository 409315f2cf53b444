#!/usr/bin/env bash
# The rank-count check (README.md in this folder): ranks.in on 1, 2 and 4 MPI ranks, the final
# state compared with check_ranks.py.
# usage: run_ranks.sh LMP PLUGIN WORKDIR
set -euo pipefail
lmp=$1 plugin=$2 work=$3
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
mkdir -p "$work"
cd "$work"
if [[ "$(id -u)" == 0 ]]; then export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; fi
for ranks in 1 2 4; do
  rm -f "state$ranks.txt"
  # 4 ranks on a 2-core machine: oversubscribed, which changes the speed, not the results.
  mpirun -np "$ranks" --oversubscribe "$lmp" -in "$here/ranks.in" -log "lammps$ranks.log" -screen none \
    -var plugin "$plugin" -var out "state$ranks.txt" -var steps 20000
done
/usr/bin/python3 "$here/check_ranks.py" state1.txt state2.txt state4.txt
