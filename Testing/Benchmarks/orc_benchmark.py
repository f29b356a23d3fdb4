# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
"""Benchmarks of OctreeRayCast beside VTK's own mappers, and the paper's tables.

Run with the benchmark venv's Python (PyPI vtk for the peers, numpy, scipy, matplotlib), normally
through scripts/benchmark.sh. Writes REPORT_DIR/README.md, plots and results.json.

  orc_benchmark.py --orc-render BUILD/bin/orc-render --data DIR --out REPORT_DIR [--quick]
"""
import argparse
import datetime
import hashlib
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
import vtk
from vtk.util import numpy_support

import reference_renderer

# Transfer functions: colour nodes (x, r, g, b) and opacity nodes (x, alpha), piecewise linear.
TRANSFER_FUNCTIONS = {
    "cthead": {
        "bone": ([(-3024, 0, 0, 0), (-16.4458, 0.729412, 0.254902, 0.301961),
                  (641.385, 0.905882, 0.815686, 0.552941), (3071, 1, 1, 1)],
                 [(-3024, 0), (-16.4458, 0), (641.385, 0.715686), (3071, 0.705882)]),
        "skin-bone": ([(-1024, 0, 0, 0), (-500, 0.55, 0.25, 0.15), (-100, 0.88, 0.66, 0.55),
                       (150, 0.9, 0.7, 0.6), (300, 0.95, 0.9, 0.8), (3071, 1, 1, 1)],
                      [(-1024, 0), (-600, 0), (-400, 0.04), (-100, 0.04), (100, 0), (250, 0),
                       (600, 0.6), (3071, 0.8)]),
    },
    "ctchest": {
        "bone": ([(0, 0, 0, 0), (120, 0.73, 0.25, 0.3), (200, 0.9, 0.82, 0.55), (255, 1, 1, 1)],
                 [(0, 0), (120, 0), (200, 0.7), (255, 0.8)]),
        "skin-bone": ([(0, 0, 0, 0), (15, 0.55, 0.25, 0.15), (60, 0.88, 0.66, 0.55),
                       (140, 0.95, 0.9, 0.8), (255, 1, 1, 1)],
                      [(0, 0), (12, 0), (25, 0.03), (60, 0.03), (100, 0), (140, 0), (200, 0.6),
                       (255, 0.8)]),
    },
}
UNIFORM_ALPHA = 0.002  # the worst case: every sample translucent, nothing skipped or terminated


def log(message):
    print(f"[{time.strftime('%H:%M:%S')}] {message}", file=sys.stderr, flush=True)


def summary(times):
    return {"median": statistics.median(times), "min": min(times), "max": max(times), "n": len(times)}


class Volume:
    def __init__(self, name, path):
        reader = vtk.vtkXMLImageDataReader()
        reader.SetFileName(path)
        reader.Update()
        self.name, self.path = name, path
        self.image = vtk.vtkImageData()
        self.image.DeepCopy(reader.GetOutput())
        nx, ny, nz = self.image.GetDimensions()
        self.voxels = numpy_support.vtk_to_numpy(self.image.GetPointData().GetScalars()).reshape(nz, ny, nx)
        self.spacing = self.image.GetSpacing()
        self.origin = self.image.GetOrigin()
        m = self.image.GetDirectionMatrix()
        self.direction = [m.GetElement(r, c) for r in range(3) for c in range(3)]
        self.voxel = min(abs(s) for s in self.spacing)


SHADING = (0.1, 0.7, 0.2, 10.0)  # vtkVolumeProperty's default ambient, diffuse, specular, power


def vtk_property(tf, unit, shade=False):
    colors, opacities = tf
    ctf = vtk.vtkColorTransferFunction()
    for x, r, g, b in colors:
        ctf.AddRGBPoint(x, r, g, b)
    otf = vtk.vtkPiecewiseFunction()
    for x, a in opacities:
        otf.AddPoint(x, a)
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(ctf)
    prop.SetScalarOpacity(otf)
    prop.SetScalarOpacityUnitDistance(unit)
    prop.SetInterpolationTypeToLinear()  # VTK 9.7 defaults to nearest
    prop.SetShade(1 if shade else 0)
    prop.SetAmbient(SHADING[0])
    prop.SetDiffuse(SHADING[1])
    prop.SetSpecular(SHADING[2])
    prop.SetSpecularPower(SHADING[3])
    return prop


def front_camera(volume, size):
    """Framed as vtkRenderer::ResetCamera frames it, from the front (+y), +z up, a little turned."""
    renderer = vtk.vtkRenderer()
    actor = vtk.vtkVolume()
    mapper = vtk.vtkFixedPointVolumeRayCastMapper()
    mapper.SetInputData(volume.image)
    actor.SetMapper(mapper)
    renderer.AddVolume(actor)
    camera = renderer.GetActiveCamera()
    camera.SetPosition(0, 1, 0)
    camera.SetFocalPoint(0, 0, 0)
    camera.SetViewUp(0, 0, 1)
    renderer.ResetCamera()
    camera.Azimuth(20)
    camera.Elevation(10)
    camera.OrthogonalizeViewUp()
    camera.Zoom(1.3)
    renderer.ResetCameraClippingRange()
    result = vtk.vtkCamera()
    result.DeepCopy(camera)
    near, far = result.GetClippingRange()
    result.SetClippingRange(max(near * 0.1, 1e-3), far * 2.0)
    return result


def camera_arguments(camera):
    args = []
    for flag, value in (("--camera-position", camera.GetPosition()), ("--focal-point", camera.GetFocalPoint()),
                        ("--view-up", camera.GetViewUp())):
        args += [flag] + [repr(v) for v in value]
    return args + ["--view-angle", repr(camera.GetViewAngle())]


def read_png(path):
    reader = vtk.vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    w, h, _ = image.GetDimensions()
    return numpy_support.vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, -1)[..., :3].copy()


EMULATED_CLUSTER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts",
                                "emulated-cluster.sh")


