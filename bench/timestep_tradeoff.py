#!/usr/bin/python3
"""Accuracy against cost of the time step and of the damping velocities:
restitution, contact time and maximum overlap of head-on collisions for
dt = t_c / n against a reference run at n = 2000, with the damping and
friction forces seeing the velocities predicted for the step's end (the
engine's default) or the half-step velocities (LAMMPS's, LIGGGHTS's).
Cases: the SPEC's impact (R = 2.5 mm, E = 10 MPa, nu = 0.35, rho = 850,
A_n = 6e-5 s, 2 m/s), the smallest rod sphere (R = 1.78 mm) at 1 m/s, and
the same sphere at 0.05 m/s, the fastest normal contact speed seen in the
sheared bed (docs/accuracy.md). Cost is steps per simulated second
relative to n = 20.

Usage: bench/timestep_tradeoff.py [build/bin]"""
import json
import subprocess
import sys

BIN = sys.argv[1] if len(sys.argv) > 1 else "build/bin"


def collision(radius, speed, dt=None, scheme="predicted"):
    cmd = [f"{BIN}/lsc-validate", "collision", "--radius", str(radius), "--youngs", "10e6", "--poisson", "0.35",
           "--density", "850", "--damping", "6e-5", "--speed", str(speed), "--damping-velocity", scheme]
    if dt:
        cmd += ["--dt", repr(dt)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode == 2 and "stability bound" in r.stderr:
        return None  # the engine refuses a step beyond its bound
    r.check_returncode()
    return json.loads(r.stdout)


def pct(a, b):
    return f"{(a - b) / b * 100:+.2f} %"


for radius, speed in ((2.5e-3, 2.0), (1.778e-3, 1.0), (1.778e-3, 0.05)):
    tc = collision(radius, speed, 1e-7)["contact_time"]
    ref = collision(radius, speed, tc / 2000)
    print(f"\nR = {radius * 1e3:.4g} mm, v = {speed} m/s: t_c = {ref['contact_time']:.4g} s, "
          f"e = {ref['restitution']:.5f}, max overlap = {ref['max_overlap'] / (2 * radius) * 100:.3f} % of d")
    print("| steps per contact | dt [s] | restitution error (predicted / half-step) | contact time error "
          "(predicted / half-step) | max overlap error (predicted) | cost |")
    print("|---|---|---|---|---|---|")
    for n in (5, 10, 20, 40, 80, 160):
        p, h = collision(radius, speed, tc / n), collision(radius, speed, tc / n, "half_step")
        if p is None:
            print(f"| {n} | {tc / n:.3g} | refused: beyond the stability bound | | | {n / 20:.2g}x |")
            continue
        print(f"| {n} | {p['dt']:.3g} | {pct(p['restitution'], ref['restitution'])} / "
              f"{pct(h['restitution'], ref['restitution'])} | {pct(p['contact_time'], ref['contact_time'])} / "
              f"{pct(h['contact_time'], ref['contact_time'])} | {pct(p['max_overlap'], ref['max_overlap'])} | "
              f"{n / 20:.2g}x |")
    d = collision(radius, speed)
    print(f"default rule (t_c at 1 m/s of this sphere / 20): dt = {d['dt']:.3g} s = t_c / {tc / d['dt']:.3g}, "
          f"e = {d['restitution']:.5f} ({pct(d['restitution'], ref['restitution'])})")
