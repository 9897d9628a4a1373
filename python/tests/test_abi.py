"""The package's ctypes mirror against the C headers, and the whole API bound.

- python/ihsim/_abi.py is what tools/gen_pyabi.py makes of include/ihsim/*.h today (a header
  change without `make pyabi` fails here);
- every struct's size and every field's offset equal the C compiler's (a C program built against
  the headers prints them), so the mirror is right, not only self-consistent;
- every IH_API function and object of the headers is called by the package, or listed in
  ihsim._C_ONLY with the reason;
- the definition wrappers against references they do not compute: the INI files' own text (read
  by configparser), the CLI's outputs, and the model-based calls of the same quantities.
Run from the repository root (make test does)."""
import configparser
import ctypes
import glob
import json
import os
import re
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(HERE, ".."))
import ihsim  # noqa: E402
from ihsim import _abi  # noqa: E402

HEADERS = sorted(glob.glob(os.path.join(ROOT, "include", "ihsim", "*.h")))


def ini(path):
    c = configparser.ConfigParser(inline_comment_prefixes=(";", "#"))
    c.optionxform = str
    c.read(path)
    return c


class MirrorTest(unittest.TestCase):
    def test_generated_from_the_headers(self):
        rel = [os.path.relpath(h, ROOT) for h in HEADERS]
        out = subprocess.run([sys.executable, "tools/gen_pyabi.py"] + rel, cwd=ROOT, capture_output=True, text=True)
        self.assertEqual(out.returncode, 0, out.stderr)
        with open(os.path.join(ROOT, "python", "ihsim", "_abi.py")) as f:
            self.assertEqual(f.read(), out.stdout, "python/ihsim/_abi.py is stale: run make pyabi")

    def test_generator_reads_c_or_stops(self):
        # C literals as C reads them; a preprocessor line it cannot follow stops it (no mirror written)
        with tempfile.TemporaryDirectory() as d:
            def gen(text):
                h = os.path.join(d, "h.h")
                with open(h, "w") as f:
                    f.write(text)
                return subprocess.run([sys.executable, "tools/gen_pyabi.py", h], cwd=ROOT, capture_output=True, text=True)
            out = gen("#ifndef H\n#define H\n#define IH_OCT 010\n#define IH_HEX 0x1F\n#define IH_U 7UL\n#define IH_F 2.5e-3\n#endif\n")
            self.assertEqual(out.returncode, 0, out.stderr)
            for want in ("IH_OCT = 8", "IH_HEX = 31", "IH_U = 7", "IH_F = 0.0025"):
                self.assertIn(want + "\n", out.stdout)
            for bad in ("#pragma pack(1)\n", "#define IH_X 1+2\n", "#if 1\n#endif\n", "typedef union u { int a; } u;\n"):
                out = gen(bad)
                self.assertEqual(out.returncode, 1, bad)
                self.assertIn("h.h:", out.stderr)

    def test_layout_equals_the_compilers(self):
        lines = ["#include <stddef.h>", "#include <stdio.h>"] + [f'#include "ihsim/{os.path.basename(h)}"' for h in HEADERS]
        lines.append("int main(void) {")
        want = []
        for s in _abi.STRUCTS:
            lines.append(f'    printf("{s.__name__} %zu\\n", sizeof({s.__name__}));')
            want.append(f"{s.__name__} {ctypes.sizeof(s)}")
            for name, _t in s._fields_:
                lines.append(f'    printf("{s.__name__}.{name} %zu\\n", offsetof({s.__name__}, {name}));')
                want.append(f"{s.__name__}.{name} {getattr(s, name).offset}")
        lines += ["    return 0;", "}"]
        with tempfile.TemporaryDirectory() as d:
            src, exe = os.path.join(d, "layout.c"), os.path.join(d, "layout")
            with open(src, "w") as f:
                f.write("\n".join(lines) + "\n")
            cc = subprocess.run([os.environ.get("CC", "cc"), "-std=c11", "-I" + os.path.join(ROOT, "include"), src, "-o", exe],
                                capture_output=True, text=True)
            self.assertEqual(cc.returncode, 0, cc.stderr)
            got = subprocess.run([exe], capture_output=True, text=True, check=True).stdout.split("\n")[:-1]
        self.assertEqual(len(got), len(want))
        for g, w in zip(got, want):
            self.assertEqual(g, w, "C layout (left) against the ctypes mirror (right)")
        self.assertGreaterEqual(len(_abi.STRUCTS), 20)

    def test_every_function_is_used(self):
        with open(ihsim.__file__) as f:
            text = f.read()
        names = set(_abi.FUNCTIONS) | set(_abi.OBJECTS)
        declared = set()
        for h in HEADERS:
            with open(h) as f:
                declared |= set(re.findall(r"IH_API[^;(]*?\b(ih_\w+)\s*[(\[]", f.read()))
        self.assertEqual(declared, names, "the generator and the headers' IH_API declarations differ")
        unused = [n for n in sorted(names) if n not in ihsim._C_ONLY and not re.search(r"\b%s\b" % n, text)]
        self.assertEqual(unused, [], "public functions without a Python wrapper (wrap them or list them in _C_ONLY)")
        for n, why in ihsim._C_ONLY.items():
            self.assertIn(n, names)
            self.assertTrue(why)

    def test_objects_from_the_library(self):
        self.assertEqual(ihsim.corner_names(), ["fl", "fr", "rl", "rr"])
        self.assertEqual(ihsim.ride_coordinates(), ["z_m", "roll_rad", "pitch_rad", "zu_fl_m", "zu_fr_m", "zu_rl_m", "zu_rr_m"])


