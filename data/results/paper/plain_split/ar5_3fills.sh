#!/usr/bin/env bash
# The AR 5 cases with the fills of ar5/ (their committed profiles_seedN.h5
# and summary_seedN.json) and every newer fill finished under NEW (default
# runs/paper: <case>/seed<s>/profiles.h5 + summary.json), combined per case
# by lsc-summary, plotted by lsc-plot and reported by lsc-report into OUT
# (default runs/paper_ar5_3fills). With DEST (data/results/paper/plain_split/ar5_3fills
# for the committed results), the small results are copied there: the
# report, its figures (PNG), and for each case with newer fills its
# summary, figures and those fills' summaries, profiles and stage times.
# Usage, from the repository root:
#   data/results/paper/plain_split/ar5_3fills.sh [NEW] [OUT] [DEST]
set -euo pipefail
new=${1:-runs/paper} out=${2:-runs/paper_ar5_3fills} dest=${3:-}
py=/usr/bin/python3
rm -rf "$out"
mkdir -p "$out"
cases=()
for mu in 0.01 0.1 0.2 0.4 0.8; do
  c=AR5_mu$mu
  cases+=("$c")
  for f in data/results/paper/plain_split/ar5/$c/summary_seed*.json; do
    s=$(basename "$f" .json)
    s=${s#summary_seed}
    mkdir -p "$out/$c/seed$s"
    cp "$f" "$out/$c/seed$s/summary.json"
    cp "data/results/paper/plain_split/ar5/$c/profiles_seed$s.h5" "$out/$c/seed$s/profiles.h5"
  done
  for d in "$new/$c"/seed*; do
    [ -f "$d/summary.json" ] && [ -f "$d/profiles.h5" ] || continue
    mkdir -p "$out/$c/$(basename "$d")"
    cp "$d/summary.json" "$d/profiles.h5" "$out/$c/$(basename "$d")/"
    [ -d "$d/timing" ] && cp -r "$d/timing" "$out/$c/$(basename "$d")/"
  done
  $py tools/lsc-summary -o "$out/$c/summary.json" "$out/$c"/seed*/summary.json
  mkdir -p "$out/$c/figures"
  $py tools/lsc-plot "$out/$c"/seed*/profiles.h5 -o "$out/$c/figures" > /dev/null
done
firsts=()
for c in "${cases[@]}"; do firsts+=("$(ls -d "$out/$c"/seed* | head -1)/profiles.h5"); done
mkdir -p "$out/figures"
$py tools/lsc-plot "${firsts[@]}" -o "$out/figures" > /dev/null
$py tools/lsc-report "$out" "${cases[@]}" --scene pipelines/paper.toml
[ -n "$dest" ] || exit 0
for c in "${cases[@]}"; do
  fills=()
  for d in "$out/$c"/seed*; do
    s=${d##*/seed}
    [ -f "data/results/paper/plain_split/ar5/$c/summary_seed$s.json" ] || fills+=("$s")
  done
  [ ${#fills[@]} -gt 0 ] || continue
  rm -rf "${dest:?}/$c"
  mkdir -p "$dest/$c/figures"
  cp "$out/$c/summary.json" "$dest/$c/"
  cp "$out/$c"/figures/*.png "$out/$c/figures/captions.json" "$dest/$c/figures/"
  for s in "${fills[@]}"; do
    cp "$out/$c/seed$s/summary.json" "$dest/$c/summary_seed$s.json"
    cp "$out/$c/seed$s/profiles.h5" "$dest/$c/profiles_seed$s.h5"
    [ -d "$out/$c/seed$s/timing" ] && cp -r "$out/$c/seed$s/timing" "$dest/$c/timing_seed$s"
  done
done
rm -rf "$dest/figures"
mkdir -p "$dest/figures"
cp "$out"/figures/*.png "$out/figures/captions.json" "$dest/figures/"
cp "$out/report.md" "$out/report.html" "$dest/"
