"""Error measures of the accuracy sweeps (docs/accuracy.md): what one point
of a sweep gives for the study's observables, its error against the sweep's
reference with the standard error of that error, the drift of a series, and
the Pareto front of error against cost.

    import lsc.accuracy as acc
    p = acc.read_point("runs/accuracy/base/AR1_mu0.4")   # every seed of one point
    e = acc.error(p, ref, "p_A")                          # dict: error, se, rel, rel_se, z, paired
    acc.pareto_front(cost, err)                           # indices, cheapest first
    acc.drift(t, y)                                       # slope and its standard error
"""
import glob
import json
import math
import os
import re

import numpy as np

import lsc
from lsc import atomic

# The observables of the study, from each seed's summary.json (lsc-profiles)
# and from sheared.h5 (the rest): key -> label. delta_p_mid is the middle
# slice of the middle layer (j = 2).
OBSERVABLES = {
    "delta_p_1": "ΔP_1 (lowest slice of the middle layer) [Pa]",
    "delta_p_mid": "ΔP_2 (middle slice) [Pa]",
    "delta_p_3": "ΔP_3 (highest slice) [Pa]",
    "delta_p_start_mid": "ΔP_2 of the filled bed (t = 0) [Pa]",
    "p_A": "⟨P⟩_z at A [Pa]",
    "p_B": "⟨P⟩_z at B [Pa]",
    "delta_phi": "φ_A − φ_B",
    "theta_x_A_deg": "⟨θ_x⟩ at A [deg]",
    "theta_x_B_deg": "⟨θ_x⟩ at B [deg]",
    "sigma_xx_A": "σ_xx at A [Pa]",
    "sigma_yy_A": "σ_yy at A [Pa]",
    "sigma_zz_A": "σ_zz at A [Pa]",
    "band_width": "band width W [m]",
    "kinetic_energy": "E_kin per particle [J]",
    "contacts_per_particle": "contacts per particle",
    "mean_overlap": "mean overlap / d",
    "max_overlap": "max overlap / d",
}
# Errors relative to the reference's value, except these, relative to the
# reference's p_A (a difference of pressures) and phi_A (of packings).
RELATIVE_TO = {"delta_p_1": "p_A", "delta_p_mid": "p_A", "delta_p_3": "p_A", "delta_p_start_mid": "p_A",
               "delta_phi": "phi_A"}


def mean_se(y, batches=10):
    """Mean of a correlated series and its standard error by batch means
    (the series cut into `batches` consecutive blocks)."""
    y = np.asarray(y, dtype=float)
    if len(y) < 2 * batches:
        return float(np.mean(y)), float("nan")
    blocks = np.array([b.mean() for b in np.array_split(y, batches)])
    return float(y.mean()), float(blocks.std(ddof=1) / math.sqrt(batches))


def drift(t, y):
    """Least-squares slope of y(t) and its standard error, corrected for
    lag-1 autocorrelation of the residuals (an AR(1) noise: the variance of
    the slope grows by (1 + rho) / (1 - rho))."""
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    if len(t) < 4:
        raise ValueError("drift: needs at least 4 points")
    tc = t - t.mean()
    slope = float(np.dot(tc, y - y.mean()) / np.dot(tc, tc))
    res = y - y.mean() - slope * tc
    var = np.dot(res, res) / (len(t) - 2)
    rho = float(np.dot(res[1:], res[:-1]) / np.dot(res, res)) if np.dot(res, res) > 0 else 0.0
    rho = min(max(rho, 0.0), 0.99)
    return slope, float(math.sqrt(var / np.dot(tc, tc) * (1 + rho) / (1 - rho)))


def pareto_front(cost, error):
    """Indices of the points that no other point beats in both cost and
    error (lower is better; ties in both keep the first), cheapest first."""
    cost, error = np.asarray(cost, dtype=float), np.asarray(error, dtype=float)
    order = np.lexsort((error, cost))
    front, best = [], math.inf
    for i in order:
        if error[i] < best:
            front.append(int(i))
            best = error[i]
    return front


