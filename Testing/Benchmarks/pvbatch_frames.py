# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
"""Time frames of a volume in a ParaView render view, under pvbatch (the benchmark's ParaView peer).

    [mpirun -np N] pvbatch pvbatch_frames.py PLUGIN.so VOLUME.vti TF.json OUT.json \\
        --representation "Volume"|"Octree Ray Cast Volume" --size S --frames F --degrees D \\
        --unit-distance U --camera PX PY PZ FX FY FZ UX UY UZ ANGLE

The volume is shown with the given representation (ParaView's own "Volume": its smart volume mapper,
and on several ranks each rank's piece composited sort-last by IceT; or this plugin's), with the
transfer function of TF.json (a ParaView colour-map preset: RGBPoints and opacity Points) and the
camera given. Frame 0 is the first (it reads and builds); each later frame turns the camera D degrees
about the view up, so that every frame is rendered anew. Rank 0 writes the frames' wall times, as
measured around Render(), to OUT.json.
"""
import argparse
import json
import time

from paraview.simple import (ColorBy, CreateView, GetColorTransferFunction, GetOpacityTransferFunction,
                             LoadPlugin, Render, Show, XMLImageDataReader)

parser = argparse.ArgumentParser()
parser.add_argument("plugin")
parser.add_argument("volume")
parser.add_argument("transfer_function")
parser.add_argument("out")
parser.add_argument("--representation", default="Volume")
parser.add_argument("--size", type=int, default=512)
parser.add_argument("--frames", type=int, default=8)
parser.add_argument("--degrees", type=float, default=1.0)
parser.add_argument("--unit-distance", type=float, default=1.0)
parser.add_argument("--camera", type=float, nargs=10, required=True)
args = parser.parse_args()
LoadPlugin(args.plugin, remote=False, ns=globals())

with open(args.transfer_function) as f:
    preset = json.load(f)[0]
reader = XMLImageDataReader(FileName=[args.volume])
reader.UpdatePipeline()
name = reader.PointData.keys()[0]
view = CreateView("RenderView")
view.ViewSize = [args.size, args.size]
view.OrientationAxesVisibility = 0
view.UseFXAA = 0
view.Background = [0, 0, 0]
try:
    view.UseColorPaletteForBackground = 0
except AttributeError:
    pass
display = Show(reader, view)
ColorBy(display, ("POINTS", name))
display.SetRepresentationType(args.representation)
colors = GetColorTransferFunction(name)
colors.ColorSpace = "RGB"
colors.RGBPoints = preset["RGBPoints"]
opacity = GetOpacityTransferFunction(name)
opacity.Points = preset["Points"]
display.ScalarOpacityUnitDistance = args.unit_distance
camera = view.GetActiveCamera()
camera.SetPosition(*args.camera[0:3])
camera.SetFocalPoint(*args.camera[3:6])
camera.SetViewUp(*args.camera[6:9])
camera.SetViewAngle(args.camera[9])
view.CameraParallelProjection = 0

seconds = []
for frame in range(args.frames):
    if frame:
        camera.Azimuth(args.degrees)
    start = time.perf_counter()
    Render(view)
    seconds.append(time.perf_counter() - start)
with open(args.out, "w") as f:
    json.dump({"representation": args.representation, "frames": args.frames, "degrees": args.degrees,
               "size": args.size, "seconds": seconds}, f)
