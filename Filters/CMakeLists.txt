# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
# The caster's parts, one idea per unit. Those named orc* are free of VTK types and not wrapped;
# vtkOctreeRayCaster is the VTK face over them.
set(classes
  vtkOctreeRayCaster)

set(nowrap_classes
  orcBrickExchange
  orcBrickStore
  orcExchangeMessage
  orcHilbertCurve
  orcMinMaxOctree
  orcNodeSteps
  orcRayCamera
  orcSampleClassifier
  orcSceneGeometry
  orcTaskQueue
  orcTileEntryBounds
  orcTransferFunctionTable)

set(nowrap_headers
  orcNodeStepMarcher.h
  orcRankLoop.h
  orcRayMarcher.h
  orcShading.h
  orcSharedBuffer.h)

vtk_module_add_module(OctreeRayCast::Filters
  CLASSES ${classes}
  NOWRAP_CLASSES ${nowrap_classes}
  NOWRAP_HEADERS ${nowrap_headers})

# SIMD by Highway, with the instruction set chosen at run time (no -march: any x86-64 runs it).
find_package(hwy REQUIRED)
vtk_module_link(OctreeRayCast::Filters PRIVATE hwy::hwy)
# Ray-triangle intersection for the geometry input by Embree's BVH (Debian's libembree-dev 3.13).
find_package(embree 3 REQUIRED)
vtk_module_link(OctreeRayCast::Filters PRIVATE embree)
# Every path rounds alike: no fused multiply-add unless written, so the SIMD lanes, the scalar code
# and every instruction set give the same bits. The hot path is not exported: no calls through the PLT.
vtk_module_compile_options(OctreeRayCast::Filters PRIVATE -ffp-contract=off)
vtk_module_set_properties(OctreeRayCast::Filters
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
