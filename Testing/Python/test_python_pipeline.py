# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
"""vtkOctreeRayCaster from /usr/bin/python3: an ordinary VTK pipeline, errors and statistics."""
import sys
import unittest

from vtkmodules.vtkCommonCore import vtkCommand
from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction
from vtkmodules.vtkImagingCore import vtkRTAnalyticSource
from vtkmodules.vtkRenderingCore import vtkCamera, vtkColorTransferFunction, vtkVolumeProperty
from vtkmodules.util import numpy_support

import octreeraycast
from octreeraycast import vtkOctreeRayCaster


def wavelet_property():
    color = vtkColorTransferFunction()
    color.AddRGBPoint(40, 0.1, 0.2, 0.8)
    color.AddRGBPoint(280, 1.0, 0.9, 0.3)
    opacity = vtkPiecewiseFunction()
    opacity.AddPoint(40, 0.0)
    opacity.AddPoint(150, 0.0)
    opacity.AddPoint(280, 0.4)
    prop = vtkVolumeProperty()
    prop.SetColor(color)
    prop.SetScalarOpacity(opacity)
    prop.SetScalarOpacityUnitDistance(2.0)
    return prop


class PythonPipeline(unittest.TestCase):
    def setUp(self):
        self.source = vtkRTAnalyticSource()  # kept referenced: see platform notes
        self.source.SetWholeExtent(-15, 15, -12, 12, -10, 10)
        self.prop = wavelet_property()

    def render(self, caster_class=vtkOctreeRayCaster, **settings):
        caster = caster_class()
        caster.SetInputConnection(self.source.GetOutputPort())
        caster.SetVolumeProperty(self.prop)
        caster.SetImageSize(90, 70)
        caster.FloatOutputOn()
        for name, value in settings.items():
            getattr(caster, "Set" + name)(value)
        caster.Update()
        return caster

    def test_pipeline_output(self):
        caster = self.render()
        image = caster.GetOutput()
        self.assertEqual(image.GetDimensions(), (90, 70, 1))
        rgba8 = numpy_support.vtk_to_numpy(image.GetPointData().GetScalars())
        self.assertEqual(rgba8.shape, (90 * 70, 4))
        self.assertGreater(rgba8[:, 3].max(), 100)  # the wavelet is visible
        self.assertEqual(rgba8[0, 3], 0)  # the corner ray misses the volume
        fd = image.GetFieldData()
        for name in ("Rays", "Samples", "TransparentNodesSkipped", "OctreeBuildSeconds",
                     "ClassificationSeconds", "MarchSeconds", "RenderSeconds", "Threads"):
            self.assertIsNotNone(fd.GetArray(name), name)
        self.assertGreater(fd.GetArray("Samples").GetTuple1(0), 0)

    def test_octree_on_off_and_camera(self):
        with_tree = self.render(LeafSize=4)
        camera = vtkCamera()
        camera.DeepCopy(with_tree.GetLastCamera())
        camera.Azimuth(20)
        moved = self.render(LeafSize=4, Camera=camera)
        plain = self.render(LeafSize=0, Camera=camera)
        a = numpy_support.vtk_to_numpy(moved.GetOutput().GetPointData().GetArray("RGBA"))
        b = numpy_support.vtk_to_numpy(plain.GetOutput().GetPointData().GetArray("RGBA"))
        self.assertTrue((a == b).all())
        c = numpy_support.vtk_to_numpy(with_tree.GetOutput().GetPointData().GetArray("RGBA"))
        self.assertFalse((a == c).all())  # the camera did move

    def test_preintegration_from_python_and_through_the_mapper(self):
        from octreeraycast import vtkOctreeRayCastVolumeMapper
        plain = self.render(LeafSize=4, SampleDistance=3.0)
        integrated = self.render(LeafSize=4, SampleDistance=3.0, PreIntegration=True)
        without_tree = self.render(LeafSize=0, SampleDistance=3.0, PreIntegration=True)
        rgba = lambda c: numpy_support.vtk_to_numpy(c.GetOutput().GetPointData().GetArray("RGBA"))
        self.assertTrue((rgba(integrated) == rgba(without_tree)).all())  # the octree changes no bit
        self.assertGreater(abs(rgba(integrated) - rgba(plain)).max(), 1e-3)  # but the integration does
        self.assertIn("PreIntegration: 1", str(integrated))
        mapper = vtkOctreeRayCastVolumeMapper()
        mapper.GetCaster().PreIntegrationOn()  # the mapper renders with its caster's settings
        self.assertTrue(mapper.GetCaster().GetPreIntegration())

    def test_maximum_error_from_python_and_through_the_mapper(self):
        from octreeraycast import vtkOctreeRayCastVolumeMapper
        bounded = self.render(LeafSize=4, MaximumError=0.01)
        fine = self.render(LeafSize=4, SampleDistance=0.05)
        rgba = lambda c: numpy_support.vtk_to_numpy(c.GetOutput().GetPointData().GetArray("RGBA"))
        self.assertLess(abs(rgba(bounded) - rgba(fine)).max(), 0.02)  # within 2E of a fine render
        self.assertIn("MaximumError: 0.01", str(bounded))
        self.assertIsNotNone(bounded.GetOutput().GetFieldData().GetArray("NodeStepLeaves"))
        mapper = vtkOctreeRayCastVolumeMapper()
        mapper.GetCaster().SetMaximumError(0.02)  # the mapper renders with its caster's settings
        self.assertEqual(mapper.GetCaster().GetMaximumError(), 0.02)

    def test_shading_gradient_opacity_blend_modes_and_geometry_from_python(self):
        from vtkmodules.vtkFiltersSources import vtkSphereSource
        rgba = lambda c: numpy_support.vtk_to_numpy(c.GetOutput().GetPointData().GetArray("RGBA"))
        flat = rgba(self.render(LeafSize=4))
        # Each setting changes the image, and the octree still changes no bit of it.
        self.prop.ShadeOn()
        shaded = rgba(self.render(LeafSize=4))
        self.assertGreater(abs(shaded - flat).max(), 1e-3)
        self.assertTrue((shaded == rgba(self.render(LeafSize=0))).all())
        gradient = vtkPiecewiseFunction()
        gradient.AddPoint(0.0, 0.0)
        gradient.AddPoint(20.0, 1.0)
        self.prop.SetGradientOpacity(gradient)
        edges = rgba(self.render(LeafSize=4))
        self.assertGreater(abs(edges - shaded).max(), 1e-3)
        self.assertTrue((edges == rgba(self.render(LeafSize=0))).all())
        self.prop = wavelet_property()
        mip = self.render(LeafSize=4, BlendMode=vtkOctreeRayCaster.MAXIMUM_INTENSITY_BLEND)
        self.assertGreater(abs(rgba(mip) - flat).max(), 1e-3)
        self.assertTrue((rgba(mip) == rgba(self.render(
            LeafSize=0, BlendMode=vtkOctreeRayCaster.MAXIMUM_INTENSITY_BLEND))).all())
        # An opaque white sphere in the middle of the wavelet: the middle pixel is opaque, a corner not.
        sphere = vtkSphereSource()
        sphere.SetRadius(4.0)
        sphere.SetThetaResolution(32)
        sphere.SetPhiResolution(32)
        caster = vtkOctreeRayCaster()
        caster.SetInputConnection(self.source.GetOutputPort())
        caster.SetGeometryConnection(sphere.GetOutputPort())
        caster.SetVolumeProperty(self.prop)
        caster.SetImageSize(90, 70)
        caster.FloatOutputOn()
        caster.Update()
        with_sphere = rgba(caster).reshape(70, 90, 4)
        self.assertLess(flat.reshape(70, 90, 4)[35, 45, 3], 0.99)
        self.assertEqual(with_sphere[35, 45, 3], 1.0)
        self.assertEqual(with_sphere[0, 0, 3], 0.0)
        self.assertGreater(caster.GetOutput().GetFieldData().GetArray("GeometryTriangles").GetTuple1(0), 0)

    def test_error_reaches_python(self):
        caster = vtkOctreeRayCaster()
        caster.SetInputConnection(self.source.GetOutputPort())
        errors = []
        caster.AddObserver(vtkCommand.ErrorEvent, lambda obj, event: errors.append(event))
        caster.Update()  # no volume property
        self.assertTrue(errors)

    def test_reset_camera_frames_as_vtk_renderer_does(self):
        import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (a concrete vtkRenderer)
        from vtkmodules.vtkRenderingCore import vtkRenderer, vtkRenderWindow

        bounds = [-3.0, 7.0, 2.0, 5.0, -1.0, 11.0]
        for size in ((400, 400), (600, 300), (300, 600)):
            for horizontal in (0, 1):
                window = vtkRenderWindow()
                window.SetOffScreenRendering(1)
                window.SetSize(*size)
                renderer = vtkRenderer()
                window.AddRenderer(renderer)
                renderer.GetActiveCamera().SetUseHorizontalViewAngle(horizontal)
                renderer.ResetCamera(bounds)
                expected = renderer.GetActiveCamera()
                camera = vtkCamera()
                camera.SetUseHorizontalViewAngle(horizontal)
                vtkOctreeRayCaster.ResetCamera(camera, bounds, size[0] / size[1])
                for got, want in ((camera.GetPosition(), expected.GetPosition()),
                                  (camera.GetFocalPoint(), expected.GetFocalPoint()),
                                  (camera.GetViewUp(), expected.GetViewUp())):
                    for g, w in zip(got, want):
                        self.assertAlmostEqual(g, w, places=9, msg=f"{size} horizontal={horizontal}")
                self.assertAlmostEqual(camera.GetParallelScale(), expected.GetParallelScale(), places=9)

    def test_print_self(self):
        text = str(self.render())
        self.assertIn("LeafSize: 8", text)
        self.assertIn("PixelOrder: Hilbert", text)
        self.assertNotIn("HostSharing", text)  # the serial caster knows no ranks

    @unittest.skipUnless(hasattr(octreeraycast, "vtkPOctreeRayCaster"), "built without MPI")
    def test_print_self_of_the_ranks_caster(self):
        ranks = octreeraycast.vtkPOctreeRayCaster()  # the ranks' caster, with the same settings and its own
        self.assertIsInstance(ranks, vtkOctreeRayCaster)
        text = str(ranks)
        self.assertIn("LeafSize: 8", text)
        self.assertIn("HostSharing: 1", text)  # the default: ranks of one host share their bricks
        self.assertIn("BrickSize: 32", text)
        self.assertIn("Schedule: Stealing", text)

    @unittest.skipUnless(hasattr(octreeraycast, "vtkPOctreeRayCaster"), "built without MPI")
    def test_the_ranks_caster_on_one_process_is_the_serial_one(self):
        # Without MPI started (one process, no controller), vtkPOctreeRayCaster renders as
        # vtkOctreeRayCaster: the same image bit for bit, and one rank in its statistics.
        serial = self.render()
        ranks = self.render(octreeraycast.vtkPOctreeRayCaster)
        self.assertEqual(ranks.GetNumberOfRanks(), 1)
        rgba = numpy_support.vtk_to_numpy(ranks.GetOutput().GetPointData().GetArray("RGBA"))
        self.assertTrue((rgba == numpy_support.vtk_to_numpy(serial.GetOutput().GetPointData().GetArray("RGBA"))).all())
        self.assertEqual(ranks.GetOutput().GetFieldData().GetArray("Ranks").GetValue(0), 1)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
