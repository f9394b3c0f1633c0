#!/usr/bin/python3
"""The shear band's width W against the bed's height H, per case of the
paper study: does the band widen with mu because the bed is taller?

The same number of particles packs looser at higher friction, so H grows
with mu. In split-bottom cells the band widens with the filling height,
W ~ H^(2/3) (Fenistein & van Hecke, Nature 425, 256 (2003), cylindrical
cells; assumed here for the linear cell). W / H^(2/3) then compares the
cases at equal height. Reads each case's summary.json (W and its standard
error over the fills, as lsc-summary combines them for the report) and
its fills' profiles_seed*.h5 (H, the attribute /layers@bed_height_window,
averaged; its spread of ~1 mm is left out of the errors), and fits a
straight line in mu, weighted by the errors.

RESULTS_DIR holds the case folders AR<ar>_mu<mu>/ (collect.sh's layout)
or ar<ar>/AR<ar>_mu<mu>/ (plain_split/'s).

Usage: data/results/paper/band_height.py RESULTS_DIR > band_height.md
"""
import glob
import json
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "python"))
from lsc import fit  # noqa: E402

MUS = ["0.01", "0.1", "0.2", "0.4", "0.8"]


def case(folder):
    """H (mean over the fills), W and its se (the case's summary), fills [m]."""
    paths = sorted(glob.glob(os.path.join(folder, "profiles_seed*.h5")))
    if not paths:
        return None
    heights = []
    for p in paths:
        with h5py.File(p, "r") as h:
            heights.append(float(h["layers"].attrs["bed_height_window"]))
    with open(os.path.join(folder, "summary.json")) as f:
        summary = json.load(f)
    return float(np.mean(heights)), summary["band_width"], summary["band_width_se"], len(paths)


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: band_height.py RESULTS_DIR > band_height.md")
    root = sys.argv[1]
    found = False
    print("| AR | μ | fills | H [mm] | W [mm] | W / H^(2/3) [m^(1/3)] |")
    print("|---|---|---|---|---|---|")
    fits = []
    for ar in ("5", "1"):
        rows = []
        for mu in MUS:
            name = f"AR{ar}_mu{mu}"
            c = case(os.path.join(root, f"ar{ar}", name)) or case(os.path.join(root, name))
            if c is None:
                continue
            found = True
            h, w, w_se, n = c
            s, s_se = w / h ** (2 / 3), w_se / h ** (2 / 3)
            rows.append((float(mu), w, w_se, s, s_se))
            print(f"| {ar} | {mu} | {n} | {h * 1e3:.1f} | {w * 1e3:.1f} ± {w_se * 1e3:.1f} | {s:.4f} ± {s_se:.4f} |")
        if len(rows) > 2:
            mu, w, w_se, s, s_se = zip(*rows)
            lw, ls = fit.weighted_line(mu, w, w_se), fit.weighted_line(mu, s, s_se)
            if lw is None or ls is None:
                sys.exit(f"band_height.py: AR {ar}: no straight line through the cases (errors missing)")
            (_, wb), (_, wb_se) = lw
            (sa, sb), (_, sb_se) = ls
            fits.append(f"AR {ar}: dW/dμ = {wb * 1e3:+.1f} ± {wb_se * 1e3:.1f} mm; "
                        f"d(W/H^(2/3))/dμ relative to its value at μ = 0: {sb / sa:+.2f} ± {sb_se / sa:.2f}")
    if not found:
        sys.exit(f"band_height.py: no case with profiles_seed*.h5 under {root}")
    print()
    for f in fits:
        print(f"- {f}")


if __name__ == "__main__":
    main()
