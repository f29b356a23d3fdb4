# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
"""OctreeRayCast: octree-classified parallel volume ray casting for VTK.

    from octreeraycast import vtkOctreeRayCaster            # the filter: vtkImageData in, RGBA image out
    from octreeraycast import vtkOctreeRayCastVolumeMapper  # the volume mapper, for a vtkVolume
"""
import vtkmodules.vtkCommonExecutionModel  # noqa: F401  (the base classes must be loaded first)

from .OctreeRayCastFilters import *  # noqa: F401,F403

import vtkmodules.vtkRenderingVolume  # noqa: F401,E402  (the mapper's base class)

from .OctreeRayCastRendering import *  # noqa: F401,F403,E402
