# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
"""The ParaView plugin: pvbatch on 1 and 2 ranks renders the CT head as the standalone build does
(the committed baseline, same tolerance); the representation "Octree Ray Cast Volume" agrees with
ParaView's Volume, and is the same on 1 and 2 ranks and in a pvserver; the ParaView GUI loads the
plugin, applies the filter and shows the representation. Run under one xvfb-run: all of ParaView's
windows share its display (see CMakeLists.txt).

Runs with Debian's /usr/bin/python3 (its VTK reads the PNGs); ParaView's processes get ParaView's
Python package through PYTHONPATH (python3-paraview cannot be installed beside python3-vtk9).
"""
import argparse
import concurrent.futures
import json
import os
import shutil
import subprocess
import sys
import time
import unittest

import numpy as np
from vtkmodules.util import numpy_support
from vtkmodules.vtkIOImage import vtkPNGReader

A = None
MAX_LEVELS, MAX_SHARE_OFF_BY_2 = 8, 0.002  # as test_orc_render.py


def read_png(path):
    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    w, h, _ = image.GetDimensions()
    return numpy_support.vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, -1).astype(int)


def paraview_env(**extra):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = A.paraview_pythonpath
    env.update(extra)
    return env


class ParaViewPlugin(unittest.TestCase):
    def pvbatch(self, ranks, out, *extra):
        command = [A.pvbatch, os.path.join(A.examples, "pvbatch_render.py"), A.plugin,
                   os.path.join(A.data, "cthead.vti"), out, "256", *extra]
        if ranks > 1:
            command = [A.mpiexec, "-np", str(ranks), *command]
        return subprocess.run(command, capture_output=True, text=True, env=paraview_env(), timeout=300)

    def test_pvbatch_one_and_two_ranks_match_the_standalone_baseline(self):
        baseline = read_png(os.path.join(A.baselines, "cthead-ct-bone-256.png"))
        images = {}
        for ranks in (1, 2):
            out = os.path.join(A.work, f"pvbatch-{ranks}.png")
            result = self.pvbatch(ranks, out)
            self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
            self.assertIn(f"on {ranks} rank(s)", result.stdout)
            images[ranks] = read_png(out)
            diff = np.abs(images[ranks][..., :3] - baseline[..., :3])
            print(f"pvbatch, {ranks} rank(s): max difference {diff.max()} from the baseline", file=sys.stderr)
            self.assertLessEqual(diff.max(), MAX_LEVELS)
            self.assertLessEqual((diff > 2).mean(), MAX_SHARE_OFF_BY_2)
        self.assertTrue((images[1] == images[2]).all(), "1 and 2 ranks differ")

    def test_pvbatch_shaded_matches_the_standalone_shaded_baseline(self):
        out = os.path.join(A.work, "pvbatch-shaded.png")
        result = self.pvbatch(1, out, "--shade")
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        image = read_png(out)[..., :3]
        diff = np.abs(image - read_png(os.path.join(A.baselines, "cthead-ct-bone-shaded-256.png"))[..., :3])
        print(f"pvbatch, shaded: max difference {diff.max()} from the baseline", file=sys.stderr)
        self.assertLessEqual(diff.max(), MAX_LEVELS)
        self.assertLessEqual((diff > 2).mean(), MAX_SHARE_OFF_BY_2)
        flat = read_png(os.path.join(A.baselines, "cthead-ct-bone-256.png"))[..., :3]
        self.assertGreater(np.abs(image - flat).mean(), 1.0, "Shade changed nothing")

    def test_pvbatch_preintegrated_on_one_and_two_ranks_matches_the_standalone_baseline(self):
        baseline = read_png(os.path.join(A.baselines, "cthead-ct-bone-preintegrated-256.png"))[..., :3]
        for ranks in (1, 2):
            out = os.path.join(A.work, f"pvbatch-preintegrated-{ranks}.png")
            result = self.pvbatch(ranks, out, "--preintegrate")
            self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
            image = read_png(out)[..., :3]
            diff = np.abs(image - baseline)
            print(f"pvbatch, preintegrated, {ranks} rank(s): max difference {diff.max()}", file=sys.stderr)
            self.assertLessEqual(diff.max(), MAX_LEVELS)
            self.assertLessEqual((diff > 2).mean(), MAX_SHARE_OFF_BY_2)
        flat = read_png(os.path.join(A.baselines, "cthead-ct-bone-256.png"))[..., :3]
        self.assertGreater(np.abs(image - flat).mean(), 0.05, "PreIntegration changed nothing")

    def test_pvbatch_max_error_on_one_and_two_ranks_matches_the_standalone_baseline(self):
        baseline = read_png(os.path.join(A.baselines, "cthead-ct-bone-max-error-256.png"))[..., :3]
        for ranks in (1, 2):
            out = os.path.join(A.work, f"pvbatch-max-error-{ranks}.png")
            result = self.pvbatch(ranks, out, "--max-error", "0.02")
            self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
            diff = np.abs(read_png(out)[..., :3] - baseline)
            print(f"pvbatch, --max-error 0.02, {ranks} rank(s): max difference {diff.max()}", file=sys.stderr)
            self.assertLessEqual(diff.max(), MAX_LEVELS)
            self.assertLessEqual((diff > 2).mean(), MAX_SHARE_OFF_BY_2)

    def test_pvbatch_geometry_on_one_and_two_ranks_matches_the_standalone_baseline(self):
        baseline = read_png(os.path.join(A.baselines, "cthead-ct-bone-slab-256.png"))[..., :3]
        slab = os.path.join(A.baselines, "cthead-slab.vtp")
        images = {}
        for ranks in (1, 2):
            out = os.path.join(A.work, f"pvbatch-slab-{ranks}.png")
            result = self.pvbatch(ranks, out, "--geometry", slab)
            self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
            images[ranks] = read_png(out)[..., :3]
            diff = np.abs(images[ranks] - baseline)
            print(f"pvbatch with geometry, {ranks} rank(s): max difference {diff.max()}", file=sys.stderr)
            self.assertLessEqual(diff.max(), MAX_LEVELS)
            self.assertLessEqual((diff > 2).mean(), MAX_SHARE_OFF_BY_2)
        self.assertTrue((images[1] == images[2]).all(), "1 and 2 ranks differ")
        flat = read_png(os.path.join(A.baselines, "cthead-ct-bone-256.png"))[..., :3]
        self.assertGreater(np.abs(images[1] - flat).mean(), 1.0, "the geometry changed nothing")

    def test_pvbatch_gradient_opacity_matches_the_standalone_baseline(self):
        baseline = read_png(os.path.join(A.baselines, "cthead-ct-bone-gradient-256.png"))[..., :3]
        out = os.path.join(A.work, "pvbatch-gradient.png")
        result = self.pvbatch(1, out, "--gradient-opacity",
                              os.path.join(A.baselines, "cthead-surfaces-gradient.json"))
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        image = read_png(out)[..., :3]
        diff = np.abs(image - baseline)
        print(f"pvbatch with gradient opacity: max difference {diff.max()}", file=sys.stderr)
        self.assertLessEqual(diff.max(), MAX_LEVELS)
        self.assertLessEqual((diff > 2).mean(), MAX_SHARE_OFF_BY_2)
        flat = read_png(os.path.join(A.baselines, "cthead-ct-bone-256.png"))[..., :3]
        self.assertGreater(np.abs(image - flat).mean(), 1.0, "gradient opacity changed nothing")

    def test_filter_renders_the_active_scalars_when_no_array_is_chosen(self):
        # OctreeRayCast(Input=reader) before the reader has run: the array selection is empty.
        script = os.path.join(A.work, "no_array.py")
        with open(script, "w") as f:
            f.write("import sys\n"
                    "from paraview.simple import LoadPlugin, XMLImageDataReader\n"
                    "LoadPlugin(sys.argv[1], remote=False, ns=globals())\n"
                    "caster = OctreeRayCast(Input=XMLImageDataReader(FileName=[sys.argv[2]]))\n"
                    "caster.ImageSize = [64, 64]\n"
                    "caster.UpdatePipeline()\n"
                    "out = caster.GetClientSideObject().GetOutputDataObject(0)\n"
                    "print('samples', int(out.GetFieldData().GetArray('Samples').GetTuple1(0)))\n")
        result = subprocess.run([A.pvbatch, script, A.plugin, os.path.join(A.data, "cthead.vti")],
                                capture_output=True, text=True, env=paraview_env(), timeout=300)
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        self.assertRegex(result.stdout, r"samples [1-9]")
        self.assertNotIn("no scalars", result.stdout + result.stderr)

    def volume(self, out, *extra, ranks=1):
        """pvbatch_volume.py: the CT head in a render view, saved as `out`; the screenshot."""
        command = [A.pvbatch, os.path.join(A.examples, "pvbatch_volume.py"), A.plugin,
                   os.path.join(A.data, "cthead.vti"), out, "256", *extra]
        if ranks > 1:
            command = [A.mpiexec, "-np", str(ranks), *command]
        result = subprocess.run(command, capture_output=True, text=True,
                                env=paraview_env(), timeout=300)
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        return result.stdout, read_png(out)[..., :3]

    def test_representation_agrees_with_paraview_volume(self):
        # Both integrate the same volume with the same colour map and camera: at least 30 dB apart.
        pictures = {}
        for azimuth in ("0", "30"):
            ours_log, ours = self.volume(os.path.join(A.work, f"orc-{azimuth}.png"), "--azimuth", azimuth)
            self.assertRegex(ours_log, r"Octree Ray Cast Volume: [1-9][0-9]* samples on 1 rank\(s\), "
                                       r"[1-9][0-9]* progress events up to (0\.9[0-9]|1\.00)")
            _, stock = self.volume(os.path.join(A.work, f"stock-{azimuth}.png"), "--azimuth", azimuth, "--stock")
            mse = ((ours.astype(float) - stock) ** 2).mean()
            psnr = 10 * np.log10(255.0 ** 2 / max(mse, 1e-12))
            print(f"representation at azimuth {azimuth}: {psnr:.1f} dB against ParaView's Volume, "
                  f"max difference {np.abs(ours - stock).max()}", file=sys.stderr)
            self.assertGreaterEqual(psnr, 30.0)
            self.assertGreater(ours.mean(), 5.0, "nothing rendered")
            pictures[azimuth] = ours
        self.assertGreater(np.abs(pictures["0"] - pictures["30"]).mean(), 1.0, "turning changed nothing")

    def assert_setting_changes_and_agrees_with_paraview_volume(self, setting, name, *extra):
        """The representation with `extra` options differs from without and stays 30 dB from ParaView's Volume."""
        _, plain = self.volume(os.path.join(A.work, f"orc-plain-for-{name}.png"))
        _, changed = self.volume(os.path.join(A.work, f"orc-{name}.png"), *extra)
        _, stock = self.volume(os.path.join(A.work, f"stock-for-{name}.png"), "--stock")
        mse = ((changed.astype(float) - stock) ** 2).mean()
        psnr = 10 * np.log10(255.0 ** 2 / max(mse, 1e-12))
        print(f"representation, {name}: {psnr:.1f} dB against ParaView's Volume", file=sys.stderr)
        self.assertGreaterEqual(psnr, 30.0)
        self.assertGreater(np.abs(changed.astype(float) - plain).mean(), 0.05, f"{setting} changed nothing")

    def test_representation_preintegrates_and_still_agrees_with_paraview_volume(self):
        self.assert_setting_changes_and_agrees_with_paraview_volume("PreIntegration", "preintegrated",
                                                                   "--preintegrate")

    def test_representation_renders_to_an_error_bound_and_still_agrees_with_paraview_volume(self):
        self.assert_setting_changes_and_agrees_with_paraview_volume("OctreeMaximumError", "max-error",
                                                                   "--max-error", "0.05")

    def test_representation_on_two_ranks_and_in_pvserver_equals_one_rank(self):
        _, one = self.volume(os.path.join(A.work, "orc-1.png"))
        log, two = self.volume(os.path.join(A.work, "orc-2.png"), ranks=2)
        self.assertIn("on 2 rank(s)", log)
        self.assertTrue((one == two).all(), "1 and 2 ranks differ")
        # pvserver on 2 ranks, pvpython connected as its client: the same screenshot.
        usr = os.path.dirname(os.path.dirname(os.path.dirname(A.paraview_pythonpath)))  # .../usr
        out = os.path.join(A.work, "orc-pvserver.png")
        client = subprocess.run(
            [sys.executable, os.path.join(os.path.dirname(__file__), "client_server.py"),
             A.mpiexec, "2", os.path.join(os.path.dirname(A.pvbatch), "pvserver"),
             os.path.join(usr, "bin", "pvpython"), str(11200 + os.getpid() % 500),
             os.path.join(A.examples, "pvbatch_volume.py"), A.plugin, os.path.join(A.data, "cthead.vti"), out, "256"],
            capture_output=True, text=True, env=paraview_env(), timeout=300)
        self.assertEqual(client.returncode, 0, client.stdout + client.stderr)
        self.assertIn("rendered on the server", client.stdout)
        self.assertTrue((read_png(out)[..., :3] == one).all(), "pvserver's image differs from pvbatch's")

    def run_gui(self, script, **variables):
        """The ParaView GUI under Xvfb running `script` with --exit; the JSON report it writes."""
        # A configuration of its own: the GUI tests may run at the same time (run_side_by_side).
        config = os.path.join(A.work, "config-" + os.path.splitext(script)[0], "ParaView")
        os.makedirs(config, exist_ok=True)
        with open(os.path.join(config, "ParaView5.11.0.ini"), "w") as f:
            f.write("[General]\nGeneralSettings.ShowWelcomeDialog=0\n")
        report = os.path.join(A.work, os.path.splitext(script)[0] + ".json")
        if os.path.exists(report):
            os.remove(report)
        env = paraview_env(XDG_CONFIG_HOME=os.path.dirname(config), ORC_PLUGIN=A.plugin,
                           ORC_VOLUME=os.path.join(A.data, "cthead.vti"), ORC_REPORT=report, **variables)
        result = subprocess.run([A.paraview,
                                 f"--script={os.path.join(A.examples, script)}", "--exit"],
                                capture_output=True, text=True, env=env, timeout=300)
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        with open(report) as f:
            facts = json.load(f)
        self.assertNotIn("error", facts)
        return facts

    def test_representation_renders_coarser_while_interactive(self):
        result = subprocess.run([A.pvbatch, os.path.join(os.path.dirname(__file__), "interactive_frames.py"),
                                 A.plugin, os.path.join(A.data, "cthead.vti")],
                                capture_output=True, text=True, env=paraview_env(), timeout=300)
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        frames = json.loads(result.stdout.strip().splitlines()[-1])
        print(f"samples per frame: {frames}", file=sys.stderr)
        self.assertLess(frames["interactive"], 0.8 * frames["still"])  # fewer rays to meet 5 frames/s
        self.assertEqual(frames["still_again"], frames["still"])       # and the full frame after it

    def test_gui_shows_turns_and_recolours_the_representation(self):
        facts = self.run_gui("gui_volume_representation.py", ORC_SCREENSHOTS=os.path.join(A.work, "gui-volume"))
        self.assertEqual(facts["representation"], "Octree Ray Cast Volume")
        self.assertGreater(facts["samples"], 0)
        shown, turned, preset = (read_png(p)[..., :3] for p in facts["screenshots"])
        for picture in (shown, turned, preset):
            h, w = picture.shape[:2]
            middle, corner = picture[h // 3: 2 * h // 3, w // 3: 2 * w // 3], picture[:20, :20]
            self.assertGreater(np.abs(middle - corner.mean(axis=(0, 1))).mean(), 20, "no volume in the view")
        self.assertGreater(np.abs(shown - turned).mean(), 1.0, "turning the camera changed nothing")
        # ct-bone is warm (red over blue); Cool to Warm maps the soft tissue to blue.
        h, w = shown.shape[:2]
        def warmth(picture):
            middle = picture[h // 3: 2 * h // 3, w // 3: 2 * w // 3]
            return middle[..., 0].mean() - middle[..., 2].mean()
        self.assertGreater(warmth(turned) - warmth(preset), 10, "the preset changed no colour")
        # The slow frame's progress reached the GUI's progress handler (at its own interval).
        print(f"GUI progress (interval {facts['progress_interval']} s): {facts['progress']}", file=sys.stderr)
        self.assertLessEqual(facts["progress_interval"], 0.1)
        ours = [value for text, value in facts["progress"] if text == "Octree Ray Cast Volume"]
        self.assertGreaterEqual(len(ours), 2, facts["progress"])
        self.assertEqual(ours, sorted(ours), "progress must rise")
        self.assertTrue(all(0 <= value <= 100 for value in ours))

    def test_gui_loads_applies_and_shows(self):
        shot = os.path.join(A.work, "gui.png")
        if os.path.exists(shot):
            os.remove(shot)
        facts = self.run_gui("gui_show_filter.py", ORC_SCREENSHOT=shot)
        self.assertTrue(facts["plugin_loaded"])
        self.assertEqual(facts["label"], "Octree Ray Cast")
        self.assertEqual(facts["dimensions"], [0, 399, 0, 399, 0, 0])
        picture = read_png(shot)
        h, w = picture.shape[:2]
        middle = picture[h // 3: 2 * h // 3, w // 3: 2 * w // 3, :3]
        corner = picture[:20, :20, :3]
        # The skull is bright and warm (ct-bone) in the middle; the view's background in the corner.
        self.assertGreater(middle.mean(), corner.mean() + 20)
        self.assertGreater(middle[..., 0].mean(), middle[..., 2].mean())


def run_side_by_side(suite, workers=2):
    """Run the suite's tests `workers` at a time, each in a thread with a result of its own: a test's
    time is in the ParaView processes it starts, one or two cores each, so two at once take about
    half the time on this project's two-core machines. Each test writes files of its own names; the
    GUI tests run one after the other, so that no two ParaView windows share the display at once.
    Prints each test's outcome in the suite's order; true if all passed."""
    def run(test):
        result = unittest.TestResult()
        started = time.monotonic()
        test(result)
        return result, time.monotonic() - started

    tests = list(suite)
    gui = [t for t in tests if t.id().split(".")[-1].startswith("test_gui_")]
    lanes = [[t] for t in tests if t not in gui] + [gui]  # the GUI's lane is one job
    with concurrent.futures.ThreadPoolExecutor(workers) as pool:
        done = dict(pair for lane in pool.map(lambda lane: [(t, run(t)) for t in lane], lanes[::-1])
                    for pair in lane)
    outcomes = [done[t] for t in tests]
    passed = True
    for test, (result, seconds) in zip(tests, outcomes):
        ok = result.wasSuccessful()
        passed = passed and ok
        print(f"{test.id()}: {'ok' if ok else 'FAILED'} ({seconds:.1f} s)", file=sys.stderr)
        for _, trace in result.errors + result.failures:
            print(trace, file=sys.stderr)
    print(f"{sum(1 for r, _ in outcomes if r.wasSuccessful())} of {len(tests)} tests passed", file=sys.stderr)
    return passed


def main():
    global A
    parser = argparse.ArgumentParser()
    for name in ("pvbatch", "paraview", "mpiexec", "plugin", "data", "paraview-pythonpath",
                 "examples", "baselines", "work"):
        parser.add_argument("--" + name, required=True)
    A, rest = parser.parse_known_args()
    shutil.rmtree(A.work, ignore_errors=True)
    os.makedirs(A.work)
    if rest:  # names of tests to run: unittest's own runner, one at a time
        unittest.main(argv=[sys.argv[0], *rest], verbosity=2)
    sys.exit(0 if run_side_by_side(unittest.defaultTestLoader.loadTestsFromTestCase(ParaViewPlugin)) else 1)


if __name__ == "__main__":
    main()
