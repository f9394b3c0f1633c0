#!/usr/bin/env bash
# Copies the small results of a paper study that Make has reported on
# (RUNS/report.md, as `make -f Makefile.runs paper` or its report target
# writes it) into DEST, the committed layout: report.md, report.html and
# figures/ (across cases) at the top, and per case AR<AR>_mu<mu>/ its
# summary.json and figures/ and per fill summary_seed<s>.json,
# profiles_seed<s>.h5 and timing_seed<s>/ (the stages' wall times). The
# report's links (case/figures/...) stay valid. DEST (a folder of its own,
# e.g. data/results/paper/dense_split) is replaced only once everything has
# been copied.
# Usage, from the repository root:
#   data/results/paper/collect.sh RUNS DEST
set -euo pipefail
runs=${1:?usage: collect.sh RUNS DEST} dest=${2:?usage: collect.sh RUNS DEST}
[ -f "$runs/report.md" ] || { echo "collect.sh: $runs/report.md: no report (make its report target first)" >&2; exit 1; }
mkdir -p "$(dirname "$dest")"
tmp=$(mktemp -d "$(dirname "$dest")/.collect.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
cp "$runs/report.md" "$runs/report.html" "$tmp/"
mkdir "$tmp/figures"
cp "$runs"/figures/*.png "$runs/figures/captions.json" "$tmp/figures/"
for d in "$runs"/AR*_mu*/; do
  c=$(basename "$d")
  [ -f "$d/summary.json" ] || continue
  mkdir -p "$tmp/$c/figures"
  cp "$d/summary.json" "$tmp/$c/"
  cp "$d"/figures/*.png "$d/figures/captions.json" "$tmp/$c/figures/"
  # The fills the case's summary combines (seed_list), not every folder.
  for s in $($py -c 'import json, sys; print(*json.load(open(sys.argv[1]))["seed_list"])' "$d/summary.json"); do
    f=${d}seed$s
    cp "$f/summary.json" "$tmp/$c/summary_seed$s.json"
    cp "$f/profiles.h5" "$tmp/$c/profiles_seed$s.h5"
    if [ -d "$f/timing" ]; then cp -r "$f/timing" "$tmp/$c/timing_seed$s"; fi
  done
done
rm -rf "$dest.old"
[ -d "$dest" ] && mv "$dest" "$dest.old"
mv "$tmp" "$dest"
trap - EXIT
rm -rf "$dest.old"
echo "collect.sh: $(ls -d "$dest"/AR*_mu* | wc -l) cases into $dest"
