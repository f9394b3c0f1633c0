#!/usr/bin/env bash
# Side-by-side: lsc against LIGGGHTS 3.8 and LAMMPS (Debian) on identical
# work. One settled SPEC bed per shape (lsc-generate + lsc-fill, mu = 0.4,
# AR 1 and AR 5) is written as a LAMMPS data file (lsc-dump), so every code
# starts from the same particles and wall spheres; same Hertz-Mindlin law
# and mu, damping at the same restitution, same dt, skin and gravity, walls
# moving at +-V0/2. Rods: LAMMPS fix rigid/small (intra-rod pairs
# excluded); LIGGGHTS runs the spheres only. Codes alternate, REPEATS times
# each, on 1 and 2 cores (peers: MPI ranks; lsc: OpenMP threads); medians
# with min and max. It is a benchmark, not a test.
# Usage: bench/peers/run.sh [BUILD_DIR] (env: REPEATS=3 STEPS=1000 WARMUP=200 DT=2e-5;
# BED1, BED5: other filled beds of AR 1 and AR 5, e.g. small ones to try the script)
set -euo pipefail
build=$(realpath "${1:-build}")
root=$(cd "$(dirname "$0")/../.." && pwd)
repeats=${REPEATS:-3} steps=${STEPS:-1000} warm=${WARMUP:-200} dt=${DT:-2e-5}
cd "$root"
scripts/install-deps.sh liggghts lammps openmpi-bin >/dev/null
[ -f "$build/CMakeCache.txt" ] || cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j"$(nproc)" --target lsc_peer_run lsc_core_latency lsc-dump lsc-fill lsc-generate lsc-validate >/dev/null
data=$build/bench-data
work=$data/peers${BED1:+-custom}
mkdir -p "$work"
for ar in 1 5; do
  if [ ! -f "$data/filled_AR$ar.h5" ] && [ -z "${BED1:-}" ]; then
    "$build/bin/lsc-generate" --aspect-ratio $ar -o "$data/particles_AR$ar.h5"
    "$build/bin/lsc-fill" -q -i "$data/particles_AR$ar.h5" -o "$data/filled_AR$ar.h5" --mu 0.4
  fi
done
bed1=$(realpath "${BED1:-$data/filled_AR1.h5}") bed5=$(realpath "${BED5:-$data/filled_AR5.h5}")
"$build/bin/lsc-dump" --input "$bed1" --data "$work/AR1.data"
"$build/bin/lsc-dump" --input "$bed5" --data "$work/AR5.data"
"$build/bin/lsc-dump" --input "$bed1" --data "$work/AR1_granular.data" --granular

# The scene of the beds (the SPEC defaults): E, nu, mu, V0, <d>; the
# restitution of lsc's damping (A_n) at an impact of 0.2 m/s between two
# spheres of the mean size, for the peers' restitution-based damping.
read -r E nu mu v0 dmean An rho < <(/usr/bin/python3 - "$bed1" <<'PY'
import sys
sys.path.insert(0, "python")
import lsc
c = lsc.config(sys.argv[1])
m, cell, p = c["material"], c["cell"], c["particles"]
print(m["youngs"], m["poisson"], m["friction"], cell["shear_speed"], p["mean_diameter"], m["damping"], m["density"])
PY
)
e=$("$build/bin/lsc-validate" collision --radius "$(/usr/bin/python3 -c "print($dmean/2)")" --youngs "$E" --poisson "$nu" \
      --density "$rho" --damping "$An" --speed 0.2 | /usr/bin/python3 -c "import json,sys; print(round(json.load(sys.stdin)['restitution'], 4))")
skin=$(/usr/bin/python3 -c "print(0.2*$dmean)")
vhalf=$(/usr/bin/python3 -c "print($v0/2)")

