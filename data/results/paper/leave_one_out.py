#!/usr/bin/python3
"""Leave-one-out check of a committed study's errors: for every case with
three or more fills and every reported quantity, each fill is left out in
turn and compared with the prediction interval of the others
(lsc.stats.leave_one_out, docs/statistics.md §3). Prints the fraction
covered per quantity (about 95 % if the errors predict a further fill)
and the misses.

Usage: data/results/paper/leave_one_out.py RESULTS_DIR > leave_one_out.md
"""
import glob
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "python"))
from lsc import stats  # noqa: E402



def fills_of(case_dir):
    """The fills' summaries of a case (summary_seed<s>.json)."""
    runs = []
    for p in sorted(glob.glob(os.path.join(case_dir, "summary_seed*.json"))):
        with open(p) as fh:
            runs.append(json.load(fh))
    return runs


def main(argv):
    if len(argv) != 2 or not os.path.isdir(argv[1]):
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    per_key, misses = {}, []
    for case_dir in sorted(glob.glob(os.path.join(argv[1], "AR*_mu*"))):
        runs = fills_of(case_dir)
        if len(runs) < 3:
            continue
        for key in runs[0]:
            if key.endswith("_se") or key + "_se" not in runs[0]:
                continue
            vals, errs = [r.get(key) for r in runs], [r.get(key + "_se") for r in runs]
            cols = range(len(vals[0])) if isinstance(vals[0], list) else [None]
            for i in cols:
                v = [x[i] if i is not None and x else x for x in vals]
                e = [x[i] if i is not None and x else x for x in errs]
                name = key if i is None else f"{key}[{i + 1}]"
                for covered, m, mean, pi in stats.leave_one_out(v, e):
                    per_key.setdefault(name, []).append(covered)
                    if not covered:
                        misses.append(f"{os.path.basename(case_dir)} {name}: {m:.4g} against {mean:.4g} ± {pi:.3g}")
    print("| quantity | fills left out | covered by the others' 95 % prediction interval |\n|---|---|---|")
    total = []
    for name, hits in per_key.items():
        total += hits
        print(f"| {name} | {len(hits)} | {sum(hits) / len(hits):.0%} |")
    if total:
        print(f"| all | {len(total)} | {sum(total) / len(total):.1%} |")
    print("\nMisses:\n" + ("\n".join(f"- {m}" for m in misses) if misses else "none"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
