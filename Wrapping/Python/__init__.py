"""OctreeRayCast: octree-classified parallel volume ray casting for VTK.

    from octreeraycast import vtkOctreeRayCaster
"""
import vtkmodules.vtkCommonExecutionModel  # noqa: F401  (the base classes must be loaded first)

from .OctreeRayCastFilters import *  # noqa: F401,F403
