// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
#include "orcProcessResources.h"

#include <cstdlib>
#include <ctime>
#include <fstream>
#include <string>
#include <sys/resource.h>
#include <unistd.h>

namespace orc
{

double ProcessCpuSeconds()
{
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double ResidentBytes()
{
  std::ifstream statm("/proc/self/statm");
  double size = 0, resident = 0; // in pages
  if (!(statm >> size >> resident))
  {
    return 0.0;
  }
  return resident * static_cast<double>(sysconf(_SC_PAGESIZE));
}

double PeakResidentBytes()
{
  // VmHWM, this address space's high-water mark: getrusage's ru_maxrss would carry over that of the
  // process that exec'd this one (a forked Python's, say).
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
  {
    if (line.compare(0, 6, "VmHWM:") == 0)
    {
      return 1024.0 * std::atof(line.c_str() + 6); // "VmHWM:   123456 kB"
    }
  }
  rusage usage;
  getrusage(RUSAGE_SELF, &usage);
  return 1024.0 * static_cast<double>(usage.ru_maxrss); // kilobytes on Linux
}

double ProportionalResidentBytes()
{
  std::ifstream rollup("/proc/self/smaps_rollup"); // the sums over every mapping (Linux 4.14 on)
  for (std::string line; std::getline(rollup, line);)
  {
    if (line.compare(0, 4, "Pss:") == 0)
    {
      return 1024.0 * std::atof(line.c_str() + 4); // "Pss:   123456 kB"
    }
  }
  return 0.0;
}

} // namespace orc
