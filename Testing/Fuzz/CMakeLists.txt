# SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
# SPDX-License-Identifier: BSD-3-Clause
# libFuzzer targets (clang only; scripts/fuzz.sh configures and runs them): the shared buffer's message
# decoder, the transfer-function JSON parser and the preset loader, each under AddressSanitizer and
# UndefinedBehaviorSanitizer. Their seed corpora are in corpus/<target>/.
if (NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "OCTREERAYCAST_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
endif ()
set(_orc_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)

# The decoder and the brick store it checks against are compiled into the target itself, as the
# presets are below: the fuzz tree then builds nothing else of the project, whose libraries take
# minutes to build under these sanitizers.
add_executable(fuzz_exchange_message FuzzExchangeMessage.cxx
  "${PROJECT_SOURCE_DIR}/Parallel/orcExchangeMessage.cxx" "${PROJECT_SOURCE_DIR}/Parallel/orcBrickStore.cxx")
target_include_directories(fuzz_exchange_message PRIVATE "${PROJECT_SOURCE_DIR}/Testing/Cxx"
  "${PROJECT_SOURCE_DIR}/Parallel" "${PROJECT_BINARY_DIR}/Parallel") # the last: the export header

set(_orc_presets "${PROJECT_SOURCE_DIR}/Apps/orcTransferFunctionPresets.cxx")
foreach (target IN ITEMS fuzz_transfer_function_file fuzz_preset)
  add_executable(${target} ${_orc_presets})
  target_include_directories(${target} PRIVATE "${PROJECT_SOURCE_DIR}/Apps")
  target_link_libraries(${target} PRIVATE
    VTK::CommonCore VTK::CommonDataModel VTK::RenderingCore VTK::jsoncpp)
endforeach ()
target_sources(fuzz_transfer_function_file PRIVATE FuzzTransferFunctionFile.cxx)
target_sources(fuzz_preset PRIVATE FuzzPreset.cxx)

foreach (target IN ITEMS fuzz_exchange_message fuzz_transfer_function_file fuzz_preset)
  target_compile_options(${target} PRIVATE ${_orc_fuzz_flags})
  target_link_options(${target} PRIVATE ${_orc_fuzz_flags})
endforeach ()
