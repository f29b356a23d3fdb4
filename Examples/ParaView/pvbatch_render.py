# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
"""Render the CT head with the Octree Ray Cast filter from pvbatch, and save the image.

    PYTHONPATH=<python3-paraview>/usr/lib/python3/dist-packages \\
      pvbatch Examples/ParaView/pvbatch_render.py PLUGIN.so IN.vti OUT.png [SIZE] [--shade]
          [--preintegrate] [--max-error E] [--geometry SURFACES.vtp] [--gradient-opacity FUNCTION.json]
    mpirun -np 2 pvbatch Examples/ParaView/pvbatch_render.py PLUGIN.so IN.vti OUT.png [SIZE]

--shade lights the volume with VTK's default coefficients; --preintegrate integrates each step's
interval whole (the filter's PreIntegration); --max-error renders to an error bound E instead of
at one step (the filter's MaximumError); --geometry renders opaque surfaces (any
file ParaView reads as polygonal data) with the volume, on the filter's second input;
--gradient-opacity sets GradientOpacityPoints from a ParaView piecewise-function JSON file (its
"Points": |gradient|, factor, midpoint, sharpness, ...).

With several ranks, every rank runs the filter (bricks shared, tasks stolen) and the image is
gathered to rank 0, which writes it. (ParaView's own PNG writer refuses image data in parallel
runs, so the script writes the gathered image with VTK's vtkPNGWriter on rank 0.)
"""
import json
import sys

from paraview.simple import LoadPlugin, OpenDataFile, XMLImageDataReader
from vtkmodules.vtkIOImage import vtkPNGWriter
from vtkmodules.vtkImagingCore import vtkImageExtractComponents

arguments = [a for a in sys.argv[1:] if a not in ("--shade", "--preintegrate")]


def take_option(name):
    """The value of `name VALUE` in the arguments (removed from them), or None."""
    if name not in arguments:
        return None
    at = arguments.index(name)
    if at + 1 >= len(arguments):
        sys.exit(__doc__)
    value = arguments[at + 1]
    del arguments[at:at + 2]
    return value


geometry, gradient = take_option("--geometry"), take_option("--gradient-opacity")
max_error = take_option("--max-error")
if len(arguments) not in (3, 4):
    sys.exit(__doc__)
plugin, volume, image = arguments[:3]
size = int(arguments[3]) if len(arguments) == 4 else 512
LoadPlugin(plugin, remote=False, ns=globals())

reader = XMLImageDataReader(FileName=[volume])
caster = OctreeRayCast(Input=reader)  # noqa: F821  (defined by the plugin)
caster.Scalars = ["POINTS", reader.PointData.keys()[0]]
caster.ImageSize = [size, size]
caster.RGBPoints = [-3024, 0, 0, 0, -16.4458, 0.729412, 0.254902, 0.301961,
                    641.385, 0.905882, 0.815686, 0.552941, 3071, 1, 1, 1]      # ct-bone
caster.ScalarOpacityPoints = [-3024, 0, -16.4458, 0, 641.385, 0.715686, 3071, 0.705882]
caster.ScalarOpacityUnitDistance = 1.0
caster.AutoCamera = 1
caster.CameraPosition = [0, 1, 0]  # framed from the front (+y), +z up
caster.CameraFocalPoint = [0, 0, 0]
caster.CameraViewUp = [0, 0, 1]
caster.Shade = 1 if "--shade" in sys.argv[1:] else 0
caster.PreIntegration = 1 if "--preintegrate" in sys.argv[1:] else 0
if max_error:
    caster.MaximumError = float(max_error)
if geometry:
    caster.Geometry = OpenDataFile(geometry)
if gradient:
    with open(gradient) as f:
        points = json.load(f)[0]["Points"]
    caster.GradientOpacityPoints = [v for k in range(0, len(points), 4) for v in points[k:k + 2]]
caster.UpdatePipeline()

# pvbatch runs this script on rank 0, where the filter's output holds the gathered image.
output = caster.GetClientSideObject().GetOutputDataObject(0)
rgb = vtkImageExtractComponents()
rgb.SetInputData(output)
rgb.SetComponents(0, 1, 2)
writer = vtkPNGWriter()
writer.SetInputConnection(rgb.GetOutputPort())
writer.SetFileName(image)
writer.Write()
stats = output.GetFieldData()
ranks = int(stats.GetArray("Ranks").GetTuple1(0))
if writer.GetErrorCode() or output.GetNumberOfPoints() == 0:
    sys.exit(f"could not write {image}")
print(f"wrote {image}: {int(stats.GetArray('Samples').GetTuple1(0))} samples on {ranks} rank(s)")
