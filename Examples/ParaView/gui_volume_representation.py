# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
"""Run inside the ParaView GUI (paraview --script=THIS [--exit]): load the plugin, open a volume, show
it as the representation "Octree Ray Cast Volume" with the CT-bone colour map, turn the camera by 30
degrees, then switch the colour map to a preset; a screenshot of the view after each step. Last, a
slow frame (fine samples) whose progress, as the session's progress handler hands it to the GUI's
progress bar, is recorded.

The plugin, the volume and the outputs come from the environment: ORC_PLUGIN, ORC_VOLUME,
ORC_SCREENSHOTS (a prefix: PREFIX-shown.png, PREFIX-turned.png, PREFIX-preset.png) and ORC_REPORT (a
JSON file the test reads).
"""
import json
import os

from paraview import servermanager
from paraview.simple import (ColorBy, GetActiveViewOrCreate, GetColorTransferFunction,
                             GetOpacityTransferFunction, LoadPlugin, Render, ResetCamera, SaveScreenshot,
                             Show, XMLImageDataReader)

report = {"screenshots": []}
try:
    LoadPlugin(os.environ["ORC_PLUGIN"], remote=False, ns=globals())
    reader = XMLImageDataReader(FileName=[os.environ["ORC_VOLUME"]])
    reader.UpdatePipeline()
    name = reader.PointData.keys()[0]
    view = GetActiveViewOrCreate("RenderView")
    view.OrientationAxesVisibility = 0
    view.UseFXAA = 0
    display = Show(reader, view)
    ColorBy(display, ("POINTS", name))
    display.SetRepresentationType("Octree Ray Cast Volume")
    report["representation"] = display.GetProperty("Representation").GetElement(0)
    colors = GetColorTransferFunction(name)
    colors.RGBPoints = [-3024, 0, 0, 0, -16.4458, 0.729412, 0.254902, 0.301961,
                        641.385, 0.905882, 0.815686, 0.552941, 3071, 1, 1, 1]  # ct-bone
    opacity = GetOpacityTransferFunction(name)
    opacity.Points = [-3024, 0, 0.5, 0, -16.4458, 0, 0.5, 0, 641.385, 0.715686, 0.5, 0, 3071, 0.705882, 0.5, 0]
    camera = view.GetActiveCamera()
    ResetCamera(view)
    focal, distance = camera.GetFocalPoint(), camera.GetDistance()
    camera.SetPosition(focal[0], focal[1] + distance, focal[2])  # the face, +z up
    camera.SetViewUp(0, 0, 1)
    ResetCamera(view)

    def shot(step):
        Render(view)
        path = f"{os.environ['ORC_SCREENSHOTS']}-{step}.png"
        SaveScreenshot(path, view, ImageResolution=[500, 500])
        report["screenshots"].append(path)

    shot("shown")
    camera.Azimuth(30)  # as a drag of the mouse would
    shot("turned")
    colors.ApplyPreset("Cool to Warm", True)  # the Color Map Editor's preset list
    shot("preset")
    display.UpdatePropertyInformation()
    report["samples"] = float(display.GetProperty("OctreeRenderedSamples").GetElement(0))

    # The progress bar: pqProgressManager shows what the session's progress handler reports, which
    # it passes on at most every ProgressInterval (0.1 s in the GUI). A frame of fine samples takes
    # longer than that, so its progress must come through, under the representation's text.
    handler = servermanager.ActiveConnection.Session.GetProgressHandler()
    report["progress_interval"] = handler.GetProgressInterval()
    progress = []
    tag = handler.AddObserver(
        "ProgressEvent", lambda h, event: progress.append([h.GetLastProgressText(), h.GetLastProgress()]))
    display.OctreeSampleDistance = 0.02
    camera.Azimuth(10)
    Render(view)
    handler.RemoveObserver(tag)
    report["progress"] = progress
except Exception as error:  # reported to the test, which fails on it
    report["error"] = repr(error)
with open(os.environ["ORC_REPORT"], "w") as f:
    json.dump(report, f)
