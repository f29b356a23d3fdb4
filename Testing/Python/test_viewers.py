# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
"""orc-view and Examples/Python/orc_view.py (run under xvfb-run): their screenshots show what orc-render
renders for the same view (the mapper draws the caster's image pixel for pixel), and bad command lines
exit non-zero with a message.

usage: test_viewers.py ORC_VIEW ORC_RENDER PYTHON_VIEWER DATA_DIR
"""
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np
from vtkmodules.vtkIOImage import vtkPNGReader
from vtkmodules.util import numpy_support

ORC_VIEW, ORC_RENDER, PYTHON_VIEWER, DATA_DIR = sys.argv[1:5]
CT_HEAD = os.path.join(DATA_DIR, "cthead.vti")


def read_png(path):
    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    w, h, _ = image.GetDimensions()
    return numpy_support.vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, -1)[..., :3].astype(int)


class Viewers(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()

    def path(self, name):
        return os.path.join(self.tmp.name, name)

    def expect_like_orc_render(self, command, name, *options):
        shot, render = self.path(f"{name}-view.png"), self.path(f"{name}-render.png")
        result = subprocess.run([*command, CT_HEAD, "--screenshot", shot, "--size", "240", "200", *options],
                                capture_output=True, text=True)
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        result = subprocess.run([ORC_RENDER, CT_HEAD, render, "--size", "240", "200", *options],
                                capture_output=True, text=True)
        self.assertEqual(result.returncode, 0, result.stderr)
        a, b = read_png(shot), read_png(render)
        difference = np.abs(a - b).max()
        print(f"{name} {' '.join(options)}: largest difference {difference} levels", file=sys.stderr)
        self.assertLessEqual(difference, 2)
        self.assertGreater(a.mean(), 5)  # and it shows something

    def test_orc_view_screenshot_is_orc_renders_picture(self):
        for options in ((), ("--shade",), ("--blend", "maximum")):
            with self.subTest(options=options):
                self.expect_like_orc_render([ORC_VIEW], "orc-view", *options)

    def test_python_viewer_screenshot_is_orc_renders_picture(self):
        self.expect_like_orc_render([sys.executable, PYTHON_VIEWER], "orc_view.py", "--shade")

    def test_bad_command_lines_exit_non_zero(self):
        for args, message in (([], "expected INPUT"), (["/nonexistent.vti"], "no such file"),
                              ([CT_HEAD, "--blend", "x"], "--blend"), ([CT_HEAD, "--bogus"], "unknown option"),
                              ([CT_HEAD, "--preset", "nope"], "unknown preset")):
            with self.subTest(args=args):
                result = subprocess.run([ORC_VIEW, *args], capture_output=True, text=True)
                self.assertNotEqual(result.returncode, 0)
                self.assertIn(message, result.stderr)


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0]], verbosity=2)
