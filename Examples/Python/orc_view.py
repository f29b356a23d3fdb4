#!/usr/bin/python3
# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
"""Look at a volume in a window you can turn and zoom, rendered by vtkOctreeRayCastVolumeMapper.

    PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 Examples/Python/orc_view.py \\
        ~/.cache/octreeraycast/cthead.vti [--shade] [--blend maximum] [--screenshot FILE.png]

The only change from a VTK program with any other volume mapper is the mapper's class. Drag to turn,
wheel to zoom; keys: s (shading), b (blend mode), q (quit). With --screenshot it renders once off
screen, writes the PNG and exits. The transfer function is ct-bone for data in Hounsfield units
(minimum below -500), else a grey ramp over the scalar range.
"""
import argparse
import sys

from vtkmodules.vtkCommonDataModel import vtkPiecewiseFunction
from vtkmodules.vtkIOImage import vtkPNGWriter
from vtkmodules.vtkIOXML import vtkXMLImageDataReader
from vtkmodules.vtkInteractionStyle import vtkInteractorStyleTrackballCamera
from vtkmodules.vtkRenderingCore import (vtkColorTransferFunction, vtkRenderWindow,
                                         vtkRenderWindowInteractor, vtkRenderer, vtkVolume,
                                         vtkVolumeProperty, vtkWindowToImageFilter)
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (the OpenGL window)
import vtkmodules.vtkRenderingUI  # noqa: F401  (the interactor)
import vtkmodules.vtkRenderingVolumeOpenGL2  # noqa: F401

from octreeraycast import vtkOctreeRayCastVolumeMapper

BLENDS = ["composite", "maximum", "minimum", "average"]


def transfer_function(lo, hi):
    color, opacity = vtkColorTransferFunction(), vtkPiecewiseFunction()
    if lo < -500:  # Hounsfield units: orc-render's ct-bone preset (after 3D Slicer's CT-Bone)
        for x, r, g, b in ((-3024, 0, 0, 0), (-16.4458, 0.729412, 0.254902, 0.301961),
                           (641.385, 0.905882, 0.815686, 0.552941), (3071, 1, 1, 1)):
            color.AddRGBPoint(x, r, g, b)
        for x, a in ((-3024, 0), (-16.4458, 0), (641.385, 0.715686), (3071, 0.705882)):
            opacity.AddPoint(x, a)
    else:
        color.AddRGBPoint(lo, 0, 0, 0)
        color.AddRGBPoint(hi, 1, 1, 1)
        opacity.AddPoint(lo, 0)
        opacity.AddPoint(lo + 0.25 * (hi - lo), 0)
        opacity.AddPoint(hi, 0.8)
    prop = vtkVolumeProperty()
    prop.SetColor(color)
    prop.SetScalarOpacity(opacity)
    prop.SetInterpolationTypeToLinear()
    return prop


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("input", help="a .vti volume")
    parser.add_argument("--size", type=int, nargs=2, default=[800, 600])
    parser.add_argument("--shade", action="store_true")
    parser.add_argument("--blend", choices=BLENDS, default="composite")
    parser.add_argument("--screenshot")
    args = parser.parse_args()

    reader = vtkXMLImageDataReader()
    reader.SetFileName(args.input)
    reader.Update()
    if reader.GetErrorCode() or reader.GetOutput().GetPointData().GetScalars() is None:
        sys.exit(f"orc_view.py: could not read a volume with scalars from {args.input}")
    lo, hi = reader.GetOutput().GetPointData().GetScalars().GetRange()

    mapper = vtkOctreeRayCastVolumeMapper()  # where another program would have its volume mapper
    mapper.SetInputConnection(reader.GetOutputPort())
    mapper.SetBlendMode(BLENDS.index(args.blend))
    prop = transfer_function(lo, hi)
    prop.SetShade(args.shade)
    volume = vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)

    renderer = vtkRenderer()
    renderer.AddVolume(volume)
    camera = renderer.GetActiveCamera()  # framed from +y, +z up, as orc-render frames a volume
    camera.SetPosition(0, 1, 0)
    camera.SetFocalPoint(0, 0, 0)
    camera.SetViewUp(0, 0, 1)
    renderer.ResetCamera()
    window = vtkRenderWindow()
    window.SetSize(*args.size)
    window.SetMultiSamples(0)
    window.AddRenderer(renderer)

    if args.screenshot:
        window.SetOffScreenRendering(1)
        window.Render()
        grab = vtkWindowToImageFilter()
        grab.SetInput(window)
        grab.SetInputBufferTypeToRGB()
        grab.ReadFrontBufferOff()
        writer = vtkPNGWriter()
        writer.SetInputConnection(grab.GetOutputPort())
        writer.SetFileName(args.screenshot)
        writer.Write()
        if writer.GetErrorCode():
            sys.exit(f"orc_view.py: could not write {args.screenshot}")
        print(f"wrote {args.screenshot}")
        return

    interactor = vtkRenderWindowInteractor()
    interactor.SetInteractorStyle(vtkInteractorStyleTrackballCamera())
    interactor.SetRenderWindow(window)

    def on_key(caller, _event):
        key = caller.GetKeySym()
        if key == "s":
            prop.SetShade(not prop.GetShade())
        elif key == "b":
            mapper.SetBlendMode((mapper.GetBlendMode() + 1) % len(BLENDS))
        else:
            return
        print(f"shading {'on' if prop.GetShade() else 'off'}, blend {BLENDS[mapper.GetBlendMode()]}")
        window.Render()

    interactor.AddObserver("KeyPressEvent", on_key)
    window.Render()
    interactor.Start()


if __name__ == "__main__":
    main()
