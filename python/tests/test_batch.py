"""ihsim.batch against `ihsim batch` (the CLI, run here as a separate process, is the reference):
the same plan gives byte-identical summary.csv, summary.md, critical.csv and critical.md and the
same run folders (summary.json minus its timing, trace.csv); each resumes the other's finished
folders; a Python shard and a CLI shard merge into the tables of one batch; bad input raises
ihsim.Error with the library's message. Run from the repository root (make test does)."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import ihsim  # noqa: E402

BIN = os.environ.get("IHSIM_BIN", "build/ihsim")
BUMP = "scenarios/bump.ini"
FISHHOOK = "scenarios/fishhook.ini"
SUSP = ["models/suspensions/U1.ini", "models/suspensions/C1.ini"]  # the CLI's natural order: U1 before C1
VARY = {"body.mass_kg": [6000, 7000]}
CLI_PLAN = ["--scenarios", BUMP, "--suspensions", ",".join(SUSP), "--vary", "body.mass_kg=6000,7000", "--baseline", "C1"]


def cli(*args):
    r = subprocess.run([BIN, "batch", *args], capture_output=True, text=True)
    return r.returncode, r.stdout, r.stderr


def read(path, mode="rb"):
    with open(path, mode) as f:
        return f.read()


def run_dirs(root):
    """The run folders under root (those holding a summary.json), relative to it, sorted."""
    out = []
    for d, _, files in os.walk(root):
        if "summary.json" in files and d != root:
            out.append(os.path.relpath(d, root))
    return sorted(out)


def summary_without_timing(path):
    s = json.loads(read(path, "r"))
    s.pop("timing", None)
    return s


class BatchIsTheCliTest(unittest.TestCase):
    def test_same_tables_and_folders(self):
        with tempfile.TemporaryDirectory() as d:
            a, b = os.path.join(d, "cli"), os.path.join(d, "py")
            rc, _, err = cli(*CLI_PLAN, "-j", "2", "-o", a)
            self.assertEqual(rc, 0, err)
            rows = ihsim.batch([BUMP], SUSP, vary=VARY, jobs=2, outdir=b, baseline="C1")
            for name in ("summary.csv", "summary.md"):
                self.assertEqual(read(os.path.join(a, name)), read(os.path.join(b, name)), name)
            self.assertEqual(read(os.path.join(a, "timing.csv")).count(b"\n"), read(os.path.join(b, "timing.csv")).count(b"\n"))
            dirs = run_dirs(a)
            self.assertEqual(len(dirs), 4)
            self.assertEqual(dirs, run_dirs(b))
            for r in dirs:
                self.assertEqual(summary_without_timing(os.path.join(a, r, "summary.json")),
                                 summary_without_timing(os.path.join(b, r, "summary.json")), r)
                self.assertEqual(read(os.path.join(a, r, "trace.csv")), read(os.path.join(b, r, "trace.csv")), r)
            # the rows returned are summary.csv's: its header's columns, its run names, its numbers
            with open(os.path.join(a, "summary.csv")) as f:
                head = f.readline().strip().split(",")
            self.assertEqual(list(rows.keys() if isinstance(rows, dict) else rows.columns), head)
            self.assertEqual(list(rows["run"]), ["U1__body.mass_kg=6000", "U1__body.mass_kg=7000",
                                                 "C1__body.mass_kg=6000", "C1__body.mass_kg=7000"])
            self.assertEqual(list(rows["status"]), ["ok"] * 4)
            for i, r in enumerate(dirs_in_plan_order(a)):
                s = json.loads(read(os.path.join(a, r, "summary.json"), "r"))
                self.assertEqual(float(rows["pitch_max_deg"][i]), float("%.9g" % s["pitch_max_deg"]))

    def test_shared_sis_pre_runs(self):
        """Fishhook x U1, C1 x 3 speeds: the CLI runs 2 SIS pre-runs shared by the 6 runs, and so does
        ihsim.batch (ih_batch_sis_groups): every run takes its pre-run's angle (timing.sis_pre_run_s 0),
        with the bytes of runs that make their own (keep_sis=True: each one's > 0)."""
        with tempfile.TemporaryDirectory() as d:
            a, b, own = (os.path.join(d, n) for n in ("cli", "py", "own"))
            vary = {"scenario.speed_kmh": [40, 45, 50]}
            plan = ["--scenarios", FISHHOOK, "--suspensions", ",".join(SUSP), "--vary", "scenario.speed_kmh=40,45,50",
                    "--set", "scenario.duration_s=6"]
            rc, _, err = cli(*plan, "-j", "2", "-o", a)
            self.assertEqual(rc, 0, err)
            self.assertIn("batch: 2 SIS pre-runs first, shared by 6 fishhook runs", err)
            ihsim.batch([FISHHOOK], SUSP, set={"scenario.duration_s": 6}, vary=vary, jobs=2, outdir=b)
            ihsim.batch([FISHHOOK], SUSP, set={"scenario.duration_s": 6}, vary=vary, jobs=2, outdir=own, keep_sis=True)
            dirs = run_dirs(a)
            self.assertEqual(len(dirs), 6)
            for r in dirs:
                sa, sb, so = (json.loads(read(os.path.join(x, r, "summary.json"), "r")) for x in (a, b, own))
                self.assertEqual(sb["timing"]["sis_pre_run_s"], 0, r)
                self.assertGreater(so["timing"]["sis_pre_run_s"], 0, r)
                for s in (sa, sb, so):
                    s.pop("timing")
                self.assertEqual(sa, sb, r)
                self.assertEqual(sb, so, r)

    def test_resume_either_way(self):
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "o")
            rc, _, err = cli(*CLI_PLAN, "--shard", "1/2", "-j", "2", "-o", out)  # the CLI makes half the runs
            self.assertEqual(rc, 0, err)
            made = {r: os.stat(os.path.join(out, r, "summary.json")).st_ino for r in run_dirs(out)}
            self.assertEqual(len(made), 2)
            ihsim.batch([BUMP], SUSP, vary=VARY, jobs=2, outdir=out, baseline="C1", resume=True)  # Python the rest
            for r, ino in made.items():  # the CLI's folders kept as they were (a rerun would commit new files)
                self.assertEqual(os.stat(os.path.join(out, r, "summary.json")).st_ino, ino, r)
            self.assertEqual(len(run_dirs(out)), 4)
            rc, _, err = cli(*CLI_PLAN, "--resume", "-j", "2", "-o", out)  # and the CLI reuses all of them
            self.assertEqual(rc, 0, err)
            self.assertIn("batch: 4 runs reused (same inputs), 0 run", err)
            whole = os.path.join(d, "whole")
            self.assertEqual(cli(*CLI_PLAN, "-j", "2", "-o", whole)[0], 0)
            self.assertEqual(read(os.path.join(out, "summary.csv")), read(os.path.join(whole, "summary.csv")))

    def test_shards_merge(self):
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "o")
            ihsim.batch([BUMP], SUSP, vary=VARY, jobs=2, outdir=out, shard=(1, 2))
            self.assertFalse(os.path.exists(os.path.join(out, "summary.csv")))  # a shard writes no tables
            self.assertEqual(cli(*CLI_PLAN, "--shard", "2/2", "-o", out)[0], 0)
            rows = ihsim.batch([BUMP], SUSP, vary=VARY, outdir=out, baseline="C1", merge=True)
            self.assertEqual(list(rows["status"]), ["ok"] * 4)
            whole = os.path.join(d, "whole")
            self.assertEqual(cli(*CLI_PLAN, "-o", whole)[0], 0)
            for name in ("summary.csv", "summary.md"):
                self.assertEqual(read(os.path.join(out, name)), read(os.path.join(whole, name)), name)


