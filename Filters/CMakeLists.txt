# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
# The caster's parts, one idea per unit. Those named orc* are free of VTK types and not wrapped;
# vtkOctreeRayCaster is the VTK face over them. No MPI here: the ranks are OctreeRayCast::Parallel's.
set(classes
  vtkOctreeRayCaster)

set(nowrap_classes
  orcHilbertCurve
  orcMinMaxOctree
  orcNodeSteps
  orcProcessResources
  orcRayCamera
  orcSampleClassifier
  orcSceneGeometry
  orcPixelEntryBounds
  orcTransferFunctionTable)

set(nowrap_headers
  orcNodeStepMarcher.h
  orcRayMarcher.h
  orcShading.h)

# The march of a frame's tasks, a few voxel types to a file, so that they compile in parallel.
set(march_sources
  orcMarchTasksNarrowIntegers.cxx
  orcMarchTasksWideIntegers.cxx
  orcMarchTasksLongIntegersAndReals.cxx)

vtk_module_add_module(OctreeRayCast::Filters
  CLASSES ${classes}
  NOWRAP_CLASSES ${nowrap_classes}
  NOWRAP_HEADERS ${nowrap_headers}
  SOURCES ${march_sources}
  PRIVATE_HEADERS orcMarchTasks.h vtkOctreeRayCasterInternals.h
  PRIVATE_TEMPLATES orcMarchTasks.txx)

# SIMD by Highway, with the instruction set chosen at run time (no -march: any x86-64 runs it).
find_package(hwy REQUIRED)
vtk_module_link(OctreeRayCast::Filters PRIVATE hwy::hwy)
# Trees that check the code rather than ship it (sanitizers, fuzzing) compile fewer instruction sets:
# the classifier is compiled once per set, and under a sanitizer that is most of their build time.
set(OCTREERAYCAST_DISABLED_SIMD_TARGETS "" CACHE STRING
  "Highway targets not to compile, as an expression (e.g. HWY_AVX2|HWY_SSE4|HWY_SSSE3); empty: all")
if (OCTREERAYCAST_DISABLED_SIMD_TARGETS)
  vtk_module_definitions(OctreeRayCast::Filters PRIVATE
    "HWY_DISABLED_TARGETS=(${OCTREERAYCAST_DISABLED_SIMD_TARGETS})")
endif ()
# Ray-triangle intersection for the geometry input by Embree's BVH (Debian's libembree-dev 3.13).
find_package(embree 3 REQUIRED)
vtk_module_link(OctreeRayCast::Filters PRIVATE embree)
# Every path rounds alike: no fused multiply-add unless written, so the SIMD lanes, the scalar code
# and every instruction set give the same bits. The hot path is not exported: no calls through the PLT.
vtk_module_compile_options(OctreeRayCast::Filters PRIVATE -ffp-contract=off)
vtk_module_set_properties(OctreeRayCast::Filters
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
# What is exported for OctreeRayCast::Parallel (the classifier, for its march over bricks) is still
# called directly from inside the library.
vtk_module_link_options(OctreeRayCast::Filters PRIVATE "LINKER:-Bsymbolic-functions")
