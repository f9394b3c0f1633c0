#!/usr/bin/python3
"""inflight.py: carry unfinished shears to a new machine in a few MB each.

  inflight.py save RUNS DEST --bin BIN     (before a machine stops)
  inflight.py restore DEST RUNS            (on the next machine, then make)
  inflight.py flags FILL                   (the flags Makefile.runs continues FILL with)

save: for every fill RUNS/<case>/seed<s>/ whose shear has checkpoints
(sheared.h5.partial/) but no sheared.h5, ends a copy of the run at its last
checkpoint (`lsc-shear --resume --finish` on a copy of the checkpoints) and
keeps of it what a continuation needs: the snapshots at t = 0 (the filled
bed) and at the checkpoint, the per-step series, the state at the
checkpoint (contact history included) and the provenance, as DEST/<case>/seed<s>/inflight.h5, with
inflight.json (time reached, the end time the run was making for, the
tools' commit from BIN/COMMIT, date, host). The running shear is not
touched. The snapshots between t = 0 and the checkpoint are not kept: a
continued fill lacks them (its time series have a gap there; its window
is whole when the checkpoint lies before the window's start; a window
"run" starts at the steady state, which may lie before the checkpoint).

restore: copies every DEST/<case>/seed<s>/inflight.* into RUNS where that
fill has no sheared.h5 yet; Makefile.runs then continues it from there
(`lsc-shear --extend inflight.h5 --end-time <the run's end time>`)
instead of starting the shear over. Cases DEST holds that RUNS has
finished are reported, so that DEST can be cleaned up.
"""
import argparse
import datetime
import glob
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import tomllib

import h5py
import numpy as np


def _text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def thin(src, dst):
    """Writes dst: src (a sheared.h5) with its first snapshot (t = 0) and its
    last (the checkpoint) only."""
    with h5py.File(src, "r") as a, h5py.File(dst + ".tmp", "w") as b:
        for k, v in a.attrs.items():
            b.attrs[k] = v
        for name in a:
            if name != "snapshots":
                a.copy(a[name], b, name)
        s, t = a["snapshots"], b.create_group("snapshots")
        n = s["time"].shape[0]
        keep = sorted({0, n - 1})
        off = s["contacts/offset"][:]
        spans = [(int(off[k]), int(off[k + 1])) for k in keep]

        def put(group, name, ds, rows):
            out = group.create_dataset(name, data=rows, maxshape=(None,) + ds.shape[1:], chunks=True,
                                       compression="gzip")
            for k, v in ds.attrs.items():
                out.attrs[k] = v

        for k, v in s.attrs.items():
            t.attrs[k] = v
        for name, ds in s.items():
            if not isinstance(ds, h5py.Group):
                put(t, name, ds, ds[keep])
        c, tc = s["contacts"], t.create_group("contacts")
        for k, v in c.attrs.items():
            tc.attrs[k] = v
        sizes = [hi - lo for lo, hi in spans]
        for name, ds in c.items():
            if name == "offset":
                put(tc, name, ds, [0] + [sum(sizes[:i + 1]) for i in range(len(sizes))])
            else:
                put(tc, name, ds, np.concatenate([ds[lo:hi] for lo, hi in spans]))
    os.replace(dst + ".tmp", dst)


