"""The error measures of the accuracy sweeps (python/lsc/accuracy.py): the
drift of a series with a known drift and AR(1) noise (recovered, and its
standard error calibrated over many trials), batch means against the
known variance of a mean, the Pareto front of a known point set, the seed
combination, and the paired and unpaired errors of synthetic points."""
import math
import os
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
import lsc.accuracy as acc  # noqa: E402


def ar1(rng, n, rho, sigma):
    e = rng.normal(0.0, sigma, n)
    y = np.empty(n)
    y[0] = e[0] / math.sqrt(1 - rho * rho)
    for i in range(1, n):
        y[i] = rho * y[i - 1] + e[i]
    return y


class Drift(unittest.TestCase):
    def test_known_drift_is_recovered_within_its_error(self):
        rng = np.random.default_rng(1)
        t = np.linspace(0, 10, 2000)
        slope, se = acc.drift(t, 3.0 + 0.25 * t + ar1(rng, len(t), 0.8, 0.1))
        self.assertLess(abs(slope - 0.25), 4 * se)
        self.assertLess(se, 0.01)

    def test_standard_error_is_calibrated_for_correlated_noise(self):
        # Over 300 trials the true slope lies within 2 se in about 95 %;
        # without the AR(1) correction only ~48 % do (rho = 0.8).
        rng = np.random.default_rng(2)
        t = np.arange(1000.0)
        hits = sum(abs(s - 0.01) < 2 * e for s, e in (acc.drift(t, 0.01 * t + ar1(rng, len(t), 0.8, 1.0))
                                                       for _ in range(300)))
        self.assertGreater(hits / 300, 0.88)
        self.assertLess(hits / 300, 0.995)

    def test_too_short(self):
        with self.assertRaises(ValueError):
            acc.drift([0, 1, 2], [0, 1, 2])


class MeanSe(unittest.TestCase):
    def test_batch_means_match_the_variance_of_the_mean(self):
        # AR(1): var(mean) = sigma^2/(1-rho^2) * (1+rho)/(1-rho) / n for large n.
        rng = np.random.default_rng(3)
        n, rho = 20000, 0.6
        exact = math.sqrt(1 / (1 - rho**2) * (1 + rho) / (1 - rho) / n)
        ses = [acc.mean_se(ar1(rng, n, rho, 1.0))[1] for _ in range(40)]
        self.assertAlmostEqual(np.mean(ses) / exact, 1.0, delta=0.15)


class Pareto(unittest.TestCase):
    def test_front_of_a_known_set(self):
        cost = [1, 2, 3, 4, 2, 5, 1]
        error = [5, 3, 4, 1, 3, 0.5, 6]
        # (1,5) (2,3) (4,1) (5,0.5) are non-dominated; (2,3) twice keeps the first;
        # (3,4) is beaten by (2,3); (1,6) by (1,5).
        self.assertEqual(acc.pareto_front(cost, error), [0, 1, 3, 5])

    def test_single_and_dominating_point(self):
        self.assertEqual(acc.pareto_front([3], [2]), [0])
        self.assertEqual(acc.pareto_front([1, 2, 3], [0.1, 0.2, 0.3]), [0])


def point(seed_values, same_fill, key="p_A"):
    seeds = []
    for i, (v, se) in enumerate(seed_values):
        fill = np.full((3, 3), float(i)) if same_fill else np.full((3, 3), float(i) + 0.5)
        seeds.append({"seed": i + 1, "obs": {key: (v, se)}, "fill_x": fill})
    return {"seeds": seeds}


class Errors(unittest.TestCase):
    def test_combine_is_the_summary_rule(self):
        m, se = acc.combine([1.0, 3.0], [0.5, 0.5])
        self.assertAlmostEqual(m, 2.0)
        self.assertAlmostEqual(se, math.sqrt(2.0 / 2 + 0.5 / 4))
        self.assertEqual(acc.combine([4.0], [0.3]), (4.0, 0.3))

    def test_paired_error_cancels_the_fill_spread(self):
        # Two fills far apart (100 and 200); the point is 2 above the
        # reference on each: paired, the error is 2 with only the
        # within-run errors, not the fill-to-fill spread of 50.
        ref = point([(100.0, 0.1), (200.0, 0.1)], True)
        p = point([(102.0, 0.1), (202.0, 0.1)], True)
        e = acc.error(p, ref, "p_A")
        self.assertTrue(e["paired"])
        self.assertAlmostEqual(e["error"], 2.0)
        self.assertAlmostEqual(e["se"], math.sqrt(2 * 0.02 / 4))
        self.assertAlmostEqual(e["rel"], 2.0 / 150.0)
        self.assertGreater(e["z"], 10)

    def test_unpaired_error_carries_both_spreads(self):
        ref = point([(100.0, 0.1), (200.0, 0.1)], True)
        p = point([(102.0, 0.1), (202.0, 0.1)], False)
        e = acc.error(p, ref, "p_A")
        self.assertFalse(e["paired"])
        self.assertAlmostEqual(e["error"], 2.0)
        self.assertGreater(e["se"], 70)  # each mean carries the between-fill se of 50
        self.assertLess(abs(e["z"]), 0.1)

    def test_same_run_errors_come_from_the_spread_over_seeds(self):
        # Two analyses of the same runs: the runs' own noise (se 5) is common
        # to both and cancels; the error's se is that of the differences.
        ref = point([(100.0, 5.0), (200.0, 5.0), (150.0, 5.0)], True)
        p = point([(101.0, 5.0), (203.0, 5.0), (152.0, 5.0)], True)
        for a, b in zip(p["seeds"], ref["seeds"]):
            a["run"] = b["run"] = f"/runs/seed{a['seed']}/sheared.h5"
        e = acc.error(p, ref, "p_A")
        self.assertEqual(e["paired"], "same run")
        self.assertAlmostEqual(e["error"], 2.0)
        self.assertAlmostEqual(e["se"], 1.0 / math.sqrt(3))  # std of (1, 3, 2) / sqrt(3)

    def test_relative_to_another_observable(self):
        ref = point([(10.0, 1.0)], True, "delta_p_mid")
        ref["seeds"][0]["obs"]["p_A"] = (200.0, 1.0)
        p = point([(14.0, 1.0)], True, "delta_p_mid")
        self.assertAlmostEqual(acc.error(p, ref, "delta_p_mid")["rel"], 4.0 / 200.0)


if __name__ == "__main__":
    unittest.main()
