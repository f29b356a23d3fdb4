find_package(GTest REQUIRED)
include(GoogleTest)

set(OCTREERAYCAST_DATA_DIR "$ENV{HOME}/.cache/octreeraycast" CACHE PATH
  "Folder of the real volumes written by Data/fetch_data.py")

add_executable(OctreeRayCastTests
  Cxx/TestAccuracy.cxx
  Cxx/TestBadInput.cxx
  Cxx/TestHilbertCurve.cxx
  Cxx/TestMinMaxOctree.cxx
  Cxx/TestOctreeEquivalence.cxx
  Cxx/TestTransferFunctionTable.cxx)
target_link_libraries(OctreeRayCastTests PRIVATE
  OctreeRayCast::Filters
  VTK::CommonCore VTK::CommonDataModel VTK::CommonTransforms VTK::RenderingCore VTK::IOXML
  GTest::gtest GTest::gtest_main)
target_compile_definitions(OctreeRayCastTests PRIVATE
  ORC_DEFAULT_DATA_DIR="${OCTREERAYCAST_DATA_DIR}")
vtk_module_autoinit(TARGETS OctreeRayCastTests MODULES VTK::RenderingCore)
gtest_discover_tests(OctreeRayCastTests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