def dirs_in_plan_order(root):
    return [os.path.join("bump", n) for n in ("U1__body.mass_kg=6000", "U1__body.mass_kg=7000",
                                              "C1__body.mass_kg=6000", "C1__body.mass_kg=7000")]


class CriticalSpeedBatchTest(unittest.TestCase):
    def test_same_tables_as_the_cli(self):
        with tempfile.TemporaryDirectory() as d:
            a, b = os.path.join(d, "cli"), os.path.join(d, "py")
            rc, out, err = cli("--scenarios", FISHHOOK, "--suspensions", ",".join(SUSP), "--critical-speed", "30:70",
                               "--resolution", "10", "-j", "2", "-o", a)
            self.assertIn(rc, (0, 1), err)
            rows = ihsim.batch([FISHHOOK], SUSP, critical_speed=(30, 70), resolution=10, jobs=2, outdir=b)
            for name in ("critical.csv", "critical.md"):
                self.assertEqual(read(os.path.join(a, name)), read(os.path.join(b, name)), name)
            self.assertEqual(list(rows["run"]), ["U1", "C1"])
            # a bisection of 30..70 to 10 km/h: LO, HI, then two halvings (40 wide -> 20 -> 10)
            for i in range(2):
                if rows["status"][i] == "ok":
                    self.assertEqual(rows["runs"][i], 4)
                    self.assertAlmostEqual(rows["above_kmh"][i] - rows["below_kmh"][i], 10.0)
            # resumed from the CLI's folders: nothing rerun, the same table
            again = ihsim.batch([FISHHOOK], SUSP, critical_speed=(30, 70), resolution=10, outdir=a, resume=True)
            self.assertEqual(list(again["critical_speed_kmh"]), list(rows["critical_speed_kmh"]))


