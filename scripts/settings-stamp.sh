#!/bin/sh
# settings-stamp.sh STAMP PROGRAM [ARGS...]: Makefile.runs' settings stamp of
# a stage. Writes what `PROGRAM ARGS --print-settings` prints (the settings
# that decide the stage's output) and PROGRAM's checksum to STAMP, only when
# that differs from what STAMP holds: STAMP's time is when they last changed,
# and make reruns the stage when STAMP is newer than its output.
# A new stamp beside an existing output (STAMP less its .settings) takes the
# output's time: outputs made before stamps existed are adopted as made with
# the present settings (said on stderr).
set -eu
stamp=$1
shift
mkdir -p "$(dirname "$stamp")"
tmp=$stamp.tmp.$$
trap 'rm -f "$tmp"' EXIT
{
  "$@" --print-settings
  echo "program = $(sha1sum < "$1" | cut -c1-40)"
} > "$tmp"
cmp -s "$tmp" "$stamp" && exit 0
out=${stamp%.settings}
if [ ! -e "$stamp" ] && [ -e "$out" ]; then
  touch -r "$out" "$tmp"
  echo "Makefile.runs: $out was made before settings stamps: taken as made with the present settings" >&2
fi
mv -f "$tmp" "$stamp"
