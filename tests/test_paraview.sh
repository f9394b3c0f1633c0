#!/usr/bin/env bash
# pipelines/paraview_state.py in Debian's ParaView (fetched and unpacked by
# scripts/paraview.sh, not installed): a tiny run through lsc-vtk, the state
# script under pvbatch and Xvfb, and a screenshot that shows the cell (many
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
$b/lsc-generate --config pipelines/tiny.toml --count 30 -o "$work/particles.h5" >/dev/null
$b/lsc-fill -q -i "$work/particles.h5" -o "$work/filled.h5" 2>/dev/null
$b/lsc-shear -q -i "$work/filled.h5" -o "$work/sheared.h5" --end-time 0.1 --set shear.output_interval=0.05
$b/lsc-coarsegrain --input "$work/sheared.h5" --output "$work/fields.h5" --window 0 0.1 >/dev/null
$b/lsc-vtk --input "$work/sheared.h5" --output-dir "$work/vtk" >/dev/null
$b/lsc-vtk --fields "$work/fields.h5" --output-dir "$work/vtk" >/dev/null

export LSC_PARAVIEW_DIR=${LSC_PARAVIEW_DIR:-$build/paraview}
xvfb-run -a scripts/paraview.sh pvbatch pipelines/paraview_state.py "$work/vtk" "$work/shot.png" \
  > "$work/pv.log" 2>&1 || { cat "$work/pv.log"; fail "pvbatch on the state script failed"; }
[ -s "$work/shot.png" ] || fail "no screenshot"
/usr/bin/python3 - "$work/shot.png" <<'PY' || fail "the screenshot does not show the cell"
import sys
import matplotlib.image as mpimg
import numpy as np
img = (mpimg.imread(sys.argv[1])[..., :3] * 255).astype(int)
h, w, _ = img.shape
assert (w, h) == (1800, 700), (w, h)
colours = np.unique(img.reshape(-1, 3), axis=0)
background = np.all(img == img[5, 5], axis=-1).mean()
grey = np.all(np.abs(img - img.mean(axis=-1, keepdims=True)) < 6, axis=-1) & (img.mean(axis=-1) > 60)
print(f"{len(colours)} colours, background {background:.2f}, grey {grey.mean():.3f}")
assert len(colours) > 200, "flat image"
assert 0.2 < background < 0.95, "blank or overfull"
assert grey.mean() > 0.01, "no grey wall spheres"
PY
echo "paraview state script: ok"
