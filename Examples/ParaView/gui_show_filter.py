# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
"""Run inside the ParaView GUI (paraview --script=THIS --exit): load the plugin, apply "Octree Ray
Cast" to a volume, show the rendered image in the render view and save a screenshot.

The plugin, the volume and the outputs come from the environment: ORC_PLUGIN, ORC_VOLUME,
ORC_SCREENSHOT, and ORC_REPORT (a JSON file the test reads).
"""
import json
import os

from paraview import servermanager
from paraview.simple import (GetActiveViewOrCreate, LoadPlugin, Render, ResetCamera, SaveScreenshot, Show,
                             XMLImageDataReader)

report = {"plugin_loaded": False}
try:
    LoadPlugin(os.environ["ORC_PLUGIN"], remote=False, ns=globals())
    prototype = servermanager.ProxyManager().GetPrototypeProxy("filters", "OctreeRayCast")
    report["plugin_loaded"] = prototype is not None
    report["label"] = prototype.GetXMLLabel() if prototype else None

    reader = XMLImageDataReader(FileName=[os.environ["ORC_VOLUME"]])
    caster = OctreeRayCast(Input=reader)  # noqa: F821  (defined by the plugin)
    caster.Scalars = ["POINTS", reader.PointData.keys()[0]]
    caster.ImageSize = [400, 400]
    caster.RGBPoints = [-3024, 0, 0, 0, -16.4458, 0.729412, 0.254902, 0.301961,
                        641.385, 0.905882, 0.815686, 0.552941, 3071, 1, 1, 1]
    caster.ScalarOpacityPoints = [-3024, 0, -16.4458, 0, 641.385, 0.715686, 3071, 0.705882]
    caster.UpdatePipeline()
    info = caster.GetDataInformation()
    report["dimensions"] = list(info.GetExtent())
    report["points"] = info.GetNumberOfPoints()

    view = GetActiveViewOrCreate("RenderView")
    display = Show(caster, view)
    display.Representation = "Slice"
    display.MapScalars = 0  # the image's own RGBA colours
    view.InteractionMode = "2D"
    view.OrientationAxesVisibility = 0
    ResetCamera(view)
    Render(view)
    SaveScreenshot(os.environ["ORC_SCREENSHOT"], view, ImageResolution=[600, 600])
    report["screenshot"] = os.environ["ORC_SCREENSHOT"]
except Exception as error:  # reported to the test, which fails on it
    report["error"] = repr(error)
with open(os.environ["ORC_REPORT"], "w") as f:
    json.dump(report, f)
