#!/usr/bin/python3
"""Accuracy against cost of the time step: restitution, contact time and
maximum overlap of the SPEC's impact (R = 2.5 mm, E = 10 MPa, nu = 0.35,
rho = 850, A_n = 6e-5 s, 2 m/s) and of the smallest rod sphere (R = 1.78 mm
at 1 m/s) for dt = t_c / n, against a reference run at n = 2000. Cost is
steps per simulated second relative to the default n = 20.

Usage: bench/timestep_tradeoff.py [build/bin]"""
import json
import subprocess
import sys

BIN = sys.argv[1] if len(sys.argv) > 1 else "build/bin"


def collision(radius, speed, dt=None):
    cmd = [f"{BIN}/lsc-validate", "collision", "--radius", str(radius), "--youngs", "10e6", "--poisson", "0.35",
           "--density", "850", "--damping", "6e-5", "--speed", str(speed)]
    if dt:
        cmd += ["--dt", repr(dt)]
    return json.loads(subprocess.check_output(cmd))


for radius, speed in ((2.5e-3, 2.0), (1.778e-3, 1.0)):
    ref0 = collision(radius, speed, 1e-6)
    tc = ref0["contact_time"]
    ref = collision(radius, speed, tc / 2000)
    print(f"\nR = {radius * 1e3:.3g} mm, v = {speed} m/s: t_c = {ref['contact_time']:.4g} s, "
          f"e = {ref['restitution']:.5f}, max overlap = {ref['max_overlap'] / (2 * radius) * 100:.3f} % of d")
    print("| steps per contact | dt [s] | restitution | error | contact time error | max overlap error | cost |")
    print("|---|---|---|---|---|---|---|")
    for n in (5, 10, 20, 40, 80, 160):
        r = collision(radius, speed, tc / n)
        print(f"| {n} | {r['dt']:.3g} | {r['restitution']:.5f} | "
              f"{(r['restitution'] - ref['restitution']) / ref['restitution'] * 100:+.2f} % | "
              f"{(r['contact_time'] - ref['contact_time']) / ref['contact_time'] * 100:+.2f} % | "
              f"{(r['max_overlap'] - ref['max_overlap']) / ref['max_overlap'] * 100:+.2f} % | {n / 20:.2g}x |")
    d = collision(radius, speed)
    print(f"default rule (t_c at 1 m/s of this sphere / 20): dt = {d['dt']:.3g} s, e = {d['restitution']:.5f} "
          f"({(d['restitution'] - ref['restitution']) / ref['restitution'] * 100:+.2f} %)")
