#!/bin/bash
# run_case.sh BIN OUT AR MU [SET...]: the five stages of the gold scene
# (scene.toml) for particles of AR spheres at friction MU, into the folder
# OUT; SET (e.g. --set material.law=linear) goes to the fill and the shear.
set -euo pipefail
bin=$1 out=$2 ar=$3 mu=$4
shift 4
scene=$(dirname "$0")/scene.toml
mkdir -p "$out"
q() { "$@" > "$out/stages.log" 2>&1 || { cat "$out/stages.log" >&2; exit 1; }; }
q "$bin/lsc-generate" --config "$scene" --aspect-ratio "$ar" -o "$out/particles.h5"
q "$bin/lsc-fill" --config "$scene" -i "$out/particles.h5" -o "$out/filled.h5" --threads 1 "$@"
q "$bin/lsc-shear" --config "$scene" -i "$out/filled.h5" -o "$out/sheared.h5" --mu "$mu" --threads 1 -q "$@"
q "$bin/lsc-coarsegrain" --config "$scene" --input "$out/sheared.h5" --output "$out/fields.h5" --threads 1
q "$bin/lsc-profiles" --config "$scene" --fields "$out/fields.h5" --snapshots "$out/sheared.h5" \
  -o "$out/profiles.h5" --threads 1
rm -f "$out/stages.log" "$out"/*.log "$out"/*.json
