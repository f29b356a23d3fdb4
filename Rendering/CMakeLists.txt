# The volume mapper: vtkOctreeRayCaster behind vtkVolumeMapper, drawn into the window exactly.
vtk_module_add_module(OctreeRayCast::Rendering
  CLASSES vtkOctreeRayCastVolumeMapper)
