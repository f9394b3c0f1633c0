#!/usr/bin/python3
"""check_layers.py [SOURCE_DIR]: the parts of libcommon/ depend one way,
base <- engine <- io <- scene <- analysis, and vtk beside analysis (on
base, engine and io): no file includes a header of a part above its own.
The file format (io) knows the state, not the simulation. Prints each
violation and exits 1, else 0."""
import glob
import os
import re
import sys

ORDER = {"base": 0, "engine": 1, "io": 2, "scene": 3, "analysis": 4, "vtk": 4}
ALLOWED = {p: {q for q in ORDER if ORDER[q] < ORDER[p] or q == p} for p in ORDER}
ALLOWED["vtk"] = {"base", "engine", "io", "vtk"}
FORBIDDEN = {("io", "engine/simulation.hpp"), ("io", "engine/validation.hpp")}


def main(root):
    bad = []
    files = glob.glob(os.path.join(root, "libcommon", "*", "*.[ch]pp"))
    if not files:
        sys.exit(f"check_layers: no libcommon/<part>/ files under {root}")
    for f in sorted(files):
        part = os.path.basename(os.path.dirname(f))
        if part not in ORDER:
            bad.append(f"{f}: part '{part}' is not in the layering")
            continue
        for n, line in enumerate(open(f), 1):
            m = re.match(r'#include "libcommon/([a-z]+)/([a-z_0-9]+\.hpp)"', line)
            if not m:
                continue
            if m.group(1) not in ALLOWED[part] or (part, f"{m.group(1)}/{m.group(2)}") in FORBIDDEN:
                bad.append(f"{os.path.relpath(f, root)}:{n}: {part} includes {m.group(1)}/{m.group(2)}")
    for b in bad:
        print(b)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "."))
