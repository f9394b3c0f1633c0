"""Combining independent fills (seeds) of a case: the random-effects mean,
its Student-t interval, and the prediction interval for one more fill.
docs/statistics.md §3 states the model and its checks."""
import math
import numbers

from scipy import stats as _st

from lsc import fit

LEVEL = 0.95  # the level of every interval the project reports


def _finite(v):
    return isinstance(v, numbers.Real) and not isinstance(v, bool) and math.isfinite(v)


def t_quantile(dof, level=LEVEL):
    """Two-sided Student-t quantile: t with P(|T| < t) = level for `dof`
    degrees of freedom (dof = inf: the normal quantile)."""
    p = 0.5 + level / 2
    return float(_st.norm.ppf(p)) if math.isinf(dof) else float(_st.t.ppf(p, dof))


def combine(means, ses):
    """Combines k fills' window means and within-run standard errors.

    Each fill's mean is the case's mean plus a frozen per-fill offset plus
    its run's own noise; the spread s of the k means already holds both,
    so the mean's standard error is s/sqrt(k) (the within-run errors are
    not added on top). s from a few fills is uncertain and can come out
    small by chance: it is not allowed below what the fills' own errors
    imply, sqrt(mean se_i^2) (when every fill has one). Intervals use
    Student-t with k - 1 degrees of freedom, or the normal quantile where
    that floor binds (dof = inf). One fill: its own error, the normal
    quantile, and no prediction interval.

    Returns a dict (mean, se, ci, pi, dof, k, s_between, se_between,
    se_within) or None without a finite mean; ci and pi are the half-widths
    of the 95 % confidence interval of the mean and of the prediction
    interval for one more fill, None where undefined."""
    pairs = [(float(m), float(s) if _finite(s) else None) for m, s in zip(means, ses) if _finite(m)]
    k = len(pairs)
    if k == 0:
        return None
    mean = sum(m for m, _ in pairs) / k
    has_all = all(s is not None for _, s in pairs)
    within = math.sqrt(sum(s * s for _, s in pairs)) / k if has_all else None
    out = {"mean": mean, "k": k, "se_within": within, "s_between": None, "se_between": None}
    if k == 1:
        se = pairs[0][1]
        out.update(se=se, dof=math.inf, ci=None if se is None else t_quantile(math.inf) * se, pi=None)
        return out
    s = math.sqrt(sum((m - mean) ** 2 for m, _ in pairs) / (k - 1))
    floor = math.sqrt(sum(e * e for _, e in pairs) / k) if has_all else 0.0
    # Where the floor binds, the spread is the runs' own noise, known from
    # their many snapshots rather than from k - 1 differences: normal quantile.
    dof = k - 1 if s >= floor else math.inf
    s_eff = max(s, floor)
    t = t_quantile(dof)
    out.update(s_between=s, se_between=s / math.sqrt(k), se=s_eff / math.sqrt(k), dof=dof,
               ci=t * s_eff / math.sqrt(k), pi=t * s_eff * math.sqrt(1 + 1 / k))
    return out


def line_fit(x, y, se):
    """fit.weighted_line with its lack-of-fit test: dict (intercept, slope,
    se_slope, chi2, dof, p, linear, ci) or None where no line can be fitted.
    Where the line is rejected (p < 1 - LEVEL) the slope's error is scaled
    by sqrt(chi2/dof) and `linear` is False: the dependence is not a line
    and its sign must be judged from the points. ci: the slope's 95 %
    half-width: the normal quantile where the error comes from the points'
    own errors (the line accepted), Student-t with the fit's dof where it
    was scaled by the residuals."""
    line = fit.weighted_line(x, y, se)
    if line is None:
        return None
    (a0, slope), (_, se_slope) = line
    pts = [(float(a), float(b), float(s)) for a, b, s in zip(x, y, se)
           if _finite(a) and _finite(b) and _finite(s) and s > 0]
    chi2 = sum(((b - a0 - slope * a) / s) ** 2 for a, b, s in pts)
    dof = len(pts) - 2
    p = float(_st.chi2.sf(chi2, dof)) if dof > 0 else 1.0
    linear = p >= 1 - LEVEL
    if not linear:
        se_slope *= math.sqrt(chi2 / dof)
    return {"intercept": a0, "slope": slope, "se_slope": se_slope, "chi2": chi2, "dof": dof, "p": p,
            "linear": linear, "ci": t_quantile(math.inf if linear else dof) * se_slope}


def leave_one_out(means, ses):
    """Each fill left out in turn: whether the prediction interval of the
    others (k - 1 >= 2 of them) covers it. [(covered, value, mean, pi)]."""
    out = []
    pts = [(m, s) for m, s in zip(means, ses) if _finite(m)]
    for i, (m, _) in enumerate(pts):
        rest = pts[:i] + pts[i + 1:]
        if len(rest) < 2:
            continue
        c = combine([x for x, _ in rest], [s for _, s in rest])
        out.append((abs(m - c["mean"]) <= c["pi"], m, c["mean"], c["pi"]))
    return out
