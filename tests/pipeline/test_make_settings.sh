#!/usr/bin/env bash
# Make follows the settings: each stage reruns when, and only when, the
# settings that decide its output (its sections of the scene, SET,
# SHEAR_SET, CG_SET) or its program change; outputs made before stamps are
# adopted; a setting refused by the scene stops make before any stage runs.
# Usage: test_make_settings.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1 build=$2
runs=$(mktemp -d /tmp/lsc_settings.XXXXXX)
trap 'rm -rf "$runs"' EXIT
cd "$src"
cp pipelines/tiny.toml "$runs/scene.toml"
out=$runs/AR1_mu0.4/seed1
mk() { make -f Makefile.runs --no-print-directory BUILD="$build" SCENE="$runs/scene.toml" RUNS="$runs" \
          ARS=1 MUS=0.4 SEEDS=1 THREADS=1 "$out/profiles.h5" "$@"; }
fail() { echo "FAIL: $*"; exit 1; }
# ran LOG STAGES...: exactly these stages ran (generate fill shear coarsegrain profiles).
ran() {
  local log=$1
  shift
  for t in generate fill shear coarsegrain profiles; do
    if [[ " $* " == *" $t "* ]]; then
      grep -q "lsc-$t " "$log" || { cat "$log"; fail "$log: lsc-$t did not rerun"; }
    else
      ! grep -q "lsc-$t " "$log" || { cat "$log"; fail "$log: lsc-$t reran"; }
    fi
  done
}
n=0
step() { n=$((n + 1)); mk "$@" > "$runs/make$n.log" 2>&1 || { cat "$runs/make$n.log"; fail "make $n failed"; }; }

step
ran "$runs/make1.log" generate fill shear coarsegrain profiles
mk -q || fail "not up to date after a run"
sleep 1.1
touch "$runs/scene.toml"
mk -q || fail "touching the scene (no change) makes the study out of date"

# An analysis setting, on the command line and in the scene: the analysis only.
step CG_SET="--set coarsegrain.cell_size=0.002"
ran "$runs/make$n.log" coarsegrain profiles
mk -q CG_SET="--set coarsegrain.cell_size=0.002" || fail "not up to date with the same CG_SET"
step
ran "$runs/make$n.log" coarsegrain profiles
sed -i 's/^window = \[0.1, 0.3\]/window = [0.15, 0.3]/' "$runs/scene.toml"
! mk -q || fail "make -q does not see a changed window"
step
ran "$runs/make$n.log" coarsegrain profiles
/usr/bin/python3 -c "import h5py,sys; a=h5py.File(sys.argv[1])['average'].attrs; sys.exit(0 if abs(a['window_begin']-0.15)<1e-12 else 1)" \
  "$out/fields.h5" || fail "the scene's new window was not applied"
step SET="--set profiles.column_width=0.012"
ran "$runs/make$n.log" profiles

# The shear's settings: the shear and what follows; the fill's: from the fill on.
step SHEAR_SET="--set shear.output_interval=0.025"
ran "$runs/make$n.log" shear coarsegrain profiles
sed -i 's/^youngs = 1e6/youngs = 2e6/' "$runs/scene.toml"
step SHEAR_SET="--set shear.output_interval=0.025"
ran "$runs/make$n.log" fill shear coarsegrain profiles
# The thread count decides nothing.
mk -q SHEAR_SET="--set shear.output_interval=0.025" THREADS=2 || fail "THREADS makes the study out of date"

# A shape's own flags (SET_AR<n>, SHEAR_SET_AR<n>) reach its cases only.
mk -q SHEAR_SET="--set shear.output_interval=0.025" SHEAR_SET_AR5="--set shear.output_interval=0.05" ||
  fail "SHEAR_SET_AR5 makes an AR 1 case out of date"
step SHEAR_SET="--set shear.output_interval=0.025" SHEAR_SET_AR1="--set shear.output_interval=0.05"
ran "$runs/make$n.log" shear coarsegrain profiles
grep -q "lsc-shear .*output_interval=0.025 .*output_interval=0.05" "$runs/make$n.log" ||
  { cat "$runs/make$n.log"; fail "SHEAR_SET_AR1 does not follow SHEAR_SET"; }
step SHEAR_SET="--set shear.output_interval=0.025" SHEAR_SET_AR1="--set shear.output_interval=0.05" \
  SET_AR1="--set fill.max_time=4"
