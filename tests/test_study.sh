#!/usr/bin/env bash
# A tiny study through Makefile.runs: every file of both cases exists and is
# a valid lsc HDF5 file of the right kind, touching an upstream file reruns
# only the stages that depend on it, and the report lists both cases.
# Usage: test_study.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1 build=$2
runs=$(mktemp -d /tmp/lsc_study.XXXXXX)
trap 'rm -rf "$runs"' EXIT
cd "$src"
mk() { make -f Makefile.runs --no-print-directory BUILD="$build" SCENE=pipelines/tiny.toml RUNS="$runs" \
          ARS=1 MUS="0.1 0.4" THREADS=1 "$runs/report.html" "$@"; }
fail() { echo "FAIL: $*"; exit 1; }

mk -j2 > "$runs/make1.log" 2>&1 || { cat "$runs/make1.log"; fail "the study did not run"; }

for c in AR1_mu0.1 AR1_mu0.4; do
  for f in particles:particles filled:state sheared:snapshots fields:fields profiles:profiles; do
    file=$runs/$c/${f%%:*}.h5 kind=${f##*:}
    [ -s "$file" ] || fail "$file missing"
    /usr/bin/python3 -c "import h5py,sys; f=h5py.File(sys.argv[1],'r'); k=f.attrs['kind']; k=k.decode() if isinstance(k,bytes) else k; sys.exit(0 if k==sys.argv[2] and f.attrs['schema_version']==1 else 1)" \
      "$file" "$kind" || fail "$file is not a valid '$kind' file"
  done
  n=$(ls "$runs/$c/figures"/*.png | wc -l)
  [ "$n" -ge 5 ] || fail "$c has only $n figures"
  for s in generate fill shear coarsegrain profiles plot; do [ -s "$runs/$c/timing/$s" ] || fail "no timing of $s for $c"; done
done
grep -q "AR1_mu0.1" "$runs/report.md" && grep -q "AR1_mu0.4" "$runs/report.md" || fail "report.md lacks a case"
grep -q "AR1_mu0.1" "$runs/report.html" && grep -q "AR1_mu0.4" "$runs/report.html" || fail "report.html lacks a case"

# Nothing to do on a second run.
mk -q || fail "an up-to-date study is not up to date"

# Touch the fields of one case: only its profiles, figures and the report rerun.
sleep 1.1
before_shear=$(stat -c %Y "$runs/AR1_mu0.1/sheared.h5")
before_other=$(stat -c %Y "$runs/AR1_mu0.4/profiles.h5")
before_prof=$(stat -c %Y "$runs/AR1_mu0.1/profiles.h5")
touch "$runs/AR1_mu0.1/fields.h5"
mk > "$runs/make2.log" 2>&1 || { cat "$runs/make2.log"; fail "rerun failed"; }
grep -q "lsc-profiles.*AR1_mu0.1" "$runs/make2.log" || fail "profiles of the touched case did not rerun"
! grep -q "lsc-shear\|lsc-fill\|lsc-generate\|lsc-coarsegrain" "$runs/make2.log" || fail "upstream stages reran"
! grep -q "lsc-profiles.*AR1_mu0.4" "$runs/make2.log" || fail "the other case reran"
[ "$(stat -c %Y "$runs/AR1_mu0.1/sheared.h5")" = "$before_shear" ] || fail "sheared.h5 was rewritten"
[ "$(stat -c %Y "$runs/AR1_mu0.4/profiles.h5")" = "$before_other" ] || fail "the other case's profiles were rewritten"
[ "$(stat -c %Y "$runs/AR1_mu0.1/profiles.h5")" != "$before_prof" ] || fail "profiles.h5 was not remade"

# Deleting one file reruns that stage alone (and what depends on it).
rm "$runs/AR1_mu0.4/fields.h5"
mk > "$runs/make3.log" 2>&1 || { cat "$runs/make3.log"; fail "rerun after delete failed"; }
grep -q "lsc-coarsegrain.*AR1_mu0.4" "$runs/make3.log" || fail "the deleted stage did not rerun"
! grep -q "lsc-shear\|lsc-fill" "$runs/make3.log" || fail "upstream stages reran after a delete"
echo "1 passed, 0 failed"
