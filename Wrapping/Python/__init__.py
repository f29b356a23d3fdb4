# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
"""OctreeRayCast: octree-classified parallel volume ray casting for VTK.

    from octreeraycast import vtkOctreeRayCaster            # the filter: vtkImageData in, RGBA image out
    from octreeraycast import vtkPOctreeRayCaster           # the same on several MPI ranks
    from octreeraycast import vtkOctreeRayCastVolumeMapper  # the volume mapper, for a vtkVolume

vtkPOctreeRayCaster is there when the project was built with MPI (OCTREERAYCAST_USE_MPI).
"""
import importlib.util

import vtkmodules.vtkCommonExecutionModel  # noqa: F401,E402  (the base classes must be loaded first)

from .OctreeRayCastFilters import *  # noqa: F401,F403

if importlib.util.find_spec(".OctreeRayCastParallel", __name__):  # built with MPI
    import vtkmodules.vtkParallelCore  # noqa: F401  (vtkMultiProcessController, the controller's class)
    from .OctreeRayCastParallel import *  # noqa: F401,F403

import vtkmodules.vtkRenderingVolume  # noqa: F401,E402  (the mapper's base class)

from .OctreeRayCastRendering import *  # noqa: F401,F403,E402
