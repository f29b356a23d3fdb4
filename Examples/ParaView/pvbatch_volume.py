# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
"""Show the CT head in a render view as the representation "Octree Ray Cast Volume" (or ParaView's
own "Volume", to compare), with the CT-bone colour map, and save a screenshot.

    PYTHONPATH=<python3-paraview>/usr/lib/python3/dist-packages \\
      pvbatch Examples/ParaView/pvbatch_volume.py PLUGIN.so IN.vti OUT.png [SIZE] [--stock] [--azimuth A]
          [--shade] [--preintegrate] [--max-error E]
    mpirun -np 2 pvbatch Examples/ParaView/pvbatch_volume.py PLUGIN.so IN.vti OUT.png
    mpirun -np 2 pvserver --server-port=11111 &
    pvpython Examples/ParaView/pvbatch_volume.py PLUGIN.so IN.vti OUT.png --connect localhost:11111

--stock renders with ParaView's own Volume representation instead; --shade and --preintegrate set
the representation's Shade and OctreePreIntegration. As with any representation type,
the colour array is chosen first (ColorBy), then the type; the colour map is edited as usual.
"""
import argparse

from paraview.simple import (ColorBy, Connect, GetColorTransferFunction, GetOpacityTransferFunction,
                             LoadPlugin, Render, ResetCamera, SaveScreenshot, Show,
                             XMLImageDataReader, CreateView)

parser = argparse.ArgumentParser()
parser.add_argument("plugin")
parser.add_argument("volume")
parser.add_argument("image")
parser.add_argument("size", nargs="?", type=int, default=400)
parser.add_argument("--stock", action="store_true", help="ParaView's own Volume representation")
parser.add_argument("--azimuth", type=float, default=0.0)
parser.add_argument("--shade", action="store_true")
parser.add_argument("--preintegrate", action="store_true", help="the representation's OctreePreIntegration")
parser.add_argument("--max-error", type=float, help="the representation's OctreeMaximumError")
parser.add_argument("--connect", metavar="HOST:PORT", help="render on a pvserver (pvpython as its client)")
args = parser.parse_args()
if args.connect:
    host, port = args.connect.rsplit(":", 1)
    Connect(host, int(port))
    LoadPlugin(args.plugin, remote=True, ns=globals())  # the server renders
LoadPlugin(args.plugin, remote=False, ns=globals())      # the client knows the proxies

reader = XMLImageDataReader(FileName=[args.volume])
reader.UpdatePipeline()
name = reader.PointData.keys()[0]
view = CreateView("RenderView")
view.ViewSize = [args.size, args.size]
view.OrientationAxesVisibility = 0
view.UseFXAA = 0          # FXAA would change edges between runs
view.Background = [0, 0, 0]
try:
    view.UseColorPaletteForBackground = 0
except AttributeError:
    pass
display = Show(reader, view)
ColorBy(display, ("POINTS", name))
display.SetRepresentationType("Volume" if args.stock else "Octree Ray Cast Volume")
colors = GetColorTransferFunction(name)
colors.RGBPoints = [-3024, 0, 0, 0, -16.4458, 0.729412, 0.254902, 0.301961,
                    641.385, 0.905882, 0.815686, 0.552941, 3071, 1, 1, 1]      # ct-bone
colors.ColorSpace = "RGB"
opacity = GetOpacityTransferFunction(name)
opacity.Points = [-3024, 0, 0.5, 0, -16.4458, 0, 0.5, 0, 641.385, 0.715686, 0.5, 0, 3071, 0.705882, 0.5, 0]
display.ScalarOpacityUnitDistance = 1.0
display.Shade = 1 if args.shade else 0
if args.preintegrate:
    display.OctreePreIntegration = 1
if args.max_error:
    display.OctreeMaximumError = args.max_error
camera = view.GetActiveCamera()
ResetCamera(view)
camera.SetFocalPoint(*camera.GetFocalPoint())
focal = camera.GetFocalPoint()
distance = camera.GetDistance()
camera.SetPosition(focal[0], focal[1] + distance, focal[2])  # from the front (+y), +z up
camera.SetViewUp(0, 0, 1)
camera.Azimuth(args.azimuth)
ResetCamera(view)
progress = []
if not args.stock and not args.connect:  # the representation's progress through the frame
    display.GetClientSideObject().GetActiveRepresentation().AddObserver(
        "ProgressEvent", lambda caller, event: progress.append(caller.GetProgress()))
Render(view)
SaveScreenshot(args.image, view, ImageResolution=[args.size, args.size])
if args.stock:
    print(f"wrote {args.image} (Volume)")
else:
    # What the caster did for the last frame (information properties of the representation).
    display.UpdatePropertyInformation()
    samples = int(display.GetProperty("OctreeRenderedSamples").GetElement(0))
    ranks = int(display.GetProperty("OctreeRenderedRanks").GetElement(0))
    if args.connect:  # the client holds no data: what the server's ranks did stays with them
        print(f"wrote {args.image} (Octree Ray Cast Volume, rendered on the server)")
    else:
        print(f"wrote {args.image} (Octree Ray Cast Volume: {samples} samples on {ranks} rank(s), "
              f"{len(progress)} progress events up to {max(progress, default=0):.2f})")
