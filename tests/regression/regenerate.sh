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
build_type=$(sed -n 's/^CMAKE_BUILD_TYPE:STRING=//p' "$build/CMakeCache.txt")
cgal=$(ls "$build"/libcommon/liblscvoronoi.a > /dev/null 2>&1 && echo ON || echo OFF)  # (the library CGAL builds)
# Into a temporary folder first, so that a failure leaves the gold files as they were.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
grep -v '^#' "$here/cases" | while read -r name ar mu set; do
  # shellcheck disable=SC2086
  "$here/run_case.sh" "$build/bin" "$tmp/$name" "$ar" "$mu" $set
done
grep -v '^#' "$here/cases" | while read -r name _; do
  rm -rf "$here/$name"
  mv "$tmp/$name" "$here/$name"
done
"$here/signature.sh" "$cxx" "$native" "$build_type" "$cgal" > "$here/BUILD.txt"
echo "regenerated the gold files in $here for $(tr '\n' ' ' < "$here/BUILD.txt")"
