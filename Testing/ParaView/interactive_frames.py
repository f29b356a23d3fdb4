# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
"""pvbatch: the representation "Octree Ray Cast Volume" renders coarser frames while the view is
interactive (ParaView asks for 5 frames a second then, and 0.002 for a still frame), and full ones
again when it is still. Prints one JSON line: the samples of a still, an interactive and a still
frame at the same camera.

    pvbatch interactive_frames.py PLUGIN.so IN.vti
"""
import json
import sys

from paraview.simple import (ColorBy, CreateView, GetOpacityTransferFunction, LoadPlugin,
                             ResetCamera, Show, XMLImageDataReader)

plugin, volume = sys.argv[1:3]
LoadPlugin(plugin, remote=False, ns=globals())
reader = XMLImageDataReader(FileName=[volume])
reader.UpdatePipeline()
name = reader.PointData.keys()[0]
view = CreateView("RenderView")
view.ViewSize = [600, 600]
display = Show(reader, view)
ColorBy(display, ("POINTS", name))
display.SetRepresentationType("Octree Ray Cast Volume")
# A still frame far over the 0.2 s an interactive one is given, on any machine of this kind (one
# at the default step took about that on a fast one, which then barely needed fewer rays).
display.OctreeSampleDistance = 0.1
display.OctreeEarlyRayTermination = 0
GetOpacityTransferFunction(name).Points = [-3024, 0, 0.5, 0, -16.4458, 0, 0.5, 0,
                                           641.385, 0.715686, 0.5, 0, 3071, 0.705882, 0.5, 0]
ResetCamera(view)
view.GetActiveCamera().Azimuth(10)


def samples():
    display.UpdatePropertyInformation()
    return display.GetProperty("OctreeRenderedSamples").GetElement(0)


view.StillRender()
still = samples()
view.InteractiveRender()  # what a drag of the mouse renders
interactive = samples()
view.StillRender()        # what the release renders
print(json.dumps({"still": still, "interactive": interactive, "still_again": samples()}))
