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
for t in lsc-plot lsc-report lsc-summary lsc-compare; do /usr/bin/python3 "$prefix/bin/$t" --help >/dev/null || fail "$t --help"; done
/usr/bin/python3 "$prefix/bin/lsc-report" --help | tr -d " \n" | grep -q "share/lsc/data/paper_targets.toml" ||
  fail "lsc-report does not default to the installed targets"
[ -f "$prefix/share/lsc/pipelines/lsc.toml" ] || fail "no scenes"
PYTHONPATH=$prefix/share/lsc/python /usr/bin/python3 -c "import lsc; lsc.read_state" || fail "module"
"$prefix/bin/lsc-generate" --config "$prefix/share/lsc/pipelines/tiny.toml" -o "$prefix/p.h5" || fail "run from the prefix"
echo "install: ok"
