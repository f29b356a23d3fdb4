# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
# ParaView's volume representation with the octree ray caster's mapper (plugin tree only).
vtk_module_add_module(OctreeRayCast::Representation
  CLASSES vtkOctreeRayCastVolumeRepresentation)