def save(runs, dest, bin_dir):
    commit = "unknown"
    if os.path.exists(os.path.join(bin_dir, "COMMIT")):
        with open(os.path.join(bin_dir, "COMMIT")) as fh:
            commit = fh.read().strip()
    n = 0
    for partial in sorted(glob.glob(os.path.join(runs, "AR*_mu*", "seed*", "sheared.h5.partial"))):
        fill = os.path.dirname(partial)
        if os.path.exists(os.path.join(fill, "sheared.h5")):
            continue
        segs = sorted(p for p in glob.glob(os.path.join(partial, "seg_*.h5")) if ".tmp." not in p)
        if not segs:
            continue
        rel = os.path.relpath(fill, runs)
        with tempfile.TemporaryDirectory(dir=os.path.dirname(os.path.abspath(dest)) or ".") as tmp:
            os.makedirs(os.path.join(tmp, "sheared.h5.partial"))
            for p in segs:
                shutil.copy2(p, os.path.join(tmp, "sheared.h5.partial"))
            # The checkpoints' own settings (the run's overrides included).
            with h5py.File(segs[0], "r") as f:
                cfg = _text(f["config"][()])
            scene = os.path.join(tmp, "scene.toml")
            with open(scene, "w") as fh:
                fh.write(cfg)
            out = os.path.join(tmp, "sheared.h5")
            # --finish wants a window inside the time reached; the run's own
            # window goes back in when the fill is continued (inflight.json).
            # A window "run" (from the steady state on) needs no change.
            settings = tomllib.loads(cfg)
            window = settings["coarsegrain"]["window"]
            min_strain = settings["shear"].get("min_strain_before_window", 0.0)  # (newer tools only)
            cmd = [os.path.join(bin_dir, "lsc-shear"), "-i", os.path.join(fill, "filled.h5"), "-o", out, "--config",
                   scene, "--resume", "--finish", "-q"]
            if window != "run":
                cmd += ["--set", f"coarsegrain.window=[0,{window[1]!r}]"]
            if min_strain and window != "run":  # a window from 0 must be allowed here
                cmd += ["--set", "shear.min_strain_before_window=0"]
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
            target = os.path.join(dest, rel)
            os.makedirs(target, exist_ok=True)
            thin(out, os.path.join(target, "inflight.h5"))
            with h5py.File(out, "r") as f:
                reached = float(f["snapshots/time"][-1])
        info = {"fill": rel, "time_reached": reached, "end_time": settings["shear"]["end_time"],
                "window": window, "min_strain_before_window": min_strain, "tools_commit": commit, "saved": datetime.datetime.now().isoformat(timespec="seconds"), "host": socket.gethostname(),
                "segments": len(segs)}
        with open(os.path.join(target, "inflight.json"), "w") as fh:
            json.dump(info, fh, indent=1)
        print(f"inflight.py: {rel}: saved at t = {reached:g} s of {info['end_time']:g} s")
        n += 1
    print(f"inflight.py: {n} unfinished fill(s) saved into {dest}")
    return 0


def restore(dest, runs):
    n = 0
    for info_path in sorted(glob.glob(os.path.join(dest, "AR*_mu*", "seed*", "inflight.json"))):
        src = os.path.dirname(info_path)
        rel = os.path.relpath(src, dest)
        fill = os.path.join(runs, rel)
        if os.path.exists(os.path.join(fill, "sheared.h5")):
            print(f"inflight.py: {rel}: finished in {runs}; remove {src} from {dest}")
            continue
        os.makedirs(fill, exist_ok=True)
        for name in ("inflight.h5", "inflight.json"):
            shutil.copy2(os.path.join(src, name), os.path.join(fill, name))
        print(f"inflight.py: {rel}: restored; make continues it")
        n += 1
    print(f"inflight.py: {n} fill(s) restored into {runs}")
    return 0


def flags(fill):
    """The lsc-shear flags that continue a restored fill to its own end time
    and window (Makefile.runs)."""
    with open(os.path.join(fill, "inflight.json")) as fh:
        d = json.load(fh)
    w = d["window"]
    extra = (f" --set shear.min_strain_before_window={d['min_strain_before_window']!r}"
             if d.get("min_strain_before_window") and w != "run" else "")
    window = "run" if w == "run" else f"[{w[0]!r},{w[1]!r}]"
    print(f"--end-time {d['end_time']!r} --set coarsegrain.window={window}{extra}")
    return 0


def main(argv):
    ap = argparse.ArgumentParser(prog="inflight.py", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("save")
    s.add_argument("runs")
    s.add_argument("dest")
    s.add_argument("--bin", required=True, help="the study's (frozen) tools")
    r = sub.add_parser("restore")
    r.add_argument("dest")
    r.add_argument("runs")
    f = sub.add_parser("flags")
    f.add_argument("fill", help="a restored fill's folder (holds inflight.json)")
    a = ap.parse_args(argv[1:])
    try:
        if a.cmd == "save":
            return save(a.runs, a.dest, a.bin)
        if a.cmd == "flags":
            return flags(a.fill)
        return restore(a.dest, a.runs)
    except (OSError, subprocess.CalledProcessError, KeyError) as e:
        print(f"inflight.py: error: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
