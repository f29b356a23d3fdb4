// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @brief   what this process has used so far: CPU time over all its threads, and resident memory
 *
 * The clocks and gauges behind the caster's statistics (CpuSeconds; per rank cpu_seconds and
 * peak_resident_bytes) and orc-render's baseline_resident_bytes.
 */
#ifndef orcProcessResources_h
#define orcProcessResources_h

#include "OctreeRayCastFiltersModule.h" // for export macro

namespace orc
{

/// The CPU time this process has used so far, over all its threads (CLOCK_PROCESS_CPUTIME_ID).
OCTREERAYCASTFILTERS_EXPORT double ProcessCpuSeconds();

/// The memory this process holds resident now, in bytes (Linux: /proc/self/statm; else 0).
OCTREERAYCASTFILTERS_EXPORT double ResidentBytes();

/// The most memory this process has held resident so far, in bytes (Linux: VmHWM; else ru_maxrss).
OCTREERAYCASTFILTERS_EXPORT double PeakResidentBytes();

} // namespace orc

#endif
