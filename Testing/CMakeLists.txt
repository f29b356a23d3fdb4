# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
find_package(GTest REQUIRED)
include(GoogleTest)

set(OCTREERAYCAST_DATA_DIR "$ENV{HOME}/.cache/octreeraycast" CACHE PATH
  "Folder of the real volumes written by Data/fetch_data.py")

add_executable(OctreeRayCastTests
  Cxx/TestAccuracy.cxx
  Cxx/TestBadInput.cxx
  Cxx/TestBlendModes.cxx
  Cxx/TestGeometry.cxx
  Cxx/TestGradientOpacity.cxx
  Cxx/TestHardCases.cxx
  Cxx/TestHardCasesAgainstReference.cxx
  Cxx/TestHilbertCurve.cxx
  Cxx/TestMaximumError.cxx
  Cxx/TestMinMaxOctree.cxx
  Cxx/TestOctreeEquivalence.cxx
  Cxx/TestPreintegration.cxx
  Cxx/TestProgressAndAbort.cxx
  Cxx/TestRayCamera.cxx
  Cxx/TestShading.cxx
  Cxx/TestPixelEntryBounds.cxx
  Cxx/TestTransferFunctionTable.cxx)
target_link_libraries(OctreeRayCastTests PRIVATE
  OctreeRayCast::Filters
  VTK::CommonCore VTK::CommonDataModel VTK::CommonTransforms VTK::FiltersSources VTK::RenderingCore
  VTK::IOXML GTest::gtest GTest::gtest_main)
target_compile_definitions(OctreeRayCastTests PRIVATE
  ORC_DEFAULT_DATA_DIR="${OCTREERAYCAST_DATA_DIR}")
