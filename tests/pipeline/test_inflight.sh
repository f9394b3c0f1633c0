#!/usr/bin/env bash
# A shear carried to a new machine: a fill of the tiny scene is stopped
# after its first checkpoint, scripts/inflight.py saves it (a few hundred
# kB), a fresh runs folder gets it back with `restore`, and Makefile.runs
# continues it (--extend) instead of starting over. The continued run ends
# in the same state, bit for bit, as an uninterrupted one, and its
# snapshots from the checkpoint on equal that run's, and its end time and
# window (one that starts after the checkpoint) are the run's; the running shear's
# checkpoints are left as they were; restore reports a finished fill.
# Usage: test_inflight.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1 build=$2
tmp=$(mktemp -d /tmp/lsc_inflight.XXXXXX)
trap '[ -n "${KEEP:-}" ] || rm -rf "$tmp"' EXIT
cd "$src"
fail() { echo "FAIL: $*"; exit 1; }
py=/usr/bin/python3
fill=AR5_mu0.4/seed1
mk() {  # mk RUNS TARGET...
  local runs=$1; shift
  make -f Makefile.runs --no-print-directory BUILD="$build" SCENE=pipelines/tiny.toml RUNS="$runs" ARS=5 MUS=0.4 \
    SEEDS=1 THREADS=1 SET="--set shear.end_time=0.45 --set coarsegrain.window=[0.2,0.45]" "$@"
}

# stop_after_checkpoint RUNS LOG [MAKE ARGS...]: the fill's shear, stopped
# (its process group) once its first checkpoint is written.
stop_after_checkpoint() {
  local runs=$1 log=$2 job
  shift 2
  set -m
  mk "$runs" "$runs/$fill/sheared.h5" "$@" >> "$log" 2>&1 &
  job=$!
  for _ in $(seq 600); do [ -f "$runs/$fill/sheared.h5.partial/seg_00000.h5" ] && break; sleep 0.05; done
  kill -TERM -- -"$job" 2>/dev/null || true
  wait "$job" 2>/dev/null || true
  set +m
  for _ in $(seq 200); do pgrep -f "lsc-shear.*$runs/" > /dev/null || break; sleep 0.05; done
}

# The reference: uninterrupted.
mk "$tmp/ref" "$tmp/ref/$fill/sheared.h5" > "$tmp/ref.log" 2>&1 || { cat "$tmp/ref.log"; fail "reference run"; }

# The first machine: stopped after its first checkpoint (of three).
mk "$tmp/a" "$tmp/a/$fill/filled.h5" > "$tmp/a.log" 2>&1 || { cat "$tmp/a.log"; fail "fill"; }
stop_after_checkpoint "$tmp/a" "$tmp/a.log"
[ -f "$tmp/a/$fill/sheared.h5.partial/seg_00000.h5" ] || fail "no checkpoint to carry"
[ ! -f "$tmp/a/$fill/sheared.h5" ] || fail "the run finished before it could be stopped"
before=$(ls "$tmp/a/$fill/sheared.h5.partial")
mkdir -p "$tmp/bin" && cp "$build/bin/lsc-shear" "$tmp/bin/" && echo test > "$tmp/bin/COMMIT"
$py scripts/inflight.py save "$tmp/a" "$tmp/carry" --bin "$tmp/bin" > "$tmp/save.log" 2>&1 \
  || { cat "$tmp/save.log"; fail "save"; }
[ "$(ls "$tmp/a/$fill/sheared.h5.partial")" = "$before" ] ||
  fail "save touched the running shear's checkpoints: $before -> $(ls "$tmp/a/$fill/sheared.h5.partial")"
[ -s "$tmp/carry/$fill/inflight.h5" ] && [ -s "$tmp/carry/$fill/inflight.json" ] || fail "nothing saved"
$py -c 'import json, sys; d = json.load(open(sys.argv[1])); sys.exit(0 if d["end_time"] == 0.45 and d["tools_commit"] == "test" and 0 < d["time_reached"] < 0.45 else 1)' \
  "$tmp/carry/$fill/inflight.json" || fail "inflight.json: $(cat "$tmp/carry/$fill/inflight.json")"