def emulated_cluster_unavailable(error):
    """Why scripts/emulated-cluster.sh cannot run here (it exits 77 with this line), or None."""
    return next((line.split(": ", 1)[1] for line in str(error).splitlines()
                 if "cannot run an emulated cluster here" in line), None)


def skipped_without_cluster(results, study, error):
    """Record `study` as skipped if `error` says the emulated cluster cannot run here; else raise it."""
    reason = emulated_cluster_unavailable(error)
    if not reason:
        raise error
    results[study] = {"skipped": reason}


class Bench:
    def __init__(self, args):
        self.args = args
        self.quick = args.quick
        self.size = 64 if self.quick else args.size
        self.repeats = 2 if self.quick else args.repeats
        self.rounds = 2 if self.quick else args.rounds
        self.threads = args.threads
        self.tmp = tempfile.mkdtemp(prefix="orc-bench-")
        self.cache = os.path.join(args.data, "bench-references")
        os.makedirs(self.cache, exist_ok=True)
        self.results = {"settings": {"image": [self.size, self.size], "repeats": self.repeats, "rounds": self.rounds,
                                     "threads": self.threads, "quick": self.quick}}
        self.volumes = {name: Volume(name, os.path.join(args.data, f"{name}.vti"))
                        for name in ("cthead", "ctchest")}

    # -- this project, through its command line ------------------------------------------------
    def ours(self, volume, tf, camera, step, extra=(), ranks=1, repeats=None, tag="ours", pin=None, prefix=()):
        repeats = self.repeats if repeats is None else repeats
        tf_path = os.path.join(self.tmp, "tf.json")
        colors, opacities = tf
        with open(tf_path, "w") as f:
            json.dump([{"Name": "bench", "ColorSpace": "RGB",
                        "RGBPoints": [v for node in colors for v in node],
                        "Points": [v for x, a in opacities for v in (x, a, 0.5, 0.0)]}], f)
        png, stats = os.path.join(self.tmp, f"{tag}.png"), os.path.join(self.tmp, f"{tag}.json")
        command = [self.args.orc_render, volume.path, png, "--size", str(self.size), str(self.size),
                   "--transfer-function", tf_path, "--unit-distance", repr(volume.voxel),
                   *(["--sample-distance", repr(step)] if step is not None else []),
                   "--repeat", str(repeats), "--stats", stats, *camera_arguments(camera), *extra]
        if ranks > 1 or self.args.mpi_always:
            command = [self.args.mpiexec, "-np", str(ranks), *command]
        if pin is not None:
            command = ["taskset", "-c", pin, *command]
        command = [*prefix, *command]
        result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        if result.returncode != 0:
            raise RuntimeError(f"{' '.join(command)}\n{result.stderr}")
        with open(stats) as f:
            report = json.load(f)
        return read_png(png), report

    # -- VTK's mappers, in this process ----------------------------------------------------------
    def peer(self, kind, volume, tf, camera, step, threads=None, repeats=None, shade=False):
        repeats = self.repeats if repeats is None else repeats
        window = vtk.vtkRenderWindow()
        window.SetOffScreenRendering(1)
        window.SetSize(self.size, self.size)
        renderer = vtk.vtkRenderer()
        renderer.SetBackground(0, 0, 0)
        window.AddRenderer(renderer)
        if kind == "fixedpoint":
            mapper = vtk.vtkFixedPointVolumeRayCastMapper()
            mapper.SetNumberOfThreads(threads or self.threads)
            mapper.SetImageSampleDistance(1.0)
            mapper.SetMinimumImageSampleDistance(1.0)
            mapper.SetMaximumImageSampleDistance(1.0)
            mapper.SetInteractiveSampleDistance(step)
        else:
            mapper = vtk.vtkOpenGLGPUVolumeRayCastMapper()
            mapper.SetUseJittering(0)
        mapper.SetAutoAdjustSampleDistances(0)
        mapper.SetLockSampleDistanceToInputSpacing(0)
        mapper.SetSampleDistance(step)
        mapper.SetInputData(volume.image)
        actor = vtk.vtkVolume()
        actor.SetMapper(mapper)
        actor.SetProperty(vtk_property(tf, volume.voxel, shade))
        renderer.AddVolume(actor)
        renderer.GetActiveCamera().DeepCopy(camera)
        window.Render()  # warm: textures, tables, threads
        times = []
        for _ in range(repeats):
            renderer.GetActiveCamera().Modified()
            start = time.perf_counter()
            window.Render()
            window.WaitForCompletion()
            times.append(time.perf_counter() - start)
        grab = vtk.vtkWindowToImageFilter()
        grab.SetInput(window)
        grab.SetInputBufferTypeToRGB()
        grab.ReadFrontBufferOff()
        grab.Update()
        out = grab.GetOutput()
        w, h, _ = out.GetDimensions()
        image = numpy_support.vtk_to_numpy(out.GetPointData().GetScalars()).reshape(h, w, 3).copy()
        window.Finalize()
        return image, times

    # -- the reference -------------------------------------------------------------------------
    def reference(self, volume, tf, camera, step):
        key = json.dumps([volume.name, tf, camera.GetPosition(), camera.GetFocalPoint(), camera.GetViewUp(),
                          camera.GetViewAngle(), self.size, step, volume.voxel], default=str)
        path = os.path.join(self.cache, hashlib.sha1(key.encode()).hexdigest() + ".npy")
        if os.path.exists(path):
            return np.load(path)
        log(f"  float64 reference for {volume.name} at step {step:.4g} (cached afterwards) ...")
        start = time.perf_counter()
        image = reference_renderer.render(volume.voxels, volume.spacing, volume.origin, volume.direction,
                                          tf[0], tf[1], volume.voxel, camera, self.size, self.size, step)
        log(f"  ... {time.perf_counter() - start:.0f} s")
        np.save(path, image)
        return image

    # -- the studies ----------------------------------------------------------------------------
    def speed_against_error(self):
        fractions = [1.0, 0.5] if self.quick else [2.0, 1.0, 0.5, 0.25, 0.125]
        ref_fraction = 1 / 8 if self.quick else 1 / 32
        rows = []
        references = {}  # all first: the slow part, and no timing runs beside it
        for vname, volume in self.volumes.items():
            camera = front_camera(volume, self.size)
            for tname, tf in TRANSFER_FUNCTIONS[vname].items():
                references[vname, tname] = self.reference(volume, tf, camera, volume.voxel * ref_fraction)
        for vname, volume in self.volumes.items():
            camera = front_camera(volume, self.size)
            for tname, tf in TRANSFER_FUNCTIONS[vname].items():
                reference = references[vname, tname]
                for fraction in fractions:
                    step = volume.voxel * fraction
                    log(f"speed/error: {vname} {tname} step {fraction} voxel")
                    rows += self.same_case_alternated(vname, tname, fraction, volume, tf, camera, step, reference)
                if not self.quick:
                    self.save_image((np.clip(reference[..., :3], 0, 1) * 255 + 0.5).astype(np.uint8),
                                    f"{vname}-{tname}-reference.png")
        self.results["speed_error"] = rows

    def same_case_alternated(self, vname, tname, fraction, volume, tf, camera, step, reference):
        """One case of the speed-against-error study: ours, ours preintegrated, FixedPoint and the GPU
        mapper in turn, for self.rounds rounds of a share of the repeats each, so that every renderer's
        times sample the same minutes of this machine (whose speed drifts by a third between minutes);
        each row's times are all its rounds'."""
        per_round = max(2, -(-self.repeats // self.rounds))
        renderers = ("octreeraycast", "octreeraycast-preintegrated", "fixedpoint", "gpu")
        times = {r: [] for r in renderers}
        colds = {"render_seconds": [], "octree_build_seconds": [], "classification_seconds": []}
        images, reports = {}, {}
        for _ in range(self.rounds):
            for renderer in renderers:
                if renderer.startswith("octreeraycast"):
                    extra = ["--threads", str(self.threads)]
                    if renderer.endswith("preintegrated"):
                        extra.append("--preintegrate")
                    images[renderer], reports[renderer] = self.ours(volume, tf, camera, step, extra, repeats=per_round)
                    times[renderer] += reports[renderer]["repeat_seconds"]
                    if renderer == "octreeraycast":  # each round is a new process: its first render is cold
                        for key in colds:
                            colds[key].append(reports[renderer][key])
                else:
                    images[renderer], seconds = self.peer(renderer, volume, tf, camera, step, repeats=per_round)
                    times[renderer] += seconds
        rows = []
        for renderer in renderers:
            row = {"volume": vname, "tf": tname, "step_voxels": fraction, "renderer": renderer,
                   "time": summary(times[renderer]), "rounds": self.rounds}
            report = reports.get(renderer)
            if report:
                row["samples"] = report["samples"]
                row["samples_classified"] = report.get("samples_classified")
            if renderer == "octreeraycast":
                # The cold render and its set-up, medians over the rounds (one cold render each).
                row.update({"cold_seconds": statistics.median(colds["render_seconds"]),
                            "cold_time": summary(colds["render_seconds"]),
                            "octree_build_seconds": statistics.median(colds["octree_build_seconds"]),
                            "classification_seconds": statistics.median(colds["classification_seconds"]),
                            "instruction_set": report.get("instruction_set", "")})
            row.update(reference_renderer.errors(images[renderer], reference))
            rows.append(row)
            if fraction == 0.5 and renderer != "octreeraycast-preintegrated":
                name = {"octreeraycast": "ours"}.get(renderer, renderer)
                self.save_image(images[renderer], f"{vname}-{tname}-{name}.png")
        return rows

    def ours_float(self, volume, tf, camera, step, extra=()):
        """ours() with the float RGBA result (premultiplied, as the reference), and its report."""
        path = os.path.join(self.tmp, "float.vti")
        _, report = self.ours(volume, tf, camera, step, ["--threads", str(self.threads), "--float-output", path,
                                                         *extra])
        reader = vtk.vtkXMLImageDataReader()
        reader.SetFileName(path)
        reader.Update()
        rgba = numpy_support.vtk_to_numpy(reader.GetOutput().GetPointData().GetArray("RGBA"))
        return rgba.reshape(self.size, self.size, 4).astype(np.float64), report

    def error_bound(self):
        """Rendering to an error bound (--max-error E) against uniform steps, errors of the float RGBA
        (every channel, 0-1 scale) against the float64 reference: the share within E, the count beyond
        2E, and the largest uniform step whose 99.9th percentile and maximum are no larger."""
        errors = [0.1, 0.04] if self.quick else [0.1, 0.04, 0.02, 0.01]
        steps = [1.0, 0.5] if self.quick else [1.0, 0.71, 0.5, 0.35, 0.25, 0.18, 0.125]
        ref_fraction = 1 / 8 if self.quick else 1 / 32
        rows = []
        for vname, volume in self.volumes.items():
            camera = front_camera(volume, self.size)
            for tname, tf in TRANSFER_FUNCTIONS[vname].items():
                reference = self.reference(volume, tf, camera, volume.voxel * ref_fraction)

                def measure(kind, value, image, report):
                    d = np.abs(image - reference)
                    rgb8 = (np.clip(image[..., :3], 0, 1) * 255 + 0.5).astype(np.uint8)  # the PNG over black
                    row = {"volume": vname, "tf": tname, "kind": kind, "value": value,
                           "psnr": reference_renderer.errors(rgb8, reference)["psnr"],
                           "time": summary(report["repeat_seconds"]), "samples": report["samples"],
                           "segments": report["segments"], "rays": report["rays"],
                           "p999": float(np.quantile(d, 0.999)), "max": float(d.max()),
                           "rmse": float(np.sqrt(np.mean(d ** 2)))}
                    if kind == "max_error":
                        row["within"] = float(np.mean(d <= value))
                        row["beyond_2e"] = int(np.sum(d > 2 * value))
                        row["node_step_leaves"] = report.get("node_step_leaves", [])
                    rows.append(row)
                for fraction in steps:
                    log(f"error bound: {vname} {tname} uniform step {fraction} voxel")
                    image, report = self.ours_float(volume, tf, camera, volume.voxel * fraction)
                    measure("step", fraction, image, report)
                for e in errors:
                    log(f"error bound: {vname} {tname} --max-error {e}")
                    image, report = self.ours_float(volume, tf, camera, None, ["--max-error", repr(e)])
                    measure("max_error", e, image, report)
        self.results["error_bound"] = rows

    def leaf_sizes(self):
        leaves = [8, 0] if self.quick else [2, 4, 8, 16, 32, 64, 128, 0]
        rows = []
        for vname, volume in self.volumes.items():
            camera = front_camera(volume, self.size)
            tf = TRANSFER_FUNCTIONS[vname]["bone"]
            for leaf in leaves:
                log(f"leaf size: {vname} K={leaf or 'off'}")
                _, report = self.ours(volume, tf, camera, 0.5 * volume.voxel,
                                      ["--threads", str(self.threads), "--leaf", str(leaf)])
                rows.append({"volume": vname, "leaf": leaf, "time": summary(report["repeat_seconds"]),
                             "samples": report["samples"], "skipped": report["transparent_nodes_skipped"],
                             "octree_build_seconds": report["octree_build_seconds"],
                             "octree_nodes": report["octree_nodes"]})
        self.results["leaf_sizes"] = rows

    def distributed(self, volume_name, ranks, extra, repeats=None):
        # The paper's shared buffer: bricks move by message, so host sharing is off (all ranks are on
        # this one host, where sharing would move none).
        volume = self.volumes[volume_name]
        camera = front_camera(volume, self.size)
        tf = TRANSFER_FUNCTIONS[volume_name]["bone"]
        _, report = self.ours(volume, tf, camera, 0.5 * volume.voxel,
                              ["--threads", "1", "--host-sharing", "off", *extra], ranks=ranks, repeats=repeats,
                              tag=f"mpi{ranks}")
        per = report["per_rank"]
        if ranks == 1:  # one rank has no shared buffer: all of its time is work (one thread: CPU = wall)
            per[0].update(samples=report["samples"], busy_seconds=report["march_seconds"],
                          cpu_seconds=report["march_seconds"], cpu_march_seconds=report["march_seconds"])
        busy = [r["busy_seconds"] for r in per]
        # Work and balance from the last warm frame where there is one (the first also builds and fetches).
        warm = report.get("last_per_rank") or per
        if ranks == 1 and "last_march_seconds" in report:
            warm = [dict(cpu_seconds=report["last_march_seconds"], cpu_march_seconds=report["last_march_seconds"])]
        cpu = [r["cpu_seconds"] for r in warm]
        return {
            "ranks": ranks, "time": summary(report["repeat_seconds"]) if report.get("repeat_seconds") else None,
            "frame_seconds": report.get("repeat_seconds", []),
            "first_render_seconds": report["render_seconds"], "march_seconds": report["march_seconds"],
            "busy_max": max(busy), "busy_mean": statistics.mean(busy), "imbalance": max(busy) / statistics.mean(busy)
            if statistics.mean(busy) > 0 else 1.0,
            "samples_per_rank": [r["samples"] for r in per], "steals": report["steals"],
            "tasks_stolen": report["tasks_stolen"],
            "bytes_received": report["bytes_received"], "bricks_fetched": report["bricks_fetched"],
            "cache_misses": report["cache_misses"], "cache_hits": report["cache_hits"],
            "faulted_tasks": report["faulted_tasks"], "idle_mean": statistics.mean(r["idle_seconds"] for r in per),
            # The distributed issue's work and balance: each rank's loop's CPU time, and its parts.
            "cpu_sum": sum(cpu), "cpu_imbalance": max(cpu) / statistics.mean(cpu) if statistics.mean(cpu) > 0 else 1.0,
            "cpu_warm": "last_per_rank" in report,
            **{f"{part}_sum": sum(r.get(f"cpu_{part}_seconds", 0.0) for r in warm)
               for part in ("march", "planning", "serving", "waiting")},
        }

    def ranks(self):
        # Every rank count in turn, at least 6 times over (the order reversed every other round), so
        # that the counts sample the same minutes of this noisy machine; each count's row is its round
        # of least CPU (the work and balance figures: the machine's slowdowns only add, and a median of
        # three rounds measured the one rank at 87 and at 141 ms in two runs a minute apart), its time
        # over all rounds' warm frames.
        counts = [1, 2] if self.quick else [1, 2, 3, 4, 5, 6, 7, 8]
        rounds = self.rounds if self.quick else max(self.rounds, 6)
        self.results["ranks"] = {}
        for vname in self.volumes:
            runs = {n: [] for n in counts}
            for round_ in range(rounds):
                for n in (counts if round_ % 2 == 0 else counts[::-1]):
                    log(f"ranks: {vname} N={n} (round {round_ + 1} of {rounds})")
                    runs[n].append(self.distributed(vname, n, ["--cache-fraction", "0.2"]))
            rows = []
            for n in counts:
                by_cpu = sorted(runs[n], key=lambda r: r["cpu_sum"])
                row = dict(by_cpu[0])
                row["time"] = summary([t for r in runs[n] for t in r["frame_seconds"]])
                row["rounds"] = len(runs[n])
                row["cpu_sum_rounds"] = [r["cpu_sum"] for r in runs[n]]
                rows.append(row)
            self.results["ranks"][vname] = rows

    def cache_fractions(self):
        fractions = [0.1, 0.5] if self.quick else [0.02, 0.03, 0.06, 0.10, 0.20, 0.30, 0.40, 0.50]
        n = 2 if self.quick else 8
        rows = []
        for fraction in fractions:
            log(f"cache: cthead {fraction:.0%} at {n} ranks")
            rows.append({"fraction": fraction, **self.distributed("cthead", n, ["--cache-fraction", str(fraction),
                                                                                "--brick", "16"], repeats=0)})
        self.results["cache"] = rows
        rows = []
        for leaf in ([8, 0] if self.quick else [2, 4, 8, 16, 32, 64, 128, 0]):
            log(f"leaf vs bytes: ctchest K={leaf or 'off'} at {n} ranks, 10 % cache")
            rows.append({"leaf": leaf, **self.distributed("ctchest", n, ["--cache-fraction", "0.1", "--brick", "16",
                                                                         "--leaf", str(leaf)], repeats=0)})
        self.results["cache_leaf"] = rows

    def orders_and_schedules(self):
        n = 2 if self.quick else 8
        rows = []
        for traversal in ("hilbert", "scanline"):
            log(f"order: {traversal} at {n} ranks")
            rows.append({"traversal": traversal, **self.distributed("cthead", n, [
                "--traversal", traversal, "--cache-fraction", "0.1", "--brick", "16"], repeats=0)})
        self.results["traversal"] = rows
        rows = []
        for schedule in ("contiguous", "interleaved", "stealing", "interleaved-stealing"):
            log(f"schedule: {schedule} at {n} ranks")
            rows.append({"schedule": schedule, **self.distributed("cthead", n, ["--schedule", schedule,
                                                                                 "--cache-fraction", "0.2"])})
        self.results["schedules"] = rows

    def worst_case(self):
        volume = self.volumes["cthead"]
        lo, hi = float(volume.voxels.min()), float(volume.voxels.max())
        tf = ([(lo, 1, 1, 1), (hi, 1, 1, 1)], [(lo, UNIFORM_ALPHA), (hi, UNIFORM_ALPHA)])
        camera = front_camera(volume, self.size)
        step = 0.5 * volume.voxel
        log("worst case: uniform translucent transfer function, 1 thread pinned to core 0, 2 threads, "
            "FixedPoint pinned, in turn")
        # VTK's mapper takes about one sample per step along each ray's chord.
        origin, direction = reference_renderer.camera_rays(camera, self.size, self.size)
        chords = self.chord_lengths(volume, origin, direction)
        estimated = float(np.sum(np.ceil(chords / step)))
        # The three in turn, for self.rounds rounds of a share of the repeats each, as the speed
        # sections do: the machine's speed drifts between minutes, and each ratio is of times taken
        # in the same minutes.
        per_round = max(2, -(-self.repeats // self.rounds))
        one, two, times = [], [], []
        for _ in range(self.rounds):
            _, report = self.ours(volume, tf, camera, step, ["--threads", "1", "--no-early-termination"],
                                  repeats=per_round, pin="0")
            if report["threads"] != 1:
                raise RuntimeError(f"the one-thread worst case ran {report['threads']} threads")
            one += report["repeat_seconds"]
            _, report2 = self.ours(volume, tf, camera, step, ["--threads", "2", "--no-early-termination"],
                                   repeats=per_round)
            two += report2["repeat_seconds"]
            affinity = os.sched_getaffinity(0)
            os.sched_setaffinity(0, {0})  # the peer pinned as well: one thread on one core
            try:
                _, seconds = self.peer("fixedpoint", volume, tf, camera, step, threads=1, repeats=per_round)
            finally:
                os.sched_setaffinity(0, affinity)
            times += seconds
        ours_rate = report["samples"] / statistics.median(one)
        ours_rate2 = report2["samples"] / statistics.median(two)
        self.results["worst_case"] = {
            "ours_samples": report["samples"], "ours_seconds": summary(one), "rounds": self.rounds,
            "ours_samples_per_second": ours_rate, "ours_threads": report["threads"], "pinned": "taskset -c 0",
            "ours_2_threads_seconds": summary(two),
            "ours_2_threads_samples_per_second": ours_rate2,
            "instruction_set": report.get("instruction_set", ""),
            "fixedpoint_seconds": summary(times),
            "fixedpoint_estimated_samples": estimated,
            "fixedpoint_samples_per_second": estimated / statistics.median(times),
        }

    @staticmethod
    def chord_lengths(volume, origin, direction):
        m = np.asarray(volume.direction).reshape(3, 3) @ np.diag(volume.spacing)
        inv = np.linalg.inv(m)
        o = (origin - np.asarray(volume.origin)) @ inv.T
        d = direction @ inv.T
        upper = np.array(volume.voxels.shape[::-1], float) - 1
        with np.errstate(divide="ignore", invalid="ignore"):
            ta, tb = (0 - o) / d, (upper - o) / d
        t0 = np.maximum(np.nan_to_num(np.minimum(ta, tb), nan=-np.inf).max(axis=1), 0)
        t1 = np.nan_to_num(np.maximum(ta, tb), nan=np.inf).min(axis=1)
        return np.maximum(t1 - t0, 0)

    def save_image(self, rgb, name):
        h, w, _ = rgb.shape
        image = vtk.vtkImageData()
        image.SetDimensions(w, h, 1)
        image.GetPointData().SetScalars(numpy_support.numpy_to_vtk(np.ascontiguousarray(rgb).reshape(-1, 3), deep=1))
        writer = vtk.vtkPNGWriter()
        writer.SetFileName(os.path.join(self.args.out, "images", name))
        writer.SetInputData(image)
        writer.Write()

    def shading(self):
        """Shaded against flat, for this caster and both peers, each with VTK's default coefficients."""
        lighting = ["--shade", "--ambient", str(SHADING[0]), "--diffuse", str(SHADING[1]),
                    "--specular", str(SHADING[2]), "--specular-power", str(SHADING[3])]
        fractions = [0.5] if self.quick else [1.0, 0.5]
        rows = []
        for vname, volume in self.volumes.items():
            camera = front_camera(volume, self.size)
            tf = TRANSFER_FUNCTIONS[vname]["bone"]
            for fraction in fractions:
                step = volume.voxel * fraction
                row = {"volume": vname, "tf": "bone", "step_voxels": fraction}
                for shade in (False, True):
                    log(f"shading: {vname} step {fraction} voxel, shade {shade}")
                    image, report = self.ours(volume, tf, camera, step,
                                              ["--threads", str(self.threads), *(lighting if shade else [])])
                    row[f"ours_{'shaded' if shade else 'flat'}"] = summary(report["repeat_seconds"])
                    if shade and fraction == 0.5:
                        self.save_image(image, f"{vname}-bone-shaded-ours.png")
                    for kind in ("fixedpoint", "gpu"):
                        image, times = self.peer(kind, volume, tf, camera, step, shade=shade)
                        row[f"{kind}_{'shaded' if shade else 'flat'}"] = summary(times)
                        if shade and fraction == 0.5:
                            self.save_image(image, f"{vname}-bone-shaded-{kind}.png")
                rows.append(row)
        self.results["shading"] = rows

    def network(self):
        # The emulated cluster (scripts/emulated-cluster.sh): 2 ranks of one thread over Open MPI's TCP
        # transport on a loopback limited to 1 Gbit/s and 100 Mbit/s, beside the same over shared memory
        # and 1 rank of 2 threads, with caches of 20 % (the default) and 50 % of the volume; host sharing
        # off (bricks must move), but for one row over shared memory with it on (none moves).
        volume = self.volumes["cthead"]
        camera = front_camera(volume, self.size)
        tf = TRANSFER_FUNCTIONS["cthead"]["bone"]
        step = 0.5 * volume.voxel
        # Each row and its own 1 x 2 take turns, self.rounds rounds over (the order flipped every other
        # round), so that both sample the same minutes of this noisy machine (a single 1 x 2 run beside
        # each row read 42 to 74 ms from one run to the next).
        rounds = 1 if self.quick else self.rounds
        per_round = max(2, -(-self.repeats // rounds))
        def one_rank_two_threads(repeats=None):
            _, report = self.ours(volume, tf, camera, step, ["--threads", "2"], pin="0,1", repeats=repeats)
            return report
        alone = one_rank_two_threads()
        references = [alone["repeat_seconds"]]
        rows = []
        links = [("100mbit", 0.5)] if self.quick else [
            (link, cache) for link in ("shared memory", "1gbit", "100mbit") for cache in (0.2, 0.5)] + [
            ("shared memory, host sharing on", 0.2)]
        for link, cache in links:
            log(f"network: cthead, 2 ranks over {link}, cache {cache:.0%}")
            prefix = () if link.startswith("shared memory") else (EMULATED_CLUSTER, link)
            sharing = "on" if link.endswith("host sharing on") else "off"
            reports, reference = [], []
            for round_ in range(rounds):
                for ranks_first in ((True, False) if round_ % 2 == 0 else (False, True)):
                    if not ranks_first:
                        reference += one_rank_two_threads(per_round)["repeat_seconds"]
                        continue
                    try:
                        _, report = self.ours(volume, tf, camera, step,
                                              ["--threads", "1", "--cache-fraction", str(cache),
                                               "--host-sharing", sharing],
                                              ranks=2, tag="net", prefix=prefix, repeats=per_round)
                    except RuntimeError as error:
                        skipped_without_cluster(self.results, "network", error)
                        return
                    reports.append(report)
            references.append(reference)
            every = lambda key: [x for r in reports for x in r[key]]
            rows.append({"link": link, "cache": cache, "rounds": rounds,
                         "first_render_seconds": statistics.median(r["render_seconds"] for r in reports),
                         "time": summary(every("repeat_seconds")),
                         "bytes_received": statistics.median(r["bytes_received"] for r in reports),
                         "one_rank_two_threads": summary(reference),
                         "warm_bytes_received": statistics.median(every("repeat_bytes_received")),
                         "warm_cache_hits": statistics.median(every("repeat_cache_hits")),
                         "warm_cache_misses": statistics.median(every("repeat_cache_misses"))})
        self.results["network"] = {"one_rank_two_threads": summary([t for r in references for t in r]),
                                   "one_rank_first_render_seconds": alone["render_seconds"], "rows": rows}

    def network_tables(self):
        # The paper's Tables 2-4 over the emulated cluster, where a brick's move costs real time: rank
        # counts over 1 Gbit/s with the default cache (Tables 2 and 3), then cache sizes at 4 ranks over
        # 100 Mbit/s (Table 4). The CT head, bone, step 1/2 voxel, one thread a rank, host sharing off.
        volume = self.volumes["cthead"]
        camera = front_camera(volume, self.size)
        tf = TRANSFER_FUNCTIONS["cthead"]["bone"]
        step = 0.5 * volume.voxel
        def row(ranks, link, cache):
            log(f"network tables: cthead, {ranks} rank(s) over {link}, cache {cache:.0%}")
            extra = ["--threads", "1", "--cache-fraction", str(cache), "--host-sharing", "off"]
            _, report = self.ours(volume, tf, camera, step, extra, ranks=ranks, repeats=3, tag="nettables",
                                  prefix=(EMULATED_CLUSTER, link) if ranks > 1 else ())
            return {"ranks": ranks, "link": link, "cache": cache, "first_render_seconds": report["render_seconds"],
                    "time": summary(report["repeat_seconds"]), "bytes_received": report["bytes_received"],
                    "warm_bytes_received": statistics.median(report["repeat_bytes_received"])
                    if ranks > 1 else 0.0}
        try:
            ranks = [row(n, "1gbit", 0.2) for n in ([1, 2] if self.quick else [1, 2, 4, 8])]
            caches = [row(4 if not self.quick else 2, "100mbit", c)
                      for c in ([0.1] if self.quick else [0.02, 0.05, 0.1, 0.2, 0.5])]
        except RuntimeError as error:
            skipped_without_cluster(self.results, "network_tables", error)
            return
        self.results["network_tables"] = {"ranks": ranks, "cache": caches,
                                          "volume_bytes": int(volume.voxels.nbytes)}

    def camera_path(self):
        # The distributed issue's camera path: 36 frames of 10 degrees azimuth on 4 ranks, what each
        # warm frame moves against the first (cold) one, by cache size and schedule.
        volume = self.volumes["cthead"]
        camera = front_camera(volume, self.size)
        tf = TRANSFER_FUNCTIONS["cthead"]["bone"]
        frames, degrees = (4, 10.0) if self.quick else (36, 10.0)
        rows = []
        for schedule, cache in ([("interleaved-stealing", 0.5)] if self.quick else
                                [("interleaved-stealing", 0.2), ("interleaved-stealing", 0.5), ("stealing", 0.2),
                                 ("stealing", 0.5)]):
            log(f"camera path: cthead, 4 ranks, {frames} frames of {degrees} degrees, {schedule}, cache {cache:.0%}")
            _, report = self.ours(volume, tf, camera, 0.5 * volume.voxel,
                                  ["--threads", "1", "--cache-fraction", str(cache), "--schedule", schedule,
                                   "--host-sharing", "off", "--orbit", str(frames - 1), str(degrees)], ranks=4,
                                  repeats=0, tag="path")
            warm = report["orbit_bytes_received"]
            hits, misses = sum(report["orbit_cache_hits"]), sum(report["orbit_cache_misses"])
            rows.append({"schedule": schedule, "cache": cache, "frames": frames, "degrees": degrees,
                         "first_bytes": report["bytes_received"], "warm_bytes_median": statistics.median(warm),
                         "warm_bytes_max": max(warm), "warm_hit_rate": hits / (hits + misses) if hits + misses else 1.0,
                         "first_seconds": report["render_seconds"], "warm": summary(report["orbit_seconds"])})
        self.results["camera_path"] = rows

    def memory(self):
        # The distributed issue's memory target: at 4 ranks on a 113 MB volume with a 10 % cache, each
        # rank's peak resident memory at most its baseline (MPI started, nothing read) + 1.5 x its
        # quarter of the volume + the cache + 24 MB. No package ships a volume that large: the CT head
        # upsampled 2x (trilinear, vtkImageResample) to 511 x 511 x 215 int16 is, and is called so.
        source = self.volumes["cthead"]
        path = os.path.join(self.tmp, "cthead-upsampled-2x.vti")
        resample = vtk.vtkImageResample()
        resample.SetInputData(source.image)
        resample.SetDimensionality(3)
        resample.SetMagnificationFactors(2.0, 2.0, 2.0)
        resample.SetInterpolationModeToLinear()
        writer = vtk.vtkXMLImageDataWriter()
        writer.SetFileName(path)
        writer.SetInputConnection(resample.GetOutputPort())
        writer.SetCompressorTypeToNone()  # read in pieces without a whole-file inflate
        writer.Write()
        upsampled = resample.GetOutput()
        volume_bytes = upsampled.GetNumberOfPoints() * upsampled.GetScalarSize()
        volume = Volume("cthead-upsampled-2x", path)
        camera = front_camera(volume, self.size)
        tf = TRANSFER_FUNCTIONS["cthead"]["bone"]
        del volume.voxels, volume.image  # this process's copy is not measured, but need not stay
        ranks, cache = 4, 0.1
        rows = []
        for label, count, extra in (("1 rank", 1, []),
                                    ("4 ranks, host sharing off", ranks,
                                     ["--cache-fraction", str(cache), "--host-sharing", "off"]),
                                    ("4 ranks, host sharing on", ranks, ["--cache-fraction", str(cache)])):
            log(f"memory: cthead upsampled 2x, {label}")
            _, report = self.ours(volume, tf, camera, 0.5 * volume.voxel, ["--threads", "1", *extra],
                                  ranks=count, repeats=2, tag="memory")
            per_rank = report.get("last_per_rank", []) if count > 1 else [
                {"rank": 0, "peak_resident_bytes": report["peak_resident_bytes"], "own_brick_bytes": 0,
                 "peak_cache_bytes": 0, "proportional_resident_bytes": report.get("proportional_resident_bytes")}]
            for row in per_rank:
                row["baseline_resident_bytes"] = (row.get("baseline_resident_bytes") if count > 1
                                                  else report["baseline_resident_bytes"])
            rows.append({"label": label, "ranks": count, "cache_budget_bytes": report.get("cache_budget_bytes", 0),
                         "per_rank": [{k: r.get(k) for k in ("rank", "baseline_resident_bytes", "peak_resident_bytes",
                                                             "own_brick_bytes", "peak_cache_bytes",
                                                             "proportional_resident_bytes")} for r in per_rank]})
        os.remove(path)
        self.results["memory"] = {"volume": "cthead upsampled 2x", "dimensions": list(upsampled.GetDimensions()),
                                  "volume_bytes": volume_bytes, "ranks": ranks, "cache_fraction": cache, "rows": rows}

    def paraview(self):
        # ParaView's own parallel Volume representation as a peer (the distributed issue): pvbatch on 1
        # and 2 ranks (sort-last: each rank renders its piece, IceT composites), beside this plugin's
        # representation there and orc-render, on the same volume, transfer function, camera path and
        # image size. Every frame turns the camera, so that every frame is rendered anew; 2 cores in
        # all (1 rank of 2 threads, or 2 ranks of 1).
        here = os.path.dirname(os.path.abspath(__file__))
        plugin = self.args.plugin or os.path.join(here, "..", "..", "build-paraview", "lib", "paraview-plugins",
                                                  "OctreeRayCast", "OctreeRayCast.so")
        pythonpath = os.path.join(self.args.data, "python3-paraview", "usr", "lib", "python3", "dist-packages")
        pvbatch = shutil.which("pvbatch")
        if not (pvbatch and os.path.exists(plugin) and os.path.isdir(pythonpath) and shutil.which("xvfb-run")):
            self.results["paraview"] = {"skipped": "pvbatch, the plugin tree or xvfb-run is missing "
                                                   "(scripts/setup.sh --paraview)"}
            return
        frames, degrees = (2, 2.0) if self.quick else (9, 2.0)
        tf_path = os.path.join(self.tmp, "tf-paraview.json")
        rows = []
        for vname in ("cthead",) if self.quick else ("cthead", "ctchest"):
            volume = self.volumes[vname]
            camera = front_camera(volume, self.size)
            tf = TRANSFER_FUNCTIONS[vname]["bone"]
            colors, opacities = tf
            with open(tf_path, "w") as f:
                json.dump([{"RGBPoints": [v for node in colors for v in node],
                            "Points": [v for x, a in opacities for v in (x, a, 0.5, 0.0)]}], f)
            view = [*camera.GetPosition(), *camera.GetFocalPoint(), *camera.GetViewUp(), camera.GetViewAngle()]
            for ranks in (1, 2):
                threads = 2 // ranks
                for representation in ("Volume", "Octree Ray Cast Volume"):
                    log(f"paraview: {vname}, pvbatch on {ranks} rank(s), {representation}")
                    out = os.path.join(self.tmp, "pvbatch-frames.json")
                    command = [pvbatch, os.path.join(here, "pvbatch_frames.py"), plugin, volume.path, tf_path, out,
                               "--representation", representation, "--size", str(self.size), "--frames",
                               str(frames), "--degrees", str(degrees), "--unit-distance", repr(volume.voxel),
                               "--camera", *[repr(v) for v in view]]
                    if ranks > 1:
                        command = [self.args.mpiexec, "-np", str(ranks), "--bind-to", "core", *command]
                    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
                    env.update(PYTHONPATH=pythonpath, LP_NUM_THREADS=str(threads), VTK_SMP_MAX_THREADS=str(threads))
                    result = subprocess.run(["xvfb-run", "-a", "-s", "-noreset -screen 0 1280x800x24", *command],
                                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
                    if result.returncode != 0:
                        raise RuntimeError(f"{' '.join(command)}\n{result.stdout}\n{result.stderr}")
                    with open(out) as f:
                        seconds = json.load(f)["seconds"]
                    rows.append({"volume": vname, "renderer": f"pvbatch, {representation}", "ranks": ranks,
                                 "threads": threads, "first_seconds": seconds[0], "warm": summary(seconds[1:])})
                log(f"paraview: {vname}, orc-render on {ranks} rank(s)")
                _, report = self.ours(volume, tf, camera, None,
                                      ["--threads", str(threads), "--orbit", str(frames - 1), str(degrees)],
                                      ranks=ranks, repeats=0, tag="pv-orc", pin="0,1" if ranks == 1 else None)
                rows.append({"volume": vname, "renderer": "orc-render", "ranks": ranks, "threads": threads,
                             "first_seconds": report["render_seconds"], "warm": summary(report["orbit_seconds"])})
        self.results["paraview"] = {"frames": frames, "degrees": degrees, "tf": "bone", "rows": rows}

    STUDIES = ("speed_against_error", "error_bound", "leaf_sizes", "ranks", "cache_fractions", "orders_and_schedules",
               "worst_case", "shading", "network", "network_tables", "camera_path", "memory", "paraview")

    def run(self):
        os.makedirs(os.path.join(self.args.out, "images"), exist_ok=True)
        started = time.time()
        studies = self.args.studies.split(",") if self.args.studies else self.STUDIES
        previous = os.path.join(self.args.out, "results.json")
        if self.args.studies and os.path.exists(previous):
            # Re-run only some studies: keep the others' results from the last full run.
            with open(previous) as f:
                kept = json.load(f)
            kept.update({k: v for k, v in self.results.items() if k != "settings"})
            self.results = kept
            facts = machine_facts(self.args)
            self.results["rerun"] = [r for r in self.results.get("rerun", []) if not set(r["studies"]) <= set(studies)]
            # The machine too: one kind of machine here is an Intel Xeon (AVX-512) one session and an AMD
            # EPYC (AVX2) the next, and a re-run's sections compare only with sections of the same CPU.
            self.results["rerun"].append({"studies": studies, "date": facts["date"], "git": facts["git"],
                                          "cpu": facts["cpu"]})
        baseline = self.args.baseline or previous
        if os.path.exists(baseline) and "speed_against_error" in studies:
            # The accuracy target compares PSNR with an earlier run: the one before this one, or the
            # results.json given with --baseline (its git is in "machine").
            with open(baseline) as f:
                before = json.load(f)
            if "speed_error" in before:
                self.results["speed_error_before"] = {
                    "git": before.get("machine", {}).get("git", ""),
                    "rows": [{k: r[k] for k in ("volume", "tf", "step_voxels", "renderer", "psnr")}
                             for r in before["speed_error"]]}
        for name in studies:
            getattr(self, name)()
        if not self.args.studies:
            self.results["machine"] = machine_facts(self.args)
            self.results["seconds"] = time.time() - started
        with open(os.path.join(self.args.out, "results.json"), "w") as f:
            json.dump(self.results, f, indent=1)
        import report
        report.write(self.results, self.args.out)
        log(f"wrote {os.path.join(self.args.out, 'README.md')} in {time.time() - started:.0f} s")  # this run's


def machine_facts(args):
    def run(*command):
        try:
            return subprocess.run(command, capture_output=True, text=True).stdout.strip()
        except OSError:
            return "unknown"
    cpu = next((line.split(":", 1)[1].strip() for line in run("lscpu").splitlines()
                if line.startswith("Model name")), platform.processor())
    return {
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "cpu": cpu, "cores": os.cpu_count(), "kernel": platform.release(),
        "peer_vtk": vtk.vtkVersion.GetVTKVersion(),
        "debian_vtk": run("dpkg-query", "-W", "-f=${Version}", "libvtk9-dev"),
        "open_mpi": run(args.mpiexec, "--version").splitlines()[0] if args.mpiexec else "",
        "opengl": "Mesa llvmpipe (EGL, off screen)",
        "git": run("git", "-C", os.path.dirname(os.path.abspath(__file__)), "rev-parse", "--short", "HEAD"),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--orc-render", required=True)
    parser.add_argument("--mpiexec", default="mpiexec")
    parser.add_argument("--data", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--rounds", type=int, default=3,
                        help="the speed-against-error study runs each case's renderers in turn this many "
                             "times, with a share of the repeats each (at least 2)")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--quick", action="store_true", help="a tiny run that proves the harness works")
    parser.add_argument("--baseline", help="results.json of an earlier run to compare PSNR with "
                        "(default: the report folder's previous results.json)")
    parser.add_argument("--studies", help="comma-separated studies to re-run, keeping the others' "
                        f"results from OUT/results.json: {', '.join(Bench.STUDIES)}")
    parser.add_argument("--mpi-always", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--plugin", help="the ParaView plugin (default: build-paraview's) for the paraview study")
    Bench(parser.parse_args()).run()


if __name__ == "__main__":
    main()
