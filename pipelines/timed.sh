#!/usr/bin/env bash
# timed.sh FILE CMD...: runs CMD and, when it succeeds, writes its wall
# time in seconds to FILE (read by the report). The time of a run that
# fails or is killed is kept in FILE.spent and added to the next run's, so
# a shear resumed from its checkpoints reports the time of all its runs.
set -uo pipefail
out=$1; shift
mkdir -p "$(dirname "$out")"
start=$(date +%s.%N)
add_spent() {  # FILE.spent += now - start
  local prev=0
  [ -s "$out.spent" ] && prev=$(cat "$out.spent")
  awk -v a="$start" -v b="$(date +%s.%N)" -v p="$prev" 'BEGIN { printf "%.3f\n", p + b - a }' > "$out.spent.tmp" &&
    mv "$out.spent.tmp" "$out.spent"
}
trap 'add_spent; exit 143' TERM INT
"$@"
rc=$?
add_spent
if [ "$rc" = 0 ]; then
  mv "$out.spent" "$out"
fi
exit "$rc"
