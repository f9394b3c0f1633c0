"""The Python reader module python/lsc on fixtures written here with h5py:
rod sphere positions from the bodies (against a rotation matrix built
here), snapshot frames, contacts and series, profiles, summaries, and the
errors for a missing file, a non-HDF5 file and a file of another kind."""
import json
import math
import os
import stat
import sys
import tempfile
import unittest

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python"))
import lsc  # noqa: E402


def matrix(q):
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def root(f, kind):
    f.attrs["schema"] = "lsc"
    f.attrs["schema_version"] = 1
    f.attrs["kind"] = kind
    f["config"] = "[material]\nfriction = 0.4\n[particles]\naspect_ratio = 3\n"


def state_group(g, x, q):
    """One wall sphere and one rod of three spheres along its body z."""
    b = g.create_group("bodies")
    b["x"], b["q"] = x, q
    b["v"] = b["w"] = np.zeros((2, 3))
    b["mass"], b["inertia"] = [np.inf, 1.0], [[np.inf] * 3, [1, 1, 0.2]]
    b["first"], b["count"], b["kinematic"] = np.array([0, 1], np.int32), np.array([1, 3], np.int32), np.array([1, 0], np.uint8)
    s = g.create_group("spheres")
    s["r"] = [1.0, 0.5, 0.5, 0.5]
    s["body"] = np.array([0, 1, 1, 1], np.int32)
    s["offset"] = [[0, 0, 0], [0, 0, -1], [0, 0, 0], [0, 0, 1]]
    s["x"] = np.zeros((4, 3))
    g["domain/lo"], g["domain/hi"], g["domain/periodic"] = [0, 0, 0], [10, 10, 10], np.array([1, 0, 0], np.uint8)
    m = g.create_group("material")
    for k, v in {"E": 1e7, "nu": 0.35, "rho": 850, "mu": 0.4, "A_n": 6e-5}.items():
        m.attrs[k] = v
    g.attrs["time"] = 2.5


