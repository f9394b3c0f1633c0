#!/usr/bin/python3
"""Verdict rules of lsc-report and the seed combination of lsc-summary, on
summaries made here with known numbers."""
import importlib.machinery
import importlib.util
import json
import math
import os
import re
import sys
import unittest

TOOLS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools")


def load(name):
    loader = importlib.machinery.SourceFileLoader(name.replace("-", "_"), os.path.join(TOOLS, name))
    spec = importlib.util.spec_from_loader(loader.name, loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    return mod


report = load("lsc-report")
summary = load("lsc-summary")
compare = load("lsc-compare")
TARGETS = report.load_targets(os.path.join(TOOLS, "..", "data", "paper_targets.toml"))


def case(ar, mu, **kw):
    """A steady per-case summary with every key lsc-report reads."""
    s = {"aspect_ratio": ar, "friction": mu, "window": [8, 14], "window_before_steady": 0, "steady_from": 2.0,
         "delta_p": [10.0, 10.0, 10.0], "delta_p_se": [1.0, 1.0, 1.0], "delta_phi": 0.01, "delta_phi_se": 0.001,
         "theta_x_A_deg": 22.0, "theta_x_A_deg_se": 0.5, "theta_x_A_count": 30,
         "theta_x_B_change_deg": 0.5, "theta_x_B_change_deg_se": 0.5,
         "sigma_yy_minus_xx_A": 5.0, "sigma_yy_minus_xx_A_se": 1.0,
         "sigma_zz_minus_xx_A": 5.0, "sigma_zz_minus_xx_A_se": 1.0,
         "p_A": 100.0, "p_A_se": 1.0, "p_B": 100.0, "p_B_se": 1.0, "band_width": 0.02, "band_width_se": 0.001}
    s.update(kw)
    return s


class Rules(unittest.TestCase):
    # Each rule takes a value and the half-width h of its 95 % interval.
    def test_positive(self):
        self.assertEqual(report.positive(3, 2), report.HOLDS)
        self.assertEqual(report.positive(1, 2), report.OPEN)
        self.assertEqual(report.positive(-3, 2), report.FAILS)
        self.assertEqual(report.positive(3, None), report.OPEN)

    def test_within_and_small(self):
        self.assertEqual(report.within(22, 1, 20, 25), report.HOLDS)
        self.assertEqual(report.within(22, 10, 20, 25), report.OPEN)  # too uncertain to tell
        self.assertEqual(report.within(40, 2, 20, 25), report.FAILS)
        self.assertEqual(report.within(19.5, 2, 20, 25), report.OPEN)
        self.assertEqual(report.small(1, 2, 5), report.HOLDS)
        self.assertEqual(report.small(10, 2, 5), report.FAILS)
        self.assertEqual(report.small(4, 2, 5), report.OPEN)

    def test_interval_of_a_summary_key(self):
        # A combined summary's _ci95; a single run's: the normal quantile times its error.
        self.assertEqual(report.q({"x": 1.0, "x_se": 0.5, "x_ci95": 2.0}, "x"), (1.0, 2.0, 0.5))
        v, h, se = report.q({"x": 1.0, "x_se": 0.5}, "x")
        self.assertAlmostEqual(h, 1.96 * 0.5, places=3)
        self.assertEqual(report.q({"x": [1.0, 2.0], "x_se": [0.1, 0.2], "x_ci95": [0.3, 0.4]}, "x", 1),
                         (2.0, 0.4, 0.2))

    def test_fills_needed(self):
        # se 10 from 3 fills (s = 17.3): an effect of 20 needs t(n-1) 17.3/sqrt(n) < 20.
        n = report.fills_needed(20.0, 43.0, 10.0, 3)
        need = next(k for k in range(2, 100) if report.stats.t_quantile(k - 1) * 10 * math.sqrt(3) / math.sqrt(k) < 20)
        self.assertEqual(n, str(need))
        self.assertEqual(report.fills_needed(0.0, 1.0, 10.0, 3), ">100")
        self.assertIsNone(report.fills_needed(20.0, 1.0, 10.0, 1))  # one fill: no spread between fills


def verdicts(rows):
    return {r.claim: r for r in rows}


class Claims(unittest.TestCase):
    def test_a_study_that_shows_every_claim(self):
        rods = dict(p_excess_mid=10.0, p_excess_mid_se=1.0, p_excess_mid_wide=10.0, p_excess_mid_wide_se=1.0,
                    slice_drop_A=[10.0, 10.0], slice_drop_A_se=[1.0, 1.0],
                    slice_drop_B=[10.0, 10.0], slice_drop_B_se=[1.0, 1.0], sigma_zz_A_change=1.0,
                    sigma_zz_A_change_se=1.0, sigma_zz_A_start=100.0, surface_drop_A=-0.005, surface_drop_A_se=0.001,
                    p_ratio_excess=0.3, p_ratio_excess_se=0.01, k_A_minus_B=0.2, k_A_minus_B_se=0.01)
        spheres = dict(rods, p_excess_mid=0.0, p_ratio_excess=0.0, delta_phi=0.0, surface_drop_A=0.0,
                       surface_drop_A_se=0.0002)
        cases = [case(5, 0.1, **dict(rods, delta_p=[5.0] * 3, band_width=0.03, delta_phi=0.02)),
                 case(5, 0.8, **dict(rods, delta_p=[20.0] * 3, p_excess_mid=20.0, delta_phi=-0.01)),
                 case(1, 0.1, **dict(spheres, band_width=0.03)), case(1, 0.8, **spheres)]
        rows = report.claims(cases, TARGETS)
        for r in rows:
            if r.claim == "AR 5: φ_A > φ_B":  # the band dilates at high μ (Fig. 10b): per μ
                self.assertEqual({m: v for m, (_, v) in r.cells.items()}, {0.1: report.HOLDS, 0.8: report.FAILS})
                self.assertEqual(r.summary(), "holds at μ = 0.1; does not hold at μ = 0.8")
            else:
                self.assertEqual(r.verdict, report.HOLDS, f"{r.claim}: {r.cells or r.text}")

    def test_failures_and_missing_cases(self):
        rows = verdicts(report.claims([case(5, 0.4, delta_p=[-10.0, 10.0, 10.0], theta_x_A_deg=40.0)], TARGETS))
        self.assertEqual(rows["AR 5: P_A > P_B at every slice j of the middle layer"].verdict, report.FAILS)
        self.assertEqual(rows["AR 5: ⟨θ_x⟩ at A in 20–25°"].verdict, report.FAILS)
        self.assertEqual(rows["AR 5: the band's excess grows with μ"].verdict, report.UNTESTED)
        self.assertTrue(any(c.startswith("AR 1") and r.verdict == report.UNTESTED for c, r in rows.items()))
        # Quantities the summary lacks are not tested, not "not resolved".
        self.assertEqual(rows["AR 5: the free surface is depressed above the band"].verdict, report.UNTESTED)

    def test_a_bent_trend_is_judged_by_its_steps(self):
        cases = [case(5, m, band_width_field=w, band_width_field_se=0.0001, band_width_field_ci95=0.0003)
                 for m, w in ((0.01, 0.016), (0.2, 0.013), (0.4, 0.015), (0.8, 0.020))]
        row = verdicts(report.claims(cases, TARGETS))["AR 5: the band is wider at low μ (W: fit of the mean profile)"]
        self.assertIn("not a line", row.text)
        self.assertEqual(row.verdict, report.FAILS)  # the last steps widen it

    def test_windows_short_of_the_papers_strain_are_flagged(self):
        rate = 0.038 / 8.55e-3  # d_p per second
        start = dict(delta_p_start=[0.0] * 3, delta_p_start_se=[1.0] * 3)
        spec = case(1, 0.1, window=[63.0, 130.5], strain_per_second=rate, **start)  # 280-580 d_p (63 s: 279.99...)
        short = case(1, 0.4, window=[7.5, 30.0], strain_per_second=rate, **start)
        _, rows = report.number_rows([("spec", spec), ("short", short)], TARGETS)
        self.assertNotIn("short of", rows[0][2])
        self.assertIn("short of the paper's strain", rows[1][2])

    def test_open_verdicts_and_the_fills_that_would_resolve_them(self):
        # theta_x at A inside 20-25 deg near 20: the lower bound decides it.
        near_lo = case(5, 0.4, theta_x_A_deg=21.0, theta_x_A_deg_se=1.0, theta_x_A_deg_ci95=4.3, seeds=3)
        row = verdicts(report.claims([near_lo], TARGETS))["AR 5: ⟨θ_x⟩ at A in 20–25°"]
        self.assertEqual(row.needs, [(0.4, report.fills_needed(21.0, 4.3, 1.0, 3, 20.0))])
        # A window before the steady state: open, but no fill count (more fills cannot mend it).
        rows = report.claims([dict(near_lo, window_before_steady=1)], TARGETS)
        self.assertTrue(all(not r.needs for r in rows))
        # sigma_zz at A against its filled value without an error: open, no crash.
        sz = verdicts(report.claims([case(5, 0.4, sigma_zz_A_change=1.0, sigma_zz_A_start=100.0)], TARGETS))
        self.assertEqual(sz["AR 5: σ_zz at A returns to its pre-shear value (within 0.1)"].verdict, report.OPEN)

    def test_band_width_of_single_fills_falls_back_to_the_snapshot_fits(self):
        one_fill = [case(1, m, band_width=w, band_width_se=0.0005, band_width_field=w, band_width_field_se=None)
                    for m, w in ((0.1, 0.02), (0.8, 0.018))]
        row = verdicts(report.claims(one_fill, TARGETS))["AR 1: the band is wider at low μ (W: snapshot fits)"]
        self.assertEqual(row.verdict, report.HOLDS)

    def test_markdown_rows_keep_their_cells(self):
        """A claim that contains "|" (|P_A/P_B − 1|) stays one cell."""
        head, rows = report.claim_table(report.claims([case(1, 0.1), case(1, 0.8)], TARGETS))
        for r in rows:
            line = report.md_row(r)
            cells = [c for c in re.split(r"(?<!\\)\|", line)[1:-1]]
            self.assertEqual(len(cells), len(head), line)
            self.assertEqual(cells[0].strip().replace("\\|", "|"), r[0])

    def test_wide_figures_are_found_from_the_png_header(self):
        import tempfile
        with tempfile.TemporaryDirectory() as d:
            def png(name, w, h, magic=b"\x89PNG\r\n\x1a\n"):
                path = os.path.join(d, name)
                with open(path, "wb") as f:
                    f.write(magic + b"\x00\x00\x00\rIHDR" + w.to_bytes(4, "big") + h.to_bytes(4, "big"))
                return path
            self.assertTrue(report.wide_png(png("two.png", 1920, 720)))
            self.assertFalse(report.wide_png(png("one.png", 960, 720)))
            self.assertFalse(report.wide_png(png("junk.png", 1920, 720, magic=b"notapng!")))
            self.assertFalse(report.wide_png(os.path.join(d, "missing.png")))

    def test_window_before_steady_state_is_not_resolved(self):
        rows = report.claims([case(5, 0.4, window_before_steady=1, theta_x_A_deg=40.0)], TARGETS)
        per_case = [r for r in rows if r.cells and r.verdict != report.UNTESTED]
        self.assertTrue(per_case)
        for r in per_case:
            self.assertEqual(r.verdict, report.OPEN, r.claim)
            self.assertIn("before steady state", r.cells[0.4][0])


class Seeds(unittest.TestCase):
    def test_combination(self):
        a = {"aspect_ratio": 5, "friction": 0.4, "window": [8, 14], "seed": 1, "p_A": 100.0, "p_A_se": 3.0,
             "delta_p": [1.0, 2.0, 3.0], "delta_p_se": [1.0, 1.0, 1.0], "steady_from": 2.0, "window_before_steady": 0}
        b = dict(a, seed=2, p_A=110.0, p_A_se=4.0, delta_p=[3.0, 2.0, None], steady_from=None)
        c = summary.combine_summaries([a, b])
        self.assertEqual(c["seeds"], 2)
        self.assertAlmostEqual(c["p_A"], 105)
        self.assertAlmostEqual(c["p_A_se_between"], 5)  # sample std 7.07 / sqrt 2
        self.assertAlmostEqual(c["p_A_se_within"], 2.5)  # sqrt(9 + 16) / 2
        self.assertAlmostEqual(c["p_A_se"], 5)  # the spread holds the runs' noise: not added again
        self.assertAlmostEqual(c["p_A_ci95"], 12.706 * 5, places=2)  # t_1
        self.assertAlmostEqual(c["p_A_pi95"], 12.706 * math.sqrt(50) * math.sqrt(1.5), places=2)
        self.assertEqual(c["p_A_per_fill"], [100.0, 110.0])
        # Fills that agree by chance: the spread is not allowed below their own errors.
        close = summary.combine_summaries([a, dict(b, p_A=100.5)])
        self.assertAlmostEqual(close["p_A_se"], math.sqrt((9 + 16) / 2) / math.sqrt(2))
        self.assertEqual(c["delta_p"][2], 3.0)  # one finite seed
        self.assertIsNone(c["steady_from"])  # one seed not steady
        with self.assertRaises(ValueError):
            summary.combine_summaries([a, dict(a, friction=0.8)])
        # Seeds stopped at their own steady times keep their own windows.
        w = summary.combine_summaries([a, dict(a, window=[9, 15])])
        self.assertEqual(w["window"], [8, 15])
        self.assertEqual(w["window_list"], [[8, 14], [9, 15]])

    def test_ratios_are_combined_from_each_fills_own(self):
        # Two fills whose P_A and P_B move together: each fill's own ratio is
        # 0.2 (lsc-profiles takes it per snapshot pair); the combination is of
        # those, so the fills agree (spread 0, floor from their own errors).
        a = {"aspect_ratio": 1, "friction": 0.2, "window": [1, 2], "p_A": 120.0, "p_A_se": 1.0, "p_B": 100.0,
             "p_B_se": 1.0, "p_ratio_excess": 0.2, "p_ratio_excess_se": 0.01}
        b = dict(a, p_A=60.0, p_B=50.0, p_ratio_excess_se=0.02)
        c = summary.combine_summaries([a, b])
        self.assertAlmostEqual(c["p_ratio_excess"], 0.2)
        self.assertEqual(c["p_ratio_excess_se_between"], 0.0)
        self.assertAlmostEqual(c["p_ratio_excess_se"], math.sqrt((0.01 ** 2 + 0.02 ** 2) / 2) / math.sqrt(2))
        self.assertIsNone(c["p_ratio_excess_dof"])  # the floor binds: the normal quantile
        self.assertEqual(c["p_A_dof"], 1)

    def test_one_seed_is_copied(self):
        a = {"aspect_ratio": 1, "friction": 0.1, "window": [1, 2], "p_A": 7.0, "p_A_se": 0.5}
        c = summary.combine_summaries([a])
        self.assertEqual((c["p_A"], c["p_A_se"]), (7.0, 0.5))

    def test_output_that_is_an_input_or_in_no_folder_is_refused(self):
        import contextlib, io, json, tempfile
        with tempfile.TemporaryDirectory() as d:
            seed = os.path.join(d, "summary.json")
            text = json.dumps({"aspect_ratio": 1, "friction": 0.1, "window": [1, 2], "p_A": 7.0})
            with open(seed, "w") as fh:
                fh.write(text)
            err = io.StringIO()
            with contextlib.redirect_stderr(err):
                self.assertEqual(summary.main(["lsc-summary", seed, "-o", seed]), 2)
                self.assertEqual(summary.main(["lsc-summary", seed, "-o", os.path.join(d, "no", "s.json")]), 2)
            self.assertIn("also an input", err.getvalue())
            self.assertIn("does not exist", err.getvalue())
            with open(seed) as fh:
                self.assertEqual(fh.read(), text)  # untouched

    def test_the_same_fill_twice_and_broken_values_are_refused(self):
        a = {"aspect_ratio": 1, "friction": 0.1, "window": [1, 2], "seed": 1, "p_A": 7.0, "p_A_se": 0.5,
             "theta_x_A_deg": None, "theta_x_A_deg_se": None, "delta_p": [1.0, None], "delta_p_se": [0.1, None]}
        b = dict(a, seed=2, p_A=8.0)
        summary.check_fills([a, b], ["a", "b"])  # a quantity null in every fill: one spheres do not have
        bad = [([a, dict(a)], "a and b are the same fill .seed 1."),
               ([dict(a, seed=None), dict(a, seed=None)], "same fill .the same summary."),
               ([a, {k: v for k, v in b.items() if k != "p_A_se"}], "b: p_A_se is missing"),
               ([a, {k: v for k, v in b.items() if k != "p_A"}], "b: p_A is missing"),
               ([a, dict(b, p_A=float("nan"))], "b: p_A is nan, not a finite number"),
               ([a, dict(b, p_A=float("inf"))], "b: p_A is inf"),
               ([a, dict(b, p_A="7")], "b: p_A is '7'"),
               ([a, dict(b, delta_p=[1.0, float("nan")])], "b: delta_p is nan"),
               ([a, dict(b, p_A_se=None)], "b: p_A_se is null where a has a value"),
               ([a, dict(b, theta_x_A_deg=20.0, theta_x_A_deg_se=1.0)], "a: theta_x_A_deg is null where b")]
        for runs, message in bad:
            with self.assertRaisesRegex(ValueError, message):
                summary.check_fills(runs, ["a", "b"])

    def test_main_refuses_a_fill_given_twice(self):
        import contextlib, io, json, tempfile
        with tempfile.TemporaryDirectory() as d:
            seed, out = os.path.join(d, "summary_seed1.json"), os.path.join(d, "summary.json")
            with open(seed, "w") as fh:
                json.dump({"aspect_ratio": 1, "friction": 0.1, "window": [1, 2], "seed": 1, "p_A": 7.0, "p_A_se": 1.0}, fh)
            err = io.StringIO()
            with contextlib.redirect_stderr(err):
                self.assertEqual(summary.main(["lsc-summary", seed, seed, "-o", out]), 1)
            self.assertIn("same fill (seed 1)", err.getvalue())
            self.assertFalse(os.path.exists(out))


class Compare(unittest.TestCase):
    def test_difference_error_and_z_of_independent_runs(self):
        a = case(5, 0.4, p_A=110.0, p_A_se=3.0, delta_p=[20.0, 5.0, 0.0], delta_p_se=[3.0, 1.0, 2.0])
        b = case(5, 0.4, p_A=100.0, p_A_se=4.0, delta_p=[10.0, 5.0, 1.0], delta_p_se=[4.0, 1.0, 2.0])
        rows = {(r[0], r[1]): r for r in compare.compare(a, b)}
        _, _, _, _, _, _, d, se, z = rows[("p_A", None)]
        self.assertEqual((d, se), (10.0, 5.0))  # sqrt(3^2 + 4^2)
        self.assertAlmostEqual(z, 2.0)
        self.assertAlmostEqual(rows[("delta_p", 0)][8], 2.0)
        self.assertAlmostEqual(rows[("delta_p", 1)][8], 0.0)
        self.assertAlmostEqual(rows[("delta_p", 2)][7], math.sqrt(8))
        table = compare.markdown(compare.compare(a, b), ["reduced", "full"], [[1, 2], [1, 2]])
        self.assertIn("| P at A [Pa] | 110.0 ± 3.0 | 100.0 ± 4.0 | 10.0 ± 5.0 | +2.0 | differ |", table)
        self.assertIn("| ΔP_2 = P_A − P_B [Pa] | 5.0 ± 1.0 | 5.0 ± 1.0 | 0.0 ± 1.4 | +0.0 | agree |", table)
        self.assertIn("| band width W (snapshot fits) [mm] | 20.0 ± 1.0 |", table)

    def test_different_cases_and_missing_errors_are_refused(self):
        with self.assertRaisesRegex(ValueError, "different cases: friction"):
            compare.compare(case(5, 0.4), case(5, 0.8))
        with self.assertRaisesRegex(ValueError, "p_B: .*not finite"):
            compare.compare(case(5, 0.4), case(5, 0.4, p_B=float("nan")))
        # A quantity one summary lacks (older, or null) is left out.
        keys = {r[0] for r in compare.compare(case(5, 0.4, p_excess_mid_wide=None), case(5, 0.4, p_excess_mid_wide=3.0))}
        self.assertNotIn("p_excess_mid_wide", keys)
        # A value without an error (W of the mean profile, one fill) is shown, not judged.
        rows = compare.compare(case(5, 0.4), case(5, 0.4, p_B_se=None))
        self.assertEqual([r[7:] for r in rows if r[0] == "p_B"], [(None, None)])
        table = compare.markdown(rows, ["a", "b"], [[1, 2], [1, 2]])
        self.assertIn("| P at B [Pa] | 100.0 ± 1.0 | 100 ± ? | 0 ± ? | – | no error |", table)
        self.assertIn("without an error not judged", table)
        with self.assertRaisesRegex(ValueError, "different numbers of slices"):
            compare.compare(case(5, 0.4), case(5, 0.4, delta_p=[1.0], delta_p_se=[1.0]))

    def test_spheres_skip_the_rods_quantities(self):
        # Committed sphere summaries (no theta_x): one fill and a case, each against itself.
        root = os.path.join(TOOLS, "..", "data", "results")
        for path in ("spec/study/AR1_mu0.1/summary_seed1.json", "long/AR1_mu0.8/summary.json"):
            with open(os.path.join(root, path)) as fh:
                s = json.load(fh)
            rows = compare.compare(s, s)
            keys = {r[0] for r in rows}
            self.assertNotIn("theta_x_A_deg", keys, path)
            self.assertIn("p_A", keys, path)
            self.assertTrue(all(r[8] in (None, 0.0) for r in rows), path)

    def test_bad_input_leaves_the_output_untouched(self):
        import contextlib, io, json, tempfile
        with tempfile.TemporaryDirectory() as d:
            a, b, out = (os.path.join(d, n) for n in ("a.json", "b.json", "out.md"))
            for path, s in ((a, case(5, 0.4)), (b, case(5, 0.8))):
                with open(path, "w") as fh:
                    json.dump(s, fh)
            with open(out, "w") as fh:
                fh.write("old")
            err = io.StringIO()
            with contextlib.redirect_stderr(err):
                self.assertEqual(compare.main([a, b, "-o", out]), 2)
                self.assertEqual(compare.main([a, os.path.join(d, "none.json"), "-o", out]), 2)
                self.assertEqual(compare.main([a, a, "-o", a]), 2)
            self.assertIn("different cases", err.getvalue())
            self.assertIn("also an input", err.getvalue())
            with open(out) as fh:
                self.assertEqual(fh.read(), "old")
            self.assertEqual(compare.main([a, a, "-o", out, "--json", out + ".json"]), 0)
            with open(out + ".json") as fh:
                self.assertTrue(all(r["z"] == 0 for r in json.load(fh)["rows"]))


if __name__ == "__main__":
    unittest.main()
