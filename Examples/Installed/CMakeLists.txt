# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
# A C++ VTK application built against an installed OctreeRayCast:
#   cmake --install build --prefix /opt/octreeraycast
#   cmake -S Examples/Installed -B app-build -DCMAKE_PREFIX_PATH=/opt/octreeraycast && cmake --build app-build
cmake_minimum_required(VERSION 3.16)
project(RenderWithOctreeRayCast LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(OctreeRayCast 0.1 REQUIRED)
find_package(VTK REQUIRED COMPONENTS IOImage IOXML ImagingCore)
add_executable(render-app render-app.cxx)
target_link_libraries(render-app PRIVATE OctreeRayCast::Filters VTK::IOImage VTK::IOXML VTK::ImagingCore)
vtk_module_autoinit(TARGETS render-app MODULES OctreeRayCast::Filters VTK::RenderingCore)

# Where the package was built with MPI, the MPI application too (its ranks render with
# vtkPOctreeRayCaster, from OctreeRayCast::Parallel).
if (OctreeRayCast_USE_MPI)
  find_package(VTK REQUIRED COMPONENTS ParallelMPI)
  add_executable(render-ranks-app ../Cxx/DistributedRender.cxx)
  target_link_libraries(render-ranks-app PRIVATE OctreeRayCast::Parallel OctreeRayCast::Filters
    VTK::IOImage VTK::IOXML VTK::ImagingCore VTK::ParallelMPI)
  vtk_module_autoinit(TARGETS render-ranks-app MODULES OctreeRayCast::Filters VTK::RenderingCore)
endif ()
