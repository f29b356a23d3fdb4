/**
 * @brief   one rank's render loop over the distributed shared buffer (the paper's section 2.5)
 *
 * Take a task from the queue (or steal one); find which bricks its rays will read; fetch those that
 * are neither this rank's own nor in its cache, all together; march the task's pixels on the worker
 * threads; repeat. When no rank has work left, finish. Meanwhile the other ranks' brick and steal
 * requests are served whenever this rank waits, and between tasks.
 *
 * The bricks a task needs are found by a dry run of its rays: the same octree walk and the same
 * sample positions as the real march, which records the brick of each sample instead of reading it.
 * Early termination can only take fewer samples, so the set is complete. A brick whose whole range is
 * transparent under the transfer function is neither recorded nor read: its samples are empty.
 *
 * If a task's remote bricks cannot all fit in the cache at once, the task is marched on this thread
 * alone, and each missing brick is fetched when a sample first needs it (the paper's page-fault-like
 * miss), evicting the least recently used one: this is the regime in which a small cache thrashes.
 *
 * All MPI calls are made by the calling thread; the worker threads (vtkSMPTools) only march.
 */
#ifndef orcRankLoop_h
#define orcRankLoop_h

#include "orcBrickExchange.h"
#include "orcBrickStore.h"
#include "orcRayMarcher.h"
#include "orcSharedBuffer.h"
#include "orcTaskQueue.h"

#include "vtkAlgorithm.h"
#include "vtkMPIController.h"
#include "vtkNew.h"
#include "vtkSMPThreadLocal.h"
#include "vtkSMPTools.h"
#include "vtkTimerLog.h"

#include <algorithm>
#include <atomic>
#include <functional>
#include <string>
#include <vector>

namespace orc
{

/// The voxels as bricks: a rank's own bricks and its cache. Used as a RayMarcher source.
template <typename T>
class BrickedVolume
{
public:
  BrickedVolume(const BrickLayout& layout, const std::vector<const char*>& table,
    const std::vector<NodeState>& brickStates, const std::function<const char*(int)>* fault)
    : Layout(layout)
    , Table(table)
    , States(brickStates)
    , Fault(fault)
  {
    const int n = layout.GetNumberOfBricks();
    this->Boxes.resize(6 * static_cast<std::size_t>(n));
    for (int b = 0; b < n; ++b)
    {
      layout.VoxelBox(b, &this->Boxes[6 * b]);
    }
  }

  bool Stencil(const int cell[3], const T*& corner, std::ptrdiff_t& row, std::ptrdiff_t& slice) const
  {
    const int brick = this->Layout.BrickOfCell(cell);
    if (this->States[brick] == NodeState::Transparent)
    {
      return false; // every sample in it reads opacity 0: leave it unread
    }
    const char* voxels = this->Table[brick];
    if (!voxels)
    {
      voxels = this->Fault ? (*this->Fault)(brick) : nullptr;
      if (!voxels)
      {
        this->Missing = true;
        return false;
      }
    }
    const int* box = &this->Boxes[6 * brick];
    row = box[1] - box[0] + 1;
    slice = row * (box[3] - box[2] + 1);
    corner = reinterpret_cast<const T*>(voxels) + (cell[0] - box[0]) + (cell[1] - box[2]) * row +
      (cell[2] - box[4]) * slice;
    return true;
  }