class DefinitionsTest(unittest.TestCase):
    def test_defaults_round_trip(self):
        for kind, (cls, fn) in ihsim._DEF_KINDS.items():
            d = ihsim.default_def(kind)
            a = getattr(ihsim._lib, fn)()
            b = ihsim._fill(getattr(ihsim._lib, fn)(), d, kind + ".")
            self.assertEqual(repr(ihsim._to_dict(a)), repr(ihsim._to_dict(b)), kind)  # repr: NaN equals NaN
            for f in ihsim._hidden(cls) & set(dict(cls._fields_)):  # size, alloc and the counts
                self.assertEqual(getattr(a, f), getattr(b, f), f"{kind}.{f}")
            if "size" in dict(cls._fields_):
                self.assertEqual(a.size, ctypes.sizeof(cls))
            for f, t in cls._fields_:  # defaults hold no parts: every pointer NULL
                if f in ihsim._COUNTS.get(cls.__name__, {}) or t is ctypes.c_void_p:
                    self.assertFalse(getattr(a, f), f"{kind}.{f}")

    def test_every_part_has_its_count(self):
        """Every pointer field of a definition struct is a variable part with a count (_COUNTS),
        or a string (c_char_p) or the library's block (alloc)."""
        for name in ("ih_design_def", "ih_suspension_def", "ih_axle_def", "ih_vehicle_def", "ih_road_def",
                     "ih_steer_def", "ih_scenario_def", "ih_strut_def", "ih_pipe_def", "ih_bump_def"):
            cls = getattr(ihsim._abi, name)
            for f, t in cls._fields_:
                if issubclass(t, ctypes._Pointer):
                    self.assertIn(f, ihsim._COUNTS.get(name, {}), f"{name}.{f}: a pointer without its count")
                    self.assertIn(ihsim._COUNTS[name][f], dict(cls._fields_), f"{name}.{f}'s count")

    def test_the_conversion_names_every_engine_field(self):
        """src/io/defs_public.c turns the public definitions into the engine's (src/core/defs.h) and
        back: every field of every def_* struct is named there (a field added to the engine and
        forgotten in the conversion would be lost silently), in both directions."""
        text = open("src/core/defs.h").read()
        conv = open("src/io/defs_public.c").read()
        body = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
        structs = re.findall(r"typedef struct (def_\w+) \{(.*?)\} def_\w+;", body, re.S)
        self.assertGreaterEqual(len(structs), 7)
        for name, fields in structs:
            for decl in fields.split(";"):
                for n in re.findall(r"(\w+)\s*(?:\[[^\]]*\])?\s*(?:,|$)", " ".join(decl.split()[1:])):
                    # read from the public one (p->) in the *_in functions, from the engine's (d->) in *_out
                    for side in ("p", "d"):
                        self.assertTrue(re.search(r"\b%s->%s\b" % (side, n), conv),
                                        f"{name}.{n} is not converted ({side}->) in src/io/defs_public.c")

    def test_parts_that_share_a_count_come_together(self):
        with self.assertRaises(ValueError):
            ihsim._fill(ihsim._lib.ih_scenario_default_def(), {"steer": {"table_t": [0.0, 1.0]}}, "scenario.")
        s = ihsim._fill(ihsim._lib.ih_scenario_default_def(), {"steer": {"table_t": [0.0, 1.0], "table_deg": [0.0, 5.0]}}, "scenario.")
        self.assertEqual((s.steer.ntable, s.steer.table_deg[1]), (2, 5.0))

    def test_suspension_as_the_file_says(self):
        path = "models/suspensions/C1.ini"
        s, f = ihsim.load_suspension(path), ini(path)
        self.assertEqual(s["name"], "C1")
        for i, c in enumerate(("fl", "fr", "rl", "rr")):
            sec = f["strut." + c]
            for key in ("A1_m2", "A3_m2", "V10_m3", "V40_m3", "p0_Pa"):
                self.assertEqual(s["strut"][i][key], float(sec[key]), f"{c} {key}")
            self.assertEqual(s["strut"][i]["a12"]["bleed_m2"], float(sec["a12_bleed_m2"]))
        self.assertEqual(s["fluid"]["rho_kg_per_m3"], float(f["fluid"]["rho_kg_per_m3"]))
        self.assertEqual(len(s["pipe"]), sum(1 for k in f.sections() if k.startswith("pipe.")))
        self.assertNotIn("npipe", s)

    def test_vehicle_and_overrides(self):
        path = "models/vehicles/truck_2axle.ini"
        v, f = ihsim.load_vehicle(path), ini(path)
        self.assertEqual(v["mass_kg"], float(f["body"]["mass_kg"]))
        self.assertEqual(v["axle"][1]["track_m"], float(f["axle.rear"]["track_m"]))
        self.assertEqual(ihsim.load_vehicle(path, set={"body.mass_kg": 7000})["mass_kg"], 7000.0)
        with self.assertRaises(ihsim.Error) as e:
            ihsim.load_vehicle(path, set={"body.mass_kg": -1})
        self.assertIn("mass_kg", str(e.exception))
        with self.assertRaises(KeyError):
            ihsim._def_struct("vehicle", {"mass": 1})
        for bad, field in (({"axle": {"track_m": 2}}, "vehicle.axle"), ({"axle": "ab"}, "vehicle.axle"),
                           ({"mass_kg": "heavy"}, "vehicle.mass_kg"), ({"axle": [{"track_m": 2}, 5]}, "vehicle.axle[1]")):
            with self.assertRaises(TypeError) as e:
                ihsim._def_struct("vehicle", bad)
            self.assertIn(field, str(e.exception))

    def test_model_definitions_follow_set(self):
        m = ihsim.Model("scenarios/bump.ini")
        d = m.definitions()
        own = ihsim.load_suspension(d["scenario"]["suspension_path"])
        self.assertEqual({k: v for k, v in d["suspension"].items() if k != "path"}, {k: v for k, v in own.items() if k != "path"})
        self.assertEqual(d["suspension"]["name"], ini("scenarios/bump.ini")["scenario"]["suspension"].split("/")[-1][:-4])
        m.set("body.mass_kg", 7100)
        self.assertEqual(m.definitions()["vehicle"]["mass_kg"], 7100.0)
        self.assertEqual(m.definitions()["scenario"]["name"], ini("scenarios/bump.ini")["scenario"].get("name", "bump"))

    def test_defs_calls_equal_the_model_calls(self):
        m = ihsim.Model("scenarios/bump.ini")
        d = m.definitions()
        names, c1 = m.compliance()
        names2, c2 = ihsim.compliance_of(d["scenario"], d["vehicle"], d["suspension"])
        self.assertEqual(names, names2)
        self.assertTrue((abs(c1 - c2) <= 1e-12 * abs(c1).max()).all())
        self.assertEqual([x["f_Hz"] for x in m.modes()], [x["f_Hz"] for x in ihsim.modes_of(d["scenario"], d["vehicle"], d["suspension"])])
        p1, p2 = m.props(), ihsim.suspension_props(d["suspension"], d["vehicle"])
        self.assertEqual(p1["k_roll_front_Nm_per_rad"], p2["k_roll_front_Nm_per_rad"])
        # the small-amplitude roll stiffness of props --defl tends to the fixed-body roll stiffness
        kf, kr, _k = ihsim.mode_stiffness(d["suspension"], d["vehicle"], "roll", 1e-5)
        self.assertAlmostEqual(kf / p1["k_roll_front_Nm_per_rad"], 1.0, delta=0.01)
        self.assertAlmostEqual(kr / p1["k_roll_rear_Nm_per_rad"], 1.0, delta=0.01)

    def test_model_from_defs(self):
        m = ihsim.Model("scenarios/bump.ini", set={"scenario.duration_s": 0.5})
        d = m.definitions()
        a = m.run().trace["pitch_deg"]
        b = ihsim.Model.from_defs(d["scenario"], d["vehicle"], d["suspension"]).run().trace["pitch_deg"]
        self.assertEqual(a.tobytes(), b.tobytes())  # bit for bit
        d["vehicle"]["mass_kg"] = 7000.0
        m2 = ihsim.Model.from_defs(d["scenario"], d["vehicle"], d["suspension"])
        self.assertEqual(m2.definitions()["vehicle"]["mass_kg"], 7000.0)
        d["suspension"]["strut"][0]["A3_m2"] = 1.0
        with self.assertRaises(ihsim.Error) as e:
            ihsim.Model.from_defs(d["scenario"], d["vehicle"], d["suspension"])
        self.assertIn("[strut.fl] A3_m2", str(e.exception))
        # the text loads as a file does, to the same definition
        text = ihsim.to_ini("vehicle", "models/vehicles/truck_2axle.ini")
        with tempfile.TemporaryDirectory() as t:
            p = os.path.join(t, "v.ini")
            with open(p, "w") as f:
                f.write(text)
            a, b = ihsim.load_vehicle(p), ihsim.load_vehicle("models/vehicles/truck_2axle.ini")
            for x in (a, b):  # paths are written absolute
                x.pop("path")
                for ax in x["axle"]:
                    ax["tyre_file"] = os.path.realpath(ax["tyre_file"])
            self.assertEqual(a, b)

    def test_size_as_the_shipped_file(self):
        sized, report = ihsim.size("models/designs/C1.ini")
        f = ini("models/suspensions/C1.ini")  # written by `ihsim size models/designs/C1.ini` (make models)
        for i, c in enumerate(("fl", "fr", "rl", "rr")):
            for key in ("A1_m2", "A3_m2", "V40_m3"):
                self.assertAlmostEqual(sized["strut"][i][key] / float(f["strut." + c][key]), 1.0, delta=1e-8)
        self.assertIn("bounce", report)
        with self.assertRaises(ihsim.Error):
            ihsim.size("models/designs/no_such.ini")

    def test_run_scenario_and_linear_write(self):
        with tempfile.TemporaryDirectory() as d:
            big = {"scenario.duration_s": 3.0, "bump.1.height_m": 0.2}  # lift-off and stop contacts
            s = ihsim.run_scenario("scenarios/bump.ini", d, set=big)
            with open(os.path.join(d, "summary.json")) as f:
                self.assertEqual(s, json.load(f))
            r = ihsim.run("scenarios/bump.ini", set=big)
            self.assertEqual(s["pitch_max_deg"], r.summary["pitch_max_deg"])
            # events as summary.json lists them, corner by name
            self.assertGreater(len(r.events), 4)
            self.assertEqual([(e["corner"], e["kind"], e["what"]) for e in r.events],
                             [(e["corner"], e["kind"], e["what"]) for e in s["events"]])
            for a, b in zip(r.events, s["events"]):  # summary.json keeps 7 significant digits of t_s
                self.assertAlmostEqual(a["t_s"], b["t_s"], delta=1e-6)
            lin = ihsim.Model("scenarios/bump.ini").linearize()
            p = os.path.join(d, "lin.json")
            lin.write(p)
            with open(p) as f:
                j = json.load(f)
            self.assertEqual(j["states"] if "states" in j else j["state_names"], lin.states)
            with self.assertRaises(ihsim.Error):
                lin.write(p, "xml")
            lin.close()


