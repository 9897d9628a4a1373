"""The Python package against the library and against physics (run from the repository root:
/usr/bin/python3 -m unittest discover -s python/tests -v). make test runs it."""
import ctypes
import math
import os
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
import numpy as np  # noqa: E402

import ihsim  # noqa: E402

BUMP = "scenarios/bump.ini"
FLAT = "scenarios/flat.ini"
U1 = "../models/suspensions/U1.ini"
C1 = "../models/suspensions/C1.ini"


class RunTest(unittest.TestCase):
    def test_trace_by_column_and_summary(self):
        r = ihsim.run(BUMP, set={"scenario.suspension": C1})
        self.assertIn("pitch_deg", r.trace)
        self.assertIn("t_s", r.trace)
        t = r.trace["t_s"]
        # rows every output step from 0 to the duration
        self.assertAlmostEqual(t[0], 0.0, places=12)
        self.assertAlmostEqual(t[-1], 4.0, places=9)
        self.assertEqual(len(t), r.summary["rows"])
        # the summary's peak is the trace's (the same rows)
        self.assertAlmostEqual(np.max(np.abs(r.trace["pitch_deg"])), r.summary["pitch_max_deg"], places=6)
        self.assertEqual(r.summary["status"], "ok")

    def test_settings_reach_the_model(self):
        a = ihsim.run(BUMP, set={"scenario.suspension": U1})
        b = ihsim.run(BUMP, set={"scenario.suspension": U1, "solver.rtol": 1e-6})
        self.assertNotEqual(a.summary["steps"], b.summary["steps"])
        # a tighter tolerance moves the peak by less than the tolerance study's 1 %
        self.assertLess(abs(a.summary["pitch_max_deg"] - b.summary["pitch_max_deg"]), 0.01 * b.summary["pitch_max_deg"])

    def test_static_equilibrium_on_a_flat_road(self):
        # on a flat road the trimmed body stays put and the tyre loads carry the whole weight,
        # body and axles, read here from the vehicle file itself
        import configparser
        veh = configparser.ConfigParser(inline_comment_prefixes=(";",))
        veh.read("models/vehicles/truck_2axle.ini")
        mass = float(veh["body"]["mass_kg"]) + 2 * float(veh["axle.front"]["unsprung_mass_kg"]) + \
            2 * float(veh["axle.rear"]["unsprung_mass_kg"])
        r = ihsim.run(FLAT, set={"scenario.suspension": U1, "scenario.duration_s": 1.0})
        z = r.trace["z_m"]
        self.assertLess(np.max(np.abs(z - z[0])), 1e-6)
        fz = sum(r.trace[f"fz_{c}_N"][-1] for c in ("fl", "fr", "rl", "rr"))
        self.assertAlmostEqual(fz / (mass * 9.80665), 1.0, places=6)

    def test_bad_key_raises_with_the_key_named(self):
        with self.assertRaises(ihsim.Error) as cm:
            ihsim.run(BUMP, set={"solver.no_such_key": 1})
        self.assertIn("no_such_key", str(cm.exception))

    def test_out_of_range_value_names_the_range(self):
        with self.assertRaises(ihsim.Error) as cm:
            ihsim.run(BUMP, set={"solver.rtol": -1})
        self.assertIn("rtol", str(cm.exception))

    def test_empty_outdir_is_refused(self):
        # as the CLI refuses -o "": an empty folder name is never meant (issue 18)
        with self.assertRaises(ihsim.Error) as cm:
            ihsim.run(FLAT, set={"scenario.duration_s": 0.2}, outdir="")
        self.assertIn("outdir", str(cm.exception))

    def test_stop_callback_ends_the_run(self):
        r = ihsim.run(BUMP, set={"scenario.suspension": U1}, stop=lambda row: row["t_s"] >= 1.0)
        self.assertAlmostEqual(r.trace["t_s"][-1], 1.0, places=9)
        self.assertEqual(r.summary["end_reason"], "stopped by the caller")

    def test_exception_in_stop_reaches_the_caller(self):
        def stop(row):
            if row["t_s"] >= 0.5:
                raise KeyError("from the callback")
            return False
        with self.assertRaises(KeyError):
            ihsim.run(BUMP, stop=stop)

    def test_arguments_of_the_wrong_kind_are_refused(self):
        with self.assertRaises(TypeError):
            ihsim.run(BUMP, set=["solver.rtol=1e-5"])
        with self.assertRaises(ValueError):
            ihsim.run("scenarios/bump.ini\0junk")
        with self.assertRaises(TypeError):
            ihsim.run(12)
        r = ihsim.run(b"scenarios/flat.ini", set={"scenario.duration_s": 0.1})
        self.assertEqual(r.summary["status"], "ok")
        self.assertIn("table", ihsim.__all__)


