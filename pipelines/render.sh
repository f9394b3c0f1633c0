#!/usr/bin/env bash
# render.sh LSC_RENDER SNAPSHOTS PNG: off-screen snapshot picture; uses
# Xvfb when there is no display. A missing renderer is reported, not fatal,
# so the rest of the study goes on.
set -u
render=$1 input=$2 out=$3
if [ -n "${DISPLAY:-}" ]; then
  "$render" --input "$input" --output "$out" && exit 0
elif command -v xvfb-run >/dev/null 2>&1; then
  xvfb-run -a "$render" --input "$input" --output "$out" && exit 0
fi
echo "render.sh: no snapshot picture for $input (install xvfb: apt-get install xvfb)" >&2
exit 0
