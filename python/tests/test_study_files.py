"""ihsim.synth and ihsim.sweep against the CLI's own runs of the same plan (real files, real runs):
the catalogue, Pareto front, summary and top files byte for byte; a CLI shard and a Python shard
completing one catalogue that equals one run's; a sweep's folders, sweep.csv and answer; bad
input raising ihsim.Error with the library's wording, the text the CLI prints."""
import filecmp
import os
import re
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import ihsim  # noqa: E402

BIN = os.environ.get("IHSIM_BIN", "build/ihsim")
PLAN = ["--types", "BBBB", "--max-pipes", "3"]  # a reduced plan: 49 chunks, about a thousand wirings
OUTPUTS = ["catalogue.csv", "pareto.csv", "summary.md", "MANIFEST"]


def cli(*args):
    return subprocess.run([BIN, *args], capture_output=True, text=True)


def tops(folder):
    return sorted(os.listdir(os.path.join(folder, "top")))


class SynthTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp()
        cls.ref = os.path.join(cls.tmp, "cli")
        r = cli("synth", *PLAN, "-j", "2", "-o", cls.ref)
        assert r.returncode == 0, r.stderr

    def assertSameOutputs(self, folder):
        for name in OUTPUTS:
            self.assertTrue(filecmp.cmp(os.path.join(self.ref, name), os.path.join(folder, name), shallow=False), name)
        self.assertEqual(tops(self.ref), tops(folder))
        self.assertGreater(len(tops(folder)), 0)
        for name in tops(folder):
            self.assertTrue(filecmp.cmp(os.path.join(self.ref, "top", name), os.path.join(folder, "top", name), shallow=False), name)

    def test_python_equals_cli(self):
        out = os.path.join(self.tmp, "py")
        r = ihsim.synth(types=["bbbb"], max_pipes=3, jobs=3, outdir=out)  # lower case: filed as the CLI files it
        self.assertSameOutputs(out)
        with open(os.path.join(out, "catalogue.csv")) as f:
            lines = f.read().splitlines()
        self.assertEqual(r["configurations"], len(lines) - 1)
        self.assertEqual(len(r["catalogue"]["index"]), len(lines) - 1)
        self.assertEqual(list(r["catalogue"].keys() if isinstance(r["catalogue"], dict) else r["catalogue"].columns),
                         lines[0].split(","))
        feasible = sum(1 for line in lines[1:] if re.match(r'^\d+,"[^"]*",\w+,\d+,\d+,\d+,\d+,1,', line))
        self.assertEqual(r["feasible"], feasible)
        self.assertEqual(r["top"], len(tops(out)))
        # the plan's folder is the CLI's: a rerun of the CLI on it finds every chunk done
        again = cli("synth", *PLAN, "-o", out)
        self.assertEqual(again.returncode, 0, again.stderr)
        self.assertNotIn("chunks of 512 wirings to evaluate", again.stderr)

    def test_evaluate_rank_equals_cli(self):
        """synth --evaluate's ranking from Python (ihsim.evaluate_rank over the batch folders the CLI
        wrote) gives the CLI's ranking.md and ranking.csv byte for byte, whatever the runs' order."""
        import shutil
        ev = os.path.join(self.tmp, "evaluate")
        shutil.copytree(self.ref, ev)
        r = cli("synth", "--evaluate", "scenarios/bump.ini", "--top", "2", "-j", "2", "-o", ev)
        self.assertEqual(r.returncode, 0, r.stderr)
        def read(n):
            with open(os.path.join(ev, "evaluate", n), "rb") as f:
                return f.read()
        ref = {n: read(n) for n in ("ranking.md", "ranking.csv")}
        for n in ref:
            os.remove(os.path.join(ev, "evaluate", n))
        runs = sorted(os.listdir(os.path.join(ev, "evaluate", "bump")), reverse=True)
        self.assertEqual(len(runs), 28)  # the top 2 and the paper's 26
        rows = ihsim.evaluate_rank(ev, ["bump"], runs)
        for n in ref:
            self.assertEqual(read(n), ref[n], n)
        self.assertEqual(len(rows["run"]), 28)
        with self.assertRaises(ihsim.Error) as e:
            ihsim.evaluate_rank(ev, ["../bump"], runs)
        self.assertIn("without '/'", str(e.exception))
        # one scenario as a string is that scenario, not one scenario per character (review r3)
        one = ihsim.evaluate_rank(ev, "bump", runs)
        for n in ref:
            self.assertEqual(read(n), ref[n], n)
        self.assertEqual(list(one["run"]), list(rows["run"]))

    def test_cli_shard_and_python_shard_merge(self):
        out = os.path.join(self.tmp, "shards")
        r = cli("synth", *PLAN, "--shard", "1/2", "-o", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        # one shard on disk: a merge names the missing chunk, the library's words the CLI prints
        with self.assertRaises(ihsim.Error) as e:
            ihsim.synth(types=["BBBB"], max_pipes=3, merge=True, outdir=out)
        self.assertEqual(e.exception.status, 2)
        m = cli("synth", *PLAN, "--merge", "-o", out)
        self.assertEqual(m.returncode, 2)
        self.assertEqual(m.stderr.strip(), "ihsim synth: " + str(e.exception))
        self.assertIn("is missing", str(e.exception))
        p = ihsim.synth(types=["BBBB"], max_pipes=3, shard=(2, 2), jobs=2, outdir=out)
        self.assertNotIn("catalogue", p)
        self.assertGreater(p["chunks"], 0)
        self.assertFalse(os.path.exists(os.path.join(out, "catalogue.csv")))
        m = cli("synth", *PLAN, "--merge", "-o", out)
        self.assertEqual(m.returncode, 0, m.stderr)
        self.assertSameOutputs(out)
        # and Python's merge of the same chunks gives the same bytes again
        os.remove(os.path.join(out, "catalogue.csv"))
        ihsim.synth(types=["BBBB"], max_pipes=3, merge=True, outdir=out)
        self.assertSameOutputs(out)

    def test_bad_input(self):
        with self.assertRaises(ihsim.Error) as e:
            ihsim.synth(types=["BBBB"], top=2000, outdir=os.path.join(self.tmp, "bad"))
        self.assertIn("def->top 2000 (valid: 0 .. 1000)", str(e.exception))
        with self.assertRaises(ihsim.Error) as e:
            ihsim.synth(types=["BBBC"], outdir=os.path.join(self.tmp, "bad"))
        self.assertIn("four letters A or B", str(e.exception))
        with self.assertRaises(ihsim.Error):
            ihsim.synth(types=["BBBB"], shard=(1, 2), merge=True, outdir=os.path.join(self.tmp, "bad"))
        self.assertFalse(os.path.exists(os.path.join(self.tmp, "bad")))


class SweepTest(unittest.TestCase):
    ARGS = ["--speed", "30:60:10", "--resolution", "2"]

    def test_python_equals_cli(self):
        tmp = tempfile.mkdtemp()
        a, b = os.path.join(tmp, "cli"), os.path.join(tmp, "py")
        r = cli("sweep", "scenarios/fishhook.ini", *self.ARGS, "-o", a)
        self.assertEqual(r.returncode, 0, r.stderr)
        got = ihsim.sweep("scenarios/fishhook.ini", speed=(30, 60, 10), resolution=2, jobs=3, outdir=b)
        self.assertEqual(sorted(os.listdir(a)), sorted(os.listdir(b)))  # the same run folders, none run ahead left
        self.assertTrue(filecmp.cmp(os.path.join(a, "sweep.csv"), os.path.join(b, "sweep.csv"), shallow=False))
        self.assertTrue(ihsim.manifest_ok(b, "sweep.csv"))
        m = re.search(r"critical speed ([0-9.]+) km/h \(no lift at ([0-9.]+) km/h\)", r.stdout)
        self.assertIsNotNone(m, r.stdout)
        self.assertEqual(got["state"], "found")
        self.assertAlmostEqual(got["critical_kmh"], float(m.group(1)), delta=5e-3)
        self.assertAlmostEqual(got["below_kmh"], float(m.group(2)), delta=5e-3)
        self.assertLessEqual(got["above_kmh"] - got["below_kmh"], 2)
        with open(os.path.join(b, "sweep.csv")) as f:
            n = len(f.read().splitlines()) - 1
        self.assertEqual(len(got["runs"]["speed_kmh"]), n)
        self.assertEqual(sorted(os.path.basename(d) for d in got["runs"]["dir"]),
                         sorted(x for x in os.listdir(b) if x.startswith("v")))

    def test_bad_input(self):
        tmp = tempfile.mkdtemp()
        out = os.path.join(tmp, "ride")
        with self.assertRaises(ihsim.Error) as e:
            ihsim.sweep("scenarios/bump.ini", outdir=out)
        self.assertEqual(e.exception.status, 2)
        r = cli("sweep", "scenarios/bump.ini", "-o", out)
        self.assertEqual(r.returncode, 2)
        tail = "is a ride scenario: sweep looks for the entrance speed of a handling manoeuvre"
        self.assertIn(tail, str(e.exception))
        self.assertIn(tail, r.stderr)
        with self.assertRaises(ihsim.Error) as e:
            ihsim.sweep("scenarios/fishhook.ini", speed=(60, 30, 5), outdir=out)
        self.assertIn("lo_kmh 60, hi_kmh 30", str(e.exception))
        with self.assertRaises(ValueError):
            ihsim.sweep("scenarios/fishhook.ini", criterion="wobble", outdir=out)
        self.assertFalse(os.path.exists(out))


if __name__ == "__main__":
    unittest.main()
