"""ihsim.Model over the analysis API (include/ihsim/ihsim_analysis.h), against references it does
not compute: numpy's eigenvalues of its A against the C library's ih_modes, its frf against
C (j w I - A)^-1 B + D solved by numpy, the C API's A against the CLI's `ihsim linearize` file, a
3 x 3 sweep through Model.set against fresh loads with the same overrides, and errors as exceptions
with the library's message. Run from the repository root (make test does)."""
import json
import os
import re
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
import numpy as np  # noqa: E402

import ihsim  # noqa: E402

BUMP = "scenarios/bump.ini"
BIN = os.environ.get("IHSIM_BIN", "build/ihsim")
U1 = "../models/suspensions/U1.ini"


class ModelLinearTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.model = ihsim.Model(BUMP)
        cls.lin = cls.model.linearize()

    def test_shapes_and_names(self):
        L = self.lin
        nx, nu, ny = len(L.states), len(L.inputs), len(L.outputs)
        self.assertEqual(L.A.shape, (nx, nx))
        self.assertEqual(L.B.shape, (nx, nu))
        self.assertEqual(L.C.shape, (ny, nx))
        self.assertEqual(L.D.shape, (ny, nu))
        self.assertEqual(L.x0.shape, (nx,))
        for name in ("z_m", "az_mps2", "pitch_rad", "defl_fl_m", "fz_rr_N"):
            self.assertIn(name, L.outputs)
        self.assertEqual(L.road_class, 0)

    def test_eigenvalues_equal_the_c_modes(self):
        lam = np.linalg.eigvals(self.lin.A)
        modes = self.model.modes()
        self.assertGreaterEqual(len(modes), 7)
        for md in modes:
            z = md["eigenvalue"]
            err = np.min(np.abs(lam - z)) / abs(z)
            self.assertLess(err, 1e-8, "%s at %.4f Hz: nearest numpy eigenvalue %.3g away" % (md["name"], md["f_Hz"], err))
            self.assertAlmostEqual(md["f_Hz"], abs(z) / (2 * np.pi), places=10)
            self.assertAlmostEqual(sum(md["share"].values()), 1.0, places=9)

    def test_matrices_equal_the_cli_file(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "lin.json")
            subprocess.run([BIN, "linearize", BUMP, "-o", path], check=True, capture_output=True)
            with open(path) as f:
                m = json.load(f)
        self.assertEqual(m["states"], self.lin.states)
        self.assertEqual(m["outputs"], self.lin.outputs)
        for key in "ABCD":
            np.testing.assert_allclose(np.array(m[key]), getattr(self.lin, key), rtol=1e-13, atol=0)

    def test_frf_equals_a_numpy_solve(self):
        f = np.array([0.3, 1.0, 4.0, 12.0])
        outs = ["z_m", "az_mps2", "pitch_rad"]
        L = self.lin
        k = L.inputs.index("force_z_N")
        mag, phase = self.model.frf("force_z_N", outs, f)
        self.assertEqual(mag.shape, (4, 3))
        rows = [L.outputs.index(o) for o in outs]
        for i, fi in enumerate(f):
            x = np.linalg.solve(2j * np.pi * fi * np.eye(L.A.shape[0]) - L.A, L.B[:, k])
            h = L.C[rows] @ x + L.D[rows, k]
            np.testing.assert_allclose(mag[i], np.abs(h), rtol=1e-9)
            np.testing.assert_allclose(phase[i], np.degrees(np.angle(h)), atol=1e-7)
        # several inputs at once: one more axis, the same numbers
        mag2, _ = L.frf(["force_z_N", "moment_pitch_Nm"], outs, f)
        self.assertEqual(mag2.shape, (2, 4, 3))
        np.testing.assert_allclose(mag2[0], mag, rtol=0)

    def test_trim_carries_the_weight(self):
        t = self.model.trim()
        fz = sum(t["outputs"]["fz_%s_N" % c] for c in ("fl", "fr", "rl", "rr"))
        self.assertGreater(fz, 0)
        np.testing.assert_allclose([t["states"][s] for s in self.lin.states], self.lin.x0, rtol=0)

    def test_validity_warnings(self):
        """Linear.validity as ihsim frf warns: none at the trim; a 3 x RMS stroke past the bump stop's
        clearance at every station (one warning each, in station order); the wrong count refused."""
        L = self.model.linearize()
        self.assertEqual(L.validity(self.model), [])
        d0 = [L.y0[L.outputs.index(f"defl_{c}_m")] for c in ("fl", "fr", "rl", "rr")]
        bump = [s["bump_m"] for s in self.model.definitions()["suspension"]["strut"]]
        w = L.validity(self.model, travel_rms_m=[(b - d) / 3 + 1e-3 for b, d in zip(bump, d0)])
        self.assertEqual(len(w), 4)
        self.assertTrue(all("reaches a stop" in x for x in w), w)
        self.assertTrue(w[0].startswith("strut fl:") and w[3].startswith("strut rr:"), w)
        with self.assertRaises(ValueError):
            L.validity(self.model, fz_rms_N=[1.0, 2.0])

    def test_props_and_compliance(self):
        p = self.model.props()
        self.assertTrue(p["feasible"])
        self.assertEqual(p["lesis_order"], 8 - p["dof"])
        names, C = self.model.compliance()
        self.assertEqual(names[0], "z_m")
        np.testing.assert_allclose(C, C.T, rtol=1e-6, atol=1e-15)  # Maxwell-Betti reciprocity
        mag, _ = self.model.frf("force_z_N", "z_m", 1e-5)
        self.assertAlmostEqual(mag[0, 0] / C[0, 0], 1.0, delta=2e-3)  # the static limit of the FRF


