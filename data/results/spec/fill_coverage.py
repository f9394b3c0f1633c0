#!/usr/bin/python3
"""fill_coverage.py STUDY: do one fill's error bars predict the next fill?

For every case of STUDY (collect.sh's layout) with two fills or more, and
every quantity that each fill's summary_seed<s>.json gives with a
standard error (X and X_se: the fill's own time series and B's two
sides), z = (x_2 - x_1) / sqrt(se_1^2 + se_2^2) of each later fill
against fill 1. If the per-fill errors held the whole spread between
fills, |z| < 1.96 would hold for about 95 % of them (less for B's values,
whose two-sided error has few degrees of freedom; the values of one bed
move together, so they are not independent). The filled bed's A - B
contrasts (*_start but sigma_zz_A_start) are shown but not counted: one
snapshot, their error is B's two sides alone. sigma_zz at A in the filled
bed and the changes from it count: their errors hold the filled bed's
spread over columns (docs/statistics.md). Prints a Markdown table (per
quantity, its z in each case) and the coverage.
"""
import glob
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "paper"))
from leave_one_out import fills_of  # noqa: E402  (the fills' summaries of a case, collect.sh's layout)


def z_values(a, b):
    """{quantity: z} of fill b against fill a."""
    out = {}
    for k, x1 in a.items():
        if k.endswith("_se") or k + "_se" not in a:
            continue
        x2, s1, s2 = b.get(k), a.get(k + "_se"), b.get(k + "_se")
        if not all(isinstance(v, (int, float)) for v in (x1, x2, s1, s2)):
            continue
        s = math.hypot(s1, s2)
        if s > 0:
            out[k] = (x2 - x1) / s
    return out


def main(study):
    cols, table = [], {}
    for case in sorted(glob.glob(os.path.join(study, "AR*_mu*"))):
        fs = fills_of(case)
        for n, f in enumerate(fs[1:], start=2):
            col = f"{os.path.basename(case)} fill {n}"
            cols.append(col)
            for k, z in z_values(fs[0], f).items():
                table.setdefault(k, {})[col] = z
    if not cols:
        sys.exit(f"fill_coverage.py: {study}: no case with two fills")
    counted = lambda k: not k.endswith("_start") or k == "sigma_zz_A_start"
    zs = [z for k, row in table.items() if counted(k) for z in row.values()]
    inside = sum(abs(z) < 1.96 for z in zs)
    print(f"# Do one fill's error bars predict the next fill? ({study})\n")
    print("z = (x_n − x_1) / √(se_1² + se_2²) of each later fill against fill 1, with each fill's own")
    print("standard errors (its time series and B's two sides); |z| > 1.96 in bold.\n")
    print("| quantity | " + " | ".join(cols) + " |")
    print("| --- |" + " --- |" * len(cols))
    for k in sorted(table):
        cells = [table[k].get(c) for c in cols]
        text = ["–" if z is None else (f"**{z:+.2f}**" if abs(z) > 1.96 else f"{z:+.2f}") for z in cells]
        print(f"| {k}{'' if counted(k) else ' (not counted)'} | " + " | ".join(text) + " |")
    print(f"\nCoverage: {inside} of {len(zs)} comparisons ({100 * inside / len(zs):.0f} %) within |z| < 1.96, "
          "where about 95 % would be if the per-fill errors held the spread between fills.")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: fill_coverage.py STUDY")
    main(sys.argv[1])
