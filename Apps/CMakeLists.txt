add_executable(orc-render orc-render.cxx orcTransferFunctionPresets.cxx)
target_link_libraries(orc-render PRIVATE
  OctreeRayCast::Filters
  VTK::CommonCore VTK::CommonDataModel VTK::RenderingCore VTK::IOImage VTK::IOXML VTK::IOLegacy
  VTK::ImagingCore VTK::ParallelMPI VTK::jsoncpp)
vtk_module_autoinit(TARGETS orc-render MODULES VTK::RenderingCore)
install(TARGETS orc-render RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
