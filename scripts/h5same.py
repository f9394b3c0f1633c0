#!/usr/bin/python3
"""h5same.py A.h5 B.h5: are two lsc files the same bit for bit, apart from
when and how they were made? Compares every dataset (values, dtype, shape)
and every attribute except the root's created/command_line; /config is
compared as text and its differing lines are listed. Exit 0 when the same,
1 when not (the differences on stdout)."""
import sys

import h5py
import numpy as np

SKIP_ROOT = {"created", "command_line"}


def same(a, b):
    """Equal values, NaN equal to NaN (attributes)."""
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype.kind == "f" and b.dtype.kind == "f":
        return a.shape == b.shape and a.tobytes() == b.tobytes()
    return np.array_equal(a, b)


def items(f):
    out = {}
    f.visititems(lambda n, o: out.__setitem__(n, o))
    return out


def main(a_path, b_path):
    diffs = []
    with h5py.File(a_path, "r") as a, h5py.File(b_path, "r") as b:
        for k in set(a.attrs) ^ set(b.attrs):
            if k not in SKIP_ROOT:
                diffs.append(f"/ attribute {k} in one file only")
        for k in set(a.attrs) & set(b.attrs) - SKIP_ROOT:
            if not same(a.attrs[k], b.attrs[k]):
                diffs.append(f"/ attribute {k}: {a.attrs[k]!r} != {b.attrs[k]!r}")
        ia, ib = items(a), items(b)
        for n in sorted(set(ia) ^ set(ib)):
            diffs.append(f"/{n}: in one file only")
        for n in sorted(set(ia) & set(ib)):
            x, y = ia[n], ib[n]
            for k in set(x.attrs) | set(y.attrs):
                if k not in x.attrs or k not in y.attrs or not same(x.attrs[k], y.attrs[k]):
                    diffs.append(f"/{n} attribute {k} differs")
            if not isinstance(x, h5py.Dataset):
                continue
            if n == "config":
                la, lb = x.asstr()[()].splitlines(), y.asstr()[()].splitlines()
                diffs += [f"/config: {l}" for l in sorted(set(la) ^ set(lb))]
                continue
            va, vb = x[()], y[()]
            if x.dtype != y.dtype or np.shape(va) != np.shape(vb):
                diffs.append(f"/{n}: dtype or shape differs")
            elif not np.array_equal(np.asarray(va).view(np.uint8) if np.asarray(va).dtype.kind == "f" else va,
                                    np.asarray(vb).view(np.uint8) if np.asarray(vb).dtype.kind == "f" else vb):
                diffs.append(f"/{n}: values differ (max |a - b| = "
                             f"{np.nanmax(np.abs(np.asarray(va, float) - np.asarray(vb, float))):.3g})")
    for d in diffs:
        print(d)
    return 1 if diffs else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1], sys.argv[2]))
