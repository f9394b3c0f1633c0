#!/usr/bin/env bash
# timed.sh FILE CMD...: runs CMD and, when it succeeds, writes its wall
# time in seconds to FILE (read by the report).
set -euo pipefail
out=$1; shift
start=$(date +%s.%N)
"$@"
end=$(date +%s.%N)
mkdir -p "$(dirname "$out")"
awk -v a="$start" -v b="$end" 'BEGIN { printf "%.3f\n", b - a }' > "$out.tmp" && mv "$out.tmp" "$out"