common() {  # $1 data file; LAMMPS and LIGGGHTS share the geometry, gravity and wall motion
  cat <<IN
units si
atom_modify map array
boundary p f f
newton off
read_data $1
group walls type 2
group grains type 1
region lower block INF INF INF 0 INF INF units box
region upper block INF INF 0 INF INF INF units box
group below region lower
group above region upper
group wlo intersect walls below
group wup intersect walls above
neighbor $skin bin
neigh_modify delay 0 every 1 check yes exclude type 2 2
fix g grains gravity 9.81 vector 0 0 -1
fix lo wlo move linear $vhalf 0 0
fix up wup move linear -$vhalf 0 0
IN
}
timed_runs() {  # the same step, contact count, thermo and runs for every peer
  cat <<IN
timestep $dt
compute c all contact/atom
compute cavg all reduce ave c_c
thermo_style custom step atoms c_cavg
thermo $steps
run $warm
run $steps
IN
}
lammps_input() {  # $1 AR
  echo "atom_style hybrid sphere molecular"
  common "$work/AR$1.data"
  cat <<IN
comm_modify vel yes
pair_style granular
pair_coeff * * hertz/material $E $e $nu tangential mindlin NULL 1.0 $mu damping tsuji
IN
  if [ "$1" = 1 ]; then echo "fix int grains nve/sphere"; else
    # Ghost atoms out to a whole rod (length ~ AR^(2/3) <d>, <d> + 20 %) and a contact beyond.
    echo "comm_modify vel yes cutoff $(/usr/bin/python3 -c "print(6*$dmean)")"
    echo "neigh_modify exclude molecule/intra grains"
    echo "fix int grains rigid/small molecule"
  fi
  timed_runs
}
liggghts_input() {
  echo "atom_style granular"
  common "$work/AR1_granular.data" | sed 's/^newton off/newton off\ncommunicate single vel yes/'
  cat <<IN
soft_particles yes
fix m1 all property/global youngsModulus peratomtype $E $E
fix m2 all property/global poissonsRatio peratomtype $nu $nu
fix m3 all property/global coefficientRestitution peratomtypepair 2 $e $e $e $e
fix m4 all property/global coefficientFriction peratomtypepair 2 $mu $mu $mu $mu
pair_style gran model hertz tangential history
pair_coeff * *
fix int grains nve/sphere
IN
  timed_runs
}
lammps_input 1 > "$work/in.lammps_AR1"
lammps_input 5 > "$work/in.lammps_AR5"
liggghts_input > "$work/in.liggghts_AR1"

# One timed run: prints "<sphere-steps/s> <contacts per sphere> <spheres>".
peer() {  # $1 program, $2 input, $3 ranks
  local log=$work/log.$(basename "$2").$3
  (cd "$work" && mpirun --allow-run-as-root --oversubscribe -np "$3" "$1" -in "$2" -log none > "$log" 2>&1) ||
    { tail -n 5 "$log" >&2; echo "peer run failed: $1 $2 ($log)" >&2; exit 1; }
  /usr/bin/python3 - "$log" "$steps" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
loops = re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms", text)
t, n, atoms = float(loops[-1][0]), int(loops[-1][1]), int(loops[-1][2])
rows = re.findall(r"^\s*(\d+)\s+(\d+)\s+([0-9.eE+-]+)\s*$", text, re.M)
print(atoms * n / t, float(rows[-1][2]), atoms)
PY
}
ours() {  # $1 AR, $2 threads
  local bed=$bed1
  [ "$1" = 1 ] || bed=$bed5
  OMP_NUM_THREADS=$2 "$build/bin/lsc_peer_run" "$bed" "$dt" "$warm" "$steps" |
    awk '{print $8, $10, $4, $16}'
}

# Before each timed run: no process of the previous one left (an MPI run's
# ranks and daemons can outlive mpirun by a moment, and lsc's segment on the
# sphere bed lasts under a second), then a second's pause.
settle() {
  local name  # one name per pgrep: procps matches nothing for a pattern over 15 characters
  for name in lmp liggghts mpirun orted prted prterun; do
    while pgrep -x "$name" > /dev/null; do sleep 0.2; done
  done
  sleep 1
}

