#!/usr/bin/python3
"""The shear band's width W against the bed's height H, per case of the
paper study: does the band widen with mu because the bed is taller?

The same number of particles packs looser at higher friction, so H grows
with mu. In split-bottom cells the band widens with the filling height,
W ~ H^(2/3) (Fenistein & van Hecke, Nature 425, 256 (2003), cylindrical
cells; assumed here for the linear cell). W / H^(2/3) then compares the
cases at equal height. Reads each fill's profiles_seed*.h5 (W and its
standard error from /window_average/band_width, H from the attribute
/layers@bed_height_window), averages the fills of a case (error: the
larger of the propagated one and the spread between fills) and fits a
straight line in mu, weighted by the errors.

Usage: data/results/paper/band_height.py [RESULTS_DIR] > band_height.md
"""
import glob
import os
import sys

import h5py
import numpy as np

ROOT = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
MUS = ["0.01", "0.1", "0.2", "0.4", "0.8"]


def fill(path):
    """(H, W, se of W) of one fill [m]."""
    with h5py.File(path, "r") as h:
        w, se = h["window_average/band_width"][:2]
        return float(h["layers"].attrs["bed_height_window"]), float(w), float(se)


def case(folder):
    """Means over the fills of a case: H, W, se(W), W/H^(2/3), its se, fills."""
    fills = [fill(p) for p in sorted(glob.glob(os.path.join(folder, "profiles_seed*.h5")))]
    if not fills:
        return None
    h, w, se = (np.array(c) for c in zip(*fills))
    s = w / h ** (2 / 3)
    s_se = np.sqrt(np.sum((se / h ** (2 / 3)) ** 2)) / len(s)
    w_se = np.sqrt(np.sum(se**2)) / len(w)
    if len(s) > 1:
        s_se = max(s_se, np.std(s, ddof=1) / np.sqrt(len(s)))
        w_se = max(w_se, np.std(w, ddof=1) / np.sqrt(len(w)))
    return h.mean(), w.mean(), w_se, s.mean(), s_se, len(s)


def slope(x, y, e):
    """Weighted straight line y = a + b x: b and its standard error."""
    wt = 1 / np.asarray(e) ** 2
    a = np.vstack([np.ones_like(x), x]).T
    cov = np.linalg.inv(a.T @ (a * wt[:, None]))
    beta = cov @ (a.T @ (wt * np.asarray(y)))
    return beta, np.sqrt(np.diag(cov))


def main():
    print("| AR | μ | fills | H [mm] | W [mm] | W / H^(2/3) [m^(1/3)] |")
    print("|---|---|---|---|---|---|")
    fits = []
    for ar in ("5", "1"):
        rows = []
        for mu in MUS:
            c = case(os.path.join(ROOT, f"ar{ar}", f"AR{ar}_mu{mu}"))
            if c is None:
                continue
            h, w, w_se, s, s_se, n = c
            rows.append((float(mu), w, w_se, s, s_se))
            print(f"| {ar} | {mu} | {n} | {h * 1e3:.1f} | {w * 1e3:.1f} ± {w_se * 1e3:.1f} | {s:.4f} ± {s_se:.4f} |")
        if len(rows) > 2:
            mu, w, w_se, s, s_se = (np.array(c) for c in zip(*rows))
            (_, wb), (_, wb_se) = slope(mu, w, w_se)
            (sa, sb), (_, sb_se) = slope(mu, s, s_se)
            fits.append(f"AR {ar}: dW/dμ = {wb * 1e3:+.1f} ± {wb_se * 1e3:.1f} mm; "
                        f"d(W/H^(2/3))/dμ relative to its value at μ = 0: {sb / sa:+.2f} ± {sb_se / sa:.2f}")
    print()
    for f in fits:
        print(f"- {f}")


if __name__ == "__main__":
    main()