def combine(values, ses):
    """Mean over seeds and its standard error, the rule of lsc-summary:
    se^2 = s_between^2 / k + sum(se_i^2) / k^2 over k seeds."""
    v, s = np.asarray(values, dtype=float), np.asarray(ses, dtype=float)
    k = len(v)
    within = float(np.sum(s * s)) / k**2
    between = float(np.var(v, ddof=1)) / k if k > 1 else 0.0
    return float(v.mean()), math.sqrt(within + between)


def _series_observables(sheared, window, n_particles):
    s = lsc.Snapshots(sheared).series()
    sel = (s["time"] >= window[0]) & (s["time"] <= window[1])
    out = {}
    for key, y in (("kinetic_energy", s["kinetic_energy"] / n_particles),
                   ("contacts_per_particle", s["contacts"] / n_particles)):
        out[key] = mean_se(y[sel])
    return out


def _snapshot_overlaps(sheared, window):
    """Overlaps (relative to the smaller sphere's diameter) and normal
    relative speeds of every contact of the snapshots in the window."""
    run = lsc.Snapshots(sheared)
    overlaps, speeds, means = [], [], []
    for k in np.flatnonzero((run.times >= window[0]) & (run.times <= window[1])):
        s, c = run.frame(k), run.contacts(k)
        d = s.sphere_x[c["si"]] - s.sphere_x[c["sj"]] - c["shift"]
        dist = np.linalg.norm(d, axis=1)
        ri, rj = s.sphere_r[c["si"]], s.sphere_r[c["sj"]]
        rel = (ri + rj - dist) / (2 * np.minimum(ri, rj))
        overlaps.append(rel)
        means.append(rel.mean())
        bi, bj = c["bi"], c["bj"]
        vi = s.v[bi] + np.cross(s.w[bi], s.sphere_x[c["si"]] - s.x[bi])
        vj = s.v[bj] + np.cross(s.w[bj], s.sphere_x[c["sj"]] - s.x[bj])
        speeds.append(np.abs(np.einsum("ij,ij->i", vi - vj, d / dist[:, None])))
    if not overlaps:
        raise lsc.LscFileError(f"{sheared}: no snapshot in the window {window}")
    overlaps, speeds = np.concatenate(overlaps), np.concatenate(speeds)
    m = mean_se(means, batches=min(5, len(means) // 2)) if len(means) >= 4 else (float(np.mean(means)), math.nan)
    return {"mean_overlap": m, "max_overlap": (float(overlaps.max()), math.nan),
            "normal_speed_p999": float(np.quantile(speeds, 0.999)), "normal_speed_max": float(speeds.max())}


def _timing(seed_dir):
    out = {}
    for stage in ("generate", "fill", "shear", "coarsegrain", "profiles"):
        f = os.path.join(seed_dir, "timing", stage)
        if os.path.isfile(f):
            out[stage] = float(open(f).read())
    return out


def read_seed(seed_dir):
    """One fill of a point: the observables (value, se), what it used, its cost."""
    summary = lsc.read_summary(os.path.join(seed_dir, "summary.json"))
    sheared = os.path.join(seed_dir, "sheared.h5")
    cfg = lsc.config(sheared)
    window = summary["window"]
    final = lsc.read_state(sheared)
    n = int(np.count_nonzero(~final.kinematic))
    obs = {}
    for key in OBSERVABLES:
        if key in summary and summary[key] is not None:
            obs[key] = (summary[key], summary.get(key + "_se") or math.nan)
    for j, key in enumerate(("delta_p_1", "delta_p_mid", "delta_p_3")):
        obs[key] = (summary["delta_p"][j], summary["delta_p_se"][j])
    obs["delta_p_start_mid"] = (summary["delta_p_start"][1], summary["delta_p_start_se"][1])
    obs["phi_A"] = (summary["phi_A"], summary["phi_A_se"])
    obs.update(_series_observables(sheared, window, n))
    snap = _snapshot_overlaps(sheared, window)
    obs["mean_overlap"], obs["max_overlap"] = snap.pop("mean_overlap"), snap.pop("max_overlap")
    with lsc._open(os.path.join(seed_dir, "filled.h5"), "state") as f:
        fill_x = f["state/bodies/x"][()]
        fill_steps = int(f["state"].attrs.get("step", 0))
    # The work of fill and shear in sphere-steps (spheres, walls included,
    # times steps): a cost that does not depend on what else ran on the machine.
    work = (fill_steps + final.step) * len(final.sphere_r)
    threads = int(cfg["run"]["threads"]) or int(re.search(r"--threads (\d+)", lsc._text(
        _root_attr(sheared, "command_line")) + " --threads 0").group(1)) or 1
    # The analysis settings are those of this point's profiles (its runs may
    # be another point's, linked).
    analysis = lsc.config(os.path.join(seed_dir, "profiles.h5"))
    return {"dir": seed_dir, "seed": int(cfg["particles"]["seed"]), "config": cfg, "window": window,
            "analysis_config": analysis,
            "run": os.path.realpath(sheared), "work": work,
            "own_run": not os.path.islink(sheared),
            "dt": _used_dt(sheared), "particles": n, "obs": obs, "speeds": snap, "timing": _timing(seed_dir),
            "threads": threads, "fill_x": fill_x}


def _root_attr(path, name):
    with lsc._open(path) as f:
        return f.attrs.get(name, "")


def _used_dt(sheared):
    with lsc._open(sheared, "snapshots") as f:
        t, steps = f["snapshots/time"][()], f["snapshots/step"][()]
    return float((t[-1] - t[0]) / (steps[-1] - steps[0]))


def read_point(case_dir):
    """Every seed<k>/ of one case folder of a sweep point."""
    seeds = sorted(glob.glob(os.path.join(case_dir, "seed*")), key=lambda d: int(d.rsplit("seed", 1)[1]))
    if not seeds:
        raise lsc.LscFileError(f"{case_dir}: no seed folder")
    out = [read_seed(d) for d in seeds]
    ends = {(s["config"]["shear"]["end_time"], tuple(s["window"])) for s in out}
    if len(ends) != 1:
        raise ValueError(f"{case_dir}: seeds with different end times or windows {sorted(ends)}")
    return {"dir": case_dir, "seeds": out}


def value(point, key):
    """Mean over the point's seeds and its standard error."""
    have = [s["obs"][key] for s in point["seeds"] if key in s["obs"]]
    if not have:
        return math.nan, math.nan
    return combine([v for v, _ in have], [0.0 if math.isnan(e) else e for _, e in have])


def core_hours(point, rate=None, analysis_only=False):
    """Core-hours per seed of the stages the point ran itself: measured
    (wall time x threads), or, with `rate` (sphere-steps per core-second,
    measured on an unloaded machine), the fill and shear modelled from
    their work. A point that analyses another's
    runs has only its coarse-graining and profiles; `analysis_only` counts
    only those for every point (a sweep of the analysis)."""
    t = []
    for s in point["seeds"]:
        stages = s["timing"]
        if analysis_only:
            stages = {k: v for k, v in stages.items() if k in ("coarsegrain", "profiles")}
            t.append(sum(stages.values()) * s["threads"])
        elif rate and s.get("own_run", True):
            t.append(s["work"] / rate)  # fill and shear, modelled
        else:
            t.append(sum(stages.values()) * s["threads"])
    return float(np.mean(t)) / 3600


def error(point, ref, key):
    """Error of `key` at `point` against `ref`: the mean difference over
    seeds, with its standard error, relative to the reference (RELATIVE_TO)
    and as z = error / se. Seed by seed where both sheared the same fill
    (the fill-to-fill spread cancels; the two runs' window errors add), or
    analysed the same run (the run's noise is common to both: the error
    comes from the spread of the differences over seeds alone); else the
    difference of the two means."""
    ref_by_seed = {s["seed"]: s for s in ref["seeds"]}
    # Paired over the fills both points have (base has a third the others lack).
    have = [(s, ref_by_seed[s["seed"]]) for s in point["seeds"]
            if s["seed"] in ref_by_seed and key in s["obs"] and key in ref_by_seed[s["seed"]]["obs"]]
    same_fill = bool(have) and all(
        r["fill_x"].shape == s["fill_x"].shape and np.array_equal(r["fill_x"], s["fill_x"]) for s, r in have)
    same_run = same_fill and all(s.get("run") is not None and s.get("run") == r.get("run") for s, r in have)
    if same_fill and have:
        d = [s["obs"][key][0] - r["obs"][key][0] for s, r in have]
        se_i = [0.0 if same_run else math.hypot(_z(s["obs"][key][1]), _z(r["obs"][key][1])) for s, r in have]
        err, se = combine(d, se_i)
        if same_run and len(d) < 2:
            se = math.nan  # one seed of the same run: no estimate of the spread
    else:
        (v, sv), (r, sr) = value(point, key), value(ref, key)
        err, se = v - r, math.hypot(sv, sr)
    scale = abs(value(ref, RELATIVE_TO.get(key, key))[0])
    rel = err / scale if scale > 0 else math.nan
    return {"error": err, "se": se, "rel": rel, "rel_se": se / scale if scale > 0 else math.nan,
            "z": err / se if se > 0 else math.nan, "paired": "same run" if same_run else bool(same_fill)}


def _z(x):
    return 0.0 if x is None or math.isnan(x) else x


def duration(profiles_path, blocks=4):
    """How the middle-slice pressure difference Delta P_2 = P_A - P_B and
    <theta_x> at A converge with strain: the snapshot series after the
    first quarter cut into `blocks` equal windows of strain, each window's
    mean with its batch-means se, and the drift (slope per strain) over the
    second half with its se. The strain is lambda = V0 t / d_p."""
    p = lsc.read_profiles(profiles_path)
    cfg = p["config"]
    lam = p["time_series/time"] * cfg["cell"]["shear_speed"] / cfg["cell"]["wall_diameter"]
    series = {"delta_p_mid": p["time_series/slice_pressure_A"][:, 1] - p["time_series/slice_pressure_B"][:, 1],
              "p_A": p["time_series/pressure_A"], "theta_x_A_deg": p["time_series/theta_x_A"]}
    out = {"strain": lam.tolist(), "series": {}, "steady_from": dict(p["attrs"].get("steady", {})),
           "youngs": cfg["material"].get("youngs"),  # (none for the linear law)
           "end_time": cfg["shear"]["end_time"],
           "x_length_dp": cfg["cell"]["size"][0]}
    start = len(lam) // 4
    edges = np.linspace(lam[start], lam[-1], blocks + 1)
    for key, y in series.items():
        y = np.asarray(y, dtype=float)
        if not np.isfinite(y).any():
            continue
        rows = []
        for a, b in zip(edges[:-1], edges[1:]):
            sel = (lam >= a) & (lam <= b) & np.isfinite(y)
            m, se = mean_se(y[sel], batches=min(5, max(2, int(sel.sum()) // 3))) if sel.sum() >= 4 else (math.nan,
                                                                                                           math.nan)
            rows.append({"from": float(a), "to": float(b), "mean": m, "se": se})
        half = (lam >= lam[len(lam) // 2]) & np.isfinite(y)
        slope, slope_se = drift(lam[half], y[half]) if half.sum() >= 4 else (math.nan, math.nan)
        out["series"][key] = {"values": y.tolist(), "blocks": rows, "drift_per_strain": slope,
                              "drift_se": slope_se}
    return out


def to_json(obj):
    """NaN -> None, numpy -> Python, for json.dump."""
    if isinstance(obj, dict):
        return {k: to_json(v) for k, v in obj.items() if k != "fill_x"}
    if isinstance(obj, (list, tuple)):
        return [to_json(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        return None if math.isnan(obj) else float(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def write_json(path, obj):
    atomic.write_text(path, json.dumps(to_json(obj), indent=1))
