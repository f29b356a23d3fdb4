# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
# The ParaView plugin: the same OctreeRayCast::Filters, ::Parallel and ::Rendering modules, built
# against ParaView's own VTK, with the server-manager XML that makes vtkPOctreeRayCaster the filter
# "Octree Ray Cast", and the representation "Octree Ray Cast Volume" of image data in a render view
# (vtkOctreeRayCastVolumeRepresentation, with vtkOctreeRayCastVolumeMapper).
paraview_add_plugin(OctreeRayCast
  VERSION "${PROJECT_VERSION}"
  MODULES OctreeRayCast::Filters OctreeRayCast::Parallel OctreeRayCast::Rendering
    OctreeRayCast::Representation
  MODULE_FILES "${PROJECT_SOURCE_DIR}/Filters/vtk.module" "${PROJECT_SOURCE_DIR}/Parallel/vtk.module"
    "${PROJECT_SOURCE_DIR}/Rendering/vtk.module" "${PROJECT_SOURCE_DIR}/Representation/vtk.module"
  SERVER_MANAGER_XML OctreeRayCast.xml OctreeRayCastRepresentation.xml
  XML_DOCUMENTATION OFF)
