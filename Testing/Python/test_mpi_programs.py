# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
"""The programs under mpiexec: orc-render, the Python example (mpi4py) and the C++ example give the
same image on 1 and N ranks, and orc-render reports every rank.

usage: test_mpi_programs.py MPIEXEC ORC_RENDER CXX_EXAMPLE PYTHON_EXAMPLE DATA_DIR
"""
import filecmp
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
import unittest

MPIEXEC, ORC_RENDER, CXX_EXAMPLE, PYTHON_EXAMPLE, DATA_DIR = sys.argv[1:6]
CT_HEAD = os.path.join(DATA_DIR, "cthead.vti")
EMULATED_CLUSTER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts",
                                "emulated-cluster.sh")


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
        # Bricks move by message with host sharing off; with it on (the default), the three ranks of this
        # one host read each other's bricks from their shared window, and none moves.
        for schedule, sharing in (("interleaved-stealing", "off"), ("contiguous", "off"),
                                  ("interleaved-stealing", "on")):
            with self.subTest(schedule=schedule, host_sharing=sharing):
                out, stats = self.path(f"r3-{schedule}-{sharing}.png"), self.path(f"r3-{schedule}-{sharing}.json")
                result = mpirun(3, ORC_RENDER, CT_HEAD, out, *args, "--stats", stats, "--host-sharing", sharing,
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
                    # Composite renders fetch bricks as rays reach them: nothing is planned.
                    self.assertEqual(row["cpu_planning_seconds"], 0)
                    self.assertGreaterEqual(row["cpu_serving_seconds"], 0)
                    self.assertAlmostEqual(row["cpu_seconds"], row["cpu_planning_seconds"] +
                                           row["cpu_march_seconds"] + row["cpu_serving_seconds"] +
                                           row["cpu_waiting_seconds"], places=6)
                self.assertEqual(sum(r["tasks_done"] for r in report["per_rank"]), report["tasks"])
                self.assertEqual(report["host_sharing"], sharing == "on")
                if sharing == "off":
                    self.assertGreater(report["bricks_fetched"], 0)
                    self.assertEqual(report["host_shared_bytes"], 0)
                else:
                    self.assertEqual(report["bricks_fetched"], 0)
                    self.assertEqual(report["bytes_received"], 0)
                    for row in report["per_rank"]:  # every other rank's bricks, from the window
                        others = sum(r["own_brick_bytes"] for r in report["per_rank"]) - row["own_brick_bytes"]
                        self.assertEqual(row["host_shared_bytes"], others)
                for row in report["per_rank"]:
                    self.assertLessEqual(row["peak_cache_bytes"], report["cache_budget_bytes"])
                    # Memory: the process's baseline (MPI started, nothing read) below its peak, which
                    # holds at least the rank's own bricks.
                    self.assertGreater(row["baseline_resident_bytes"], 0)
                    self.assertGreater(row["peak_resident_bytes"],
                                       row["baseline_resident_bytes"] + row["own_brick_bytes"])
                    # Its share of the host's memory after the frame: at least its own bricks, at most
                    # what it held resident (pages it shares count in part).
                    self.assertGreater(row["proportional_resident_bytes"], row["own_brick_bytes"])
                    self.assertLessEqual(row["proportional_resident_bytes"], row["peak_resident_bytes"])
                # Over the ranks, the shares add up (the host's total).
                self.assertAlmostEqual(report["proportional_resident_bytes"],
                                       sum(r["proportional_resident_bytes"] for r in report["per_rank"]))
                self.assertEqual(report["peak_resident_bytes"],
                                 max(r["peak_resident_bytes"] for r in report["per_rank"]))

    def test_orc_render_orbit_on_1_and_2_ranks(self):
        # A camera path: the last of 4 frames turned 10 degrees each is the serial one's, bit for bit, and
        # every frame reports its time and, on 2 ranks, its traffic; with the whole volume cached, the
        # turned frames fetch less than the first.
        args = ["--size", "120", "96", "--orbit", "4", "10"]
        serial = subprocess.run([ORC_RENDER, CT_HEAD, self.path("o1.png"), *args, "--stats", self.path("o1.json")],
                                capture_output=True, text=True)
        self.assertEqual(serial.returncode, 0, serial.stderr)
        result = mpirun(2, ORC_RENDER, CT_HEAD, self.path("o2.png"), *args, "--stats", self.path("o2.json"),
                        "--cache-fraction", "1", "--brick", "16", "--host-sharing", "off")
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertTrue(filecmp.cmp(self.path("o1.png"), self.path("o2.png"), shallow=False))
        with open(self.path("o1.json")) as f:
            one = json.load(f)
        with open(self.path("o2.json")) as f:
            two = json.load(f)
        self.assertEqual(len(one["orbit_seconds"]), 4)
        self.assertNotIn("orbit_bytes_received", one)
        self.assertEqual(len(two["orbit_bytes_received"]), 4)
        self.assertLess(max(two["orbit_bytes_received"]), two["bytes_received"])

    def test_over_an_emulated_cluster_network(self):
        # Two ranks over Open MPI's TCP transport on a loopback limited to 100 Mbit/s
        # (scripts/emulated-cluster.sh): bricks really cross the link, and the image is the serial one,
        # bit for bit.
        args = ["--size", "160", "120", "--azimuth", "25"]
        serial = subprocess.run([ORC_RENDER, CT_HEAD, self.path("n1.png"), *args], capture_output=True, text=True)
        self.assertEqual(serial.returncode, 0, serial.stderr)
        stats = self.path("n2.json")
        result = subprocess.run([EMULATED_CLUSTER, "100mbit", MPIEXEC, "-np", "2", ORC_RENDER, CT_HEAD,
                                 self.path("n2.png"), *args, "--stats", stats, "--brick", "16",
                                 "--cache-fraction", "0.1", "--repeat", "1", "--host-sharing", "off"],
                                capture_output=True, text=True, timeout=240)
        if result.returncode == 77:
            self.skipTest(result.stderr.strip())
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertTrue(filecmp.cmp(self.path("n1.png"), self.path("n2.png"), shallow=False))
        with open(stats) as f:
            report = json.load(f)
        self.assertEqual(report["ranks"], 2)
        self.assertGreater(report["bytes_received"], 0)
        self.assertGreater(report["bricks_fetched"], 0)
        # A cache of 10 % cannot hold a rank's remote bricks: the warm frame fetches again, and says so.
        self.assertEqual(len(report["repeat_bytes_received"]), 1)
        self.assertGreater(report["repeat_bytes_received"][0], 0)
        self.assertGreater(report["repeat_cache_misses"][0], 0)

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
                # The last (warm) frame's per-rank figures beside the first's: its CPU, split in parts.
                self.assertEqual(len(report["last_per_rank"]), 2)
                for row in report["last_per_rank"]:
                    self.assertGreater(row["cpu_march_seconds"], 0)
                    self.assertAlmostEqual(row["cpu_seconds"], row["cpu_planning_seconds"] +
                                           row["cpu_march_seconds"] + row["cpu_serving_seconds"] +
                                           row["cpu_waiting_seconds"], places=6)
                self.assertGreater(report["last_march_seconds"], 0)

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

    def test_a_killed_rank_ends_every_rank_in_bounded_time(self):
        # kill -9 of one rank mid-render: the others must not wait for it forever.
        out = self.path("killed.png")
        job = subprocess.Popen([MPIEXEC, "-np", "3", ORC_RENDER, CT_HEAD, out, "--size", "256", "256",
                                "--threads", "1", "--repeat", "400"],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            ranks = []
            for _ in range(200):  # until the ranks run (at most 20 s)
                time.sleep(0.1)
                ranks = [pid for pid in os.listdir("/proc") if pid.isdigit() and self.is_rank_of(pid, out)]
                if len(ranks) == 3:
                    break
            self.assertEqual(len(ranks), 3, "the three ranks did not start")
            time.sleep(2.0)  # into the renders
            self.assertIsNone(job.poll(), "the render ended before the kill")
            os.kill(int(max(ranks, key=int)), signal.SIGKILL)
            started = time.monotonic()
            code = job.wait(timeout=60)
            print(f"killed one of 3 ranks: mpiexec ended in {time.monotonic() - started:.1f} s with {code}",
                  file=sys.stderr)
            self.assertNotEqual(code, 0)
        finally:
            if job.poll() is None:
                job.kill()
                job.wait()

    def test_an_error_on_one_rank_mid_render_ends_every_rank(self):
        # The test switch makes rank 1 fail after its first task; every rank must end with an error.
        env = dict(os.environ, ORC_TEST_FAIL_RANK="1")
        for schedule in ("interleaved-stealing", "interleaved"):
            with self.subTest(schedule=schedule):
                started = time.monotonic()
                result = subprocess.run([MPIEXEC, "-np", "3", ORC_RENDER, CT_HEAD, self.path("fault.png"),
                                         "--size", "128", "128", "--brick", "16", "--schedule", schedule],
                                        capture_output=True, text=True, env=env, timeout=120)
                self.assertNotEqual(result.returncode, 0)
                self.assertIn("injected fault", result.stderr)
                # every rank says so, in one line
                self.assertEqual(result.stderr.count("The render was aborted: rank 1: injected fault"), 3,
                                 result.stderr)
                self.assertLess(time.monotonic() - started, 60)

    def test_a_malformed_message_aborts_every_rank(self):
        # The test switch makes rank 0 send rank 1 one malformed message after its first task: rank 1
        # must find it malformed (never read past it) and every rank end with that error.
        for variant, what in ((1, "a request for brick"), (2, "bytes instead of"), (3, "unknown kind 99"),
                              (4, "too short for its kind"), (5, "steal reply")):
            with self.subTest(variant=variant):
                env = dict(os.environ, ORC_TEST_CORRUPT_MESSAGE=str(variant))
                started = time.monotonic()
                result = subprocess.run([MPIEXEC, "-np", "3", ORC_RENDER, CT_HEAD, self.path("malformed.png"),
                                         "--size", "128", "128", "--brick", "16", "--host-sharing", "off"],
                                        capture_output=True, text=True, env=env, timeout=120)
                self.assertNotEqual(result.returncode, 0)
                reason = "rank 1 received a malformed message from rank 0: "
                self.assertEqual(result.stderr.count(reason), 3, result.stderr)
                self.assertIn(what, result.stderr)
                self.assertFalse(os.path.exists(self.path("malformed.png")))
                self.assertLess(time.monotonic() - started, 60)

    def test_random_message_delays_change_no_pixel(self):
        args = ["--size", "128", "96", "--brick", "16", "--cache-fraction", "0.1", "--threads", "1",
                "--host-sharing", "off"]
        calm, delayed = self.path("calm.png"), self.path("delayed.png")
        self.assertEqual(mpirun(3, ORC_RENDER, CT_HEAD, calm, *args).returncode, 0)
        env = dict(os.environ, ORC_TEST_MESSAGE_DELAY_US="400")
        result = subprocess.run([MPIEXEC, "-np", "3", ORC_RENDER, CT_HEAD, delayed, *args],
                                capture_output=True, text=True, env=env, timeout=240)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertTrue(filecmp.cmp(calm, delayed, shallow=False))

    @staticmethod
    def is_rank_of(pid, out):
        try:
            with open(f"/proc/{pid}/comm") as f:
                if f.read().strip() != "orc-render":
                    return False
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                return out.encode() in f.read()
        except OSError:
            return False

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
