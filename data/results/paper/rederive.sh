#!/usr/bin/env bash
# Re-derives a committed study (collect.sh's layout) with the present
# estimators, from its profiles files alone (no shear, no coarse-graining):
# every fill's summary_seed<s>.json from profiles_seed<s>.h5
# (lsc-profiles --from-profiles), every case's summary.json (lsc-summary),
# report.md and report.html (lsc-report; the figures stay as they were
# drawn), and leave_one_out.md (leave_one_out.py) where a case has three
# fills or more.
# Usage, from the repository root, after building:
#   data/results/paper/rederive.sh DIR [BIN]     (BIN: default build/bin)
set -euo pipefail
dir=${1:?usage: rederive.sh DIR [BIN]} bin=${2:-build/bin}
dir=${dir%/}
py=${PYTHON:-/usr/bin/python3}
here=$(dirname "$0")
cases=()
for c in "$dir"/AR*_mu*/; do
  c=${c%/}
  fills=("$c"/profiles_seed*.h5)
  [ -e "${fills[0]}" ] || { echo "rederive.sh: $c: no profiles_seed*.h5" >&2; exit 1; }
  for p in "${fills[@]}"; do
    s=${p##*/profiles_seed}; s=${s%.h5}
    "$bin/lsc-profiles" --from-profiles "$p" --summary "$c/summary_seed$s.json" > /dev/null
  done
  "$py" tools/lsc-summary -o "$c/summary.json" "$c"/summary_seed*.json > /dev/null
  cases+=("$(basename "$c")")
done
"$py" tools/lsc-report "$dir" "${cases[@]}" --scene "$(grep -o 'scene `[^`]*`' "$dir/report.md" | head -1 | tr -d '`' | cut -d' ' -f2)"
if compgen -G "$dir/AR*_mu*/summary_seed3.json" > /dev/null; then  # cases of three fills or more
  "$py" "$here/leave_one_out.py" "$dir" > "$dir/leave_one_out.md"
fi
echo "rederive.sh: ${#cases[@]} cases of $dir"
