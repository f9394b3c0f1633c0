#!/usr/bin/env bash
# Runs Debian's ParaView (pvbatch, pvpython or paraview) without installing
# it: python3-paraview conflicts with the python3-vtk9 that libvtk9-dev needs,
# so the packages are fetched with `apt-get download` and unpacked with
# `dpkg -x` into a private folder, with the libraries they need that are not
# installed (their Depends, and theirs, as far as something is missing).
#   scripts/paraview.sh pvbatch pipelines/paraview_state.py VTK_DIR shot.png
#   scripts/paraview.sh paraview --script=pipelines/paraview_state.py
# Folder: $LSC_PARAVIEW_DIR (default ~/.cache/lsc/paraview). Without an X
# display, put xvfb-run -a in front. Exits 3 with the reason if the
# packages cannot be fetched or ParaView's Python cannot start.
set -euo pipefail
[ $# -ge 1 ] || { echo "usage: scripts/paraview.sh pvbatch|pvpython|paraview [ARGS...]" >&2; exit 2; }
dir=${LSC_PARAVIEW_DIR:-$HOME/.cache/lsc/paraview}
root=$dir/root

installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }
# A real package (not a virtual one) that apt can fetch.
fetchable() { [ -n "$(apt-cache show --no-all-versions "$1" 2>/dev/null | head -n1)" ]; }
# ParaView Web (python3-paraview's autobahn and twisted) is not needed here.
skip=" python3-autobahn python3-twisted "
# First alternative of each Depends of package $1, without versions.
depends() {
  apt-cache show --no-all-versions "$1" 2>/dev/null | sed -n 's/^Depends: //p' | tr ',' '\n' |
    sed -E 's/\|.*//; s/\(.*\)//; s/:any//; s/[[:space:]]//g' | grep -v '^$' || true
}

if [ ! -f "$dir/complete" ]; then
  rm -rf "$root" "$dir/debs"
  mkdir -p "$dir/debs"
  # A fresh machine may have no package lists yet.
  fetchable paraview || apt-get update -qq >/dev/null 2>&1 || true
  want=(paraview python3-paraview)
  level=("${want[@]}")
  for _ in 1 2 3 4 5 6 7 8; do  # until nothing new is missing
    [ ${#level[@]} -gt 0 ] || break
    next=()
    for p in "${level[@]}"; do
      for d in $(depends "$p"); do
        [[ " ${want[*]} $skip " == *" $d "* ]] && continue
        installed "$d" || ! fetchable "$d" || { want+=("$d"); next+=("$d"); }
      done
    done
    level=("${next[@]+"${next[@]}"}")
  done
  echo "paraview.sh: fetching ${want[*]} into $dir" >&2
  (cd "$dir/debs" && apt-get download "${want[@]}" >/dev/null 2>"$dir/download.log") || {
    echo "paraview.sh: apt-get download failed: $(grep -m1 -E '^E:' "$dir/download.log" || tail -n1 "$dir/download.log")" >&2
    exit 3
  }
  for deb in "$dir"/debs/*.deb; do dpkg -x "$deb" "$root"; done
  touch "$dir/complete"
fi

libs=$(find "$root" -name '*.so*' -printf '%h\n' | sort -u | tr '\n' ':')
export LD_LIBRARY_PATH=${libs}${LD_LIBRARY_PATH:-}
export PYTHONPATH=$root/usr/lib/python3/dist-packages${PYTHONPATH:+:$PYTHONPATH}
export QT_PLUGIN_PATH=$root/usr/lib/$(gcc -print-multiarch 2>/dev/null || echo x86_64-linux-gnu)/qt5/plugins
if ! "$root/usr/bin/pvpython" -c "import paraview.simple" >/dev/null 2>"$dir/check.log"; then
  echo "paraview.sh: ParaView's Python does not start from $root: $(tail -n1 "$dir/check.log")" >&2
  exit 3
fi
tool=$1
shift
exec "$root/usr/bin/$tool" "$@"
