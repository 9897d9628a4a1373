"""The public functions the CLI's analyze, props, synth and keys are clients of, from Python, against
what the CLI itself prints for the same shipped files (ihsim analyze --json, ihsim props, ihsim synth
--show, ihsim keys), the paper's Eq. 1 worked by hand, and a folder's MANIFEST checked before and
after a file of it is changed."""
import csv
import io
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import ihsim  # noqa: E402

BIN = os.environ.get("IHSIM_BIN", "build/ihsim")
C1 = "models/suspensions/C1.ini"
TRUCK = "models/vehicles/truck_2axle.ini"
WIRING = "BBBB:fl1-rr3,fr1-rl3,fl3-rr1,fr3-rl1"


def cli(*args):
    r = subprocess.run([BIN, *args], capture_output=True, text=True)
    if r.returncode != 0:
        raise AssertionError(f"ihsim {' '.join(args)}: exit {r.returncode}: {r.stderr}")
    return r.stdout


def close(a, b, rel=1e-8):
    return (math.isnan(a) and math.isnan(b)) or abs(a - b) <= rel * max(abs(a), abs(b), 1e-300)


class FixedBodyTest(unittest.TestCase):
    def test_groups_and_ports_as_analyze(self):
        ref = json.loads(cli("analyze", C1, "--json"))
        with ihsim.FixedBody(C1) as b:
            self.assertEqual(b.dof, ref["dof"])
            self.assertEqual(b.static_groups, ref["static_groups"])
            self.assertEqual(b.port3_piped, {c: ref["ports"][c]["port3_piped"] for c in ("fl", "fr", "rl", "rr")})
            self.assertTrue(b.has_geometry)

    def test_stiffness_and_damping_rows_as_props(self):
        rows = list(csv.DictReader(io.StringIO(cli("props", C1, "--mode", "roll", "--defl", "-0.05:0.05:5",
                                                   "--vehicle", TRUCK))))
        with ihsim.FixedBody(C1, TRUCK) as b:
            for r in rows:
                k = b.stiffness("roll", float(r["defl_m"]))
                for key, col in (("k_front", "k_front_Nm_per_rad"), ("k_rear", "k_rear_Nm_per_rad"), ("rsdr", "rsdr")):
                    self.assertTrue(close(k[key], float(r[col]), 1e-8), (r, k))
        rows = list(csv.DictReader(io.StringIO(cli("props", C1, "--mode", "pitch", "--vel", "-0.5:0.5:5"))))
        with ihsim.FixedBody(C1) as b:
            for r in rows:
                m, rest = b.damping("pitch", float(r["vel_mps"]))
                self.assertTrue(close(m, float(r["m_pitch_Nm"]), 1e-8), (r, m))
                self.assertTrue(math.isnan(rest))
            with self.assertRaises(ValueError):
                b.stiffness("heave", 0.0)

    def test_vary_as_analyze(self):
        ref = json.loads(cli("analyze", C1, "--vary", "fl.A3,fr.A3=+20%", "--json"))
        s = ihsim.suspension_vary(C1, "fl.A3,fr.A3=+20%")
        self.assertTrue(close(s["strut"][0]["A3_m2"], ref["struts"]["fl"]["A3_m2"], 1e-9))
        p = ihsim.suspension_props(s)
        self.assertTrue(close(p["k_roll_front_Nm_per_rad"], ref["k_roll_front_Nm_per_rad"], 1e-9))
        with self.assertRaises(ihsim.Error):
            ihsim.suspension_vary(C1, "fl.X=+2%")

    def test_three_axles_as_props(self):
        # the bogie circuit of tests/fixtures: the modes and their shapes (orthogonal, the first
        # axle's entry positive), a stiffness row and a damping row as `ihsim props` prints them,
        # and analyze's JSON modes as suspension_props's
        s, v = "tests/fixtures/sym_3axle_bogie_susp.ini", "tests/fixtures/sym_3axle.ini"
        ref = json.loads(cli("analyze", s, "--vehicle", v, "--json"))
        p = ihsim.suspension_props(s, v)
        self.assertEqual(p["naxle"], 3)
        self.assertEqual(p["nfree"], ref["articulations_free"])
        self.assertEqual(list(p["modes"]), [m["name"] for m in ref["fixed_body_modes"]])
        for m in ref["fixed_body_modes"]:
            self.assertTrue(close(p["modes"][m["name"]], m["k"], 1e-9) or abs(m["k"]) < 1e-6, m)
        with ihsim.FixedBody(s, v) as b:
            self.assertEqual(b.mode_names, ["bounce", "roll", "pitch", "twist1", "bend2", "twist2"])
            shapes = [b.mode_shape(n) for n in b.mode_names]
            for i, a in enumerate(shapes):
                self.assertTrue(all(abs(x - y) < 1e-12 for x, y in zip(a, ref["fixed_body_modes"][i]["shape"])))
                for c in shapes[:i]:
                    self.assertLess(abs(sum(x * y for x, y in zip(a, c))), 1e-12)
            row = next(csv.DictReader(io.StringIO(cli("props", s, "--vehicle", v, "--mode", "twist2", "--defl", "0.01:0.02:2"))))
            k = b.mode_stiffness("twist2", 0.01)
            self.assertTrue(close(k["k_total"], float(row["k_twist2_N_per_m"])) and
                            close(k["k_fixed"], float(row["k_twist2_fixed_N_per_m"])), (row, k))
            row = next(csv.DictReader(io.StringIO(cli("props", s, "--vehicle", v, "--mode", "bounce", "--vel", "0.5:1:2"))))
            d = b.mode_damping("bounce", 0.5)
            self.assertTrue(all(close(d["f_axle"][a], float(row[f"f_axle{a + 1}_N"])) for a in range(3)), (row, d))
            self.assertEqual(list(b.port3_piped), ["1l", "1r", "2l", "2r", "3l", "3r"])
            with self.assertRaises(ValueError):
                b.mode_stiffness("warp")
            with self.assertRaises(ihsim.Error):
                b.stiffness("roll", 0.0)  # the front/rear form is of two axles

    def test_vpi_is_eq1(self):
        # Eq. 1: 0.3 |b - 3| + 0.5 |r - 5| + 0.1 |p - 5| + 0.1 |w - 1|
        self.assertAlmostEqual(ihsim.vpi(3, 5, 5, 1), 0.0)
        self.assertAlmostEqual(ihsim.vpi(4, 2, 3, 4), 0.3 * 1 + 0.5 * 3 + 0.1 * 2 + 0.1 * 3)


