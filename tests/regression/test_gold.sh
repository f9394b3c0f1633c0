#!/bin/bash
# test_gold.sh BIN CXX NATIVE BUILD_TYPE CGAL: runs every gold case (cases) with the
# programs in BIN and compares each stage's file with the gold file.
# A build of the gold's signature (BUILD.txt) must give them bit for bit;
# another build (another compiler or CPU type) gives other last bits, which
# the chaotic fill and shear grow, so there only the layout of every file
# and its /config, and the generated particles (within 1e-12), are
# compared, and the test reports itself skipped (exit 77).
set -euo pipefail
bin=$1
shift
sig=("$@")  # CXX NATIVE BUILD_TYPE CGAL (signature.sh)
here=$(cd "$(dirname "$0")" && pwd)
# (the input paths profiles.h5 records are how it was made, not what)
same="/usr/bin/python3 $here/../../scripts/h5same.py --ignore fields_file --ignore snapshots_file"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
if [ "$("$here/signature.sh" "${sig[@]}")" = "$(cat "$here/BUILD.txt")" ]; then exact=1; else exact=0; fi
fail=0
while read -r name ar mu set; do
  # shellcheck disable=SC2086
  "$here/run_case.sh" "$bin" "$tmp/$name" "$ar" "$mu" $set
  for f in particles filled sheared fields profiles; do
    if [ $exact = 1 ]; then
      $same "$here/$name/$f.h5" "$tmp/$name/$f.h5" > "$tmp/diff" || { echo "FAIL $name/$f.h5:"; head -20 "$tmp/diff"; fail=1; }
    else
      $same --structure "$here/$name/$f.h5" "$tmp/$name/$f.h5" > "$tmp/diff" || { echo "FAIL $name/$f.h5 (layout):"; head -20 "$tmp/diff"; fail=1; }
      if [ $f = particles ]; then
        $same --rtol 1e-12 "$here/$name/$f.h5" "$tmp/$name/$f.h5" > "$tmp/diff" || { echo "FAIL $name/$f.h5:"; head "$tmp/diff"; fail=1; }
      fi
    fi
  done
done < <(grep -v '^#' "$here/cases")
[ $fail = 0 ] || { echo "the outputs differ from the gold files (tests/regression/README.md)"; exit 1; }
if [ $exact = 0 ]; then
  echo "SKIPPED the bit comparison: this build ($("$here/signature.sh" "${sig[@]}" | tr '\n' ' ')) is not the gold's ($(tr '\n' ' ' < "$here/BUILD.txt")); layouts, /config and particles agree"
  exit 77
fi
echo "every stage's file of every case equals its gold file, bit for bit"