class ModelSetTest(unittest.TestCase):
    def test_sweep_3x3_through_set_equals_fresh_loads(self):
        speeds, masses = [30, 40, 50], [6000.0, 6500.0, 7000.0]
        base = {"scenario.duration_s": 1.5, "scenario.suspension": U1}
        m = ihsim.Model(BUMP, set=base)
        table = []
        for v in speeds:
            for mass in masses:
                m.set("scenario.speed_kmh", v).set("body.mass_kg", mass)
                r = m.run()
                table.append({"speed_kmh": v, "mass_kg": mass, "pitch_max_deg": r.summary["pitch_max_deg"],
                              "f1_Hz": m.modes()[0]["f_Hz"]})
        self.assertEqual(len(table), 9)
        self.assertEqual(len({(row["speed_kmh"], row["mass_kg"]) for row in table}), 9)
        # two cells against a model loaded afresh with the same overrides (ih_model_load's path)
        for row in (table[0], table[-1]):
            fresh = ihsim.run(BUMP, set=dict(base, **{"scenario.speed_kmh": row["speed_kmh"], "body.mass_kg": row["mass_kg"]}))
            self.assertEqual(fresh.summary["pitch_max_deg"], row["pitch_max_deg"])
        # the trim and so the modes do not depend on the speed; a heavier body on the same gas charge
        # raises the static pressure, and the polytropic gas stiffens faster than the mass grows
        # (k = n p A^2 / V with p ~ m and V ~ 1 / p): the lowest mode is faster
        for j in range(3):
            self.assertEqual(len({table[3 * i + j]["f1_Hz"] for i in range(3)}), 1)
        f = [table[j]["f1_Hz"] for j in range(3)]
        self.assertLess(f[0], f[1])
        self.assertLess(f[1], f[2])


class ModelErrorTest(unittest.TestCase):
    def test_errors_are_exceptions_with_the_library_message(self):
        with self.assertRaises(ihsim.Error) as cm:
            ihsim.Model("scenarios/no_such.ini")
        self.assertIn("no_such.ini", str(cm.exception))
        m = ihsim.Model(BUMP)
        fp = m.fingerprint()
        with self.assertRaises(ihsim.Error) as cm:
            m.set("body.no_such_key", 1)
        self.assertIn("no_such_key", str(cm.exception))
        self.assertEqual(m.fingerprint(), fp)  # unchanged
        with self.assertRaises(ihsim.Error) as cm:
            m.frf("road_fl_m", ["nope_m"], [1.0])
        self.assertIn("nope_m", str(cm.exception))
        with self.assertRaises(ihsim.Error):
            m.frf("road_fl_m", ["z_m"], [0.0])
        with self.assertRaises(ValueError):
            m.linearize(road_class="Z")
        m.close()
        with self.assertRaises(ValueError):
            m.modes()

    def test_handling_model_refuses_a_road_class(self):
        m = ihsim.Model("scenarios/step_steer.ini")
        with self.assertRaises(ihsim.Error) as cm:
            m.linearize("C")
        self.assertIn("ride scenario", str(cm.exception))
        self.assertTrue(m.linearize().handling)


class SisTest(unittest.TestCase):
    def test_sis_is_the_fishhooks_amplitude(self):
        m = ihsim.Model("scenarios/fishhook.ini", set={"scenario.duration_s": 4})
        delta = m.sis()
        self.assertGreater(delta, 10.0)
        r = m.run()  # takes the pre-run Model.sis kept in the process's cache
        self.assertEqual(r.metric("fishhook_sis_delta_sw_0p3g_deg"), delta)
        self.assertEqual(r.metric("fishhook_amplitude_deg"), 6.5 * delta)
        self.assertIsNone(ihsim.Model("scenarios/fishhook.ini", set={"steer.amplitude_deg": 200}).sis())
        self.assertIsNone(ihsim.Model("scenarios/bump.ini").sis())


class ExampleTest(unittest.TestCase):
    def test_critical_and_frf_example_runs(self):
        here = os.path.dirname(os.path.abspath(__file__))
        script = os.path.join(here, "..", "examples", "critical_and_frf.py")
        with tempfile.TemporaryDirectory() as tmp:
            r = subprocess.run([sys.executable, script, "--out", tmp], capture_output=True, text=True, timeout=600)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            self.assertIn("FRF az_mps2 per road_m", r.stdout)
            self.assertIn("sweep: 9 rows", r.stdout)
            # the example's critical speed (Model.critical_speed, the library's search) against the CLI's own sweep
            sw = subprocess.run([BIN, "sweep", "scenarios/fishhook.ini", "--speed", "30:90:10", "--resolution", "2.5",
                                 "-o", os.path.join(tmp, "sweep")], capture_output=True, text=True)
            self.assertEqual(sw.returncode, 0, sw.stderr)
            cli = float(re.search(r"critical speed ([0-9.]+) km/h", sw.stdout).group(1))
            py = float(re.search(r"critical speed C1: ([0-9.]+) km/h", r.stdout).group(1))
            self.assertEqual(py, cli)
            with open(os.path.join(tmp, "frf.csv")) as f:
                lines = f.read().splitlines()
            self.assertEqual(lines[0], "f_Hz,C1_mag,U1_mag")
            self.assertEqual(len(lines), 1 + 40)


if __name__ == "__main__":
    unittest.main()
