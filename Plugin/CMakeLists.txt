# The ParaView plugin: the same OctreeRayCast::Filters module, built against ParaView's own VTK,
# with the server-manager XML that makes vtkOctreeRayCaster the filter "Octree Ray Cast".
paraview_add_plugin(OctreeRayCast
  VERSION "${PROJECT_VERSION}"
  MODULES OctreeRayCast::Filters
  MODULE_FILES "${PROJECT_SOURCE_DIR}/Filters/vtk.module"
  SERVER_MANAGER_XML OctreeRayCast.xml
  XML_DOCUMENTATION OFF)
