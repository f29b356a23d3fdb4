// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @brief   what this process has used so far: CPU time over all its threads, and resident memory
 *
 * The clocks and gauges behind the caster's statistics (CpuSeconds; per rank cpu_seconds and
 * peak_resident_bytes) and orc-render's baseline_resident_bytes and proportional_resident_bytes.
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

/**
 * This process's share of the memory resident now, in bytes: each page counted once over the
 * processes that map it, split among them (Linux: the Pss of /proc/self/smaps_rollup; else 0). Over
 * the ranks of a host it adds up to what the host holds for them, where resident memory counts a
 * shared page (a host-shared brick, a library) once in every rank. The kernel keeps no peak of it.
 */
OCTREERAYCASTFILTERS_EXPORT double ProportionalResidentBytes();

} // namespace orc

#endif
