"""ihsim_study.h from Python: Model.critical_speed against the bracket `ihsim sweep` finds for the
same shipped case (the CLI's own search, its sweep.csv read here), and pareto_front, rank_order and
competition_rank on hand-made sets whose answers are worked out by hand."""
import csv
import json
import math
import os
import shlex
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import ihsim  # noqa: E402

BIN = os.environ.get("IHSIM_BIN", "build/ihsim")
U1 = "scenario.suspension=../models/suspensions/U1.ini"


def sweep_bracket(path):
    """(highest speed without a lift, lowest with one) over the runs of sweep.csv, km/h."""
    below, above = -math.inf, math.inf
    with open(path) as f:
        for row in csv.DictReader(f):
            v = float(row["speed_kmh"])
            if row["two_wheel_lift"] == "1":
                above = min(above, v)
            else:
                below = max(below, v)
    return below, above


class CriticalSpeedTest(unittest.TestCase):
    def test_matches_cli_sweep(self):
        out = tempfile.mkdtemp()
        r = subprocess.run([BIN, "sweep", "scenarios/fishhook.ini", "--speed", "30:60:30", "--resolution", "2", "--set", U1,
                            "-o", out], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        below, above = sweep_bracket(os.path.join(out, "sweep.csv"))
        seen = []
        with ihsim.Model("scenarios/fishhook.ini", set={"scenario.suspension": "../models/suspensions/U1.ini"}) as m:
            c = m.critical_speed(lo_mps=30 / 3.6, hi_mps=60 / 3.6, step_mps=30 / 3.6, resolution_mps=2 / 3.6,
                                 criterion="load", on_run=lambda v, met: seen.append((v, met)))
        self.assertEqual(c["state"], "found")
        self.assertEqual(c["runs"], len(seen))
        self.assertAlmostEqual(c["above_mps"] * 3.6, above, delta=1e-6)
        self.assertAlmostEqual(c["below_mps"] * 3.6, below, delta=1e-6)
        self.assertEqual(c["critical_mps"], c["above_mps"])
        # the same runs as the CLI's, in order: sweep.csv has one line per run
        with open(os.path.join(out, "sweep.csv")) as f:
            cli = [(float(row["speed_kmh"]), row["two_wheel_lift"] == "1") for row in csv.DictReader(f)]
        self.assertEqual(len(cli), len(seen))
        for (vc, mc), (vp, mp) in zip(cli, seen):
            self.assertAlmostEqual(vc, vp * 3.6, delta=1e-6)
            self.assertEqual(mc, mp)

    def test_refusals_name_the_field(self):
        with ihsim.Model("scenarios/fishhook.ini") as m:
            with self.assertRaises(ihsim.Error) as e:
                m.critical_speed(lo_mps=20, hi_mps=10)
            self.assertIn("lo_mps", str(e.exception))
            self.assertEqual(e.exception.status, 2)
            with self.assertRaises(ihsim.Error) as e:
                m.critical_speed(resolution_mps=0)
            self.assertIn("resolution_mps", str(e.exception))
            with self.assertRaises(ValueError):
                m.critical_speed(criterion="wobble")
            stopped = m.critical_speed(lo_mps=30 / 3.6, hi_mps=60 / 3.6, on_run=lambda v, met: True)
            self.assertEqual((stopped["state"], stopped["stopped"], stopped["runs"]), ("running", 1, 1))
        with ihsim.Model("scenarios/bump.ini") as ride:
            with self.assertRaises(ihsim.Error) as e:
                ride.critical_speed()
            self.assertIn("ride scenario", str(e.exception))


class ParetoTest(unittest.TestCase):
    def test_known_front(self):
        # minimise cost, maximise range: (1, 1) (2, 3) (4, 4) are the front; (3, 2) is beaten by (2, 3),
        # (5, 4) by (4, 4), (2, 1) by (1, 1); the duplicate (2, 3) stays (equal rows do not dominate)
        pts = [[1, 1], [2, 3], [3, 2], [4, 4], [5, 4], [2, 1], [2, 3]]
        front = ihsim.pareto_front(pts, minimise=[True, False])
        self.assertEqual(list(front), [True, True, False, True, False, False, True])
        # without (2, 3) and its twin, (3, 2) is on it
        front = ihsim.pareto_front(pts, minimise=[True, False], eligible=[1, 0, 1, 1, 1, 1, 0])
        self.assertEqual(list(front), [True, False, True, True, False, False, False])
        with self.assertRaises(ValueError):
            ihsim.pareto_front(pts, minimise=[True])

    def test_ranks(self):
        self.assertEqual(ihsim.rank_order([0.5, 0.2, float("nan"), 0.2]), [1, 3, 0, 2])
        self.assertEqual(ihsim.rank_order([[0.5, 3], [0.5, 2], [0.1, 9]]), [2, 1, 0])
        self.assertEqual(ihsim.competition_rank([1.0, 1.05, 2.0, float("nan")], [0.1] * 4), [1, 1, 3, 0])
        with self.assertRaises(ihsim.Error) as e:
            ihsim.competition_rank([1.0, 2.0], [0.1, -1])
        self.assertIn("floor_abs[1]", str(e.exception))


if __name__ == "__main__":
    unittest.main()


class PlanTest(unittest.TestCase):
    """ihsim.Plan names the folders `ihsim batch` writes: the same run folders as the CLI's --list
    for the same options, the fingerprints of the summaries the CLI's batch then writes there, and
    done() true for exactly the runs that batch has run."""

    def test_plan_is_the_cli_batch(self):
        out = tempfile.mkdtemp()
        susp = ["models/suspensions/C1.ini", "models/suspensions/U1.ini"]
        args = ["batch", "--scenarios", "scenarios/bump.ini", "--suspensions", ",".join(susp), "--vary",
                "body.mass_kg=6000,7000", "--set", "solver.rtol=1e-6", "-j", "2", "-o", out]
        listed = subprocess.run([BIN, *args, "--list"], capture_output=True, text=True)
        self.assertEqual(listed.returncode, 0, listed.stderr)
        dirs = []
        for line in listed.stdout.splitlines():
            words = shlex.split(line)
            dirs.append(words[words.index("-o") + 1])
        natural = susp[::-1]  # the CLI's natural order of --suspensions: U1..U4bar before C1..C18
        with ihsim.Plan(["scenarios/bump.ini"], natural, set={"solver.rtol": "1e-6"}, vary={"body.mass_kg": [6000, 7000]},
                        outdir=out) as p:
            self.assertEqual([r["dir"] for r in p], dirs)
            self.assertEqual(p.total, 4)
            self.assertEqual([r["suspension_name"] for r in p], ["U1", "U1", "C1", "C1"])
            self.assertFalse(any(p.done(i) for i in range(len(p))))
            ran = subprocess.run([BIN, *args], capture_output=True, text=True)
            self.assertEqual(ran.returncode, 0, ran.stderr)
            for i, r in enumerate(p):
                with open(os.path.join(r["dir"], "summary.json")) as f:
                    self.assertEqual(json.load(f)["inputs_fingerprint"], r["fingerprint"])
                self.assertTrue(p.done(i))
        with ihsim.Plan(["scenarios/bump.ini"], natural, set={"solver.rtol": "1e-7"}, vary={"body.mass_kg": [6000, 7000]},
                        outdir=out, shard=(1, 2)) as other:  # other inputs: the folders hold no result of theirs
            self.assertEqual([r["dir"] for r in other], dirs[0::2])
            self.assertFalse(any(other.done(i) for i in range(len(other))))

    def test_plan_errors_are_the_library_s(self):
        with self.assertRaises(ihsim.Error) as e:
            ihsim.Plan(["scenarios/bump.ini"], vary={"body.mass_kg": ["1;2"]})
        self.assertIn("';'", str(e.exception))
