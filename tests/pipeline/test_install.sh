#!/usr/bin/env bash
# cmake --install into a fresh prefix: every program is there and runs from
# there (the Python tools find the reader module and the paper's targets in
# PREFIX/share/lsc), with the scenes.
# Usage: test_install.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1 build=$2
prefix=$(mktemp -d /tmp/lsc_install.XXXXXX)
trap 'rm -rf "$prefix"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
cmake --install "$build" --prefix "$prefix" >/dev/null || fail "cmake --install failed"
for t in lsc-generate lsc-fill lsc-shear lsc-coarsegrain lsc-profiles lsc-validate lsc-dump lsc-import; do
  "$prefix/bin/$t" --help >/dev/null || fail "$t --help"
done
for t in lsc-vtk lsc-render; do
  [ ! -x "$build/bin/$t" ] || "$prefix/bin/$t" --help >/dev/null || fail "$t --help"
done
cd "$prefix"  # away from the source tree
for t in lsc-plot lsc-report lsc-summary lsc-compare lsc-shapes; do /usr/bin/python3 "$prefix/bin/$t" --help >/dev/null || fail "$t --help"; done
/usr/bin/python3 "$prefix/bin/lsc-report" --help | tr -d " \n" | grep -q "share/lsc/data/paper_targets.toml" ||
  fail "lsc-report does not default to the installed targets"
[ -f "$prefix/share/lsc/pipelines/lsc.toml" ] || fail "no scenes"
PYTHONPATH=$prefix/share/lsc/python /usr/bin/python3 -c "import lsc; lsc.read_state" || fail "module"
"$prefix/bin/lsc-generate" --config "$prefix/share/lsc/pipelines/tiny.toml" -o "$prefix/p.h5" || fail "run from the prefix"
# The study from the install, away from the tree, with make alone: the
# programs of PREFIX/bin, the scenes of PREFIX/share/lsc, and never apt-get,
# sudo or cmake (shims that fail loudly stand in for them on PATH).
shims=$prefix/shims
mkdir -p "$shims"
for t in apt-get sudo cmake; do printf '#!/bin/sh\necho "%s called" >> %s/called\nexit 1\n' "$t" "$shims" > "$shims/$t"; chmod +x "$shims/$t"; done
mk="make -f $prefix/share/lsc/Makefile.runs --no-print-directory RUNS=$prefix/runs THREADS=1"
PATH=$shims:$PATH $mk -n case AR=1 MU=0.4 > "$prefix/dry.txt" || fail "make -n case from the install"
grep -q "^$prefix/share/lsc/pipelines/timed.sh .* $prefix/bin/lsc-generate --config $prefix/share/lsc/pipelines/lsc.toml" "$prefix/dry.txt" ||
  fail "the install's make does not run the install's programs and scenes: $(head -3 "$prefix/dry.txt")"
PATH=$shims:$PATH $mk "$prefix/runs/AR1_mu0.4/seed1/profiles.h5" SCENE="$prefix/share/lsc/pipelines/tiny.toml" \
  > "$prefix/make.log" 2>&1 || { tail -5 "$prefix/make.log"; fail "a fill through the install's Makefile.runs"; }
[ -f "$prefix/runs/AR1_mu0.4/seed1/summary.json" ] || fail "no summary from the install's make"
[ ! -f "$shims/called" ] || fail "the study targets called $(cat "$shims/called")"
PATH=$shims:$PATH $mk build > /dev/null 2>&1 && fail "make build in an install did something"
# A tree without built programs: the study targets say how to get them.
if make -f "$src/Makefile.runs" --no-print-directory quick BIN="$prefix/none" > "$prefix/none.txt" 2>&1; then
  fail "ran without programs"
fi
grep -q "no lsc programs in $prefix/none: build them with 'make -f Makefile.runs build'" "$prefix/none.txt" ||
  fail "no hint to build: $(cat "$prefix/none.txt")"
echo "install: ok"
