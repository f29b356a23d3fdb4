# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
"""orc-render on the real CT head: the baseline image, the statistics, and clear errors.

usage: test_orc_render.py ORC_RENDER DATA_DIR BASELINE_DIR [--update-baseline]
"""
import json
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np
from vtkmodules.vtkIOImage import vtkPNGReader
from vtkmodules.util import numpy_support

ORC_RENDER, DATA_DIR, BASELINE_DIR = sys.argv[1:4]
UPDATE = "--update-baseline" in sys.argv
CT_HEAD = os.path.join(DATA_DIR, "cthead.vti")

# Stated tolerance against the baseline: the render is deterministic, so on the machine that made
# the baseline it is exact; another compiler or CPU may round the last bits differently.
MAX_LEVELS = 8           # no channel of any pixel off by more than this (0..255)
MAX_SHARE_OFF_BY_2 = 0.002  # and at most 0.2 % of the values off by more than 2


def read_png(path):
    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    w, h, _ = image.GetDimensions()
    return numpy_support.vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, -1)


def run(*args):
    return subprocess.run([ORC_RENDER, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


class OrcRender(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        if not os.path.exists(CT_HEAD):
            raise RuntimeError(f"{CT_HEAD} is missing: run Data/fetch_data.py first")
        cls.tmp = tempfile.TemporaryDirectory()

    def path(self, name):
        return os.path.join(self.tmp.name, name)

    def test_ct_head_matches_baseline(self):
        slab = os.path.join(BASELINE_DIR, "cthead-slab.vtp")  # opaque geometry through the head
        surfaces = os.path.join(BASELINE_DIR, "cthead-surfaces-gradient.json")  # a gradient opacity
        for preset, extra, suffix in (("ct-bone", (), ""), ("ct-skin-bone", (), ""),
                                      ("ct-bone", ("--shade",), "-shaded"),
                                      ("ct-bone", ("--preintegrate",), "-preintegrated"),
                                      ("ct-bone", ("--max-error", "0.02"), "-max-error"),
                                      ("ct-bone", ("--geometry", slab), "-slab"),
                                      ("ct-bone", ("--gradient-opacity", surfaces), "-gradient")):
            name = preset + suffix
            with self.subTest(baseline=name):
                out, stats = self.path(f"{name}.png"), self.path(f"{name}.json")
                result = run(CT_HEAD, out, "--preset", preset, "--size", "256", "256", "--stats", stats,
                             *extra)
                self.assertEqual(result.returncode, 0, result.stderr)
                self.assertIn("wrote", result.stdout)
                baseline = os.path.join(BASELINE_DIR, f"cthead-{name}-256.png")
                if UPDATE:
                    os.replace(out, baseline)
                    continue
                image, expected = read_png(out).astype(int), read_png(baseline).astype(int)
                self.assertEqual(image.shape, (256, 256, 3))
                diff = np.abs(image - expected)
                print(f"{preset}: max difference {diff.max()} levels, "
                      f"{(diff > 2).mean():.5f} of values off by more than 2", file=sys.stderr)
                self.assertLessEqual(diff.max(), MAX_LEVELS)
                self.assertLessEqual((diff > 2).mean(), MAX_SHARE_OFF_BY_2)
                # The picture has a skull in it: bright bone in the middle, black corners.
                self.assertGreater(image[96:160, 96:160].mean(), 60)
                self.assertEqual(image[:8, :8].max(), 0)

    def test_statistics_json(self):
        stats_path = self.path("stats.json")
        result = run(CT_HEAD, self.path("s.png"), "--size", "64", "48", "--stats", stats_path,
                     "--leaf", "4", "--threads", "2", "--no-early-termination")
        self.assertEqual(result.returncode, 0, result.stderr)
        with open(stats_path) as f:
            stats = json.load(f)
        for key in ("rays", "samples", "render_seconds", "transparent_nodes_skipped",
                    "octree_build_seconds", "classification_seconds", "march_seconds", "threads"):
            self.assertIn(key, stats)
        self.assertEqual(stats["image_size"], [64, 48])
        self.assertEqual(stats["leaf_size"], 4)
        self.assertEqual(stats["threads"], 2)
        self.assertEqual(stats["early_terminations"], 0)
        self.assertGreater(stats["rays"], 0)
        self.assertLessEqual(stats["rays"], 64 * 48)
        self.assertGreater(stats["samples"], stats["rays"])

    def test_max_error_renders_the_head_and_reports_its_steps(self):
        coarse, fine = self.path("coarse.json"), self.path("fine.json")
        for error, stats in (("0.05", coarse), ("0.005", fine)):
            result = run(CT_HEAD, self.path("e.png"), "--size", "96", "96", "--max-error", error,
                         "--stats", stats)
            self.assertEqual(result.returncode, 0, result.stderr)
        with open(coarse) as f:
            a = json.load(f)
        with open(fine) as f:
            b = json.load(f)
        self.assertEqual(a["max_error"], 0.05)
        self.assertEqual(len(a["node_step_leaves"]), 15)  # leaves by step, 1/16 voxel to 8 voxels
        self.assertEqual(sum(a["node_step_leaves"]), sum(b["node_step_leaves"]))
        self.assertGreater(b["samples"], 1.5 * a["samples"])  # a smaller error takes more samples

    def test_shade_lights_the_head_and_says_so(self):
        flat, lit, stats = self.path("flat.png"), self.path("lit.png"), self.path("lit.json")
        self.assertEqual(run(CT_HEAD, flat, "--size", "96", "96").returncode, 0)
        result = run(CT_HEAD, lit, "--size", "96", "96", "--shade", "--ambient", "0.2", "--diffuse", "0.8",
                     "--specular", "0.3", "--specular-power", "20", "--stats", stats)
        self.assertEqual(result.returncode, 0, result.stderr)
        with open(stats) as f:
            self.assertTrue(json.load(f)["shade"])
        a, b = read_png(flat).astype(int), read_png(lit).astype(int)
        self.assertGreater(np.abs(a - b).mean(), 1.0)  # lighting changed the picture
        self.assertEqual(b[:8, :8].max(), 0)           # and not the empty corners

    def test_blend_modes_project_the_head(self):
        images = {}
        for mode in ("composite", "maximum", "minimum", "average"):
            out, stats = self.path(f"{mode}.png"), self.path(f"{mode}.json")
            result = run(CT_HEAD, out, "--size", "64", "64", "--blend", mode, "--stats", stats)
            self.assertEqual(result.returncode, 0, result.stderr)
            with open(stats) as f:
                self.assertEqual(json.load(f)["blend_mode"], mode)
            images[mode] = read_png(out).astype(int)
        # --blend-mode is the same option, with the short names too.
        for mode, same in (("mip", "maximum"), ("minip", "minimum"), ("average", "average")):
            out = self.path(f"{mode}-mode.png")
            result = run(CT_HEAD, out, "--size", "64", "64", "--blend-mode", mode)
            self.assertEqual(result.returncode, 0, result.stderr)
            self.assertTrue((read_png(out).astype(int) == images[same]).all(), mode)
        # The maximum shows the skull brightest; each projection is its own picture.
        self.assertGreater(images["maximum"].mean(), images["average"].mean())
        for a, b in (("composite", "maximum"), ("maximum", "minimum"), ("maximum", "average")):
            self.assertGreater(np.abs(images[a] - images[b]).mean(), 1.0, f"{a} and {b} look alike")

    def test_transfer_function_file_and_float_output(self):
        tf = self.path("tf.json")
        with open(tf, "w") as f:
            json.dump([{"Name": "bone", "ColorSpace": "RGB",
                        "RGBPoints": [-1024, 0, 0, 0, 300, 1, 0.9, 0.8, 3000, 1, 1, 1],
                        "Points": [-1024, 0, 0.5, 0, 250, 0, 0.5, 0, 1000, 0.8, 0.5, 0]}], f)
        vti = self.path("float.vti")
        result = run(CT_HEAD, self.path("tf.png"), "--transfer-function", tf, "--size", "40", "40",
                     "--float-output", vti, "--azimuth", "90", "--elevation", "10", "--zoom", "1.5")
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertTrue(os.path.getsize(vti) > 0)

    def test_gradient_opacity_keeps_the_surfaces(self):
        gradient = self.path("gradient.json")
        with open(gradient, "w") as f:  # none where the density is homogeneous, all at surfaces
            json.dump([{"Points": [0, 0, 0.5, 0, 60, 0, 0.5, 0, 300, 1, 0.5, 0]}], f)
        plain, surfaces, stats = self.path("g0.png"), self.path("g1.png"), self.path("g1.json")
        view = ("--size", "96", "96", "--preset", "ct-skin-bone", "--shade")
        self.assertEqual(run(CT_HEAD, plain, *view).returncode, 0)
        result = run(CT_HEAD, surfaces, *view, "--gradient-opacity", gradient, "--stats", stats)
        self.assertEqual(result.returncode, 0, result.stderr)
        with open(stats) as f:
            self.assertTrue(json.load(f)["gradient_opacity"])
        a, b = read_png(plain).astype(int), read_png(surfaces).astype(int)
        self.assertGreater(np.abs(a - b).mean(), 1.0)  # the homogeneous parts went
        self.assertGreater(b[32:64, 32:64].mean(), 20)  # and the surfaces stayed

    def write_slab(self, name, writer_class):
        """A slab across the CT head's middle (y), in world units, in the format of writer_class."""
        from vtkmodules.vtkFiltersSources import vtkCubeSource
        from vtkmodules.vtkFiltersCore import vtkTriangleFilter
        slab = vtkCubeSource()
        slab.SetBounds(20, 224, 118, 126, -20, 180)  # the head spans x, y 0..244, z 0..160
        triangles = vtkTriangleFilter()
        triangles.SetInputConnection(slab.GetOutputPort())
        writer = writer_class()
        writer.SetFileName(self.path(name))
        writer.SetInputConnection(triangles.GetOutputPort())
        writer.Write()
        return self.path(name)

    def test_geometry_in_every_format_hides_the_back_of_the_head(self):
        from vtkmodules.vtkIOGeometry import vtkOBJWriter, vtkSTLWriter
        from vtkmodules.vtkIOLegacy import vtkPolyDataWriter
        from vtkmodules.vtkIOPLY import vtkPLYWriter
        from vtkmodules.vtkIOXML import vtkXMLPolyDataWriter
        plain = self.path("plain.png")
        view = ("--size", "96", "96", "--azimuth", "40", "--elevation", "10")
        self.assertEqual(run(CT_HEAD, plain, *view).returncode, 0)
        without = read_png(plain).astype(int)
        images = {}
        for extension, writer in ((".vtp", vtkXMLPolyDataWriter), (".stl", vtkSTLWriter), (".obj", vtkOBJWriter),
                                  (".ply", vtkPLYWriter), (".vtk", vtkPolyDataWriter)):
            with self.subTest(format=extension):
                geometry = self.write_slab("slab" + extension, writer)
                out, stats = self.path(f"slab{extension}.png"), self.path(f"slab{extension}.json")
                result = run(CT_HEAD, out, *view, "--geometry", geometry, "--stats", stats)
                self.assertEqual(result.returncode, 0, result.stderr)
                with open(stats) as f:
                    self.assertEqual(json.load(f)["geometry_triangles"], 12)
                images[extension] = read_png(out).astype(int)
        for extension, image in images.items():
            # Each format holds the same slab (some in single precision): the same picture.
            self.assertLessEqual(np.abs(image - images[".vtp"]).max(), 2, extension)
        changed = np.abs(images[".vtp"] - without).max(axis=2) > 8
        self.assertGreater(changed.mean(), 0.05)         # the slab shows, and hides the back
        self.assertEqual(images[".vtp"][:4, :4].max(), 0)  # the corners stay empty

    def test_errors_exit_non_zero_with_a_message(self):
        out = self.path("bad.png")
        cases = [
            ([], "expected INPUT"),
            (["/nonexistent.vti", out], "no such file"),
            ([CT_HEAD, out, "--size", "0", "5"], "--size"),
            ([CT_HEAD, out, "--leaf", "-1"], "--leaf"),
            ([CT_HEAD, out, "--sample-distance", "abc"], "not a number"),
            ([CT_HEAD, out, "--preset", "nope"], "unknown preset"),
            ([CT_HEAD, out, "--transfer-function", "/nonexistent.json"], "cannot open"),
            ([CT_HEAD, out, "--bogus"], "unknown option"),
            ([CT_HEAD, out, "--traversal", "zigzag"], "--traversal"),
            ([CT_HEAD, out, "--shade", "--ambient", "-1"], "--ambient"),
            ([CT_HEAD, out, "--blend", "brightest"], "--blend"),
            ([CT_HEAD, out, "--blend-mode", "xip"], "--blend-mode must be"),
            ([CT_HEAD, out, "--blend", "mip", "--blend-mode", "mip"], "give one"),
            ([CT_HEAD, out, "--orbit", "0", "10"], "--orbit"),
            ([CT_HEAD, out, "--orbit", "3", "nan"], "--orbit"),
            ([CT_HEAD, out, "--specular-power", "x"], "not a number"),
            ([CT_HEAD, out, "--max-error", "0"], "--max-error must be in (0, 1]"),
            ([CT_HEAD, out, "--max-error", "0.01", "--sample-distance", "1"], "replaces --sample-distance"),
            ([CT_HEAD, out, "--max-error", "0.01", "--leaf", "0"], "needs the octree"),
            ([CT_HEAD, out, "--max-error", "0.01", "--preintegrate"], "do not combine"),
            ([CT_HEAD, out, "--camera-position", "0", "0", "0", "--focal-point", "0", "0", "0"],
             "Degenerate view"),
            ([CT_HEAD, "/nonexistent-dir/x.png"], "could not write"),
        ]
        bad_json = self.path("bad.json")
        with open(bad_json, "w") as f:
            f.write('{"RGBPoints": [0, 1, 1]}')
        cases.append(([CT_HEAD, out, "--transfer-function", bad_json], "RGBPoints"))
        for name, text, message in (
                ("colour-out-of-range.json", '{"RGBPoints": [0, 2, 0, 0], "Points": [0, 1, 0.5, 0]}', "in [0, 1]"),
                ("infinite.json", '{"RGBPoints": [1e999, 0, 0, 0], "Points": [0, 1, 0.5, 0]}', "finite"),
                ("space-not-text.json", '{"ColorSpace": [1], "RGBPoints": [0, 0, 0, 0], "Points": [0, 1, 0.5, 0]}',
                 "ColorSpace")):
            with open(self.path(name), "w") as f:
                f.write(text)
            cases.append(([CT_HEAD, out, "--transfer-function", self.path(name)], message))
        not_volume = self.path("not-a-volume.vti")
        with open(not_volume, "w") as f:
            f.write("this is not XML")
        cases.append(([not_volume, out], "could not read"))
        for args, message in cases:
            with self.subTest(args=args):
                result = run(*args)
                self.assertNotEqual(result.returncode, 0)
                self.assertIn(message, result.stderr)

    def write_volume(self, name, change=None, writer=None):
        """An 8x8x8 float ramp, changed by `change(image)`, written as `name`; its path."""
        from vtkmodules.vtkCommonDataModel import vtkImageData
        from vtkmodules.vtkIOXML import vtkXMLImageDataWriter
        image = vtkImageData()
        image.SetDimensions(8, 8, 8)
        values = numpy_support.numpy_to_vtk(np.arange(512, dtype=np.float32), deep=1)
        values.SetName("ramp")
        image.GetPointData().SetScalars(values)
        if change:
            change(image)
        w = (writer or vtkXMLImageDataWriter)()
        w.SetFileName(self.path(name))
        w.SetInputData(image)
        w.Write()
        return self.path(name)

    def test_bad_input_fails_in_one_line_and_writes_nothing(self):
        """Each bad input ends with exit 2, one line naming the problem, and no image."""
        import struct
        from vtkmodules.vtkIOImage import vtkNIFTIImageWriter
        from vtkmodules.vtkIOParallelXML import vtkXMLPImageDataWriter

        def vectors(image):
            v = numpy_support.numpy_to_vtk(np.zeros((512, 3), dtype=np.float32), deep=1)
            v.SetName("v")
            image.GetPointData().SetScalars(v)

        def cell_data_only(image):
            image.GetPointData().RemoveArray("ramp")
            c = numpy_support.numpy_to_vtk(np.zeros(343, dtype=np.float32), deep=1)
            c.SetName("c")
            image.GetCellData().AddArray(c)

        good = self.write_volume("good.vti")
        multi = self.write_volume("multi.vti", vectors)
        no_scalars = self.write_volume("no-scalars.vti", cell_data_only)
        singular = self.write_volume("singular.vti", lambda im: im.SetDirectionMatrix(1, 0, 0, 1, 0, 0, 0, 0, 1))
        # NIfTI keeps a NaN voxel size as it is (the XML and MetaImage readers refuse it themselves).
        with open(self.write_volume("good.nii", writer=vtkNIFTIImageWriter), "rb") as f:
            nifti = bytearray(f.read())
        nifti[84:88] = struct.pack("<f", float("nan"))  # pixdim[2], the y spacing
        nan_spacing = self.path("nan-spacing.nii")
        with open(nan_spacing, "wb") as f:
            f.write(nifti)
        empty_folder = self.path("empty-dicom")
        os.makedirs(empty_folder, exist_ok=True)
        from vtkmodules.vtkImagingCore import vtkRTAnalyticSource
        source = vtkRTAnalyticSource()  # a source, so that the writer's two pieces are two halves
        source.SetWholeExtent(0, 7, 0, 7, 0, 7)
        pieces_writer = vtkXMLPImageDataWriter()
        pieces_writer.SetNumberOfPieces(2)
        pieces_writer.SetEndPiece(1)  # this process writes both pieces
        pieces_writer.SetFileName(self.path("pieces.pvti"))
        pieces_writer.SetInputConnection(source.GetOutputPort())
        pieces_writer.Write()
        pieces = self.path("pieces.pvti")
        os.remove(self.path("pieces_1.vti"))
        corrupt_geometry = self.path("corrupt.vtp")
        with open(corrupt_geometry, "w") as f:
            f.write("<VTKFile type='PolyData'><Poly")
        gradient_without_points = self.path("no-points.json")
        with open(gradient_without_points, "w") as f:
            json.dump([{"Name": "empty"}], f)
        corrupt_volume = self.path("corrupt.vti")  # the parser's own error too, in the one line
        with open(corrupt_volume, "w") as f:
            f.write("<VTKFile type='ImageData'><Ima")
        cases = [
            ([multi], "3 components"),
            ([no_scalars], "no point scalars"),
            ([good, "--array", "nope"], "no point array named 'nope'"),
            ([singular], "direction matrix is singular"),
            ([nan_spacing], "spacing (1, nan, 1) must be finite"),
            ([good, "--brick", "0"], "--brick"),
            ([good, "--cache-fraction", "2"], "--cache-fraction"),
            ([good, "--leaf", "-1"], "--leaf"),
            ([good, "--threads", "0"], "--threads"),
            ([empty_folder], "no DICOM files"),
            ([pieces], "piece 1 cannot be read"),
            ([good, "--geometry", "/nonexistent.stl"], "no such geometry file"),
            ([good, "--gradient-opacity", "/nonexistent.json"], "cannot open gradient opacity file"),
            ([good, "--gradient-opacity", corrupt_geometry], "is not valid JSON"),
            ([good, "--gradient-opacity", gradient_without_points], "Points (gradient opacity)"),
            ([good, "--geometry", good], "unknown geometry format"),
            ([good, "--geometry", corrupt_geometry], "could not read geometry from " + corrupt_geometry),
            ([corrupt_volume], "Error parsing XML"),
        ]
        for args, message in cases:
            with self.subTest(args=args):
                out = self.path("never-written.png")
                result = run(args[0], out, "--preset", "ramp", *args[1:])
                self.assertEqual(result.returncode, 2, result.stderr)
                lines = [line for line in result.stderr.splitlines() if line.strip()]
                self.assertEqual(len(lines), 1, result.stderr)
                self.assertTrue(lines[0].startswith("orc-render: "), lines[0])
                self.assertIn(message, lines[0])
                self.assertFalse(os.path.exists(out))

    def test_help(self):
        result = run("--help")
        self.assertEqual(result.returncode, 0)
        self.assertIn("--transfer-function", result.stdout)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
