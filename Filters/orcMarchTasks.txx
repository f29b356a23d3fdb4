// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// The definition of orc::MarchTasks (see orcMarchTasks.h), included by the files that instantiate it
// for their voxel types with ORC_MARCH_TASKS_FOR.
#ifndef orcMarchTasks_txx
#define orcMarchTasks_txx

#include "orcMarchTasks.h"

#include "orcNodeStepMarcher.h"
#include "orcRayMarcher.h"

#include "vtkAlgorithm.h"
#include "vtkCommand.h"
#include "vtkSMPThreadLocal.h"
#include "vtkSMPTools.h"

#include <algorithm>
#include <atomic>
#include <cstdint>

namespace orc
{

/**
 * March every task, on this rank's threads, in parallel loops whose workers take tasks from one
 * counter, so that no thread waits for another until a loop ends. With no progress observer there is
 * one loop. With one, the tasks go in 20 loops, between which the calling thread reports progress and
 * honours an abort (a worker on the calling thread is not guaranteed by every SMP backend, so the
 * reports cannot come from inside a loop). On one thread, the tasks are marched here. Returns true if
 * the render was aborted. `marcher` is an orc::RayMarcher or an orc::NodeStepMarcher.
 */
template <typename Marcher>
bool MarchTasksWith(
  vtkAlgorithm* self, const Marcher& marcher, const PixelJob& job, vtkSMPThreadLocal<MarchCounters>& counters)
{
  const std::int64_t tasks = job.NumberOfTasks();
  std::atomic<std::int64_t> next{ 0 };
  std::int64_t end = 0; // the current loop's tasks: next .. end - 1
  const auto work = [&]() {
    MarchCounters& mine = counters.Local();
    for (std::int64_t task = next++; task < end; task = next++)
    {
      MarchPixels(marcher, job, job.TaskBegin(task), job.TaskEnd(task), mine);
    }
  };
  const int threads = vtkSMPTools::GetEstimatedNumberOfThreads();
  const std::int64_t loops =
    self->HasObserver(vtkCommand::ProgressEvent) ? std::min<std::int64_t>(tasks, 20) : 1;
  bool aborted = false;
  for (std::int64_t loop = 0; loop < loops && !aborted; ++loop)
  {
    next = loop * tasks / loops;
    end = (loop + 1) * tasks / loops;
    if (threads <= 1)
    {
      work(); // here, not on a pool thread: "one thread" means this one
    }
    else
    {
      vtkSMPTools::For(0, threads, 1, [&](vtkIdType, vtkIdType) { work(); });
    }
    if (loop + 1 < loops)
    {
      self->UpdateProgress(static_cast<double>(end) / tasks);
      aborted = self->GetAbortExecute() != 0;
    }
  }
  if (aborted)
  {
    // The loops that ran marched every task up to `end`; the pixels of the others stay transparent.
    for (std::size_t p = job.TaskBegin(end); p < job.Pixels; ++p)
    {
      job.WriteEmpty(p);
    }
  }
  return aborted;
}

template <typename T>
bool MarchTasks(vtkAlgorithm* self, const T* voxels, const int dims[3], const TransferFunctionTable& table,
  const MinMaxOctree* octree, const MarchSettings& settings, const PixelJob& job,
  vtkSMPThreadLocal<MarchCounters>& counters)
{
  // The marcher that `settings` ask for, over the flat volume.
  bool aborted = false;
  const FlatVolume<T> volume(voxels, dims);
  WithMarcher<T>(volume, dims, table, octree, settings,
    [&](const auto& marcher) { aborted = MarchTasksWith(self, marcher, job, counters); });
  return aborted;
}

} // namespace orc

/// Instantiates orc::MarchTasks for voxels of type T (in the orcMarchTasks*.cxx files).
#define ORC_MARCH_TASKS_FOR(T)                                                                      \
  template bool orc::MarchTasks<T>(vtkAlgorithm*, const T*, const int[3],                            \
    const orc::TransferFunctionTable&, const orc::MinMaxOctree*, const orc::MarchSettings&,         \
    const orc::PixelJob&, vtkSMPThreadLocal<orc::MarchCounters>&)

#endif
