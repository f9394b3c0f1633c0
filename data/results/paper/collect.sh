#!/usr/bin/env bash
# Copies the small results of a paper study that Make has reported on
# (RUNS/report.md, as `make -f Makefile.runs paper` or its report target
# writes it) into DEST, the committed layout: report.md, report.html and
# figures/ (across cases) at the top, and per case the report lists,
# AR<AR>_mu<mu>/, its summary.json and figures/ and, for the fills that
# summary combines
# (seed_list), summary_seed<s>.json, profiles_seed<s>.h5 and timing_seed<s>/
# (the stages' wall times); band_height.md (band_height.py) at the top. The
# report's links (case/figures/...) stay valid. DEST is a folder of its own
# (data/results/paper/dense_split), replaced only once everything has been
# copied; whatever else it held is gone then (write comparisons and other
# additions after collecting).
# Usage, from the repository root:
#   data/results/paper/collect.sh RUNS DEST
set -euo pipefail
usage="usage: collect.sh RUNS DEST"
runs=${1:?$usage} dest=${2:?$usage}
runs=${runs%/} dest=${dest%/}
py=${PYTHON:-/usr/bin/python3}
die() { echo "collect.sh: $*" >&2; exit 1; }
[ -f "$runs/report.md" ] || die "$runs/report.md: no report (make its report target first)"
r=$(realpath -m "$runs") d=$(realpath -m "$dest")
[[ $d != "$r" && $d != "$r"/* && $r != "$d"/* ]] || die "DEST $dest and RUNS $runs must not contain each other"
[ ! -e "$dest.old" ] || die "$dest.old exists (left by an interrupted run?): restore or remove it first"
mkdir -p "$(dirname "$dest")"
tmp=$(mktemp -d "$(dirname "$dest")/.collect.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
chmod 755 "$tmp"
cp "$runs/report.md" "$runs/report.html" "$tmp/"
mkdir "$tmp/figures"
cp "$runs"/figures/*.png "$runs/figures/captions.json" "$tmp/figures/"
# The cases the report lists (its table "Numbers per case"), not every
# case folder that RUNS happens to hold.
# (The wall-time table lists them again: each once.)
cases=$(grep -oE '^\| AR[0-9]+_mu[0-9.]+ \|' "$runs/report.md" | tr -d '| ' | awk '!seen[$0]++' || true)
[ -n "$cases" ] || die "$runs/report.md lists no case"
n=0
for name in $cases; do
  c=$runs/$name
  [ -f "$c/summary.json" ] || die "$c/summary.json: missing (the report lists $name)"
  mkdir -p "$tmp/$name/figures"
  cp "$c/summary.json" "$tmp/$name/"
  cp "$c"/figures/*.png "$c/figures/captions.json" "$tmp/$name/figures/"
  seeds=$("$py" -c 'import json, sys; print(*json.load(open(sys.argv[1]))["seed_list"])' "$c/summary.json")
  [ -n "$seeds" ] || die "$c/summary.json: no seed_list"
  for s in $seeds; do
    cp "$c/seed$s/summary.json" "$tmp/$name/summary_seed$s.json"
    cp "$c/seed$s/profiles.h5" "$tmp/$name/profiles_seed$s.h5"
    if [ -d "$c/seed$s/timing" ]; then cp -r "$c/seed$s/timing" "$tmp/$name/timing_seed$s"; fi
  done
  n=$((n + 1))
done
"$py" "$(dirname "$0")/band_height.py" "$tmp" > "$tmp/band_height.md"
if [ -d "$dest" ]; then mv "$dest" "$dest.old"; fi
mv "$tmp" "$dest"
trap - EXIT
rm -rf "$dest.old"
echo "collect.sh: $n cases into $dest"