  /// True if a sample found its brick absent (a bug in the prefetch; reported, never silent).
  bool HadMissingBrick() const { return this->Missing; }

private:
  const BrickLayout& Layout;
  const std::vector<const char*>& Table;
  const std::vector<NodeState>& States;
  const std::function<const char*(int)>* Fault;
  std::vector<int> Boxes;
  mutable std::atomic<bool> Missing{ false };
};

/// A RayMarcher source that reads nothing: it marks the brick of every sample.
template <typename T>
class BrickRecorder
{
public:
  BrickRecorder(const BrickLayout& layout, const std::vector<NodeState>& brickStates,
    std::vector<std::uint8_t>& marks)
    : Layout(layout)
    , States(brickStates)
    , Marks(marks)
  {
  }
  bool Stencil(const int cell[3], const T*&, std::ptrdiff_t&, std::ptrdiff_t&) const
  {
    const int brick = this->Layout.BrickOfCell(cell);
    if (this->States[brick] != NodeState::Transparent)
    {
      this->Marks[brick] = 1;
    }
    return false;
  }

private:
  const BrickLayout& Layout;
  const std::vector<NodeState>& States;
  std::vector<std::uint8_t>& Marks;
};

/**
 * The loop above, for one rank: collective over `ranks`. Writes the pixels of the tasks this rank
 * did into job.Result (the others stay as they were); returns a problem, or an empty string.
 */
template <typename T>
std::string RunRankLoop(vtkAlgorithm* self, vtkMPIController* ranks, SharedBuffer& in,
  const TransferFunctionTable& table, const MinMaxOctree* octree, const int dims[3],
  const MarchSettings& settings, const PixelJob& job,
  vtkSMPThreadLocal<MarchCounters>& counters, Schedule schedule, RankStatistics& statistics)
{
  // Progress: this rank's share of the tasks (an abort cannot be honoured alone: ranks depend on
  // each other's bricks until all are done).
  const double share = std::max(1.0, double(job.NumberOfTasks()) / ranks->GetNumberOfProcesses());
  TaskQueue queue;
  queue.Assign(schedule, job.NumberOfTasks(), ranks->GetLocalProcessId(), ranks->GetNumberOfProcesses());
  in.Store.ResetPeak();
  BrickExchange exchange(ranks, in.Store, queue, statistics);
  const int bricks = in.Layout.GetNumberOfBricks();
  std::vector<std::uint8_t> needed(bricks);
  vtkSMPThreadLocal<std::vector<std::uint8_t>> localMarks;
  vtkNew<vtkTimerLog> timer;
  bool missing = false;

  const std::function<const char*(int)> fault = [&](int brick) -> const char* {
    ++statistics.CacheMisses;
    exchange.FetchBricks({ brick }, nullptr);
    return in.Store.Find(brick);
  };
  const BrickedVolume<T> prefetched(in.Layout, in.Store.Table(), in.BrickStates, nullptr);
  const BrickedVolume<T> faulting(in.Layout, in.Store.Table(), in.BrickStates, &fault);
  const RayMarcher<T, BrickedVolume<T>> marcher(prefetched, dims, table, octree, settings);
  const RayMarcher<T, BrickedVolume<T>> faultMarcher(faulting, dims, table, octree, settings);

  for (;;)
  {
    exchange.Poll();
    if (queue.Empty())
    {
      if (TaskQueue::Steals(schedule) && exchange.Steal())
      {
        continue;
      }
      break;
    }
    const std::int64_t task = queue.Take();
    const std::size_t first = job.TaskBegin(task), last = job.TaskEnd(task);
    timer->StartTimer();

    // Which bricks will this task's rays read? A dry run over the same samples says.
    vtkSMPTools::For(static_cast<vtkIdType>(first), static_cast<vtkIdType>(last), 16,
      [&](vtkIdType b, vtkIdType e) {
        std::vector<std::uint8_t>& marks = localMarks.Local();
        marks.resize(bricks);
        const BrickRecorder<T> recorder(in.Layout, in.BrickStates, marks);
        const RayMarcher<T, BrickRecorder<T>> dryRun(recorder, dims, table, octree, settings);
        MarchCounters ignored;
        MarchPixels(dryRun, job, static_cast<std::size_t>(b), static_cast<std::size_t>(e), ignored);
      });
    std::fill(needed.begin(), needed.end(), 0);
    for (std::vector<std::uint8_t>& marks : localMarks)
    {
      for (int b = 0; b < static_cast<int>(marks.size()); ++b)
      {
        needed[b] |= marks[b];
        marks[b] = 0;
      }
    }
    std::vector<int> fetch;
    std::size_t remoteBytes = 0;
    for (int b = 0; b < bricks; ++b)
    {
      if (!needed[b] || in.Store.IsOwn(b))
      {
        continue;
      }
      remoteBytes += in.Store.BrickBytes(b);
      if (in.Store.Find(b))
      {
        ++statistics.CacheHits;
      }
      else
      {
        fetch.push_back(b);
      }
    }
    timer->StopTimer();
    statistics.BusySeconds += timer->GetElapsedTime();

    if (remoteBytes <= in.Store.GetCacheBudget())
    {
      // Fetch the missing bricks together, then march on every thread.
      statistics.CacheMisses += fetch.size();
      exchange.FetchBricks(fetch, &needed);
      timer->StartTimer();
      vtkSMPTools::For(static_cast<vtkIdType>(first), static_cast<vtkIdType>(last), 16,
        [&](vtkIdType b, vtkIdType e) {
          MarchPixels(marcher, job, static_cast<std::size_t>(b), static_cast<std::size_t>(e),
            counters.Local());
        });
      missing = missing || prefetched.HadMissingBrick();
    }
    else
    {
      // Too many bricks for the cache at once: march here, fetching each brick on its first miss.
      ++statistics.FaultedTasks;
      timer->StartTimer();
      MarchPixels(faultMarcher, job, first, last, counters.Local());
    }
    timer->StopTimer();
    statistics.BusySeconds += timer->GetElapsedTime();
    ++statistics.TasksDone;
    self->UpdateProgress(std::min(0.99, statistics.TasksDone / share));
  }
  exchange.Finish();
  statistics.Evictions = static_cast<double>(in.Store.GetEvictions());
  statistics.OwnBrickBytes = static_cast<double>(in.Store.GetOwnBytes());
  statistics.PeakCacheBytes = static_cast<double>(in.Store.GetPeakCacheBytes());
  statistics.PeakBrickBytes = statistics.OwnBrickBytes + statistics.PeakCacheBytes;
  return missing ? "Internal error: a brick was missing during a prefetched march." : "";
}

} // namespace orc

#endif
