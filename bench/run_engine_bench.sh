#!/usr/bin/env bash
# Makes the settled 4500-particle beds (AR = 1 and AR = 5, mu = 0.4) once
# with lsc-generate and lsc-fill, then runs the engine benchmark on them.
# Usage: bench/run_engine_bench.sh [build-dir]   (default: build)
set -euo pipefail
build=${1:-build}
data=$build/bench-data
mkdir -p "$data"
for ar in 1 5; do
  if [ ! -f "$data/filled_AR$ar.h5" ]; then
    "$build/bin/lsc-generate" --aspect-ratio $ar -o "$data/particles_AR$ar.h5"
    "$build/bin/lsc-fill" -i "$data/particles_AR$ar.h5" -o "$data/filled_AR$ar.h5" --mu 0.4
  fi
done
LSC_BENCH_SPHERES=$data/filled_AR1.h5 LSC_BENCH_RODS=$data/filled_AR5.h5 \
  "$build/bin/bench_engine" --benchmark_counters_tabular=true "${@:2}"
