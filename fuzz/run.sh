#!/usr/bin/env bash
# Fuzzes the scene parser and the HDF5 readers for a bounded time each.
# Usage: fuzz/run.sh [seconds per target, default 120] [build dir, default build-fuzz]
# Installs clang's libFuzzer runtime if missing, builds the targets with ASan
# and UBSan, seeds them with the pipeline's own files (the tiny scene through
# every stage, made with the regular build in build/ when there is one) and
# runs each with -max_total_time. Inputs that crash are kept under
# <build>/fuzz-artifacts/<target>/; the script exits 1 if there is any.
set -euo pipefail
seconds=${1:-120}
build=${2:-build-fuzz}
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
scripts/install-deps.sh clang libclang-rt-dev libomp-dev
CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLSC_FUZZ=ON \
  -DLSC_WITH_VTK=OFF -DLSC_WITH_CGAL=OFF -DLSC_NATIVE=OFF >/dev/null
cmake --build "$build" -j"$(nproc)" --target fuzz_config fuzz_h5

# Seeds: the scenes of pipelines/ and the files of a tiny run.
seeds=$build/fuzz-seeds
mkdir -p "$seeds/config" "$seeds/h5"
cp pipelines/*.toml "$seeds/config/"
if [ ! -f "$seeds/h5/fields.h5" ]; then
  [ -x build/bin/lsc-coarsegrain ] || { cmake -S . -B build >/dev/null && cmake --build build -j"$(nproc)"; }
  b=build/bin t=$seeds/h5
  $b/lsc-generate --config pipelines/tiny.toml --count 20 -o "$t/particles.h5"
  $b/lsc-fill -q -i "$t/particles.h5" -o "$t/filled.h5"
  $b/lsc-shear -q -i "$t/filled.h5" -o "$t/sheared.h5" --set shear.end_time=0.1 --set shear.output_interval=0.05
  $b/lsc-coarsegrain --input "$t/sheared.h5" --output "$t/fields.h5" --window 0 0.1
fi

# Fork mode, so that a hang inside libhdf5 (a corrupted global heap makes
# 1.10's reader loop forever: HDFGroup/hdf5#1707) is recorded and the search
# goes on. Crashes and leaks fail the run; hangs and out-of-memory inputs are
# listed (docs/reliability.md, "Fuzzing").
status=0
for target in fuzz_config fuzz_h5; do
  kind=${target#fuzz_}
  corpus=$build/fuzz-corpus/$kind artifacts=$build/fuzz-artifacts/$target
  mkdir -p "$corpus" "$artifacts"
  echo "== $target: $seconds s"
  "$build/bin/$target" "$corpus" "$seeds/$([ "$kind" = config ] && echo config || echo h5)" \
    -fork=1 -ignore_timeouts=1 -ignore_ooms=1 -ignore_crashes=1 \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 -artifact_prefix="$artifacts/" \
    2>&1 | grep -E '^#[0-9]+: (cov|DONE)|INFO: (exiting|log)|SUMMARY' | tail -n 5 || true
  for a in "$artifacts"/*; do
    [ -e "$a" ] || continue
    case $(basename "$a") in
      crash-* | leak-*) echo "$target: FAILED on $a"; status=1 ;;
      *) echo "$target: $a (a hang or out-of-memory in libhdf5; see docs/reliability.md)" ;;
    esac
  done
done
exit $status
