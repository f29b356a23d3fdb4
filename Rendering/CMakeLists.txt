# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
# The volume mapper: vtkOctreeRayCaster behind vtkVolumeMapper, drawn into the window exactly.
vtk_module_add_module(OctreeRayCast::Rendering
  CLASSES vtkOctreeRayCastVolumeMapper)
