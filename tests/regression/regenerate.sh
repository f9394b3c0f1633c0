#!/bin/bash
# regenerate.sh [BUILD]: rewrites the gold files of every case (cases) with
# the programs of BUILD (default: build), and their build's signature
# (BUILD.txt). Run it when a change is meant to alter results, and say in
# the commit which results changed and why.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "${1:-$here/../../build}" && pwd)
cxx=$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$build/CMakeCache.txt")
native=$(sed -n 's/^LSC_NATIVE:BOOL=//p' "$build/CMakeCache.txt")
grep -v '^#' "$here/cases" | while read -r name ar mu set; do
  rm -rf "$here/$name"
  # shellcheck disable=SC2086
  "$here/run_case.sh" "$build/bin" "$here/$name" "$ar" "$mu" $set
done
"$here/signature.sh" "$cxx" "$native" > "$here/BUILD.txt"
echo "regenerated the gold files in $here for $(tr '\n' ' ' < "$here/BUILD.txt")"