class SynthTest(unittest.TestCase):
    def test_show_row_as_cli(self):
        lines = cli("synth", "--show", WIRING).splitlines()
        ref = next(csv.DictReader(lines))
        with ihsim.Synth("models/designs/C1.ini", TRUCK) as y:
            row, sized = y.evaluate_wiring(WIRING)
            self.assertEqual(row["wiring"], ref["wiring"])
            self.assertEqual(row["dof"], int(ref["dof"]))
            self.assertEqual(row["feasible"], ref["feasible"] == "1")
            self.assertTrue(close(row["k_roll"][0], float(ref["k_roll_Nm_per_rad"]), 1e-8))
            self.assertTrue(close(row["vpi"], float(ref["vpi"]), 1e-8))
            self.assertIsNotNone(sized)
            self.assertGreater(y.space_size, 0)
            i = next(i for i in range(y.space_size) if y.in_plan(i))
            self.assertEqual(y.evaluate(i)["index"], i)

    def test_wiring_strings(self):
        # the mirror swaps fl <-> fr and rl <-> rr: "BABB:" is "ABBB:"'s, whose string is the smaller
        self.assertEqual(ihsim.wiring_canonical("BABB:"), ("ABBB:", False))
        self.assertEqual(ihsim.wiring_canonical("ABBB:"), ("ABBB:", True))
        r = subprocess.run([BIN, "synth", "--show", "BABB:"], capture_output=True, text=True)
        self.assertIn("the mirror image's string is the canonical one", r.stderr)
        canon, is_canon = ihsim.wiring_canonical(WIRING)  # lines and ports sorted: as synth --show writes it
        self.assertEqual(canon, next(csv.DictReader(cli("synth", "--show", WIRING).splitlines()))["wiring"])
        self.assertEqual(ihsim.wiring_canonical(canon), (canon, True))
        self.assertEqual(ihsim.wiring_of_suspension(ihsim.load_design("models/designs/C1.ini")),
                         ihsim.wiring_of_suspension(C1))
        with self.assertRaises(ihsim.Error):
            ihsim.wiring_canonical("XX")

    def test_plan_types(self):
        with ihsim.Synth("models/designs/C1.ini", load_cases=False, types=["BBBB"], max_pipes=2) as y:
            self.assertFalse(y.range_in_plan(0, 1))  # index 0 is AAAA
        with self.assertRaises(ihsim.Error):
            ihsim.Synth("models/designs/C1.ini", load_cases=False, types=["ABC"])


class FilesTest(unittest.TestCase):
    def test_key_reference_is_keys(self):
        ref = cli("keys")
        text = ihsim.key_reference()
        self.assertGreater(len(text), 1000)
        self.assertTrue(ref.startswith(text), "ihsim keys starts with the key reference")

    def test_suspension_text_reads_back(self):
        text = ihsim.suspension_file_text(C1, "; a comment\n")
        self.assertTrue(text.startswith("; a comment\n"))
        back = ihsim.load_suspension_text(text, name=os.path.abspath(C1))
        orig = ihsim.load_suspension(C1)
        for c in range(4):
            for k in ("A1_m2", "A3_m2", "V40_m3", "p0_Pa"):
                self.assertEqual(back["strut"][c][k], orig["strut"][c][k])
        with self.assertRaises(ihsim.Error):
            ihsim.load_suspension_text("[strut.fl]\nA1_m2 = x\n")

    def test_manifest(self):
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "run")
            subprocess.run([BIN, "run", "scenarios/flat.ini", "-o", out, "--set", "scenario.duration_s=0.2"],
                           check=True, capture_output=True)
            self.assertTrue(ihsim.manifest_ok(out, "summary.json"))
            self.assertEqual(ihsim.manifest_verify(out, "summary.json"), ("ok", ""))
            with open(os.path.join(out, "summary.json"), "a") as f:
                f.write(" ")
            state, why = ihsim.manifest_verify(out, "summary.json")
            self.assertEqual(state, "bad")
            self.assertTrue(why)
            self.assertFalse(ihsim.manifest_ok(out))
            self.assertEqual(ihsim.manifest_verify(out, "nothing.csv")[0], "unlisted")


if __name__ == "__main__":
    unittest.main()
