#!/usr/bin/env bash
# The README's "One case by hand" block, pasted as it stands into a shell in
# a fresh folder (with build/ and pipelines/ as in the checkout): every
# stage runs and writes its file.
# Usage: test_readme.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1 build=$2
tmp=$(mktemp -d /tmp/lsc_readme.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
awk '/^## One case by hand/ { on = 1; next } on && /^```sh/ { code = 1; next } code && /^```/ { exit } code' \
  "$src/README.md" > "$tmp/block.sh"
[ "$(wc -l < "$tmp/block.sh")" -ge 6 ] || fail "no block under 'One case by hand' in the README"
ln -s "$build" "$tmp/build"
ln -s "$src/pipelines" "$tmp/pipelines"
(cd "$tmp" && bash -euo pipefail block.sh > log.txt 2>&1) || { tail -5 "$tmp/log.txt"; fail "the README's block failed"; }
for f in particles filled sheared fields profiles; do [ -s "$tmp/$f.h5" ] || fail "the block wrote no $f.h5"; done
[ -s "$tmp/summary.json" ] || fail "the block wrote no summary.json"
echo "readme: ok"