vtk_module_autoinit(TARGETS OctreeRayCastTests MODULES VTK::RenderingCore)
gtest_discover_tests(OctreeRayCastTests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# The SIMD classifier timed alone (Testing/Benchmarks/orcClassifierBenchmark.cxx): a benchmark, not a
# test of speed; ctest only checks that it runs and refuses a bad option.
add_executable(orc-classifier-benchmark Benchmarks/orcClassifierBenchmark.cxx)
target_link_libraries(orc-classifier-benchmark PRIVATE OctreeRayCast::Filters)
add_test(NAME benchmark.classifier_runs COMMAND orc-classifier-benchmark --count 16 --repeats 1)
set_tests_properties(benchmark.classifier_runs PROPERTIES PASS_REGULAR_EXPRESSION "ns a sample")
add_test(NAME benchmark.classifier_refuses_bad_count COMMAND orc-classifier-benchmark --count 0)
set_tests_properties(benchmark.classifier_refuses_bad_count PROPERTIES WILL_FAIL TRUE)

# The volume mapper in a render window, under Xvfb (Debian's VTK renders through X).
find_program(XVFB_RUN_EXECUTABLE xvfb-run REQUIRED)
# -noreset: an X server resets when its last client disconnects, and drops a connection that arrives
# during the reset without a reply. VTK then aborts ("bad X server connection"). That happens whenever
# one process closes its display as another opens one: MPI ranks, pvserver and its client.
set(OCTREERAYCAST_XVFB_RUN "${XVFB_RUN_EXECUTABLE}" -a -s "-noreset -screen 0 1024x768x24")
add_executable(OctreeRayCastRenderingTests Cxx/TestVolumeMapper.cxx)
target_link_libraries(OctreeRayCastRenderingTests PRIVATE
  OctreeRayCast::Rendering OctreeRayCast::Filters
  VTK::CommonCore VTK::CommonDataModel VTK::FiltersSources VTK::RenderingCore VTK::RenderingOpenGL2
  VTK::RenderingVolume VTK::RenderingVolumeOpenGL2 VTK::IOXML GTest::gtest GTest::gtest_main)
target_compile_definitions(OctreeRayCastRenderingTests PRIVATE
  ORC_DEFAULT_DATA_DIR="${OCTREERAYCAST_DATA_DIR}")
vtk_module_autoinit(TARGETS OctreeRayCastRenderingTests MODULES
  VTK::RenderingCore VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2)
add_test(NAME rendering.volume_mapper
  COMMAND ${OCTREERAYCAST_XVFB_RUN} "$<TARGET_FILE:OctreeRayCastRenderingTests>")
# xvfb-run -a picks a free display by its lock files: two started at once may pick the same one, so
# the tests that run under Xvfb never run at the same time.
set_tests_properties(rendering.volume_mapper PROPERTIES TIMEOUT 300 RESOURCE_LOCK x_display)

# Python: the wrapped module in an ordinary VTK pipeline, and the command line on the real CT head.
if (OCTREERAYCAST_WRAP_PYTHON)
  set(_orc_python_env
    "PYTHONPATH=${CMAKE_BINARY_DIR}/${OCTREERAYCAST_PYTHON_DESTINATION}"
    "OCTREERAYCAST_DATA_DIR=${OCTREERAYCAST_DATA_DIR}")
  add_test(NAME python.pipeline
    COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/Python/test_python_pipeline.py")
  add_test(NAME orc-render.cthead
    COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/Python/test_orc_render.py"
      "$<TARGET_FILE:orc-render>" "${OCTREERAYCAST_DATA_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/Data")
  add_test(NAME viewers
    COMMAND ${OCTREERAYCAST_XVFB_RUN}
      "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/Python/test_viewers.py"
      "$<TARGET_FILE:orc-view>" "$<TARGET_FILE:orc-render>"
      "${PROJECT_SOURCE_DIR}/Examples/Python/orc_view.py" "${OCTREERAYCAST_DATA_DIR}")
  set_tests_properties(python.pipeline orc-render.cthead viewers PROPERTIES
    ENVIRONMENT "${_orc_python_env}" TIMEOUT 300)
  set_tests_properties(viewers PROPERTIES RESOURCE_LOCK x_display)
endif ()

if (OCTREERAYCAST_WRAP_PYTHON)
  add_test(NAME example.python.render_volume
    COMMAND "${Python3_EXECUTABLE}" "${PROJECT_SOURCE_DIR}/Examples/Python/render_volume.py"
      "${OCTREERAYCAST_DATA_DIR}/cthead.vti" "${CMAKE_CURRENT_BINARY_DIR}/example-cthead.png")
  set_tests_properties(example.python.render_volume PROPERTIES
    ENVIRONMENT "${_orc_python_env}" TIMEOUT 120 PASS_REGULAR_EXPRESSION "wrote .* samples")
endif ()

# cmake --install puts headers, library, CMake package and Python package where users look.
add_test(NAME install.find_package
  COMMAND "${CMAKE_COMMAND}" "-DBUILD=${CMAKE_BINARY_DIR}" "-DSOURCE=${PROJECT_SOURCE_DIR}"
    "-DWORK=${CMAKE_CURRENT_BINARY_DIR}/installed" "-DVOLUME=${OCTREERAYCAST_DATA_DIR}/headsq.vti"
    "-DUSE_MPI=${OCTREERAYCAST_USE_MPI}"
    -P "${CMAKE_CURRENT_SOURCE_DIR}/install_and_build_app.cmake")
set_tests_properties(install.find_package PROPERTIES TIMEOUT 300 RUN_SERIAL ON)

# The march's code as built: no calls to the C library's memcpy, memmove or memset in the functions a
# ray goes through once or more (GCC made such calls of std::copy of three ints). Release builds only:
# the sanitizers' builds instrument and intercept copies.
if (CMAKE_BUILD_TYPE STREQUAL "Release")
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  set(_orc_hot_libraries "$<TARGET_FILE:OctreeRayCast::Filters>")
  if (OCTREERAYCAST_USE_MPI)
    list(APPEND _orc_hot_libraries "$<TARGET_FILE:OctreeRayCast::Parallel>")
  endif ()
  add_test(NAME build.hot_path_calls
    COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/Python/test_hot_path_calls.py"
      ${_orc_hot_libraries})
endif ()

# Everything below needs MPI (OctreeRayCast::Parallel): without it, the serial tests above are all,
# and these two, that the build is one without MPI: orc-render links no MPI library, and refuses
# the options of several ranks with a clear error.
if (NOT OCTREERAYCAST_USE_MPI)
  add_test(NAME serial.links_no_mpi
    COMMAND sh -c "! ldd \"$1\" | grep -E 'libmpi|vtkParallelMPI|OctreeRayCastParallel'" sh
      "$<TARGET_FILE:orc-render>")
  add_test(NAME serial.refuses_rank_options
    COMMAND sh -c "out=$(\"$1\" \"$2\" \"$3\" --cache-fraction 0.5 2>&1) && exit 1; echo \"$out\" | grep 'built without MPI'"
      sh "$<TARGET_FILE:orc-render>" "${OCTREERAYCAST_DATA_DIR}/cthead.vti" "${CMAKE_CURRENT_BINARY_DIR}/serial.png")
  return ()
endif ()

# The parts of the shared buffer on their own, in one process.
add_executable(OctreeRayCastParallelPartsTests Cxx/TestSharedBufferParts.cxx)
target_link_libraries(OctreeRayCastParallelPartsTests PRIVATE
  OctreeRayCast::Parallel OctreeRayCast::Filters
  VTK::CommonCore VTK::CommonDataModel VTK::RenderingCore VTK::ParallelCore VTK::ParallelMPI VTK::IOXML
  GTest::gtest GTest::gtest_main)
target_compile_definitions(OctreeRayCastParallelPartsTests PRIVATE
  ORC_DEFAULT_DATA_DIR="${OCTREERAYCAST_DATA_DIR}")
vtk_module_autoinit(TARGETS OctreeRayCastParallelPartsTests MODULES VTK::RenderingCore)
gtest_discover_tests(OctreeRayCastParallelPartsTests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# MPI: the same filter on 2, 3, 4 and 8 ranks (more ranks than cores: oversubscribed). One rank runs
# the serial path (no shared buffer below 2 processes), which the serial tests cover.
add_executable(OctreeRayCastDistributedTests Cxx/TestDistributed.cxx)
target_link_libraries(OctreeRayCastDistributedTests PRIVATE
  OctreeRayCast::Parallel OctreeRayCast::Filters
  VTK::CommonCore VTK::CommonDataModel VTK::CommonMath VTK::FiltersCore VTK::FiltersSources
  VTK::ImagingCore VTK::RenderingCore VTK::IOXML VTK::ParallelMPI GTest::gtest)
target_compile_definitions(OctreeRayCastDistributedTests PRIVATE
  ORC_DEFAULT_DATA_DIR="${OCTREERAYCAST_DATA_DIR}")
vtk_module_autoinit(TARGETS OctreeRayCastDistributedTests MODULES VTK::RenderingCore)
set(OCTREERAYCAST_MPI_ENVIRONMENT
  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
  "OCTREERAYCAST_DATA_DIR=${OCTREERAYCAST_DATA_DIR}")
foreach (ranks IN ITEMS 2 3 4 8)
  add_test(NAME mpi.distributed.${ranks}
    COMMAND "${MPIEXEC_EXECUTABLE}" ${MPIEXEC_NUMPROC_FLAG} ${ranks} ${MPIEXEC_PREFLAGS}
      "$<TARGET_FILE:OctreeRayCastDistributedTests>" ${MPIEXEC_POSTFLAGS})
  set_tests_properties(mpi.distributed.${ranks} PROPERTIES
    ENVIRONMENT "${OCTREERAYCAST_MPI_ENVIRONMENT}" TIMEOUT 600 PROCESSORS 2)
endforeach ()

# The volume mapper in an MPI program: each rank reads its piece, rank 0's window shows the image.
add_executable(OctreeRayCastDistributedMapperTest Cxx/TestDistributedVolumeMapper.cxx)
target_link_libraries(OctreeRayCastDistributedMapperTest PRIVATE
  OctreeRayCast::Rendering OctreeRayCast::Parallel OctreeRayCast::Filters
  VTK::CommonCore VTK::CommonDataModel VTK::RenderingCore VTK::RenderingOpenGL2 VTK::RenderingVolume
  VTK::RenderingVolumeOpenGL2 VTK::IOXML VTK::ParallelMPI GTest::gtest) # orctest helpers use gtest
target_compile_definitions(OctreeRayCastDistributedMapperTest PRIVATE
  ORC_DEFAULT_DATA_DIR="${OCTREERAYCAST_DATA_DIR}")
vtk_module_autoinit(TARGETS OctreeRayCastDistributedMapperTest MODULES
  VTK::RenderingCore VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2)
foreach (ranks IN ITEMS 2 3)
  add_test(NAME mpi.volume_mapper.${ranks}
    COMMAND ${OCTREERAYCAST_XVFB_RUN}
      "${MPIEXEC_EXECUTABLE}" ${MPIEXEC_NUMPROC_FLAG} ${ranks} ${MPIEXEC_PREFLAGS}
      "$<TARGET_FILE:OctreeRayCastDistributedMapperTest>" ${MPIEXEC_POSTFLAGS})
  set_tests_properties(mpi.volume_mapper.${ranks} PROPERTIES
    ENVIRONMENT "${OCTREERAYCAST_MPI_ENVIRONMENT}" TIMEOUT 300 PROCESSORS 2 RESOURCE_LOCK x_display)
endforeach ()

if (OCTREERAYCAST_WRAP_PYTHON)
  add_test(NAME mpi.programs
    COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/Python/test_mpi_programs.py"
      "${MPIEXEC_EXECUTABLE}" "$<TARGET_FILE:orc-render>" "$<TARGET_FILE:orc-distributed-example>"
      "${PROJECT_SOURCE_DIR}/Examples/Python/render_volume.py" "${OCTREERAYCAST_DATA_DIR}")
  set_tests_properties(mpi.programs PROPERTIES
    ENVIRONMENT "${_orc_python_env};${OCTREERAYCAST_MPI_ENVIRONMENT}" TIMEOUT 600 PROCESSORS 2)
endif ()

# The benchmark harness, tiny; the full run is scripts/benchmark.sh.
add_test(NAME benchmark.quick
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/Benchmarks/run_quick.sh" "$<TARGET_FILE:orc-render>"
    "${MPIEXEC_EXECUTABLE}" "${OCTREERAYCAST_DATA_DIR}" "${CMAKE_CURRENT_BINARY_DIR}/benchmark-quick")
# It is timed by nothing, so it runs beside the others (started first: its minute and a half is the
# longest); its pvbatch runs under Xvfb.
set_tests_properties(benchmark.quick PROPERTIES
  ENVIRONMENT "${OCTREERAYCAST_MPI_ENVIRONMENT}" TIMEOUT 900 COST 1000 RESOURCE_LOCK x_display)

# Each test its own Open MPI session directory. Every MPI program (orc-render and the examples start
# MPI even alone) makes its session directory under a shared one in /tmp, which Open MPI removes when
# a job ends and finds it empty: a job starting at that moment fails with "A call to mkdir was unable
# to create the desired directory" (it failed orc-render.cthead once in CI, with tests running two at
# a time). The bases are short paths, as Open MPI's sockets live under them (at most 107 characters),
# and named by this build tree, so that two trees' tests may run at once.
string(MD5 _orc_tree "${CMAKE_CURRENT_BINARY_DIR}")
string(SUBSTRING "${_orc_tree}" 0 8 _orc_tree)
get_directory_property(_orc_tests TESTS)
set(_orc_index 0)
foreach (_orc_test IN LISTS _orc_tests)
  set(_orc_session "/tmp/orc-ompi-${_orc_tree}/${_orc_index}")
  file(MAKE_DIRECTORY "${_orc_session}")
  set_property(TEST "${_orc_test}" APPEND PROPERTY ENVIRONMENT "OMPI_MCA_orte_tmpdir_base=${_orc_session}")
  math(EXPR _orc_index "${_orc_index} + 1")
endforeach ()