class BatchErrorsTest(unittest.TestCase):
    def test_errors_are_the_library_s(self):
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "o")
            with self.assertRaises(ihsim.Error) as e:
                ihsim.batch([BUMP], SUSP, outdir=out, baseline="C9")
            self.assertEqual(e.exception.status, 2)
            self.assertEqual(str(e.exception), "baseline 'C9' names no run; the runs are: U1 C1")
            self.assertFalse(os.path.exists(out))  # refused before anything runs
            with self.assertRaises(ihsim.Error) as e:
                ihsim.batch([BUMP], outdir=out, critical_speed=(30, 70))
            self.assertIn("scenarios/bump.ini is a ride scenario (valid: a handling scenario", str(e.exception))
            rc, _, err = cli("--scenarios", BUMP, "--critical-speed", "30:70", "-o", out)
            self.assertEqual(rc, 2)
            self.assertIn("scenarios/bump.ini is a ride scenario (valid: a handling scenario", err)
            with self.assertRaises(ihsim.Error) as e:
                ihsim.batch([FISHHOOK], outdir=out, critical_speed=(70, 30))
            self.assertIn("(valid: 0 <= lo < hi <= 360)", str(e.exception))
            with self.assertRaises(ihsim.Error) as e:
                ihsim.batch([FISHHOOK], outdir=out, critical_speed=(30, 70), resolution=50)
            self.assertIn("resolution_kmh 50 (valid:", str(e.exception))
            self.assertFalse(os.path.exists(out))  # the critical-speed refusals too: nothing written, as the CLI
            with self.assertRaises(ValueError) as e:  # the CLI refuses -j 0; so does batch, before anything runs
                ihsim.batch([BUMP], SUSP, outdir=out, jobs=0)
            self.assertIn("jobs=0 (valid: at least 1)", str(e.exception))
            self.assertFalse(os.path.exists(out))

    def test_failed_run_is_a_row(self):
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "o")
            rows = ihsim.batch([BUMP], set={"body.mass_kg": -1}, outdir=out)
            self.assertEqual(list(rows["status"]), ["bad_input"])
            rc, _, err = cli("--scenarios", BUMP, "--set", "body.mass_kg=-1", "-o", os.path.join(d, "c"))
            self.assertEqual(rc, 1)
            self.assertEqual(read(os.path.join(out, "summary.csv")), read(os.path.join(d, "c", "summary.csv")))
            self.assertTrue(rows["message"][0].startswith("--set: [body] mass_kg = -1 is out of range (valid: > 0"),
                            rows["message"][0])


if __name__ == "__main__":
    unittest.main()