if __name__ == "__main__":
    unittest.main()


class BracketTest(unittest.TestCase):
    def test_threshold_in_closed_form(self):
        # the lowest x met by x >= c: the bracket holds c and is no wider than the resolution
        for c in (31.3, 44.44, 59.9):
            b = ihsim.Bracket(30, 60, resolution=0.25)
            n = 0
            while (x := b.next()) is not None:
                b.report(x, x >= c)
                n += 1
            self.assertEqual(b.state, "found")
            self.assertTrue(b.below < c <= b.above and b.above - b.below <= 0.25)
            self.assertLessEqual(n, b.max_runs())
            self.assertEqual(n, b.runs)
        b = ihsim.Bracket(30, 60, resolution=0.25)
        b.report(b.next(), True)
        self.assertEqual(b.state, "met_at_lo")
        with self.assertRaises(ihsim.Error):
            ihsim.Bracket(60, 30, resolution=0.25)
        b = ihsim.Bracket(30, 60, resolution=0.25)
        with self.assertRaises(ihsim.Error):
            b.report(31.0, True)  # not the point next() gave


class DefinitionChecksTest(unittest.TestCase):
    def test_nan_and_bad_values_refused_by_every_defs_call(self):
        # a NaN bar rate reached LAPACK through ih_modes_of_defs (the process ended) and gave an
        # all-zero compliance; every call on definitions now checks them as a file is checked
        m = ihsim.Model("scenarios/bump.ini", set={"scenario.suspension": "../models/suspensions/U1bar.ini"})
        d = m.definitions()
        for bad in (float("nan"), -4e5):
            s = dict(d["suspension"], bar_Nm_per_rad=[bad, bad])
            for call in (lambda: ihsim.modes_of(d["scenario"], d["vehicle"], s),
                         lambda: ihsim.compliance_of(d["scenario"], d["vehicle"], s),
                         lambda: ihsim.suspension_props(s, d["vehicle"]),
                         lambda: ihsim.mode_stiffness(s, d["vehicle"], "roll", 0.01),
                         lambda: ihsim.Model.from_defs(d["scenario"], d["vehicle"], s)):
                with self.assertRaises(ihsim.Error) as e:
                    call()
                self.assertIn("[bar.front] k_Nm_per_rad", str(e.exception))
        v = dict(d["vehicle"], mass_kg=float("inf"))
        with self.assertRaises(ihsim.Error) as e:
            ihsim.compliance_of(d["scenario"], v, d["suspension"])
        self.assertIn("mass_kg", str(e.exception))
