# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
# Tests of the ParaView plugin tree: pvbatch on 1 and 2 ranks against the standalone tree's
# baseline, the representation, and the plugin in the ParaView GUI, all on one Xvfb display (several
# xvfb-run -a started close together may pick the same display).
find_program(PVBATCH_EXECUTABLE pvbatch REQUIRED)
find_program(PARAVIEW_EXECUTABLE paraview REQUIRED)
find_program(XVFB_RUN_EXECUTABLE xvfb-run REQUIRED)
set(OCTREERAYCAST_DATA_DIR "$ENV{HOME}/.cache/octreeraycast" CACHE PATH
  "Folder of the real volumes written by Data/fetch_data.py")
set(OCTREERAYCAST_PARAVIEW_PYTHONPATH
  "${OCTREERAYCAST_DATA_DIR}/python3-paraview/usr/lib/python3/dist-packages" CACHE PATH
  "ParaView's Python package (python3-paraview, unpacked beside Debian's VTK; see platform notes)")

add_test(NAME paraview.plugin
  # -noreset: see Testing/CMakeLists.txt (Xvfb drops a connection that arrives while it resets).
  COMMAND "${XVFB_RUN_EXECUTABLE}" -a -s "-noreset -screen 0 1280x800x24"
    /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/test_paraview.py"
    --pvbatch "${PVBATCH_EXECUTABLE}" --paraview "${PARAVIEW_EXECUTABLE}"
    --mpiexec "${MPIEXEC_EXECUTABLE}" --plugin "$<TARGET_FILE:OctreeRayCast>"
    --data "${OCTREERAYCAST_DATA_DIR}" --paraview-pythonpath "${OCTREERAYCAST_PARAVIEW_PYTHONPATH}"
    --examples "${PROJECT_SOURCE_DIR}/Examples/ParaView" --baselines "${PROJECT_SOURCE_DIR}/Testing/Data"
    --work "${CMAKE_CURRENT_BINARY_DIR}/work")
set_tests_properties(paraview.plugin PROPERTIES TIMEOUT 600 RUN_SERIAL ON
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_MCA_btl_vader_single_copy_mechanism=none")
