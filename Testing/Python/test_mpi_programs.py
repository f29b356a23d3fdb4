"""The programs under mpiexec: orc-render, the Python example (mpi4py) and the C++ example give the
same image on 1 and N ranks, and orc-render reports every rank.

usage: test_mpi_programs.py MPIEXEC ORC_RENDER CXX_EXAMPLE PYTHON_EXAMPLE DATA_DIR
"""
import filecmp
import json
import os
import subprocess
import sys
import tempfile
import unittest

MPIEXEC, ORC_RENDER, CXX_EXAMPLE, PYTHON_EXAMPLE, DATA_DIR = sys.argv[1:6]
CT_HEAD = os.path.join(DATA_DIR, "cthead.vti")


def mpirun(ranks, *command):
    result = subprocess.run([MPIEXEC, "-np", str(ranks), *command], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, timeout=240)
    return result


class MPIPrograms(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()

    def path(self, name):
        return os.path.join(self.tmp.name, name)

    def test_orc_render_on_1_and_3_ranks(self):
        args = ["--size", "160", "120", "--azimuth", "25"]
        serial = subprocess.run([ORC_RENDER, CT_HEAD, self.path("r1.png"), *args,
                                 "--stats", self.path("r1.json")], capture_output=True, text=True)
        self.assertEqual(serial.returncode, 0, serial.stderr)
        for schedule in ("interleaved-stealing", "contiguous"):
            with self.subTest(schedule=schedule):
                out, stats = self.path(f"r3-{schedule}.png"), self.path(f"r3-{schedule}.json")
                result = mpirun(3, ORC_RENDER, CT_HEAD, out, *args, "--stats", stats,
                                "--schedule", schedule, "--brick", "16", "--cache-fraction", "0.1")
                self.assertEqual(result.returncode, 0, result.stderr)
                self.assertTrue(filecmp.cmp(self.path("r1.png"), out, shallow=False))
                with open(stats) as f:
                    report = json.load(f)
                self.assertEqual(report["ranks"], 3)
                self.assertEqual(len(report["per_rank"]), 3)
                for key in ("bytes_received", "bricks_fetched", "cache_hits", "cache_misses", "steals",
                            "tasks_done", "busy_seconds", "idle_seconds", "peak_brick_bytes", "cpu_seconds",
                            "cpu_planning_seconds", "cpu_march_seconds", "cpu_serving_seconds",
                            "cpu_waiting_seconds"):
                    self.assertIn(key, report)
                    self.assertIn(key, report["per_rank"][0])
                for row in report["per_rank"]:  # CPU time, split into its parts
                    self.assertGreater(row["cpu_march_seconds"], 0)
                    self.assertGreater(row["cpu_planning_seconds"], 0)
                    self.assertGreaterEqual(row["cpu_serving_seconds"], 0)
                    self.assertAlmostEqual(row["cpu_seconds"], row["cpu_planning_seconds"] +
                                           row["cpu_march_seconds"] + row["cpu_serving_seconds"] +
                                           row["cpu_waiting_seconds"], places=6)
                self.assertEqual(sum(r["tasks_done"] for r in report["per_rank"]), report["tasks"])
                self.assertGreater(report["bricks_fetched"], 0)
                for row in report["per_rank"]:
                    self.assertLessEqual(row["peak_cache_bytes"], report["cache_budget_bytes"])

    def test_orc_render_repeats_and_describes_the_whole_input(self):
        # Each rank reads only its piece; the render must not leave orc-render holding freed scalars
        # (it did: a use-after-free that crashed repeat renders and misreported the input).
        for attempt in range(3):
            with self.subTest(attempt=attempt):
                stats = self.path(f"repeat-{attempt}.json")
                result = mpirun(2, "--bind-to", "core", ORC_RENDER, CT_HEAD,
                                self.path(f"repeat-{attempt}.png"), "--size", "128", "128",
                                "--threads", "1", "--repeat", "4", "--stats", stats)
                self.assertEqual(result.returncode, 0, result.stderr)
                with open(stats) as f:
                    report = json.load(f)
                self.assertEqual(report["scalar_type"], "short")
                self.assertEqual(report["volume_dimensions"], [256, 256, 108])
                self.assertEqual(len(report["repeat_seconds"]), 4)

    def test_orc_render_error_on_every_rank(self):
        result = mpirun(2, ORC_RENDER, CT_HEAD, self.path("bad.png"), "--cache-fraction", "0.0001")
        self.assertNotEqual(result.returncode, 0)
        self.assertIn("CacheFraction", result.stderr)

    def test_orc_render_shaded_on_1_and_2_ranks(self):
        args = ["--size", "96", "96", "--shade", "--specular", "0.4"]
        one = subprocess.run([ORC_RENDER, CT_HEAD, self.path("lit1.png"), *args], capture_output=True, text=True)
        self.assertEqual(one.returncode, 0, one.stderr)
        two = mpirun(2, ORC_RENDER, CT_HEAD, self.path("lit2.png"), *args, "--brick", "20")
        self.assertEqual(two.returncode, 0, two.stderr)
        self.assertTrue(filecmp.cmp(self.path("lit1.png"), self.path("lit2.png"), shallow=False))

    def test_python_example_with_mpi4py(self):
        env = dict(os.environ)
        one = subprocess.run([sys.executable, PYTHON_EXAMPLE, CT_HEAD, self.path("p1.png")],
                             capture_output=True, text=True, env=env)
        self.assertEqual(one.returncode, 0, one.stderr)
        three = mpirun(3, sys.executable, PYTHON_EXAMPLE, "--mpi", CT_HEAD, self.path("p3.png"))
        self.assertEqual(three.returncode, 0, three.stderr)
        self.assertIn("on 3 rank(s)", three.stdout)
        self.assertTrue(filecmp.cmp(self.path("p1.png"), self.path("p3.png"), shallow=False))

    def test_cxx_example(self):
        one = mpirun(1, CXX_EXAMPLE, CT_HEAD, self.path("c1.png"))
        self.assertEqual(one.returncode, 0, one.stderr)
        two = mpirun(2, CXX_EXAMPLE, CT_HEAD, self.path("c2.png"))
        self.assertEqual(two.returncode, 0, two.stderr)
        self.assertIn("on 2 rank(s)", two.stdout)
        self.assertTrue(filecmp.cmp(self.path("c1.png"), self.path("c2.png"), shallow=False))


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
