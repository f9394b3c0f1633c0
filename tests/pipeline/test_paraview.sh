#!/usr/bin/env bash
# pipelines/paraview_state.py in Debian's ParaView (fetched and unpacked by
# scripts/paraview.sh, not installed): a tiny run through lsc-vtk, the state
# script under pvbatch and Xvfb on a rod run, and a screenshot that shows the cell (many
# colours, grey walls, not one flat background). If ParaView cannot be
# fetched this test fails and says why.
# Usage: test_paraview.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1 build=$2
work=$(mktemp -d /tmp/lsc_paraview.XXXXXX)
trap 'rm -rf "$work"' EXIT
cd "$src"
b=$build/bin
fail() { echo "FAIL: $*"; exit 1; }
# Rods: their band fit leaves rows undetermined (lsc-vtk drops them), which
# once put the band at y = -1e12 m and the picture out of view.
$b/lsc-generate --config pipelines/tiny.toml --count 30 --aspect-ratio 5 -o "$work/particles.h5" >/dev/null
$b/lsc-fill -q -i "$work/particles.h5" -o "$work/filled.h5" 2>/dev/null
$b/lsc-shear -q -i "$work/filled.h5" -o "$work/sheared.h5" --end-time 0.1 --set shear.output_interval=0.05
$b/lsc-coarsegrain --input "$work/sheared.h5" --output "$work/fields.h5" --window 0 0.1 >/dev/null
$b/lsc-vtk --input "$work/sheared.h5" --output-dir "$work/vtk" >/dev/null
$b/lsc-vtk --fields "$work/fields.h5" --output-dir "$work/vtk" >/dev/null

export LSC_PARAVIEW_DIR=${LSC_PARAVIEW_DIR:-$build/paraview}
shot() {  # $1 vtk folder, $2 png
  # Its own X server: Xvfb picks a free display and writes its number to
  # -displayfd once it accepts connections (under ctest -j other tests start
  # X servers too, and on a loaded machine xvfb-run's fixed start-up wait can
  # run out: "bad X server connection"). -noreset: by default the server
  # resets when its last client disconnects, and a connection made during
  # that reset fails the same way (pvbatch connects more than once). Three
  # tries.
  local try n xpid rc
  for try in 1 2 3; do
    : > "$work/display"
    Xvfb -displayfd 1 -screen 0 1280x1024x24 -nolisten tcp -noreset > "$work/display" 2> "$work/xvfb.log" &
    xpid=$!
    for _ in $(seq 300); do [ -s "$work/display" ] && break; kill -0 "$xpid" 2>/dev/null || break; sleep 0.2; done
    n=$(head -n 1 "$work/display")
    rc=1
    if [ -n "$n" ] && kill -0 "$xpid" 2>/dev/null; then
      if DISPLAY=":$n" scripts/paraview.sh pvbatch pipelines/paraview_state.py "$1" "$2" > "$work/pv.log" 2>&1; then
        rc=0
      fi
    else
      echo "Xvfb did not start" > "$work/pv.log"
    fi
    kill "$xpid" 2>/dev/null || true
    wait "$xpid" 2>/dev/null || true
    [ "$rc" = 0 ] && break
    [ "$try" = 3 ] && { cat "$work/pv.log" "$work/xvfb.log"; fail "pvbatch on the state script failed"; }
  done
  [ -s "$2" ] || fail "no screenshot"
}
shot "$work/vtk" "$work/shot.png"
# The same without the walls, to see that the walls are what is grey.
mkdir -p "$work/nowalls"
cp "$work"/vtk/particles* "$work"/vtk/fields* "$work"/vtk/band* "$work/nowalls/"
shot "$work/nowalls" "$work/nowalls.png"
/usr/bin/python3 - "$work/shot.png" "$work/nowalls.png" <<'PY' || fail "the screenshot does not show the cell"
import sys
import matplotlib.image as mpimg
import numpy as np
def stats(path):
    img = (mpimg.imread(path)[..., :3] * 255).astype(int)
    h, w, _ = img.shape
    colours = len(np.unique(img.reshape(-1, 3), axis=0))
    background = np.all(img == img[5, 5], axis=-1).mean()
    grey = (np.all(np.abs(img - img.mean(axis=-1, keepdims=True)) < 6, axis=-1) & (img.mean(axis=-1) > 60)).mean()
    return (w, h), colours, background, grey
size, colours, background, grey = stats(sys.argv[1])
_, _, _, grey_without = stats(sys.argv[2])
print(f"{colours} colours, background {background:.2f}, grey {grey:.3f} (without walls {grey_without:.3f})")
assert size == (1800, 700), size
assert colours > 200, "flat image"
assert 0.2 < background < 0.95, "blank or overfull"
assert grey > grey_without + 0.01, "the grey wall spheres are missing"
PY
echo "paraview state script: ok"
