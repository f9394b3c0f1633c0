#!/usr/bin/python3
"""The fill combination of python/lsc/stats.py against synthetic studies of
known truth: each fill's series is the true mean plus a frozen per-fill
offset plus correlated noise, analysed as the study analyses a run (window
mean, within-run error). The mean's 95 % interval must cover the true mean,
and the prediction interval a further fill, about 95 % of the time; the old
rule (2 standard errors with the within-run errors added on top) must not."""
import math
import os
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
from lsc import stats  # noqa: E402

REPS = 3000


def fills(rng, k, offset_sd, noise_sd, n=200, phi=0.5):
    """k fills of a case with true mean 0: per fill a frozen offset
    N(0, offset_sd) and AR(1) noise of stationary sd noise_sd over n
    snapshots. Returns the window means and their within-run errors (the
    exact AR(1) standard error of a mean, as a well-estimated se_i)."""
    eps = rng.normal(0, noise_sd * math.sqrt(1 - phi * phi), (k, n))
    x = np.empty((k, n))
    x[:, 0] = rng.normal(0, noise_sd, k)
    for t in range(1, n):
        x[:, t] = phi * x[:, t - 1] + eps[:, t]
    tau = (1 + phi) / (2 * (1 - phi))
    se = noise_sd * math.sqrt(2 * tau / n)
    return x.mean(axis=1) + rng.normal(0, offset_sd, k), [se] * k


class Coverage(unittest.TestCase):
    def coverage(self, offset_sd, noise_sd, k=3, seed=1):
        rng = np.random.default_rng(seed)
        mean_hits = pred_hits = old_hits = 0
        for _ in range(REPS):
            m, se = fills(rng, k + 1, offset_sd, noise_sd)
            c = stats.combine(m[:k], se[:k])
            mean_hits += abs(c["mean"]) < c["ci"]
            pred_hits += abs(m[k] - c["mean"]) < c["pi"]
            # The rule before: se^2 = s^2/k + sum se_i^2/k^2, two standard errors.
            old = math.sqrt(c["s_between"] ** 2 / k + sum(e * e for e in se[:k]) / k ** 2)
            old_hits += abs(c["mean"]) < 2 * old
        return mean_hits / REPS, pred_hits / REPS, old_hits / REPS

    def test_frozen_offsets_dominate(self):
        # The quasi-static bulk: fills differ by far more than a run's noise.
        mean, pred, old = self.coverage(offset_sd=10.0, noise_sd=1.0)
        self.assertAlmostEqual(mean, 0.95, delta=0.02)
        self.assertAlmostEqual(pred, 0.95, delta=0.02)
        self.assertLess(old, 0.88)  # two errors with k = 3 is an ~82 % interval

    def test_run_noise_dominates(self):
        # No offsets: the floor from the runs' own errors keeps s from coming
        # out small by chance (about 63 % of the time at k = 3).
        # Measured: 97 % for both (the floor errs on the safe side).
        mean, pred, _ = self.coverage(offset_sd=0.0, noise_sd=1.0, seed=2)
        for c in (mean, pred):
            self.assertGreater(c, 0.94)
            self.assertLess(c, 0.985)

    def test_offsets_like_the_runs_noise(self):
        # The hardest mix (measured: 94 %): offsets as large as a run's error.
        mean, pred, _ = self.coverage(offset_sd=1.0, noise_sd=1.0 / math.sqrt(2 * 1.5 / 200), seed=4)
        self.assertAlmostEqual(mean, 0.95, delta=0.025)
        self.assertAlmostEqual(pred, 0.95, delta=0.025)

    def test_five_fills(self):
        mean, pred, _ = self.coverage(offset_sd=3.0, noise_sd=1.0, k=5, seed=3)
        self.assertAlmostEqual(mean, 0.95, delta=0.02)
        self.assertAlmostEqual(pred, 0.95, delta=0.025)


    def test_leaving_each_fill_out(self):
        # The study's own check: each of 4 fills against the prediction
        # interval of the other 3.
        rng = np.random.default_rng(5)
        hits = [c for _ in range(REPS // 4) for c, *_ in stats.leave_one_out(*fills(rng, 4, 3.0, 1.0))]
        self.assertAlmostEqual(sum(hits) / len(hits), 0.95, delta=0.02)
        self.assertEqual(stats.leave_one_out([1.0, 2.0], [0.1, 0.1]), [])  # one fill left: no interval


class Rules(unittest.TestCase):
    def test_t_quantiles(self):
        self.assertAlmostEqual(stats.t_quantile(2), 4.303, places=3)
        self.assertAlmostEqual(stats.t_quantile(math.inf), 1.960, places=3)

    def test_one_fill_and_missing_errors(self):
        c = stats.combine([5.0], [2.0])
        self.assertEqual((c["mean"], c["se"], c["pi"], c["dof"]), (5.0, 2.0, None, math.inf))
        self.assertAlmostEqual(c["ci"], 1.96 * 2.0, places=2)
        self.assertIsNone(stats.combine([None, float("nan")], [1, 1]))
        # Without every fill's own error there is no floor: the spread alone.
        c = stats.combine([1.0, 3.0], [None, 0.1])
        self.assertAlmostEqual(c["se"], math.sqrt(2) / math.sqrt(2))
        self.assertIsNone(c["se_within"])

    def test_line_and_its_lack_of_fit(self):
        on_line = stats.line_fit([0, 1, 2, 3], [1, 3, 5, 7.1], [0.1] * 4)
        self.assertTrue(on_line["linear"])
        self.assertAlmostEqual(on_line["slope"], 2.03, places=2)
        bent = stats.line_fit([0, 1, 2, 3], [0, 1, 4, 9], [0.1] * 4)
        self.assertFalse(bent["linear"])
        plain = math.sqrt(1 / sum((x - 1.5) ** 2 / 0.01 for x in range(4)))
        self.assertAlmostEqual(bent["se_slope"], plain * math.sqrt(bent["chi2"] / 2))
        # The accepted line's error is the points' own: the normal quantile,
        # whatever the number of points; the rejected one's: t(n - 2).
        self.assertAlmostEqual(on_line["ci"] / on_line["se_slope"], 1.960, places=3)
        self.assertAlmostEqual(bent["ci"] / bent["se_slope"], 4.303, places=3)
        self.assertIsNone(stats.line_fit([1, 1], [1, 2], [1, 1]))


if __name__ == "__main__":
    unittest.main()
