# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
add_executable(orc-render orc-render.cxx orcTransferFunctionPresets.cxx orcVolumeReader.cxx)
target_link_libraries(orc-render PRIVATE
  OctreeRayCast::Filters
  VTK::CommonCore VTK::CommonDataModel VTK::CommonSystem VTK::RenderingCore VTK::IOImage VTK::IOXML VTK::IOLegacy
  VTK::IOGeometry VTK::IOPLY VTK::ImagingCore VTK::ParallelCore VTK::jsoncpp)
# With MPI, several ranks (mpirun -np N orc-render ...) render with vtkPOctreeRayCaster.
if (OCTREERAYCAST_USE_MPI)
  target_link_libraries(orc-render PRIVATE OctreeRayCast::Parallel VTK::ParallelMPI)
endif ()
target_compile_definitions(orc-render PRIVATE OCTREERAYCAST_USE_MPI=$<BOOL:${OCTREERAYCAST_USE_MPI}>)
vtk_module_autoinit(TARGETS orc-render MODULES VTK::RenderingCore)
install(TARGETS orc-render RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")

# orc-view: a window to turn and zoom, with the volume mapper.
add_executable(orc-view orc-view.cxx orcTransferFunctionPresets.cxx orcVolumeReader.cxx)
target_link_libraries(orc-view PRIVATE
  OctreeRayCast::Rendering OctreeRayCast::Filters
  VTK::CommonCore VTK::CommonDataModel VTK::CommonSystem VTK::RenderingCore VTK::RenderingOpenGL2 VTK::RenderingUI
  VTK::RenderingVolume VTK::RenderingVolumeOpenGL2 VTK::InteractionStyle VTK::IOImage VTK::IOXML
  VTK::IOLegacy VTK::IOGeometry VTK::IOPLY VTK::ImagingCore VTK::jsoncpp)
vtk_module_autoinit(TARGETS orc-view MODULES VTK::RenderingCore VTK::RenderingOpenGL2
  VTK::RenderingUI VTK::RenderingVolumeOpenGL2 VTK::InteractionStyle)
install(TARGETS orc-view RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
