#!/usr/bin/env bash
# Writes the generated seeds of fuzz/corpus/fuzz_checkpoint/: real checkpoints of a 20-particle
# powdem-compact run (the default scene, which fuzz_checkpoint.cpp's seed_scene() mirrors), one
# per protocol phase, and the --save-compacted state at D0, and three cuts of the first (the magic,
# the prelude, a body cut short). Rows every 2000 steps keep them small. v2_step1000.ckpt, a
# checkpoint of format 2 (before the image counters and the rows journal), is kept as it is: this
# script cannot write the old format.
#
#   fuzz/make_checkpoint_seeds.sh build/bin/powdem-compact fuzz/corpus/fuzz_checkpoint
set -euo pipefail
exe="$(realpath "$1")"
dest="$(realpath "$2")"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
common=(--particles 20 --observe-every 2000 --checkpoint-every 500 --no-plot --quiet)
cd "$work"
# Step 1000: early in the compaction; 343000: the settle hold after unloading (the default scene's
# quasi-static compaction makes the run 345416 steps long).
for step in 1000 343000; do
  rc=0
  "$exe" "${common[@]}" --stop-after "$step" --out "stop$step" >/dev/null || rc=$?
  if ((rc != 4)); then
    echo "make_checkpoint_seeds.sh: --stop-after $step exited with $rc, expected 4 (stopped)" >&2
    exit 1
  fi
  cp "stop$step/checkpoint.ckpt" "$dest/step$step.ckpt"
done
"$exe" "${common[@]}" --out compacted --save-compacted "$dest/compacted.ckpt" >/dev/null
head -c 17 "$dest/step1000.ckpt" >"$dest/magic_only"
head -c 33 "$dest/step1000.ckpt" >"$dest/prelude_only"
head -c 300 "$dest/step1000.ckpt" >"$dest/cut_in_body"
ls -l "$dest"
