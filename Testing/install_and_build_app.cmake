# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
# ctest: install the build tree into a fresh prefix, build Examples/Installed against it with
# find_package(OctreeRayCast), and run the application on a real volume.
#   cmake -DBUILD=... -DSOURCE=... -DWORK=... -DVOLUME=... -P install_and_build_app.cmake
file(REMOVE_RECURSE "${WORK}")
foreach (step
    "${CMAKE_COMMAND};--install;${BUILD};--prefix;${WORK}/prefix"
    "${CMAKE_COMMAND};-S;${SOURCE}/Examples/Installed;-B;${WORK}/app;-DCMAKE_PREFIX_PATH=${WORK}/prefix;-DCMAKE_BUILD_TYPE=Release"
    "${CMAKE_COMMAND};--build;${WORK}/app"
    "${WORK}/app/render-app;${VOLUME};${WORK}/app.png")
  execute_process(COMMAND ${step} RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if (NOT result EQUAL 0)
    message(FATAL_ERROR "failed: ${step}\n${out}\n${err}")
  endif ()
endforeach ()
if (NOT EXISTS "${WORK}/app.png")
  message(FATAL_ERROR "the application wrote no image")
endif ()
# The MPI application, where the package has OctreeRayCast::Parallel: one process (MPI's singleton).
if (EXISTS "${WORK}/app/render-ranks-app")
  execute_process(COMMAND "${WORK}/app/render-ranks-app" "${VOLUME}" "${WORK}/ranks-app.png"
    RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if (NOT result EQUAL 0 OR NOT EXISTS "${WORK}/ranks-app.png")
    message(FATAL_ERROR "the MPI application failed\n${out}\n${err}")
  endif ()
elseif (USE_MPI)
  message(FATAL_ERROR "the package was built with MPI, but the MPI application was not built")
endif ()
message(STATUS "installed, built against the install and rendered ${WORK}/app.png")
