// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
#include "orcProcessResources.h"

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <string>
#include <sys/resource.h>
#include <unistd.h>

namespace orc
{
namespace
{
/// The value of a "Key:   123456 kB" line of a /proc file, in bytes; -1 if there is none.
double KilobyteField(const char* path, const std::string& key)
{
  std::ifstream file(path);
  for (std::string line; std::getline(file, line);)
  {
    if (line.compare(0, key.size(), key) == 0)
    {
      return 1024.0 * std::atof(line.c_str() + key.size());
    }
  }
  return -1.0;
}
} // namespace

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
  const double peak = KilobyteField("/proc/self/status", "VmHWM:");
  if (peak >= 0.0)
  {
    return peak;
  }
  rusage usage;
  getrusage(RUSAGE_SELF, &usage);
  return 1024.0 * static_cast<double>(usage.ru_maxrss); // kilobytes on Linux
}

double ProportionalResidentBytes()
{
  // The sums over every mapping (Linux 4.14 on).
  return std::max(0.0, KilobyteField("/proc/self/smaps_rollup", "Pss:"));
}

} // namespace orc
