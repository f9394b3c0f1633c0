#!/usr/bin/env bash
# make shapes on the tiny scene: chains of 1 and 3 spheres, two fills each,
# through every stage to shapes.md, whose values are the cases' summaries.
# Usage: test_shapes.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1 build=$2
runs=$(mktemp -d /tmp/lsc_shapes.XXXXXX)
trap 'rm -rf "$runs"' EXIT
cd "$src"
fail() { echo "FAIL: $*"; exit 1; }
make -f Makefile.runs --no-print-directory shapes BUILD="$build" SHAPES_SCENE=pipelines/tiny.toml RUNS_SHAPES="$runs" \
  SHAPES_ARS="1 3" SHAPES_SEEDS="1 2" THREADS=1 > "$runs/make.log" 2>&1 || { cat "$runs/make.log"; fail "make shapes"; }
for f in shapes.md shapes.json shapes_vs_ar.png shapes_vs_ar.pdf; do [ -s "$runs/$f" ] || fail "no $f"; done
/usr/bin/python3 - "$runs" <<'PY'
import json, sys
runs = sys.argv[1]
rows = json.load(open(f"{runs}/shapes.json"))
assert [r["aspect_ratio"] for r in rows] == [1, 3], rows
for r in rows:
    s = json.load(open(f"{runs}/{r['case']}/summary.json"))
    assert r["seeds"] == 2 == s["seeds"], r
    for key, scale in (("p_excess_mid", 1), ("band_width", 1e3), ("delta_phi", 1), ("k_A_minus_B", 1)):
        assert abs(r[key] - s[key] * scale) <= 1e-12 * abs(s[key] * scale), (key, r[key], s[key])
        assert abs(r[key + "_ci95"] - s[key + "_ci95"] * scale) <= 1e-12 * abs(s[key + "_ci95"] * scale), key
assert rows[0]["theta_x_A_deg"] is None and rows[1]["theta_x_A_deg"] == json.load(
    open(f"{runs}/AR3_mu0.4/summary.json"))["theta_x_A_deg"]
md = open(f"{runs}/shapes.md").read()
assert "| 1 | 0.4 | 2 |" in md and "| 3 | 0.4 | 2 |" in md, md
PY
echo "make shapes: ok"
