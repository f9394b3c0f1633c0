#!/usr/bin/env bash
# A tiny study through Makefile.runs: every file of both cases (two seeds of
# one) exists and is a valid lsc HDF5 file of the right kind, each case has a
# summary.json across its seeds, touching an upstream file reruns only the
# stages that depend on it, the report lists both cases and the claims, and
# SEEDS_<case> leaves a fill out of one case.
# Usage: test_study.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1 build=$2
runs=$(mktemp -d /tmp/lsc_study.XXXXXX)
trap 'rm -rf "$runs"' EXIT
cd "$src"
# LAUNCH: a stub batch launcher (like srun -n1 -c1) that records each call and runs it.
cat > "$runs/srun" <<'SH'
#!/bin/sh
while [ $# -gt 0 ] && [ "${1#-}" != "$1" ]; do shift; done
echo "$*" >> "$(dirname "$0")/launch.log"
exec "$@"
SH
chmod +x "$runs/srun"
mk() { make -f Makefile.runs --no-print-directory BUILD="$build" SCENE=pipelines/tiny.toml RUNS="$runs" \
          ARS=1 MUS="0.1 0.4" SEEDS="$seeds" THREADS=1 LAUNCH="$runs/srun -n1 -c1" "$runs/report.html" "$@"; }
seeds="1 2"
fail() { echo "FAIL: $*"; exit 1; }

mk -j2 > "$runs/make1.log" 2>&1 || { cat "$runs/make1.log"; fail "the study did not run"; }

for c in AR1_mu0.1 AR1_mu0.4; do
  for s in 1 2; do
    d=$runs/$c/seed$s
    for f in particles:particles filled:state sheared:snapshots fields:fields profiles:profiles; do
      file=$d/${f%%:*}.h5 kind=${f##*:}
      [ -s "$file" ] || fail "$file missing"
      /usr/bin/python3 -c "import h5py,sys; f=h5py.File(sys.argv[1],'r'); k=f.attrs['kind']; k=k.decode() if isinstance(k,bytes) else k; sys.exit(0 if k==sys.argv[2] and f.attrs['schema_version']==2 else 1)" \
        "$file" "$kind" || fail "$file is not a valid '$kind' file"
    done
    [ -s "$d/summary.json" ] || fail "$d/summary.json missing"
    for t in generate fill shear coarsegrain profiles; do [ -s "$d/timing/$t" ] || fail "no timing of $t for $d"; done
  done
  # The two fills differ (seeds), and the case's summary combines both.
  ! cmp -s "$runs/$c/seed1/particles.h5" "$runs/$c/seed2/particles.h5" || fail "$c: the seeds made the same particles"
  /usr/bin/python3 - "$runs/$c" <<'PY' || fail "$c/summary.json does not combine its seeds"
import json, sys, math
d = sys.argv[1]
s1, s2, c = (json.load(open(f"{d}/{p}")) for p in ("seed1/summary.json", "seed2/summary.json", "summary.json"))
assert c["seeds"] == 2 and c["seed_list"] == [1, 2], c.get("seed_list")
assert abs(c["p_A"] - (s1["p_A"] + s2["p_A"]) / 2) <= 1e-9 * abs(c["p_A"])
# The between-seed term alone is |m1 - m2| / 2; the total is at least that.
assert abs(c["p_A_se_between"] - abs(s1["p_A"] - s2["p_A"]) / 2) <= 1e-9 * abs(c["p_A"])
assert c["p_A_se"] >= c["p_A_se_between"]
for k in ("delta_p", "delta_p_se", "phi_A", "phi_B_se", "band_width", "window", "steady_from", "friction", "aspect_ratio"):
    assert k in c, k
PY
  n=$(ls "$runs/$c/figures"/*.png | wc -l)
  [ "$n" -ge 5 ] || fail "$c has only $n figures"
  [ -s "$runs/$c/figures/captions.json" ] || fail "$c has no figure captions"
  ! ls "$runs/$c/figures" | grep -q "AR5" || fail "$c has a placeholder figure for AR 5"
  [ -s "$runs/$c/timing/plot" ] || fail "no timing of plot for $c"
done
# Every heavy stage of every case and seed went through LAUNCH, and nothing else.
for c in AR1_mu0.1 AR1_mu0.4; do
  for s in 1 2; do
    for t in fill shear coarsegrain profiles; do
      grep -q "lsc-$t .*$c/seed$s/" "$runs/launch.log" || fail "lsc-$t of $c/seed$s did not go through LAUNCH"
    done
  done
done
[ "$(wc -l < "$runs/launch.log")" -eq 16 ] || fail "LAUNCH ran $(wc -l < "$runs/launch.log") commands, expected 16"
grep -q "AR1_mu0.1" "$runs/report.md" && grep -q "AR1_mu0.4" "$runs/report.md" || fail "report.md lacks a case"
grep -q "AR1_mu0.1" "$runs/report.html" && grep -q "AR1_mu0.4" "$runs/report.html" || fail "report.html lacks a case"
grep -q "## Claims of the paper" "$runs/report.md" || fail "report.md has no claims table"
# The friction section's trends against mu, from the cases' summaries (two mu here).
[ -s "$runs/figures/trends_vs_mu.png" ] || fail "no trends_vs_mu figure across the two mu"
grep -q '"trends_vs_mu": "Against μ' "$runs/figures/captions.json" || fail "trends_vs_mu has no caption"
grep -q "AR 1: pressure uniform in y" "$runs/report.md" || fail "the AR 1 claim is missing"
grep -q "AR 5: P_A > P_B.*no AR 5 case.*not tested" "$runs/report.md" || fail "an untestable claim is not marked"

# Nothing to do on a second run.
mk -q || fail "an up-to-date study is not up to date"

# Touch the fields of one case: only its profiles, figures and the report rerun.
sleep 1.1
before_shear=$(stat -c %Y "$runs/AR1_mu0.1/seed1/sheared.h5")
before_other=$(stat -c %Y "$runs/AR1_mu0.4/seed1/profiles.h5")
before_prof=$(stat -c %Y "$runs/AR1_mu0.1/seed1/profiles.h5")
touch "$runs/AR1_mu0.1/seed1/fields.h5"
mk > "$runs/make2.log" 2>&1 || { cat "$runs/make2.log"; fail "rerun failed"; }
grep -q "lsc-profiles.*AR1_mu0.1" "$runs/make2.log" || fail "profiles of the touched case did not rerun"
! grep -q "lsc-profiles.*AR1_mu0.1/seed2" "$runs/make2.log" || fail "the other seed of the touched case reran"
! grep -q "lsc-shear\|lsc-fill\|lsc-generate\|lsc-coarsegrain" "$runs/make2.log" || fail "upstream stages reran"
! grep -q "lsc-profiles.*AR1_mu0.4" "$runs/make2.log" || fail "the other case reran"
[ "$(stat -c %Y "$runs/AR1_mu0.1/seed1/sheared.h5")" = "$before_shear" ] || fail "sheared.h5 was rewritten"
[ "$(stat -c %Y "$runs/AR1_mu0.4/seed1/profiles.h5")" = "$before_other" ] || fail "the other case's profiles were rewritten"
[ "$(stat -c %Y "$runs/AR1_mu0.1/seed1/profiles.h5")" != "$before_prof" ] || fail "profiles.h5 was not remade"

# Deleting one file reruns that stage alone (and what depends on it).
rm "$runs/AR1_mu0.4/seed1/fields.h5"
mk > "$runs/make3.log" 2>&1 || { cat "$runs/make3.log"; fail "rerun after delete failed"; }
grep -q "lsc-coarsegrain.*AR1_mu0.4" "$runs/make3.log" || fail "the deleted stage did not rerun"
! grep -q "lsc-shear\|lsc-fill" "$runs/make3.log" || fail "upstream stages reran after a delete"

# SEEDS_<case> gives one case fewer fills: without seed 2 of AR1_mu0.4 the
# study remakes it, with SEEDS_AR1_mu0.4=1 the case's summary uses seed 1 alone.
rm -rf "$runs/AR1_mu0.4/seed2"
mk -n > "$runs/make4.log" 2>&1 || fail "make -n failed"
grep -q "lsc-generate.*AR1_mu0.4/seed2" "$runs/make4.log" || fail "a missing fill is not remade"
touch "$runs/AR1_mu0.4/seed1/profiles.h5"
mk -n SEEDS_AR1_mu0.4=1 > "$runs/make5.log" 2>&1 || fail "make -n SEEDS_AR1_mu0.4=1 failed"
! grep -q "AR1_mu0.4/seed2" "$runs/make5.log" || fail "SEEDS_AR1_mu0.4=1 still makes seed 2"
grep -q "lsc-summary -o $runs/AR1_mu0.4/summary.json $runs/AR1_mu0.4/seed1/summary.json\$" "$runs/make5.log" ||
  fail "the summary of AR1_mu0.4 does not use seed 1 alone"
# One fill outside SEEDS, asked for by its profiles.h5 alone: make keeps
# its upstream stage files (none is an intermediate file deleted at the end).
mk_one() { make -f Makefile.runs --no-print-directory BUILD="$build" SCENE=pipelines/tiny.toml RUNS="$runs" \
             ARS=1 MUS=0.1 SEEDS=1 THREADS=1 "$@"; }
mk_one "$runs/AR1_mu0.1/seed3/profiles.h5" > "$runs/make6.log" 2>&1 || { cat "$runs/make6.log"; fail "one fill"; }
for f in particles filled sheared fields profiles; do
  [ -f "$runs/AR1_mu0.1/seed3/$f.h5" ] || fail "make deleted seed3/$f.h5 after making seed3/profiles.h5"
done
echo "1 passed, 0 failed"
