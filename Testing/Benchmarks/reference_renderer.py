# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
"""A float64 reference volume renderer for the benchmarks, written with numpy and scipy only.

It shares no code with the caster (nor with VTK's mappers): rays come from vtkCamera's composite
projection matrix, samples are trilinear (scipy.ndimage.map_coordinates, order 1) in float64, the
piecewise-linear transfer function is evaluated exactly (numpy.interp on its nodes), and the emission-
absorption integral is composited with a fine uniform step h: each interval of length l takes opacity
1 - (1 - alpha)^(l / u) at its middle. Rays stop once their transmittance is below 1e-7 (a change of
at most 2.6e-5 of a level of 255).
"""
import numpy as np
from scipy.ndimage import map_coordinates


def camera_rays(camera, width, height):
    """World origin and unit direction of the ray through each pixel centre (row 0 at the bottom)."""
    m = np.array([[camera.GetCompositeProjectionTransformMatrix(width / height, -1, 1).GetElement(r, c)
                   for c in range(4)] for r in range(4)])
    inverse = np.linalg.inv(m)
    i, j = np.meshgrid(np.arange(width), np.arange(height))
    x = (2.0 * (i.ravel() + 0.5) / width - 1.0)
    y = (2.0 * (j.ravel() + 0.5) / height - 1.0)
    ones = np.ones_like(x)
    near = inverse @ np.stack([x, y, -ones, ones])
    far = inverse @ np.stack([x, y, ones, ones])
    near = (near[:3] / near[3]).T
    far = (far[:3] / far[3]).T
    direction = far - near
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    if camera.GetParallelProjection():
        origin = near - camera.GetClippingRange()[0] * direction
    else:
        origin = np.broadcast_to(np.array(camera.GetPosition()), direction.shape).copy()
    return origin, direction


def render(voxels_zyx, spacing, origin, direction_matrix, color_nodes, opacity_nodes, unit_distance,
           camera, width, height, step, cutoff=1e-7, chunk=1 << 16):
    """Premultiplied RGB and opacity per pixel, shape (height, width, 4), float64.

    voxels_zyx: the volume as a (z, y, x) array; spacing, origin, direction_matrix (3x3, row major)
    as in vtkImageData; color_nodes: [(x, r, g, b), ...]; opacity_nodes: [(x, alpha), ...].
    """
    voxels = np.asarray(voxels_zyx, dtype=np.float64)
    index_to_world = np.asarray(direction_matrix, dtype=np.float64).reshape(3, 3) @ np.diag(spacing)
    world_to_index = np.linalg.inv(index_to_world)
    ray_origin, ray_direction = camera_rays(camera, width, height)
    o = (ray_origin - np.asarray(origin)) @ world_to_index.T     # index space (x, y, z)
    d = ray_direction @ world_to_index.T                           # per unit of world length
    upper = np.array(voxels.shape[::-1], dtype=np.float64) - 1.0
    with np.errstate(divide="ignore", invalid="ignore"):
        ta = (0.0 - o) / d
        tb = (upper - o) / d
    inside = (o >= 0.0) & (o <= upper)
    lo = np.where(d == 0, np.where(inside, -np.inf, np.inf), np.minimum(ta, tb))
    hi = np.where(d == 0, np.where(inside, np.inf, -np.inf), np.maximum(ta, tb))
    t0 = np.maximum(lo.max(axis=1), 0.0)
    t1 = hi.min(axis=1)

    cx, cr, cg, cb = (np.array(c, dtype=np.float64) for c in zip(*color_nodes))
    ox, oa = (np.array(c, dtype=np.float64) for c in zip(*opacity_nodes))
    result = np.zeros((width * height, 4))
    hit = np.nonzero(t1 > t0)[0]
    for start in range(0, hit.size, chunk):
        rays = hit[start:start + chunk]
        ro, rd, a, b = o[rays], d[rays], t0[rays], t1[rays]
        C = np.zeros((rays.size, 3))
        T = np.ones(rays.size)
        active = np.arange(rays.size)
        k = 0
        while active.size:
            begin = a[active] + k * step
            length = np.minimum(step, b[active] - begin)
            t = begin + 0.5 * length
            p = ro[active] + t[:, None] * rd[active]
            v = map_coordinates(voxels, [p[:, 2], p[:, 1], p[:, 0]], order=1, mode="nearest")
            alpha = 1.0 - (1.0 - np.clip(np.interp(v, ox, oa), 0.0, 1.0)) ** (length / unit_distance)
            w = T[active] * alpha
            C[active, 0] += w * np.interp(v, cx, cr)
            C[active, 1] += w * np.interp(v, cx, cg)
            C[active, 2] += w * np.interp(v, cx, cb)
            T[active] *= 1.0 - alpha
            k += 1
            keep = (a[active] + k * step < b[active]) & (T[active] > cutoff)
            active = active[keep]
        result[rays, :3] = C
        result[rays, 3] = 1.0 - T
    return result.reshape(height, width, 4)


def errors(image_rgb8, reference):
    """RMSE, PSNR, max abs error (0..255) and shares of values off by more than 1 and 2 levels,
    of an 8-bit RGB image over black against the reference's premultiplied RGB."""
    ref = 255.0 * reference[..., :3]
    diff = np.abs(image_rgb8.astype(np.float64) - ref)
    rmse = float(np.sqrt(np.mean(diff ** 2)))
    return {
        "rmse": rmse,
        "psnr": float("inf") if rmse == 0 else float(20 * np.log10(255.0 / rmse)),
        "max": float(diff.max()),
        "over1": float(np.mean(diff > 1.0)),
        "over2": float(np.mean(diff > 2.0)),
    }
