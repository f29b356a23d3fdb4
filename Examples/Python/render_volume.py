#!/usr/bin/python3
# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
"""Render a .vti volume with vtkOctreeRayCaster in an ordinary VTK pipeline.

    PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 Examples/Python/render_volume.py \
        ~/.cache/octreeraycast/cthead.vti cthead.png

reader -> vtkOctreeRayCaster -> vtkPNGWriter, with the view from a vtkCamera and the transfer
function from a vtkVolumeProperty, as a vtkVolume would use them.

With --mpi, run under mpirun: the ranks render together with vtkPOctreeRayCaster over the
distributed shared buffer (mpi4py starts MPI, as VTK's Python needs), each reading only its piece
of the volume, and rank 0 writes the image:

    mpirun -np 4 /usr/bin/python3 Examples/Python/render_volume.py --mpi IN.vti OUT.png
"""
import sys

from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline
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


def start_mpi():
    """Start MPI through mpi4py and make VTK's global controller use it."""
    from mpi4py import MPI  # noqa: F401  (initializes MPI before VTK's controller)
    from vtkmodules.vtkParallelCore import vtkMultiProcessController
    from vtkmodules.vtkParallelMPI import vtkMPIController

    controller = vtkMPIController()
    controller.Initialize()
    vtkMultiProcessController.SetGlobalController(controller)
    return controller


def read_piece(input_path, controller):
    """The reader, having read this rank's piece (the whole volume on one process): the extent
    vtkPOctreeRayCaster asks for, so that the render reuses it. On several ranks its data is
    released once the caster's bricks are built (ReleaseDataFlag), and no voxel is read again while
    they stay current. Returns the reader and the whole extent."""
    reader = vtkXMLImageDataReader()
    reader.SetFileName(input_path)
    reader.UpdateInformation()
    whole = list(reader.GetOutputInformation(0).Get(vtkStreamingDemandDrivenPipeline.WHOLE_EXTENT()))
    piece = list(whole)
    if controller:
        from octreeraycast import vtkPOctreeRayCaster
        vtkPOctreeRayCaster.ComputePieceExtent(
            controller.GetLocalProcessId(), controller.GetNumberOfProcesses(), whole, piece)
        reader.ReleaseDataFlagOn()
    reader.UpdateExtent(piece)
    return reader, whole


def main(input_path, output_path, controller=None):
    reader, whole = read_piece(input_path, controller)

    # Frame the volume as vtkRenderer::ResetCamera would, seen from +y with +z up, then turn.
    camera = vtkCamera()
    camera.SetPosition(0, 1, 0)
    camera.SetFocalPoint(0, 0, 0)
    camera.SetViewUp(0, 0, 1)
    bounds = [0.0] * 6
    vtkOctreeRayCaster.ComputeWorldBounds(reader.GetOutput(), whole, bounds)  # the whole volume's
    vtkOctreeRayCaster.ResetCamera(camera, bounds, 1.0)
    camera.Azimuth(35)
    camera.Elevation(15)
    camera.OrthogonalizeViewUp()
    camera.Zoom(1.4)

    if controller:
        from octreeraycast import vtkPOctreeRayCaster  # the ranks' caster (a build with MPI)
        caster = vtkPOctreeRayCaster()
        caster.SetController(controller)
    else:
        caster = vtkOctreeRayCaster()  # this process alone
    caster.SetInputConnection(reader.GetOutputPort())
    caster.SetVolumeProperty(bone_property())
    caster.SetCamera(camera)
    caster.SetImageSize(512, 512)

    caster.Update()
    if controller and controller.GetLocalProcessId() != 0:
        return  # the image is gathered on rank 0
    rgb = vtkImageExtractComponents()  # drop alpha: RGB over the (black) background
    rgb.SetInputConnection(caster.GetOutputPort())
    rgb.SetComponents(0, 1, 2)
    writer = vtkPNGWriter()
    writer.SetInputConnection(rgb.GetOutputPort())
    writer.SetFileName(output_path)
    writer.Write()

    stats = caster.GetOutput().GetFieldData()
    ranks = controller.GetNumberOfProcesses() if controller else 1
    print(f"wrote {output_path}: {int(stats.GetArray('Samples').GetTuple1(0))} samples, "
          f"{stats.GetArray('RenderSeconds').GetTuple1(0):.3f} s on {ranks} rank(s)")
    if ranks > 1:
        fetched = stats.GetArray("PerRank_bricks_fetched")
        print("  bricks fetched per rank:", [int(fetched.GetTuple1(r)) for r in range(ranks)])


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--mpi"]
    if len(args) != 2:
        sys.exit(__doc__)
    main(args[0], args[1], start_mpi() if "--mpi" in sys.argv else None)