declare -A rate contacts spheres step latency
for r in $(seq "$repeats"); do
  for cores in 1 2; do
    for job in lsc:1 liggghts:1 lammps:1 lsc:5 lammps:5; do
      code=${job%%:*} ar=${job##*:}
      settle
      # Where the VM's two vCPUs sit now: the cross-core cache-line time.
      latency[$code AR$ar $cores]="${latency[$code AR$ar $cores]:-} $("$build/bin/lsc_core_latency")"
      case $code in
        lsc) out=$(ours "$ar" "$cores") ;;
        liggghts) out=$(peer liggghts "in.liggghts_AR$ar" "$cores") ;;
        lammps) out=$(peer lmp "in.lammps_AR$ar" "$cores") ;;
      esac
      read -r rt ct n own_dt <<< "$out"
      key="$code AR$ar $cores"
      rate[$key]="${rate[$key]:-} $rt"
      contacts[$key]=$ct spheres[$key]=$n step[$key]=${own_dt:-$dt}
    done
  done
done

/usr/bin/python3 - "$dt" <<PY
import statistics, sys
dt = float(sys.argv[1])
rows = """$(for k in "${!rate[@]}"; do echo "$k|${rate[$k]}|${contacts[$k]}|${spheres[$k]}|${step[$k]}|${latency[$k]}"; done)"""
data, lat = {}, {}
for line in rows.strip().splitlines():
    key, rates, c, n, own, ns = line.split("|")
    data[key] = ([float(x) for x in rates.split()], float(c), int(n), float(own))
    lat[key] = [float(x) for x in ns.split()]
print(f"work: dt = {dt:g} s, skin = $skin m, restitution $e (lsc A_n = $An s at 0.2 m/s), mu = $mu, "
      f"E = $E Pa, $steps timed steps after $warm, $repeats repeats")
print(f"{'code':9} {'bed':5} {'cores':>5} {'spheres':>8} {'contacts/sphere':>15} "
      f"{'sphere-steps/s (median)':>24} {'min':>10} {'max':>10} {'wall s per sim. s':>18} "
      f"{'default dt':>11} {'wall s per sim. s at it':>24} {'cross-core ns':>14}")
med = {}
for key in sorted(data):
    code, bed, cores = key.split()
    r, c, n, own = data[key]
    med[key] = statistics.median(r)
    print(f"{code:9} {bed:5} {cores:>5} {n:>8} {c:>15.3f} {med[key]:>24.4g} {min(r):>10.4g} {max(r):>10.4g} "
          f"{n / med[key] / dt:>18.1f} {own:>11.4g} {n / med[key] / own:>24.1f} "
          f"{' '.join(f'{x:.0f}' for x in lat[key]):>14}")
every = [x for v in lat.values() for x in v]
print(f"cross-core ns: one cache line from one core to the other just before each timed run "
      f"(lsc_core_latency), {min(every):.0f}-{max(every):.0f} ns in this run; threads sharing data gain "
      f"less where it is large (docs/performance.md)")
print(f"default dt: lsc's own rule (the shape's steps per contact of the smallest sphere at 1 m/s: 15 for "
      f"spheres, 10 for rods); the peers at the step of their inputs, {dt:g} s")
def ratio(a, b):
    return med[a] / med[b] if a in med and b in med else float("nan")
def per_sim_s(key):  # wall seconds per simulated second at the code's own default step
    return data[key][2] / med[key] / data[key][3] if key in med else float("nan")
def faster(a, b):  # how many times less wall time per simulated second a takes than b
    return per_sim_s(b) / per_sim_s(a)
print(f"ratios: spheres_1core_vs_liggghts={ratio('lsc AR1 1', 'liggghts AR1 1'):.2f} "
      f"spheres_1core_vs_lammps={ratio('lsc AR1 1', 'lammps AR1 1'):.2f} "
      f"rods_1core_vs_lammps={ratio('lsc AR5 1', 'lammps AR5 1'):.2f} "
      f"threads_2_vs_1={ratio('lsc AR1 2', 'lsc AR1 1'):.2f} "
      f"rods_per_sim_s_vs_lammps={faster('lsc AR5 1', 'lammps AR5 1'):.2f} "
      f"spheres_per_sim_s_vs_liggghts={faster('lsc AR1 1', 'liggghts AR1 1'):.2f} "
      f"ar5_2threads_s_per_sim_s={per_sim_s('lsc AR5 2'):.1f}")
PY
