"""Read the files of the lsc pipeline (docs/hdf5-schema.md) as numpy arrays.

    import lsc                      # PYTHONPATH=<source>/python, or installed by cmake --install
    d = lsc.read_particles("particles.h5")      # equivalent diameters
    s = lsc.read_state("filled.h5")             # a State: bodies, spheres, domain, material
    run = lsc.Snapshots("sheared.h5")           # len(run), run.times, run.frame(k), run.series()
    f = lsc.read_fields("fields.h5")            # grid and per-snapshot fields (dict of arrays)
    p = lsc.read_profiles("profiles.h5")        # every dataset, attribute and the scene
    lsc.read_summary("summary.json")

Every reader checks the file's schema and kind and raises lsc.LscFileError
with the file name otherwise. Needs h5py and numpy (Debian: python3-h5py,
python3-numpy; run with /usr/bin/python3).
"""
import json
import os

import h5py
import numpy as np

try:
    import tomllib
except ImportError:  # Python < 3.11
    tomllib = None

__all__ = ["LscFileError", "kind", "config", "rotate", "read_particles", "State", "read_state", "Snapshots",
           "read_fields", "read_profiles", "read_summary"]


class LscFileError(Exception):
    """A file that is missing, not HDF5, not an lsc file, or of another kind."""


def _text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def _open(path, want=None):
    if not os.path.isfile(path):
        raise LscFileError(f"{path}: no such file")
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise LscFileError(f"{path}: not an HDF5 file ({e})") from None
    if _text(f.attrs.get("schema", "")) != "lsc":
        f.close()
        raise LscFileError(f"{path}: not an lsc file (no root attribute schema = \"lsc\")")
    k = _text(f.attrs.get("kind", ""))
    if want is not None and k not in (want if isinstance(want, tuple) else (want,)):
        f.close()
        raise LscFileError(f"{path}: is a '{k}' file, expected '{want}'")
    return f


def kind(path):
    """The file's kind: particles, state, snapshots, fields or profiles."""
    with _open(path) as f:
        return _text(f.attrs["kind"])


def _parse_toml(text):
    if tomllib is not None:
        return tomllib.loads(text)
    cfg, sec = {}, None
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if line.startswith("[") and line.endswith("]"):
            sec = cfg.setdefault(line[1:-1], {})
        elif "=" in line and sec is not None:
            k, v = (s.strip() for s in line.split("=", 1))
            try:
                sec[k] = json.loads(v)
            except ValueError:
                sec[k] = v.strip('"')
    return cfg


def config(path):
    """The scene stored in a file (/config), as a dict of sections."""
    with _open(path) as f:
        return _parse_toml(f["config"].asstr()[()]) if "config" in f else {}