class Reader(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.q = np.array([math.cos(0.4), math.sin(0.4) * 0.6, 0.0, math.sin(0.4) * 0.8])
        self.x = np.array([[5.0, 5.0, 0.0], [3.0, 4.0, 5.0]])

    def tearDown(self):
        self.dir.cleanup()

    def path(self, name):
        return os.path.join(self.dir.name, name)

    def test_state_gives_rod_sphere_positions(self):
        with h5py.File(self.path("s.h5"), "w") as f:
            root(f, "state")
            state_group(f.create_group("state"), self.x, [[1, 0, 0, 0], self.q])
        s = lsc.read_state(self.path("s.h5"))
        R = matrix(self.q)
        for k, off in enumerate([[0, 0, -1], [0, 0, 0], [0, 0, 1]]):
            np.testing.assert_allclose(s.sphere_x[1 + k], self.x[1] + R @ off, atol=1e-14)
        np.testing.assert_allclose(s.rod_axis[1], R[:, 2], atol=1e-14)
        self.assertEqual(list(s.particles), [1])
        self.assertEqual(s.material["density"], 850)  # version 1's "rho", by the scene's name
        self.assertEqual(s.material["friction"], 0.4)
        self.assertEqual(s.material["law"], "hertz_mindlin")  # a file from before the law was stored
        self.assertEqual(s.wall_material, s.material)  # version 1: one material
        self.assertEqual(s.time, 2.5)
        self.assertEqual(lsc.kind(self.path("s.h5")), "state")
        self.assertEqual(lsc.config(self.path("s.h5"))["material"]["friction"], 0.4)

    def test_state_of_version_2_names_the_walls_material(self):
        with h5py.File(self.path("s2.h5"), "w") as f:
            root(f, "state")
            f.attrs["schema_version"] = 2
            g = f.create_group("state")
            state_group(g, self.x, [[1, 0, 0, 0], self.q])
            del g["material"]
            m = g.create_group("material")
            m.attrs["law"] = "hertz_mindlin"
            for k, v in {"youngs": 1e7, "poisson": 0.35, "density": 850, "friction": 0.4, "damping": 6e-5}.items():
                m.attrs[k], m.attrs[k + "_units"] = v, "1"
            g.create_group("wall_material").attrs["friction"] = 0.9
        s = lsc.read_state(self.path("s2.h5"))
        self.assertEqual(s.material["friction"], 0.4)
        self.assertEqual(s.wall_material["friction"], 0.9)
        self.assertEqual(s.wall_material["youngs"], 1e7)
        self.assertNotIn("youngs_units", s.material)

    def test_a_summary_names_the_friction_as_the_scene_does(self):
        with open(self.path("new.json"), "w") as fh:
            json.dump({"aspect_ratio": 5, "friction": 0.2}, fh)
        with open(self.path("old.json"), "w") as fh:  # written before the name was the scene's
            json.dump({"aspect_ratio": 5, "mu": 0.2}, fh)
        for name in ("new.json", "old.json"):
            s = lsc.read_summary(self.path(name))
            self.assertEqual(s["friction"], 0.2)
            self.assertNotIn("mu", s)

    def test_snapshots_frames_contacts_series(self):
        with h5py.File(self.path("sh.h5"), "w") as f:
            root(f, "snapshots")
            state_group(f.create_group("initial"), self.x, [[1, 0, 0, 0], [1, 0, 0, 0]])
            g = f.create_group("snapshots")
            g["time"], g["step"] = [0.0, 1.0], np.array([0, 100], np.int64)
            g["x"] = np.stack([self.x, self.x + [0.5, 0, 0]])
            g["v"] = g["w"] = np.zeros((2, 2, 3))
            g["q"] = np.array([[[1, 0, 0, 0], [1, 0, 0, 0]], [[1, 0, 0, 0], self.q]])
            c = g.create_group("contacts")
            c["offset"] = np.array([0, 1, 3], np.int64)
            for n, dt in (("si", np.int32), ("sj", np.int32), ("bi", np.int32), ("bj", np.int32)):
                c[n] = np.array([0, 0, 1], dt)
            for n in ("point", "force", "shift"):
                c[n] = np.arange(9.0).reshape(3, 3)
            f["series/time"] = [0.0, 0.5]
            f["series/kinetic_energy"] = [1.0, 2.0]
        r = lsc.Snapshots(self.path("sh.h5"))
        self.assertEqual(len(r), 2)
        fr = r.frame(1)
        self.assertEqual((fr.time, fr.step), (1.0, 100))
        np.testing.assert_allclose(fr.sphere_x[3], self.x[1] + [0.5, 0, 0] + matrix(self.q) @ [0, 0, 1], atol=1e-14)
        np.testing.assert_allclose(r.frame(0).sphere_x[2], self.x[1])
        self.assertEqual(r.contacts(1)["force"].shape, (2, 3))
        self.assertEqual(list(r.series()["kinetic_energy"]), [1.0, 2.0])
        s = lsc.read_state(self.path("sh.h5"), group="initial")
        self.assertEqual(s.x.shape, (2, 3))

    def test_profiles_and_summary(self):
        with h5py.File(self.path("p.h5"), "w") as f:
            root(f, "profiles")
            f["positions/A/pressure"] = np.ones((4, 6))
            f.create_group("band").attrs["width"] = 0.012
        p = lsc.read_profiles(self.path("p.h5"))
        self.assertEqual(p["positions/A/pressure"].shape, (4, 6))
        self.assertEqual(p["attrs"]["band"]["width"], 0.012)
        self.assertEqual(p["config"]["particles"]["aspect_ratio"], 3)
        with open(self.path("summary.json"), "w") as fh:
            json.dump({"p_A": 1.5}, fh)
        self.assertEqual(lsc.read_summary(self.path("summary.json"))["p_A"], 1.5)

    def test_particles(self):
        with h5py.File(self.path("p.h5"), "w") as f:
            root(f, "particles")
            f["particles/diameter"] = [7e-3, 8e-3]
        self.assertEqual(list(lsc.read_particles(self.path("p.h5"))), [7e-3, 8e-3])
        with self.assertRaises(lsc.LscFileError):
            lsc.read_template(self.path("p.h5"))
        with h5py.File(self.path("p.h5"), "a") as f:
            g = f.create_group("particles/template")
            g.attrs["shape"], g.attrs["n"], g.attrs["equivalent"] = "chain", 2, 2.0
            g["offsets"], g["radii"] = [[0, 0, -0.5], [0, 0, 0.5]], [0.5, 0.5]
        t = lsc.read_template(self.path("p.h5"), d_eq=2.0 ** (1 / 3))
        self.assertEqual((t["shape"], t["n"]), ("chain", 2))
        np.testing.assert_allclose(t["radii"], [0.5, 0.5])
        np.testing.assert_allclose(t["offsets"][1], [0, 0, 0.5])
        with self.assertRaises(lsc.LscFileError):
            lsc.read_state(self.path("p.h5"))

    def test_errors_name_the_file(self):
        with open(self.path("junk.h5"), "w") as fh:
            fh.write("not hdf5")
        with h5py.File(self.path("other.h5"), "w") as f:
            root(f, "fields")
        for path, message in ((self.path("none.h5"), "no such file"), (self.path("junk.h5"), "not an HDF5 file"),
                              (self.path("other.h5"), "is a 'fields' file")):
            with self.assertRaises(lsc.LscFileError) as e:
                lsc.read_state(path)
            self.assertIn(message, str(e.exception))
            self.assertIn(path, str(e.exception))
        with self.assertRaises(lsc.LscFileError):
            lsc.read_summary(self.path("junk.h5"))


class Fit(unittest.TestCase):
    """lsc.fit against independent calculations written here."""

    def test_weighted_line(self):
        from lsc import fit
        x, y, se = [0.0, 0.1, 0.4, 0.8], [1.0, 1.3, 1.7, 2.9], [0.1, 0.2, 0.1, 0.4]
        (a, b), (sa, sb) = fit.weighted_line(x, y, se)
        wt = 1 / np.array(se) ** 2
        m = np.vstack([np.ones(4), x]).T
        cov = np.linalg.inv(m.T @ (m * wt[:, None]))
        beta = cov @ (m.T @ (wt * np.array(y)))
        np.testing.assert_allclose([a, b], beta, rtol=1e-12)
        np.testing.assert_allclose([sa, sb], np.sqrt(np.diag(cov)), rtol=1e-12)
        self.assertIsNone(fit.weighted_line([1, 1], [1, 2], [1, 1]))  # one distinct x
        self.assertIsNone(fit.weighted_line([0, 1], [1, 2], [1, None]))  # a point without an error

    def test_ratio_excess(self):
        """a / b - 1 with the error propagated through numerical derivatives."""
        from lsc import fit
        a, sa, b, sb = 117.0, 3.8, 96.0, 5.4
        r, se = fit.ratio_excess(a, sa, b, sb)
        h = 1e-6
        da = ((a + h) / b - (a - h) / b) / (2 * h)
        db = (a / (b + h) - a / (b - h)) / (2 * h)
        self.assertAlmostEqual(r, a / b - 1, places=12)
        self.assertAlmostEqual(se, np.hypot(da * sa, db * sb), places=8)
        self.assertEqual(fit.ratio_excess(a, None, b, sb), (a / b - 1, None))
        self.assertIsNone(fit.ratio_excess(a, sa, 0.0, sb))
        self.assertIsNone(fit.ratio_excess(float("nan"), sa, b, sb))


class Atomic(unittest.TestCase):
    """lsc.atomic: an output is replaced whole, or not at all when its writer fails."""

    def test_replaces_whole_or_keeps_the_old_file(self):
        from lsc import atomic
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "figure.png")
            atomic.write_text(path, "old")
            with self.assertRaises(RuntimeError):
                with atomic.output(path) as tmp:
                    self.assertTrue(tmp.endswith(".png"), tmp)  # writers pick the format by it
                    with open(tmp, "w") as f:
                        f.write("half")
                    raise RuntimeError("writer failed")
            with open(path) as f:
                self.assertEqual(f.read(), "old")
            self.assertEqual(os.listdir(d), ["figure.png"])
            atomic.write_json(path, {"a": 1}, indent=1)
            with open(path) as f:
                self.assertEqual(json.load(f), {"a": 1})
            self.assertEqual(os.listdir(d), ["figure.png"])

    def test_outputs_that_are_not_files_and_links(self):
        from lsc import atomic
        with tempfile.TemporaryDirectory() as d:
            # A symbolic link is written through: the link stays, its file changes.
            real, link = os.path.join(d, "real.json"), os.path.join(d, "link.json")
            atomic.write_text(real, "old")
            os.symlink("real.json", link)
            atomic.write_text(link, "new")
            self.assertTrue(os.path.islink(link))
            with open(real) as f:
                self.assertEqual(f.read(), "new")
            # A FIFO, a folder and a device are refused and left as they were.
            fifo = os.path.join(d, "fifo")
            os.mkfifo(fifo)
            for path, kind in ((fifo, "a FIFO"), (d, "a folder"), (os.devnull, "a character device")):
                with self.assertRaisesRegex(ValueError, f"is {kind}, not a regular file"):
                    atomic.write_text(path, "x")
            self.assertTrue(stat.S_ISFIFO(os.stat(fifo).st_mode))
            self.assertTrue(stat.S_ISCHR(os.stat(os.devnull).st_mode))
            self.assertEqual(sorted(os.listdir(d)), ["fifo", "link.json", "real.json"])


if __name__ == "__main__":
    unittest.main()
