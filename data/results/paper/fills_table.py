#!/usr/bin/python3
"""One Markdown table of every fill and every case of a committed paper
study (collect.sh's layout): per fill its summary_seed<s>.json, per case
its summary.json (the fills combined, lsc-summary), ± one standard error.
ΔP_j = P_A - P_B in slice j of the middle layer (1 = lowest), in Pa; "at
t = 0" is the same in the filled bed; P_A/P_B - 1 is the AR 1 claim's
measure (each fill's own, per snapshot pair; a case's combines its fills').

Usage: data/results/paper/fills_table.py RESULTS_DIR [AR] > table.md
"""
import glob
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "python"))
from lsc import fit  # noqa: E402


def pm(v, se, digits=0, scale=1.0, sign=False):
    if v is None:
        return "–"
    f = f"{{:{'+' if sign else ''}.{digits}f}}"
    text = f.format(v * scale)
    if float(text) == 0:  # no "-0"
        text = f.format(0.0)
    err = "?" if se is None else f"{abs(se) * scale:.{digits}f}"
    return f"{text} ± {err}".replace("-", "−")


def row(mu, fill, d):
    dp, dps = d["delta_p"], d["delta_p_se"]
    st, sts = d["delta_p_start"], d["delta_p_start_se"]
    w = d["window"]
    # The fill's own ratio (per snapshot pair) or, in a case's summary, the
    # combination of its fills' ratios; older summaries: from P_A and P_B.
    ratio = ((d["p_ratio_excess"], d.get("p_ratio_excess_se")) if d.get("p_ratio_excess") is not None
             else fit.ratio_excess(d["p_A"], d["p_A_se"], d["p_B"], d["p_B_se"]) or (None, None))
    return "| " + " | ".join([
        mu, fill, f"{w[0]:g}–{w[1]:g}",
        pm(d["p_A"], d["p_A_se"]), pm(d["p_B"], d["p_B_se"]), pm(*ratio, 2, sign=True),
        *(pm(dp[j], dps[j], sign=True) for j in range(3)),
        *(pm(st[j], sts[j], sign=True) for j in range(2)),
        pm(d["delta_phi"], d["delta_phi_se"], 3, sign=True),
        pm(d.get("theta_x_A_deg"), d.get("theta_x_A_deg_se"), 1),
        pm(d["band_width"], d["band_width_se"], 1, 1e3),
    ]) + " |"


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__.strip().splitlines()[-1])
    root, ar = sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else "5"
    cases = sorted(glob.glob(os.path.join(root, f"AR{ar}_mu*")),
                   key=lambda c: float(os.path.basename(c).split("_mu")[1]))
    if not cases:
        sys.exit(f"fills_table.py: no AR{ar}_mu* case under {root}")
    print("| μ | fill | window [s] | P_A [Pa] | P_B [Pa] | P_A/P_B − 1 | ΔP_1 | ΔP_2 | ΔP_3 | ΔP_1 at t = 0 | ΔP_2 at t = 0 "
          "| φ_A − φ_B | θ_x at A [°] | W [mm] |")
    print("|" + "---|" * 14)
    for c in cases:
        mu = os.path.basename(c).split("_mu")[1]
        seeds = sorted(glob.glob(os.path.join(c, "summary_seed*.json")),
                       key=lambda p: int(p.rsplit("seed", 1)[1][:-5]))
        for p in seeds:
            with open(p) as f:
                print(row(mu, p.rsplit("seed", 1)[1][:-5], json.load(f)))
        with open(os.path.join(c, "summary.json")) as f:
            d = json.load(f)
        print(row(mu, f"all ({d['seeds']})", d))


if __name__ == "__main__":
    main()
