# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
# Examples, built in the tree and run by ctest.
if (NOT OCTREERAYCAST_USE_MPI)
  return ()
endif ()
add_executable(orc-distributed-example Cxx/DistributedRender.cxx)
target_link_libraries(orc-distributed-example PRIVATE
  OctreeRayCast::Parallel OctreeRayCast::Filters
  VTK::CommonCore VTK::CommonDataModel VTK::RenderingCore VTK::IOImage VTK::IOXML
  VTK::ImagingCore VTK::ParallelMPI)
vtk_module_autoinit(TARGETS orc-distributed-example MODULES VTK::RenderingCore)