ran "$runs/make$n.log" fill shear coarsegrain profiles
step SHEAR_SET="--set shear.output_interval=0.025"
ran "$runs/make$n.log" fill shear coarsegrain profiles
# make spec gives the rods (only) their 10 steps per contact and quarter-radius overlap.
make -n -f Makefile.runs --no-print-directory spec BUILD="$build" RUNS_SPEC="$runs/spec" > "$runs/spec.log" 2>&1 ||
  { cat "$runs/spec.log"; fail "make -n spec failed"; }
[[ $(grep "lsc-shear .*/AR5_mu" "$runs/spec.log" | grep -c "max_overlap=0.25 .*steps_per_contact=10") == 5 ]] ||
  { grep lsc-shear "$runs/spec.log"; fail "make spec: not every AR 5 shear takes 10 steps per contact"; }
! grep -E "lsc-[a-z]+ .*/AR1_mu" "$runs/spec.log" | grep -qE "steps_per_contact|max_overlap" ||
  fail "make spec: an AR 1 stage took the rods' flags"
# A user's SET_AR5 adds to the rods' flags, its analysis words reach the analysis stages.
make -n -f Makefile.runs --no-print-directory spec BUILD="$build" RUNS_SPEC="$runs/spec2" \
  SET_AR5="--set coarsegrain.cell_size=0.003" > "$runs/spec2.log" 2>&1 || { cat "$runs/spec2.log"; fail "make -n spec (2)"; }
[[ $(grep "lsc-fill .*/AR5_mu" "$runs/spec2.log" | grep -c "max_overlap=0.25 --set coarsegrain.cell_size=0.003") == 5 &&
   $(grep "lsc-coarsegrain .*/AR5_mu" "$runs/spec2.log" | grep -c "cell_size=0.003") == 5 ]] ||
  { grep -E "lsc-(fill|coarsegrain)" "$runs/spec2.log"; fail "make spec: SET_AR5 not added to the rods' flags"; }

# Outputs without stamps (made before them) are adopted, not remade.
rm "$out"/*.settings
step SHEAR_SET="--set shear.output_interval=0.025"
ran "$runs/make$n.log"
grep -q "made before settings stamps" "$runs/make$n.log" || fail "adoption not said"

# A changed program reruns its stage.
mkdir "$runs/bin"
cp "$build"/bin/lsc-* "$runs/bin/"
echo >> "$runs/bin/lsc-coarsegrain"  # other bytes, same program
step SHEAR_SET="--set shear.output_interval=0.025" BIN="$runs/bin"
ran "$runs/make$n.log" coarsegrain profiles

# A window outside the run is refused before anything runs.
if mk SHEAR_SET="--set shear.output_interval=0.025" SET="--set coarsegrain.window=[5,6]" > "$runs/bad.log" 2>&1; then
  fail "a window after the end of the run was accepted"
fi
grep -q "outside the run (0-0.3 s" "$runs/bad.log" || { cat "$runs/bad.log"; fail "no message naming the run's span"; }
ran "$runs/bad.log"

# The stamps know the case's shape (its default step, 10 steps per contact
# for rods, and the step's bound): a rod shear whose bound refuses that
# step stops make before any stage runs.
if make -f Makefile.runs --no-print-directory BUILD="$build" SCENE=pipelines/quick.toml RUNS="$runs/q5" ARS=5 \
  MUS=0.4 SEEDS=1 THREADS=1 SHEAR_SET="--set run.max_overlap=0.5" "$runs/q5/AR5_mu0.4/seed1/sheared.h5" \
  > "$runs/rods.log" 2>&1; then
  fail "a rod shear beyond its step bound was accepted"
fi
grep -q "exceeds the stability bound" "$runs/rods.log" || { cat "$runs/rods.log"; fail "no message naming the bound"; }
[ ! -e "$runs/q5/AR5_mu0.4/seed1/particles.h5" ] || fail "a stage ran before the refused shear's stamp"
make -n -f Makefile.runs --no-print-directory BUILD="$build" SCENE=pipelines/quick.toml RUNS="$runs/q5" ARS=5 \
  MUS=0.4 SEEDS=1 "$runs/q5/AR5_mu0.4/seed1/filled.h5" > "$runs/rods2.log" 2>&1 || { cat "$runs/rods2.log"; fail "make -n fill"; }
grep -q "run.steps_per_contact = 10" "$runs/q5/AR5_mu0.4/seed1/filled.h5.settings" ||
  fail "the rods' fill stamp does not hold their 10 steps per contact"
echo "1 passed, 0 failed"