class AbiTest(unittest.TestCase):
    """The package's mirror of ih_run_options against the library it loaded (soversion 1: the
    structs carry their size, which the library checks)."""

    def test_options_mirror_has_the_library_size(self):
        lib = ihsim._lib
        lib.ih_run_default_options.restype = ihsim._Options
        d = lib.ih_run_default_options()
        self.assertEqual(d.size, ctypes.sizeof(ihsim._Options))
        self.assertEqual((d.outdir, d.verbose, d.fsync), (None, 0, 0))

    def test_soversion_matches_the_header(self):
        header = os.path.join(os.path.dirname(__file__), "..", "..", "include", "ihsim", "ihsim.h")
        if not os.path.exists(header):
            self.skipTest("no include/ihsim/ihsim.h beside the package")
        with open(header) as f:
            import re
            m = re.search(r"^#define IH_SOVERSION (\d+)", f.read(), re.M)
        self.assertIsNotNone(m)
        self.assertEqual(int(m.group(1)), ihsim._SOVERSION)

    def test_wrong_size_is_refused_with_a_message(self):
        lib = ihsim._lib
        model = ctypes.c_void_p()
        sets = (ctypes.c_char_p * 1)(b"scenario.duration_s=0.1")
        self.assertEqual(lib.ih_model_load(FLAT.encode(), sets, 1, ctypes.byref(model)), 0)
        try:
            opt = ihsim._Options(size=ctypes.sizeof(ihsim._Options) - 8)
            self.assertEqual(lib.ih_model_run(model, ctypes.byref(opt), None), 2)
            msg = lib.ih_last_error().decode()
            self.assertIn("options->size is %d bytes" % (ctypes.sizeof(ihsim._Options) - 8), msg)
        finally:
            lib.ih_model_free(model)

    def test_fsync_run_writes_the_folder(self):
        import tempfile
        with tempfile.TemporaryDirectory() as d:
            r = ihsim.run(FLAT, set={"scenario.duration_s": 0.2}, outdir=os.path.join(d, "o"), fsync=True)
            self.assertEqual(r.summary["status"], "ok")
            self.assertEqual(sorted(f for f in os.listdir(os.path.join(d, "o")) if not f.startswith(".")),
                             ["MANIFEST", "summary.json", "trace.csv"])


class BatchTest(unittest.TestCase):
    """ihsim.batch writes the CLI's folders and tables (python/tests/test_batch.py compares them
    with `ihsim batch`); here: its rows are the runs' own summaries, whatever jobs."""

    def test_threads_give_what_one_after_the_other_gives(self):
        import tempfile
        with tempfile.TemporaryDirectory() as d:
            susp = ["models/suspensions/U1.ini", "models/suspensions/C1.ini"]
            rows = ihsim.batch([BUMP], suspensions=susp, jobs=2, outdir=os.path.join(d, "two"))
            ihsim.batch([BUMP], suspensions=susp, jobs=1, outdir=os.path.join(d, "one"))
            with open(os.path.join(d, "two", "summary.csv"), "rb") as a, open(os.path.join(d, "one", "summary.csv"), "rb") as b:
                self.assertEqual(a.read(), b.read())
            self.assertEqual(list(rows["suspension"]), ["U1", "C1"])
            for i, s in enumerate(susp):
                one = ihsim.run(BUMP, set={"scenario.suspension": "../" + s})
                for col in ("pitch_max_deg", "roll_max_deg", "az_wk_rms_mps2"):
                    self.assertEqual(float(rows[col][i]), float("%.9g" % one.summary[col]), col)

    def test_vary_and_table(self):
        import tempfile
        with tempfile.TemporaryDirectory() as d:
            rows = ihsim.batch(BUMP, vary={"scenario.speed_kmh": [20, 40]}, jobs=2, outdir=d)
            self.assertEqual(list(rows["scenario.speed_kmh"]), ["20", "40"])  # as --vary gave them: text
            tab = ihsim.table(rows)
            self.assertEqual(list(tab.keys() if isinstance(tab, dict) else tab.columns),
                             ["scenario", "suspension", "status", "pitch_max_deg", "roll_max_deg", "az_wk_rms_mps2"])
            self.assertEqual(len(tab["scenario"]), 2)


if __name__ == "__main__":
    unittest.main()