# The new machine: nothing but what was carried.
$py scripts/inflight.py restore "$tmp/carry" "$tmp/b" > "$tmp/restore.log" || fail "restore"
mk "$tmp/b" "$tmp/b/$fill/sheared.h5" > "$tmp/b.log" 2>&1 || { cat "$tmp/b.log"; fail "continued run"; }
grep -q -- "--extend $tmp/b/$fill/inflight.h5 --end-time 0.45 --set coarsegrain.window=\[0.2,0.45\]" "$tmp/b.log" ||
  fail "make did not continue the carried run with its end time and window"
$py - "$tmp/ref/$fill/sheared.h5" "$tmp/b/$fill/sheared.h5" <<'PY' || fail "the continued run differs from the uninterrupted one"
import sys
import h5py
import numpy as np
a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
bad = []
a["final"].visititems(lambda n, o: bad.append(n) if isinstance(o, h5py.Dataset) and
                      a["final"][n][()].tobytes() != b["final"][n][()].tobytes() else None)
ta, tb = a["snapshots/time"][:], b["snapshots/time"][:]
assert 2 < len(tb) < len(ta), (ta, tb)  # t = 0, the checkpoint, then the continuation
for k, t in enumerate(tb):
    i = int(np.flatnonzero(ta == t)[0])
    bad += [f"{n} at t = {t}" for n in ("x", "v", "w", "q") if not np.array_equal(a["snapshots/" + n][i],
                                                                                  b["snapshots/" + n][k])]
assert np.array_equal(a["series/time"][:], b["series/time"][:])
cfg = lambda f: f["config"][()].decode() if isinstance(f["config"][()], bytes) else f["config"][()]
bad += [line for line in cfg(a).splitlines() if line.startswith(("window", "end_time")) and line not in cfg(b)]
sys.exit(1 if bad else 0)
PY
[ -f "$tmp/b/$fill/inflight_used.h5" ] && [ ! -e "$tmp/b/$fill/inflight.h5" ] || fail "the used carry-over was not set aside"
$py scripts/inflight.py restore "$tmp/carry" "$tmp/b" | grep "finished in" > /dev/null || fail "restore did not report the finished fill"
# A carried fill whose inflight.json cannot be read stops make, instead of
# ending the run at its checkpoint.
$py scripts/inflight.py restore "$tmp/carry" "$tmp/c" > /dev/null
echo "{" > "$tmp/c/$fill/inflight.json"
if mk "$tmp/c" "$tmp/c/$fill/sheared.h5" > "$tmp/c.log" 2>&1; then fail "make ran with an unreadable inflight.json"; fi
grep -q "cannot read the carried run" "$tmp/c.log" || { cat "$tmp/c.log"; fail "no message for an unreadable inflight.json"; }
[ ! -e "$tmp/c/$fill/sheared.h5" ] || fail "a shear ran from an unreadable inflight.json"
# A run whose window is "run" (from its steady state on) is carried with
# that window, and continued with it.
runwin=(SET="--set shear.end_time=0.45 --set coarsegrain.window=run")
mk "$tmp/d" "$tmp/d/$fill/filled.h5" "${runwin[@]}" > "$tmp/d.log" 2>&1 || { cat "$tmp/d.log"; fail "fill (d)"; }
stop_after_checkpoint "$tmp/d" "$tmp/d.log" "${runwin[@]}"
[ ! -f "$tmp/d/$fill/sheared.h5" ] || fail "the run (d) finished before it could be stopped"
$py scripts/inflight.py save "$tmp/d" "$tmp/carry_d" --bin "$tmp/bin" > "$tmp/save_d.log" 2>&1 \
  || { cat "$tmp/save_d.log"; fail "save of a run with window = \"run\""; }
[ "$($py scripts/inflight.py flags "$tmp/carry_d/$fill")" = "--end-time 0.45 --set coarsegrain.window=run" ] ||
  fail "flags of a run with window = \"run\": $($py scripts/inflight.py flags "$tmp/carry_d/$fill")"
echo "inflight: ok"
