"""Straight-line fits of results that carry standard errors."""
import math
import numbers


def _finite(v):
    return isinstance(v, numbers.Real) and math.isfinite(v)


def weighted_line(x, y, se):
    """Least-squares line y = a + b x with weights 1/se^2: ((a, b), (se_a,
    se_b)). Points without a finite positive se are left out; None when fewer
    than two distinct x remain."""
    pts = [(float(a), float(b), float(s)) for a, b, s in zip(x, y, se)
           if _finite(a) and _finite(b) and _finite(s) and s > 0]
    if len({a for a, _, _ in pts}) < 2:
        return None
    w = [1 / s ** 2 for _, _, s in pts]
    sw = sum(w)
    xm = sum(wi * a for wi, (a, _, _) in zip(w, pts)) / sw
    ym = sum(wi * b for wi, (_, b, _) in zip(w, pts)) / sw
    sxx = sum(wi * (a - xm) ** 2 for wi, (a, _, _) in zip(w, pts))
    slope = sum(wi * (a - xm) * (b - ym) for wi, (a, b, _) in zip(w, pts)) / sxx
    return (ym - slope * xm, slope), (math.sqrt(1 / sw + xm ** 2 / sxx), math.sqrt(1 / sxx))


def ratio_excess(a, se_a, b, se_b):
    """a / b - 1 and its standard error by first-order propagation of
    independent errors: (r, se), se None when an error is missing; None when
    a or b is missing or b is 0."""
    if not (_finite(a) and _finite(b)) or b == 0:
        return None
    r = a / b - 1
    if not (_finite(se_a) and _finite(se_b)):
        return r, None
    return r, math.hypot(se_a / b, a * se_b / b ** 2)
