#!/usr/bin/env bash
# make accuracy-quick (the sweep machinery of pipelines/accuracy.mk on the
# tiny scene): every point ran with what it asked for (the dt of 10, 20, 40
# steps per contact halve one after another; E = 0.5 MPa where set), points
# that differ only in the shear were paired on one fill and the stiffness
# points not, the finest step's collision error is the least, and the tables,
# figures and report exist.
# Usage: test_accuracy_quick.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1 build=$2
runs=$(mktemp -d /tmp/lsc_accq.XXXXXX)
trap 'rm -rf "$runs"' EXIT
cd "$src"
make -f Makefile.runs --no-print-directory accuracy-quick BUILD="$build" ACCQ_RUNS="$runs" THREADS=1 \
  > "$runs/make.log" 2>&1 || { tail -30 "$runs/make.log"; echo "FAIL: make accuracy-quick"; exit 1; }
for f in report.md points.json dtq.csv stiffq.csv dtq.png stiffq.png; do
  [ -s "$runs/report/$f" ] || { echo "FAIL: $f missing"; exit 1; }
done
/usr/bin/python3 - "$runs/report" <<'PY'
import csv, json, sys
out = sys.argv[1]
p = json.load(open(f"{out}/points.json"))["points"]
dt = {n: p[f"dtq/spc{n}"]["used"]["dt"] for n in (10, 20, 40)}
# (the engine rounds dt so that an output interval is a whole number of steps)
assert abs(dt[10] / dt[20] - 2) < 0.01 and abs(dt[20] / dt[40] - 2) < 0.01, dt
assert p["stiffq/E0.5MPa"]["used"]["youngs"] == 5e5 and p["dtq/spc20"]["used"]["youngs"] == 1e6
# Each point's collision is at the fastest normal speed its own run saw
# (0.016-0.035 m/s here, set by chaos), so errors at neighbouring steps
# need not be ordered; the finest step's, at 2-4x the steps, is the least.
e = [abs(p[f"dtq/spc{n}"]["collision"]["restitution_error"]) for n in (10, 20, 40)]
assert e[2] < min(e[0], e[1]) and max(e) < 0.05, e
sweeps = {s["name"]: s for s in json.load(open(f"{out}/points.json"))["sweeps"]}
for name, paired in (("dtq", "True"), ("stiffq", "False")):
    rows = list(csv.DictReader(open(f"{out}/{name}.csv")))
    assert {r["point"] for r in rows} == set(sweeps[name]["points"]), name
    others = {r["paired"] for r in rows if r["point"] != sweeps[name]["reference"]}
    assert others == {paired}, (name, others)
    assert all(float(r["error"]) == 0 for r in rows if r["point"] == sweeps[name]["reference"])
report = open(f"{out}/report.md").read()
assert "## dtq (reference: dtq/spc40)" in report and "## stiffq (reference: dtq/spc20)" in report
print("accuracy-quick: dt", dt, "restitution errors", e)
PY