def rotate(q, v):
    """Rotates vectors v (..., 3) by unit quaternions q (..., 4) given as w, x, y, z."""
    q = np.asarray(q, dtype=float)
    v = np.asarray(v, dtype=float)
    w, u = q[..., :1], q[..., 1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def read_particles(path):
    """The equivalent diameters of a particles file (lsc-generate) [m]."""
    with _open(path, "particles") as f:
        return f["particles/diameter"][()]


def read_template(path, d_eq=1.0):
    """The particles' template of a particles file (/particles/template):
    dict of shape, n, and the sphere offsets (n, 3) and radii (n) in the body
    frame for an equivalent diameter d_eq [m] (the body axis is body z)."""
    with _open(path, "particles") as f:
        if "particles/template" not in f:
            raise LscFileError(f"{path}: no /particles/template (a file from before templates were stored)")
        g = f["particles/template"]
        length = d_eq / float(g.attrs["equivalent"]) ** (1.0 / 3.0)
        return {"shape": _text(g.attrs["shape"]), "n": int(g.attrs["n"]),
                "offsets": g["offsets"][()] * length, "radii": g["radii"][()] * length}


# Schema version 1's material attribute names, and the scene's names that
# version 2 uses (libcommon/engine/material.cpp: material_keys).
_V1_MATERIAL_NAMES = {"E": "youngs", "nu": "poisson", "rho": "density", "mu": "friction", "A_n": "damping",
                      "k_n": "stiffness", "e": "restitution"}


def _material(attrs, version):
    """The numeric material attributes by the scene's names."""
    out = {}
    for k, v in attrs.items():
        if k.endswith("_units") or k == "law":
            continue
        out[_V1_MATERIAL_NAMES.get(k, k) if version == 1 else k] = float(v)
    return out


class State:
    """A state group as arrays. Bodies: x, v, w, q (w,x,y,z), mass, inertia,
    first, count, kinematic; spheres: sphere_r, sphere_body, sphere_offset and
    sphere_x (world positions, computed from the bodies: rods included);
    domain_lo, domain_hi, periodic; material and wall_material (dicts: "law"
    and the law's parameters by the scene's names, e.g. "friction"; the walls'
    are the particles' but where the file's /state/wall_material differs);
    time, step."""

    def __init__(self, g):
        b, s = g["bodies"], g["spheres"]
        self.x, self.v, self.w, self.q = (b[n][()] for n in ("x", "v", "w", "q"))
        self.mass, self.inertia = b["mass"][()], b["inertia"][()]
        self.first, self.count = b["first"][()], b["count"][()]
        self.kinematic = b["kinematic"][()].astype(bool)
        self.sphere_r, self.sphere_body, self.sphere_offset = s["r"][()], s["body"][()], s["offset"][()]
        self.domain_lo, self.domain_hi = g["domain/lo"][()], g["domain/hi"][()]
        self.periodic = g["domain/periodic"][()].astype(bool)
        # The law (a name; "hertz_mindlin" in files before it was stored) and its parameters.
        self.material = _material(g["material"].attrs, int(g.file.attrs.get("schema_version", 2)))
        law = g["material"].attrs.get("law", "hertz_mindlin")
        self.material["law"] = law.decode() if isinstance(law, bytes) else str(law)
        self.wall_material = dict(self.material)
        if "wall_material" in g:
            self.wall_material.update(_material(g["wall_material"].attrs, 2))
        self.time, self.step = float(g.attrs.get("time", 0.0)), int(g.attrs.get("step", 0))
        self.update_spheres()

    def update_spheres(self):
        """sphere_x from the bodies' x and q (after changing them)."""
        k = self.sphere_body
        self.sphere_x = self.x[k] + rotate(self.q[k], self.sphere_offset)

    @property
    def particles(self):
        """Indices of the particle (non-wall) bodies."""
        return np.flatnonzero(~self.kinematic)

    @property
    def rod_axis(self):
        """Unit axis (body z in the world: every template lies along it) of every body, (N, 3)."""
        return rotate(self.q, np.broadcast_to([0.0, 0.0, 1.0], self.x.shape))


def read_state(path, group=None):
    """The State of a state file (/state) or of a snapshot file (/final)."""
    with _open(path, ("state", "snapshots")) as f:
        g = group or ("state" if "state" in f else "final")
        if g not in f:
            raise LscFileError(f"{path}: no group /{g}")
        return State(f[g])


class Snapshots:
    """A snapshot series (sheared.h5). times, steps; frame(k) is the State
    at snapshot k (the static parts from /initial); contacts(k) a dict of
    the contact arrays; series() the per-step series."""

    def __init__(self, path):
        self.path = path
        with _open(path, "snapshots") as f:
            self.times = f["snapshots/time"][()]
            self.steps = f["snapshots/step"][()]
            self.initial = State(f["initial"])

    def __len__(self):
        return len(self.times)

    def frame(self, k):
        s = State.__new__(State)
        s.__dict__.update(self.initial.__dict__)
        with h5py.File(self.path, "r") as f:
            g = f["snapshots"]
            s.x, s.v, s.w, s.q = (g[n][k] for n in ("x", "v", "w", "q"))
        s.time, s.step = float(self.times[k]), int(self.steps[k])
        s.update_spheres()
        return s

    def contacts(self, k):
        with h5py.File(self.path, "r") as f:
            g = f["snapshots/contacts"]
            a, b = g["offset"][k], g["offset"][k + 1]
            return {n: g[n][a:b] for n in ("si", "sj", "bi", "bj", "point", "force", "shift")}

    def series(self):
        with h5py.File(self.path, "r") as f:
            return {n: d[()] for n, d in f["series"].items()} if "series" in f else {}


def _all(f):
    out = {}
    f.visititems(lambda n, o: out.__setitem__(n, o[()]) if isinstance(o, h5py.Dataset) else None)
    return out


def _attrs(f):
    out = {}
    f.visititems(lambda n, o: out.__setitem__(n, dict(o.attrs)) if isinstance(o, h5py.Group) and o.attrs else None)
    return out


def _read_all(path, kind):
    with _open(path, kind) as f:
        d = _all(f)
        d["attrs"] = _attrs(f)
    d["config"] = _parse_toml(_text(d.pop("config", b"")))
    return d


def read_fields(path):
    """Every dataset of a fields file by path ("grid/y_centres",
    "snapshots/phi" (n, ny, nz), "average/...", ...), "attrs" (group
    attributes by group) and "config"."""
    return _read_all(path, "fields")


def read_profiles(path):
    """Every dataset of a profiles file by path; estimates are (..., 6)
    arrays [mean, se, se_time, se_space, tau_int, n]; "attrs" and "config"."""
    return _read_all(path, "profiles")


def read_summary(path):
    """A summary.json (one seed's or a case's) as a dict. The friction is
    "friction", as in the scene; summaries written before it had that name
    call it "mu", which is read as "friction"."""
    try:
        with open(path) as fh:
            s = json.load(fh)
    except (OSError, ValueError) as e:
        raise LscFileError(f"{path}: {e}") from None
    if isinstance(s, dict) and "mu" in s and "friction" not in s:
        s["friction"] = s.pop("mu")
    return s
