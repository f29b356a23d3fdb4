#!/usr/bin/python3
"""Render a .vti volume with vtkOctreeRayCaster in an ordinary VTK pipeline.

    PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 Examples/Python/render_volume.py \
        ~/.cache/octreeraycast/cthead.vti cthead.png

reader -> vtkOctreeRayCaster -> vtkPNGWriter, with the view from a vtkCamera and the transfer
function from a vtkVolumeProperty, as a vtkVolume would use them.
"""
import sys

from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction
from vtkmodules.vtkIOImage import vtkPNGWriter
from vtkmodules.vtkIOXML import vtkXMLImageDataReader
from vtkmodules.vtkImagingCore import vtkImageExtractComponents
from vtkmodules.vtkRenderingCore import vtkCamera, vtkColorTransferFunction, vtkVolumeProperty

from octreeraycast import vtkOctreeRayCaster


def bone_property():
    color = vtkColorTransferFunction()
    color.AddRGBPoint(-1024, 0.0, 0.0, 0.0)
    color.AddRGBPoint(200, 0.85, 0.55, 0.4)
    color.AddRGBPoint(1200, 1.0, 0.97, 0.9)
    opacity = vtkPiecewiseFunction()
    opacity.AddPoint(-1024, 0.0)
    opacity.AddPoint(150, 0.0)
    opacity.AddPoint(700, 0.6)
    opacity.AddPoint(3000, 0.8)
    prop = vtkVolumeProperty()
    prop.SetColor(color)
    prop.SetScalarOpacity(opacity)
    prop.SetScalarOpacityUnitDistance(1.0)
    prop.SetInterpolationTypeToLinear()
    return prop


def main(input_path, output_path):
    reader = vtkXMLImageDataReader()
    reader.SetFileName(input_path)
    reader.Update()

    # Frame the volume as vtkRenderer::ResetCamera would, seen from +y with +z up, then turn.
    camera = vtkCamera()
    camera.SetPosition(0, 1, 0)
    camera.SetFocalPoint(0, 0, 0)
    camera.SetViewUp(0, 0, 1)
    bounds = [0.0] * 6
    vtkOctreeRayCaster.ComputeWorldBounds(reader.GetOutput(), bounds)
    vtkOctreeRayCaster.ResetCamera(camera, bounds, 1.0)
    camera.Azimuth(35)
    camera.Elevation(15)
    camera.OrthogonalizeViewUp()
    camera.Zoom(1.4)

    caster = vtkOctreeRayCaster()
    caster.SetInputConnection(reader.GetOutputPort())
    caster.SetVolumeProperty(bone_property())
    caster.SetCamera(camera)
    caster.SetImageSize(512, 512)

    rgb = vtkImageExtractComponents()  # drop alpha: RGB over the (black) background
    rgb.SetInputConnection(caster.GetOutputPort())
    rgb.SetComponents(0, 1, 2)
    writer = vtkPNGWriter()
    writer.SetInputConnection(rgb.GetOutputPort())
    writer.SetFileName(output_path)
    writer.Write()

    stats = caster.GetOutput().GetFieldData()
    print(f"wrote {output_path}: {int(stats.GetArray('Samples').GetTuple1(0))} samples, "
          f"{stats.GetArray('RenderSeconds').GetTuple1(0):.3f} s")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
