# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
cmake_minimum_required(VERSION 3.18) # find_program(... REQUIRED)
project(OctreeRayCast VERSION 0.1.0 LANGUAGES C CXX)

# One project, two kinds of build tree from the same Filters/ sources:
#  - standalone (default): against Debian's VTK 9.1, with Python wrapping, the command line and tests;
#  - ParaView plugin (-DOCTREERAYCAST_BUILD_PARAVIEW_PLUGIN=ON): against ParaView's own VTK.
option(OCTREERAYCAST_BUILD_PARAVIEW_PLUGIN "Build the ParaView plugin instead of the standalone module" OFF)
option(OCTREERAYCAST_WRAP_PYTHON "Wrap the module for Python (package octreeraycast)" ON)
option(BUILD_TESTING "Build the tests" ON)
option(BUILD_SHARED_LIBS "Build shared libraries" ON)
option(OCTREERAYCAST_FUZZ "Build the libFuzzer targets (clang; see scripts/fuzz.sh)" OFF)
# Off: the serial caster alone (OctreeRayCast::Filters, ::Rendering), its command line and its tests,
# without MPI; on: also OctreeRayCast::Parallel (vtkPOctreeRayCaster, the ranks).
option(OCTREERAYCAST_USE_MPI "Build the distributed caster (OctreeRayCast::Parallel) over MPI" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if (NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif ()

include(GNUInstallDirs)
# Installed, the project's libraries find each other (an application that links only
# OctreeRayCast::Parallel loads OctreeRayCast::Filters through it), and its tools find them.
set(CMAKE_INSTALL_RPATH "$ORIGIN" "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")

# MPI first: VTK::ParallelMPI's imported targets need MPI::MPI_C to exist.
if (OCTREERAYCAST_USE_MPI OR OCTREERAYCAST_BUILD_PARAVIEW_PLUGIN)
  find_package(MPI REQUIRED COMPONENTS C CXX)
endif ()

if (OCTREERAYCAST_BUILD_PARAVIEW_PLUGIN)
  # ParaView 5.11 ships its own VTK: this tree builds the same Filters/ sources against it.
  # (Asking for these components spares find_package(ParaView) a search for Qt's CMake files.)
  find_package(ParaView REQUIRED COMPONENTS RemotingCore RemotingServerManager RemotingApplication
    RemotingViews)
  # The Rendering module links ParaView's VTK::RenderingOpenGL2, whose link interface names targets
  # of X11, GLEW and OpenGL: find them (with VTK's own find modules) as VTK's config would.
  list(APPEND CMAKE_MODULE_PATH "${ParaView_DIR}/vtk")
  find_package(X11 REQUIRED)
  find_package(OpenGL REQUIRED)
  find_package(GLEW REQUIRED)
  paraview_plugin_scan(
    PLUGIN_FILES      "${CMAKE_CURRENT_SOURCE_DIR}/Plugin/paraview.plugin"
    PROVIDES_PLUGINS  octreeraycast_plugins
    ENABLE_BY_DEFAULT ON)
  paraview_plugin_build(
    RUNTIME_DESTINATION  "${CMAKE_INSTALL_BINDIR}"
    LIBRARY_DESTINATION  "${CMAKE_INSTALL_LIBDIR}"
    LIBRARY_SUBDIRECTORY "paraview-plugins"
    PLUGINS              ${octreeraycast_plugins})
  if (BUILD_TESTING)
    enable_testing()
    add_subdirectory(Testing/ParaView)
  endif ()
  return ()
endif ()

set(_orc_mpi_components)
set(_orc_module_files "${CMAKE_CURRENT_SOURCE_DIR}/Filters/vtk.module"
  "${CMAKE_CURRENT_SOURCE_DIR}/Rendering/vtk.module")
set(_orc_modules OctreeRayCast::Filters OctreeRayCast::Rendering)
if (OCTREERAYCAST_USE_MPI)
  set(_orc_mpi_components ParallelMPI)
  list(APPEND _orc_module_files "${CMAKE_CURRENT_SOURCE_DIR}/Parallel/vtk.module")
  list(APPEND _orc_modules OctreeRayCast::Parallel)
endif ()
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel CommonSystem RenderingCore
  CommonTransforms ImagingCore ParallelCore ${_orc_mpi_components} IOImage IOXML IOLegacy IOGeometry IOPLY jsoncpp
  CommonMath RenderingVolume RenderingOpenGL2 RenderingVolumeOpenGL2 InteractionStyle RenderingUI
  FiltersCore FiltersSources
  OPTIONAL_COMPONENTS Python WrappingPythonCore)

vtk_module_scan(
  MODULE_FILES        ${_orc_module_files}
  REQUEST_MODULES     ${_orc_modules}
  PROVIDES_MODULES    octreeraycast_modules
  ENABLE_TESTS        OFF)

vtk_module_build(
  MODULES             ${octreeraycast_modules}
  INSTALL_EXPORT      OctreeRayCast
  CMAKE_DESTINATION   "${CMAKE_INSTALL_LIBDIR}/cmake/OctreeRayCast"
  HEADERS_DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/OctreeRayCast"
  VERSION             "${PROJECT_VERSION}")

if (OCTREERAYCAST_WRAP_PYTHON)
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
  vtk_module_python_default_destination(OCTREERAYCAST_PYTHON_DESTINATION)
  vtk_module_wrap_python(
    MODULES             ${octreeraycast_modules}
    TARGET              OctreeRayCast::Python
    PYTHON_PACKAGE      octreeraycast
    MODULE_DESTINATION  "${OCTREERAYCAST_PYTHON_DESTINATION}"
    CMAKE_DESTINATION   "${CMAKE_INSTALL_LIBDIR}/cmake/OctreeRayCast"
    INSTALL_HEADERS     OFF
    INSTALL_EXPORT      OctreeRayCastPython
    BUILD_STATIC        OFF)
  # The package's __init__.py puts the wrapped classes under `octreeraycast`.
  configure_file(Wrapping/Python/__init__.py
    "${CMAKE_BINARY_DIR}/${OCTREERAYCAST_PYTHON_DESTINATION}/octreeraycast/__init__.py" COPYONLY)
  install(FILES Wrapping/Python/__init__.py
    DESTINATION "${OCTREERAYCAST_PYTHON_DESTINATION}/octreeraycast")
endif ()

add_subdirectory(Apps)
add_subdirectory(Examples)

if (BUILD_TESTING)
  enable_testing()
  add_subdirectory(Testing)
endif ()
if (OCTREERAYCAST_FUZZ)
  add_subdirectory(Testing/Fuzz)
endif ()

# The CMake package, for applications: find_package(OctreeRayCast).
include(CMakePackageConfigHelpers)
if (NOT OCTREERAYCAST_PYTHON_DESTINATION)
  set(OCTREERAYCAST_PYTHON_DESTINATION "")
endif ()
configure_file(CMake/OctreeRayCastConfig.cmake.in
  "${CMAKE_BINARY_DIR}/CMakeFiles/OctreeRayCastConfig.cmake" @ONLY)
write_basic_package_version_file("${CMAKE_BINARY_DIR}/CMakeFiles/OctreeRayCastConfigVersion.cmake"
  VERSION "${PROJECT_VERSION}" COMPATIBILITY SameMinorVersion)
install(FILES
  "${CMAKE_BINARY_DIR}/CMakeFiles/OctreeRayCastConfig.cmake"
  "${CMAKE_BINARY_DIR}/CMakeFiles/OctreeRayCastConfigVersion.cmake"
  DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/OctreeRayCast")
