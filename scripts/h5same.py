#!/usr/bin/python3
"""h5same.py [--rtol R] [--atol A] [--structure] [--ignore NAME]... A.h5 B.h5: are two lsc
files the same bit for bit, apart from when and how they were made?
Compares every dataset (values, dtype, shape) and every attribute except
the root's created/command_line and the --ignore'd attribute names; /config
is compared as text and its differing lines are listed. With --rtol or
--atol, floating-point values (datasets and attributes) need only agree
within |a - b| <= atol + rtol |b|. With --structure, only the layout is
compared: the same groups and datasets, each of the same dtype and rank,
the same attribute names, and /config as text (for files of two builds
whose chaotic runs differ from the last bits on). Exit 0 when the same, 1
when not (the differences on stdout)."""
import argparse
import sys

import h5py
import numpy as np

SKIP_ROOT = {"created", "command_line"}
TOL = {"rtol": 0.0, "atol": 0.0, "structure": False}


def same(a, b):
    """Equal values (floats: bit for bit, or within TOL), NaN equal to NaN."""
    a, b = np.asarray(a), np.asarray(b)
    if TOL["structure"]:
        return a.dtype.kind == b.dtype.kind and a.ndim == b.ndim
    if a.dtype.kind == "f" and b.dtype.kind == "f":
        if a.shape != b.shape:
            return False
        if TOL["rtol"] == 0 and TOL["atol"] == 0:
            return a.tobytes() == b.tobytes()
        return bool(np.allclose(a, b, rtol=TOL["rtol"], atol=TOL["atol"], equal_nan=True))
    return np.array_equal(a, b)


def items(f):
    out = {}
    f.visititems(lambda n, o: out.__setitem__(n, o))
    return out


def main(a_path, b_path, ignore=()):
    diffs = []
    with h5py.File(a_path, "r") as a, h5py.File(b_path, "r") as b:
        skip = SKIP_ROOT | set(ignore)
        for k in set(a.attrs) ^ set(b.attrs):
            if k not in skip:
                diffs.append(f"/ attribute {k} in one file only")
        for k in set(a.attrs) & set(b.attrs) - skip:
            if not same(a.attrs[k], b.attrs[k]):
                diffs.append(f"/ attribute {k}: {a.attrs[k]!r} != {b.attrs[k]!r}")
        ia, ib = items(a), items(b)
        for n in sorted(set(ia) ^ set(ib)):
            diffs.append(f"/{n}: in one file only")
        for n in sorted(set(ia) & set(ib)):
            x, y = ia[n], ib[n]
            for k in (set(x.attrs) | set(y.attrs)) - set(ignore):
                if k not in x.attrs or k not in y.attrs or not same(x.attrs[k], y.attrs[k]):
                    diffs.append(f"/{n} attribute {k} differs")
            if not isinstance(x, h5py.Dataset):
                continue
            if n == "config":
                la, lb = x.asstr()[()].splitlines(), y.asstr()[()].splitlines()
                diffs += [f"/config: {l}" for l in sorted(set(la) ^ set(lb))]
                continue
            if TOL["structure"]:
                if x.dtype != y.dtype or x.ndim != y.ndim:
                    diffs.append(f"/{n}: dtype or rank differs")
                continue
            va, vb = x[()], y[()]
            if x.dtype != y.dtype or np.shape(va) != np.shape(vb):
                diffs.append(f"/{n}: dtype or shape differs")
            elif not same(va, vb):
                with np.errstate(invalid="ignore"):  # inf - inf (the walls' masses)
                    d = np.abs(np.asarray(va, float) - np.asarray(vb, float))
                    rel = d / np.maximum(np.abs(np.asarray(vb, float)), np.finfo(float).tiny)
                diffs.append(f"/{n}: values differ (max |a - b| = {np.nanmax(d):.3g}, "
                             f"max |a - b| / |b| = {np.nanmax(rel):.3g})")
    for d in diffs:
        print(d)
    return 1 if diffs else 0


if __name__ == "__main__":
    ap = argparse.ArgumentParser(usage=__doc__)
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--rtol", type=float, default=0.0)
    ap.add_argument("--atol", type=float, default=0.0)
    ap.add_argument("--structure", action="store_true")
    ap.add_argument("--ignore", action="append", default=[], help="an attribute name to leave out")
    args = ap.parse_args()
    if not (args.rtol >= 0 and args.atol >= 0):
        sys.exit("h5same.py: --rtol and --atol must be >= 0")
    TOL.update(rtol=args.rtol, atol=args.atol, structure=args.structure)
    sys.exit(main(args.a, args.b, args.ignore))
