# The caster's parts, one idea per unit. Those named orc* are free of VTK types and not wrapped;
# vtkOctreeRayCaster is the VTK face over them.
set(classes
  vtkOctreeRayCaster)

set(nowrap_classes
  orcBrickExchange
  orcBrickStore
  orcHilbertCurve
  orcMinMaxOctree
  orcRayCamera
  orcTaskQueue
  orcTransferFunctionTable)

set(nowrap_headers
  orcRankLoop.h
  orcRayMarcher.h
  orcSharedBuffer.h)

vtk_module_add_module(OctreeRayCast::Filters
  CLASSES ${classes}
  NOWRAP_CLASSES ${nowrap_classes}
  NOWRAP_HEADERS ${nowrap_headers})
