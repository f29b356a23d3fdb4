# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
# The paper's distributed part (sections 2.2-2.5) over MPI: bricks owned round-robin, each rank's LRU
# cache of remote bricks, the message exchange, host sharing, task schedules and stealing, and the
# per-rank loop; vtkPOctreeRayCaster is the VTK face over them, on vtkOctreeRayCaster's seam.
set(classes
  vtkPOctreeRayCaster)

set(nowrap_classes
  orcBrickExchange
  orcBrickStore
  orcExchangeMessage
  orcHostWindow
  orcTaskQueue)

set(nowrap_headers
  orcRankLoop.h
  orcSharedBuffer.h)

# The rank loop, a few voxel types to a file, so that they compile in parallel.
set(loop_sources
  orcRankLoopNarrowIntegers.cxx
  orcRankLoopWideIntegers.cxx
  orcRankLoopLongIntegersAndReals.cxx)

vtk_module_add_module(OctreeRayCast::Parallel
  CLASSES ${classes}
  NOWRAP_CLASSES ${nowrap_classes}
  NOWRAP_HEADERS ${nowrap_headers}
  SOURCES ${loop_sources}
  PRIVATE_TEMPLATES orcRankLoop.txx)
# As OctreeRayCast::Filters: every path rounds alike, and the march over bricks is not exported.
# -fno-plt: the march's calls into the Filters library (the classifier, once a batch) go through the
# GOT, not a PLT stub.
vtk_module_compile_options(OctreeRayCast::Parallel PRIVATE -ffp-contract=off -fno-plt)
vtk_module_set_properties(OctreeRayCast::Parallel
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
