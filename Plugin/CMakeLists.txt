# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
# The ParaView plugin: the same OctreeRayCast::Filters and ::Rendering modules, built against
# ParaView's own VTK, with the server-manager XML that makes vtkOctreeRayCaster the filter
# "Octree Ray Cast" (and, in pvpython, vtkOctreeRayCastVolumeMapper available to VTK code).
paraview_add_plugin(OctreeRayCast
  VERSION "${PROJECT_VERSION}"
  MODULES OctreeRayCast::Filters OctreeRayCast::Rendering
  MODULE_FILES "${PROJECT_SOURCE_DIR}/Filters/vtk.module" "${PROJECT_SOURCE_DIR}/Rendering/vtk.module"
  SERVER_MANAGER_XML OctreeRayCast.xml
  XML_DOCUMENTATION OFF)
