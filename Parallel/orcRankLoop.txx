// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// The definition of orc::RunRankLoop (see orcRankLoop.h), included by the files that instantiate it
// for their voxel types with ORC_RANK_LOOP_FOR.
#ifndef orcRankLoop_txx
#define orcRankLoop_txx

#include "orcRankLoop.h"

#include "orcBrickExchange.h"
#include "orcBrickStore.h"
#include "orcNodeStepMarcher.h"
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
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace orc
{

/// Which brick holds a cell, and where in it: per-axis tables, so no division per sample.
class BrickLookup
{
public:
  explicit BrickLookup(const BrickLayout& layout)
  {
    const int* bricks = layout.GetBrickDims();
    const int size = layout.GetBrickSize(), apron = layout.GetApron();
    for (int a = 0; a < 3; ++a)
    {
      const int cells = bricks[a] * size;
      this->BrickOf[a].resize(cells);
      this->Local[a].resize(cells);
      for (int i = 0; i < cells; ++i)
      {
        this->BrickOf[a][i] = i / size;
        this->Local[a][i] = i - std::max(0, i / size * size - apron); // from the brick's first voxel
      }
    }
    this->BricksX = bricks[0];
    this->BricksXY = bricks[0] * bricks[1];
    this->Size = size;
    const int n = layout.GetNumberOfBricks();
    this->RowSliceStrides.resize(2 * static_cast<std::size_t>(n));
    this->Voxels.resize(n);
    for (int b = 0; b < n; ++b)
    {
      int box[6];
      layout.VoxelBox(b, box);
      this->RowSliceStrides[2 * b] = box[1] - box[0] + 1;
      this->RowSliceStrides[2 * b + 1] = this->RowSliceStrides[2 * b] * (box[3] - box[2] + 1);
      this->Voxels[b] = this->RowSliceStrides[2 * b + 1] * (box[5] - box[4] + 1);
    }
  }

  int Brick(const int cell[3]) const
  {
    return this->BrickOf[2][cell[2]] * this->BricksXY + this->BrickOf[1][cell[1]] * this->BricksX +
      this->BrickOf[0][cell[0]];
  }
  /// The cells of the brick that holds `cell`: [lo, hi) per axis (hi may pass the volume's last cell).
  void Cells(const int cell[3], int lo[3], int hi[3]) const
  {
    for (int a = 0; a < 3; ++a)
    {
      lo[a] = this->BrickOf[a][cell[a]] * this->Size;
      hi[a] = lo[a] + this->Size;
    }
  }
  /// A brick's row and slice strides.
  void Strides(int brick, std::ptrdiff_t& row, std::ptrdiff_t& slice) const
  {
    row = this->RowSliceStrides[2 * brick];
    slice = this->RowSliceStrides[2 * brick + 1];
  }
  /// Offset of the cell's corner voxel in its brick, and the brick's row and slice strides.
  std::ptrdiff_t Offset(int brick, const int cell[3], std::ptrdiff_t& row, std::ptrdiff_t& slice) const
  {
    this->Strides(brick, row, slice);
    return this->Local[0][cell[0]] + this->Local[1][cell[1]] * row + this->Local[2][cell[2]] * slice;
  }
  /// The cell at a brick's corner voxel (from any cell in it), and the brick's voxel count.
  void Corner(const int cell[3], int corner[3]) const
  {
    for (int a = 0; a < 3; ++a)
    {
      corner[a] = cell[a] - this->Local[a][cell[a]];
    }
  }
  std::ptrdiff_t NumberOfVoxels(int brick) const { return this->Voxels[brick]; }

private:
  std::vector<int> BrickOf[3], Local[3];
  std::vector<std::ptrdiff_t> RowSliceStrides, Voxels;
  int BricksX = 0, BricksXY = 0, Size = 0;
};

/**
 * The voxels as bricks: a rank's own bricks and its cache. Used as a RayMarcher source. A brick that
 * is not held is fetched by `fault` (null: none is, and the march is wrong: HadMissingBrick); where
 * `parks`, a run of samples that reaches one parks its ray instead (RayMarcher::Parked), and only the
 * single samples (Sample(): a ray's last, intensity projections, preintegration) fault. `reads`, if
 * given, marks (by brick id) every brick a sample read.
 */
template <typename T>
class BrickedVolume
{
public:
  BrickedVolume(const BrickLookup& lookup, const std::vector<const char*>& table,
    const std::vector<NodeState>& brickStates, const std::function<const char*(int)>* fault,
    bool parks = false, std::atomic<std::uint8_t>* reads = nullptr)
    : Lookup(lookup)
    , Table(table)
    , States(brickStates)
    , Fault(fault)
    , Parks(parks)
    , Reads(reads)
  {
  }

  bool Stencil(const int cell[3], const T*& corner, std::ptrdiff_t& row, std::ptrdiff_t& slice) const
  {
    const int brick = this->Lookup.Brick(cell);
    const char* voxels = this->Resolve(brick);
    if (!voxels)
    {
      return false;
    }
    corner = reinterpret_cast<const T*>(voxels) + this->Lookup.Offset(brick, cell, row, slice);
    return true;
  }

  static constexpr bool IsBricked = true; // runs inside one brick go to the SIMD classifier

  /// Which brick holds a cell.
  int BrickOf(const int cell[3]) const { return this->Lookup.Brick(cell); }
  /// The cells of the brick that holds a cell: [lo, hi) per axis.
  void BrickCells(const int cell[3], int lo[3], int hi[3]) const { this->Lookup.Cells(cell, lo, hi); }

  /// The cell at the corner voxel of the brick that holds `cell`.
  void BrickCorner(const int cell[3], int corner[3]) const { this->Lookup.Corner(cell, corner); }

  /**
   * A brick as one flat array: its voxels, strides and voxel count; or Empty if its samples are known
   * empty (a transparent brick); or, if it is not held, Absent where this source parks rays, else
   * Empty after a fault (faulted in if this source fetches, else recorded as missing).
   */
  BrickRead ReadBrick(
    int brick, const T*& voxels, std::ptrdiff_t& row, std::ptrdiff_t& slice, std::ptrdiff_t& count) const
  {
    if (this->Parks && this->States[brick] != NodeState::Transparent && !this->Table[brick])
    {
      return BrickRead::Absent;
    }
    const char* bytes = this->Resolve(brick);
    if (!bytes)
    {
      return BrickRead::Empty;
    }
    voxels = reinterpret_cast<const T*>(bytes);
    this->Lookup.Strides(brick, row, slice);
    count = this->Lookup.NumberOfVoxels(brick);
    return BrickRead::Voxels;
  }

  /// Whether runs that reach a brick not held park their rays (ReadBrick gives Absent).
  bool ParksRays() const { return this->Parks; }

  /// True if a sample found its brick absent (a bug in the prefetch; reported, never silent).
  bool HadMissingBrick() const { return this->Missing; }

private:
  /// A brick's voxels, or null if its samples are empty (transparent) or it is absent (faulted in if
  /// this source fetches, else recorded as missing).
  const char* Resolve(int brick) const
  {
    if (this->States[brick] == NodeState::Transparent)
    {
      return nullptr; // every sample in it reads opacity 0: leave it unread
    }
    const char* voxels = this->Table[brick];
    if (!voxels)
    {
      voxels = this->Fault ? (*this->Fault)(brick) : nullptr;
      if (!voxels)
      {
        this->Missing = true;
      }
    }
    if (voxels && this->Reads)
    {
      this->Reads[brick].store(1, std::memory_order_relaxed);
    }
    return voxels;
  }

  const BrickLookup& Lookup;
  const std::vector<const char*>& Table;
  const std::vector<NodeState>& States;
  const std::function<const char*(int)>* Fault;
  const bool Parks;
  std::atomic<std::uint8_t>* const Reads;
  mutable std::atomic<bool> Missing{ false };
};

/**
 * Which bricks a task's rays can reach, found once per frame on the screen instead of by marching:
 * each non-transparent brick's voxel box is projected to the image (the bounding rectangle of its 8
 * corners, widened by a pixel against rounding) and each task's pixels have a bounding rectangle; a
 * task needs the bricks whose rectangles meet its own. A ray that passes through a brick's box has its
 * pixel centre inside the box's projection, so the set holds every brick the task's samples read (a
 * brick with a corner behind the eye counts as seen by every task). It holds more, too: bricks behind
 * what stops the rays early, and the corners of the rectangles.
 */
class BrickFootprints
{
public:
  BrickFootprints(const BrickLayout& layout, const std::vector<NodeState>& states, const PixelJob& job)
  {
    const int bricks = layout.GetNumberOfBricks();
    this->Bricks.resize(bricks);
    for (int b = 0; b < bricks; ++b)
    {
      Rectangle& r = this->Bricks[b];
      if (states[b] == NodeState::Transparent)
      {
        r = Rectangle::Empty();
        continue; // meets no task: never read
      }
      int box[6];
      layout.VoxelBox(b, box);
      const double lo[3] = { double(box[0]), double(box[2]), double(box[4]) };
      const double hi[3] = { double(box[1]), double(box[3]), double(box[5]) };
      double image[4];
      r = Rectangle::Everything();
      if (job.Camera->BoxImage(lo, hi, image))
      {
        r = Rectangle{ image[0] - 1.0, image[1] + 1.0, image[2] - 1.0, image[3] + 1.0 };
      }
    }
    const std::int64_t tasks = job.NumberOfTasks();
    this->Tasks.resize(tasks);
    const double perRow = 1.0 / job.Width; // PixelJob::ColumnAndRow

    for (std::int64_t t = 0; t < tasks; ++t)
    {
      int x0 = std::numeric_limits<int>::max(), x1 = -1, y0 = x0, y1 = -1;
      for (std::size_t p = job.TaskBegin(t); p < job.TaskEnd(t); ++p)
      {
        int column, row;
        job.ColumnAndRow(job.Order[p], perRow, column, row);
        x0 = std::min(x0, column);
        x1 = std::max(x1, column);
        y0 = std::min(y0, row);
        y1 = std::max(y1, row);
      }
      this->Tasks[t] =
        x1 < 0 ? Rectangle::Empty() : Rectangle{ double(x0), double(x1), double(y0), double(y1) };
    }
  }

  /// The bricks task `task` can read (never a transparent one), in ascending order.
  void Needed(std::int64_t task, std::vector<int>& needed) const
  {
    needed.clear();
    const Rectangle& t = this->Tasks[task];
    for (std::size_t b = 0; b < this->Bricks.size(); ++b)
    {
      if (this->Bricks[b].Meets(t))
      {
        needed.push_back(static_cast<int>(b));
      }
    }
  }

private:
  /// In pixel coordinates, pixel (i, j)'s centre at (i, j); empty if X0 > X1.
  struct Rectangle
  {
    double X0, X1, Y0, Y1;
    static Rectangle Empty()
    {
      const double inf = std::numeric_limits<double>::infinity();
      return Rectangle{ inf, -inf, inf, -inf };
    }
    static Rectangle Everything()
    {
      const double inf = std::numeric_limits<double>::infinity();
      return Rectangle{ -inf, inf, -inf, inf };
    }
    bool Meets(const Rectangle& o) const
    {
      return this->X0 <= o.X1 && this->X1 >= o.X0 && this->Y0 <= o.Y1 && this->Y1 >= o.Y0;
    }
  };
  std::vector<Rectangle> Bricks;
  std::vector<Rectangle> Tasks;
};

/**
 * Whether tasks fetch their bricks on demand (their rays parked at absent bricks, RayMarcher::Parked)
 * rather than planned from the footprints before they are marched: the composite march, whose runs
 * can park; the intensity projections and preintegration read single samples, which cannot.
 */
inline bool FetchesOnDemand(const MarchSettings& settings)
{
  return settings.Blend == BlendMode::Composite && !settings.Preintegrated;
}

/// What a task needs from the shared buffer, found from the bricks' footprints on the screen.
struct TaskPlan
{
  std::int64_t Task = -1;
  std::vector<int> Needed;          // the bricks its samples read (never transparent ones)
  std::vector<int> Fetch;           // needed remote bricks not held when they were asked for
  std::size_t RemoteBytes = 0;      // bytes of all needed remote bricks
};

template <typename T>
std::string RunRankLoop(vtkAlgorithm* self, vtkMPIController* ranks, SharedBuffer& in,
  const TransferFunctionTable& table, const MinMaxOctree* octree, const int dims[3],
  const MarchSettings& settings, const PixelJob& job,
  vtkSMPThreadLocal<MarchCounters>& counters, Schedule schedule, TaskDirection direction,
  const std::vector<std::int64_t>& expectedCosts, RankStatistics& statistics,
  std::vector<std::int64_t>& marchedTasks, std::vector<std::int64_t>& taskNanoseconds,
  std::vector<TaskReads>& taskReads)
{
  marchedTasks.clear();
  taskNanoseconds.assign(static_cast<std::size_t>(job.NumberOfTasks()), 0);
  // Progress: this rank's share of the tasks (an abort cannot be honoured alone: ranks depend on
  // each other's bricks until all are done).
  const double share = std::max(1.0, double(job.NumberOfTasks()) / ranks->GetNumberOfProcesses());
  TaskQueue queue;
  queue.Assign(schedule, job.NumberOfTasks(), ranks->GetLocalProcessId(), ranks->GetNumberOfProcesses(),
    direction, expectedCosts);
  in.Store.ResetPeak();
  BrickExchange exchange(ranks, in.Store, queue, statistics);
  const int bricks = in.Layout.GetNumberOfBricks();
  const std::size_t budget = in.Store.GetCacheBudget();
  const BrickLookup lookup(in.Layout);
  vtkNew<vtkTimerLog> timer;
  const double cpuStart = ProcessCpuSeconds();
  // Work on this rank's threads: its wall time is busy time (and returned), its CPU time goes to `cpu`.
  const auto busy = [&](RankStatistics::Statistic cpu, const std::function<void()>& work) {
    const double cpuBefore = ProcessCpuSeconds();
    timer->StartTimer();
    work();
    timer->StopTimer();
    statistics[orc::RankStatistics::BusySeconds] += timer->GetElapsedTime();
    statistics[cpu] += ProcessCpuSeconds() - cpuBefore;
    return timer->GetElapsedTime();
  };

  // Rays fetch their bricks on demand, parking where one is absent (FetchesOnDemand); or the
  // bricks a task's rays may read are found from their footprints on the screen, once per frame,
  // and fetched before the task is marched.
  const bool onDemand = FetchesOnDemand(settings);
  if (taskReads.size() != static_cast<std::size_t>(job.NumberOfTasks()))
  {
    taskReads.assign(static_cast<std::size_t>(job.NumberOfTasks()), {}); // another image's tasks
  }
  const bool firstFrame =
    std::none_of(taskReads.begin(), taskReads.end(), [](const TaskReads& r) { return r.Known; });
  std::unique_ptr<BrickFootprints> footprints; // made when first needed
  const auto footprintOf = [&](std::int64_t task, std::vector<int>& needed) {
    if (!footprints)
    {
      busy(RankStatistics::CpuPlanningSeconds,
        [&] { footprints.reset(new BrickFootprints(in.Layout, in.BrickStates, job)); });
    }
    footprints->Needed(task, needed);
  };
  const auto plan = [&](std::int64_t task) {
    TaskPlan p;
    p.Task = task;
    const TaskReads& read = taskReads[static_cast<std::size_t>(task)];
    if (!onDemand || (!read.Known && !firstFrame))
    {
      footprintOf(task, p.Needed); // planned; or on demand, a task this rank did not march before
    }
    else
    {
      // On demand, what the task's rays read when this rank last marched it is asked for first (a
      // still or slowly turning camera reads the same again); the rest is fetched as rays park.
      for (const int b : read.Bricks)
      {
        if (b < bricks && in.BrickStates[b] != NodeState::Transparent)
        {
          p.Needed.push_back(b);
        }
      }
    }
    for (const int b : p.Needed)
    {
      p.RemoteBytes += in.Store.IsLocal(b) ? 0 : in.Store.BrickBytes(b);
    }
    if (onDemand && p.RemoteBytes > budget)
    {
      p = TaskPlan(); // more than the cache holds at once: all on demand
      p.Task = task;
    }
    return p;
  };
  // Ask for the plan's remote bricks that are not held now (hits: those that are).
  const auto request = [&](TaskPlan& p) {
    p.Fetch.clear();
    for (const int b : p.Needed)
    {
      if (!in.Store.IsLocal(b))
      {
        if (in.Store.Find(b))
        {
          statistics[orc::RankStatistics::CacheHits] += onDemand ? 0 : 1; // on demand: as read
        }
        else
        {
          p.Fetch.push_back(b);
        }
      }
    }
    statistics[orc::RankStatistics::CacheMisses] += p.Fetch.size();
    exchange.RequestBricks(p.Fetch);
  };
  // The next task: this rank's own, or stolen; its plan (Task -1: no work left anywhere).
  const auto planNext = [&]() {
    exchange.Poll();
    if (queue.Empty() && !(TaskQueue::Steals(schedule) && exchange.Steal()))
    {
      return TaskPlan();
    }
    return plan(queue.Take());
  };

  const std::function<const char*(int)> fault = [&](int brick) -> const char* {
    if (exchange.Aborted())
    {
      return nullptr; // the render is stopping: ask for nothing more
    }
    ++statistics[orc::RankStatistics::CacheMisses];
    exchange.RequestBricks({ brick });
    exchange.AwaitBricks();
    return in.Store.Find(brick);
  };
  std::vector<std::atomic<std::uint8_t>> reads(onDemand ? bricks : 0); // by brick: read in this task
  const BrickedVolume<T> prefetched(lookup, in.Store.Table(), in.BrickStates, nullptr);
  const BrickedVolume<T> faulting(lookup, in.Store.Table(), in.BrickStates, &fault);
  const BrickedVolume<T> parking(lookup, in.Store.Table(), in.BrickStates, nullptr, true, reads.data());
  const RayMarcher<T, BrickedVolume<T>> marcher(prefetched, dims, table, octree, settings);
  const RayMarcher<T, BrickedVolume<T>> faultMarcher(faulting, dims, table, octree, settings);
  const RayMarcher<T, BrickedVolume<T>> parkingMarcher(parking, dims, table, octree, settings);
  // For a maximum error, each leaf at its own step (orc::NodeStepMarcher) instead.
  std::unique_ptr<const NodeStepMarcher<T, BrickedVolume<T>>> stepped, steppedFaulting, steppedParking;
  if (MarchesByNodeSteps(settings, octree))
  {
    stepped.reset(new NodeStepMarcher<T, BrickedVolume<T>>(prefetched, dims, octree, settings));
    steppedFaulting.reset(new NodeStepMarcher<T, BrickedVolume<T>>(faulting, dims, octree, settings));
    steppedParking.reset(new NodeStepMarcher<T, BrickedVolume<T>>(parking, dims, octree, settings));
  }
  const auto march = [&](bool faults, std::size_t first, std::size_t last, MarchCounters& mine) {
    if (stepped)
    {
      MarchPixels(faults ? *steppedFaulting : *stepped, job, first, last, mine);
    }
    else
    {
      MarchPixels(faults ? faultMarcher : marcher, job, first, last, mine);
    }
  };
  const std::size_t chunk = 64; // pixels marched between two polls
  const int threads = vtkSMPTools::GetEstimatedNumberOfThreads();

  // The bricks that must stay in the cache (by brick id), and which are set.
  std::vector<std::uint8_t> pinned(bricks);
  std::vector<int> pinnedIds;
  const auto pin = [&](const std::vector<int>& ids) {
    for (const int b : ids)
    {
      pinned[b] = 1;
    }
    pinnedIds.insert(pinnedIds.end(), ids.begin(), ids.end());
  };
  const auto unpinAll = [&] {
    for (const int b : pinnedIds)
    {
      pinned[b] = 0;
    }
    pinnedIds.clear();
  };
  // Work over [0, n) on this rank's threads (here, with one: a parallel loop costs).
  const auto inParallel = [&](std::size_t n, const std::function<void(std::size_t, std::size_t)>& work) {
    if (threads <= 1)
    {
      work(0, n);
      return;
    }
    vtkSMPTools::For(0, static_cast<vtkIdType>(n), 16,
      [&](vtkIdType b, vtkIdType e) { work(static_cast<std::size_t>(b), static_cast<std::size_t>(e)); });
  };
  // A task's pixels chunk by chunk on this rank's threads (`pixels` marches [b, e) of the job's
  // order), a poll between; the chunks and polls are timed as one (the clocks are system calls, too
  // dear per chunk). Returns the time.
  const auto marchChunks = [&](std::int64_t task,
                             const std::function<void(std::size_t, std::size_t)>& pixels) {
    const std::size_t begin = job.TaskBegin(task), end = job.TaskEnd(task);
    return busy(RankStatistics::CpuMarchSeconds, [&] {
      for (std::size_t first = begin; first < end && !exchange.Aborted(); first += chunk)
      {
        inParallel(std::min(end, first + chunk) - first,
          [&](std::size_t b, std::size_t e) { pixels(first + b, first + e); });
        exchange.Poll();
      }
    });
  };
  // A task's march with its bricks fetched on demand: its pixels chunk by chunk, a poll between;
  // then, round by round, the bricks that the parked rays await (as many as the cache holds at once,
  // pinned while they are read) and the rays that awaited them, until no ray is parked. Returns the
  // march's time (the waits for bricks left out).
  const auto marchOnDemand = [&](const auto& m, const TaskPlan& planned) {
    const std::int64_t task = planned.Task;
    using Marcher = std::decay_t<decltype(m)>;
    using Rays = std::vector<ParkedRay<typename Marcher::RayWalk>>;
    vtkSMPThreadLocal<Rays> parkedHere;
    Rays waiting;
    const auto collectParked = [&] {
      for (Rays& rays : parkedHere)
      {
        waiting.insert(waiting.end(), rays.begin(), rays.end());
        rays.clear();
      }
    };
    double marched = marchChunks(task, [&](std::size_t b, std::size_t e) {
      MarchPixels(m, job, b, e, counters.Local(), &parkedHere.Local());
    });
    collectParked();
    statistics[orc::RankStatistics::ParkedRays] += waiting.size();
    std::vector<std::uint8_t> fetched(bricks);
    for (const int b : planned.Fetch)
    {
      fetched[b] = 1;
    }
    while (!waiting.empty() && !exchange.Aborted())
    {
      std::sort(waiting.begin(), waiting.end(), [](const auto& a, const auto& b) {
        return Marcher::AwaitedBrick(a.W) < Marcher::AwaitedBrick(b.W);
      });
      // This round's bricks: the first awaited ones that fit in the cache together (one at least).
      std::vector<int> round;
      std::size_t bytes = 0, resumed = 0;
      for (; resumed < waiting.size(); ++resumed)
      {
        const int b = Marcher::AwaitedBrick(waiting[resumed].W);
        if (round.empty() || round.back() != b)
        {
          if (!round.empty() && bytes + in.Store.BrickBytes(b) > budget)
          {
            break;
          }
          round.push_back(b);
          bytes += in.Store.BrickBytes(b);
        }
      }
      unpinAll();
      pin(round);
      exchange.SetPinned(&pinned);
      std::vector<int> fetch;
      for (const int b : round)
      {
        if (!in.Store.Find(b))
        {
          fetch.push_back(b);
          fetched[b] = 1;
        }
      }
      statistics[orc::RankStatistics::CacheMisses] += fetch.size();
      ++statistics[orc::RankStatistics::FetchRounds];
      exchange.RequestBricks(fetch);
      exchange.AwaitBricks();
      if (exchange.Aborted())
      {
        break;
      }
      marched += busy(RankStatistics::CpuMarchSeconds, [&] {
        inParallel(resumed, [&](std::size_t b, std::size_t e) {
          ResumeParkedRays(m, job, waiting, b, e, counters.Local(), parkedHere.Local());
        });
      });
      waiting.erase(waiting.begin(), waiting.begin() + static_cast<std::ptrdiff_t>(resumed));
      const std::size_t before = waiting.size();
      collectParked();
      statistics[orc::RankStatistics::ParkedRays] += waiting.size() - before;
    }
    // Hits: the remote bricks the task read that it did not fetch. Each is marked used (LRU), and
    // the next frame's march of this task asks for them first.
    TaskReads& known = taskReads[static_cast<std::size_t>(task)];
    known.Known = true;
    std::vector<int>& read = known.Bricks;
    read.clear();
    for (int b = 0; b < bricks; ++b)
    {
      if (!reads[b].load(std::memory_order_relaxed))
      {
        continue; // (a load, not an exchange: a locked exchange a brick a task costs)
      }
      reads[b].store(0, std::memory_order_relaxed);
      if (!in.Store.IsLocal(b))
      {
        statistics[orc::RankStatistics::CacheHits] += fetched[b] ? 0 : 1;
        in.Store.Find(b);
        read.push_back(b);
      }
    }
    return marched;
  };
  const bool injectFault = TestSwitch("ORC_TEST_FAIL_RANK") == ranks->GetLocalProcessId();
  const int malformedMessage = ranks->GetLocalProcessId() == 0 ? TestSwitch("ORC_TEST_CORRUPT_MESSAGE") : -1;
  TaskPlan current = planNext();
  bool requested = false; // current's bricks already asked for, while the previous task ran
  while (current.Task >= 0 && !exchange.Aborted())
  {
    TaskPlan next;
    double marched = 0; // the task's march, in seconds: its cost for the next frame's shares
    if (onDemand || current.RemoteBytes <= budget)
    {
      unpinAll();
      pin(current.Needed);
      exchange.SetPinned(&pinned);
      if (!requested)
      {
        request(current);
      }
      exchange.AwaitBricks();
      // Ask for the next task's bricks now, if both tasks' bricks fit in the cache together.
      next = planNext();
      requested = next.Task >= 0 && current.RemoteBytes + next.RemoteBytes <= budget;
      if (requested)
      {
        pin(next.Needed);
        request(next);
      }
      const std::size_t end = job.TaskEnd(current.Task);
      // The task's chunks and the polls between them are timed as one (the clocks are system calls,
      // too dear per chunk); what the polls spent serving other ranks is taken out of the march.
      const double servingBefore = statistics[RankStatistics::CpuServingSeconds];
      marched = !onDemand ? marchChunks(current.Task, [&](std::size_t b, std::size_t e) {
        march(false, b, e, counters.Local());
      })
        : steppedParking ? marchOnDemand(*steppedParking, current)
                         : marchOnDemand(parkingMarcher, current);
      statistics[RankStatistics::CpuMarchSeconds] -=
        statistics[RankStatistics::CpuServingSeconds] - servingBefore;
    }
    else
    {
      // Too many bricks for the cache at once: march here, fetching each brick on its first miss
      // (nothing else is on its way: a next task is only asked for when both fit).
      ++statistics[orc::RankStatistics::FaultedTasks];
      exchange.SetPinned(nullptr);
      marched = busy(RankStatistics::CpuMarchSeconds, [&] {
        march(true, job.TaskBegin(current.Task), job.TaskEnd(current.Task), counters.Local());
      });
      next = planNext();
      requested = false;
    }
    ++statistics[orc::RankStatistics::TasksDone];
    marchedTasks.push_back(current.Task); // its pixels are this rank's to send
    taskNanoseconds[static_cast<std::size_t>(current.Task)] =
      std::max<std::int64_t>(1, std::llround(marched * 1e9));
    self->UpdateProgress(std::min(0.99, statistics[orc::RankStatistics::TasksDone] / share));
    current = std::move(next);
    if (malformedMessage > 0 && statistics[orc::RankStatistics::TasksDone] == 1)
    {
      exchange.SendMalformedMessage(malformedMessage); // the next rank is to abort the render
    }
    if (injectFault)
    {
      // As an error in the middle of a render: every other rank is told, and stops too.
      exchange.Abort("rank " + std::to_string(ranks->GetLocalProcessId()) +
        ": injected fault (ORC_TEST_FAIL_RANK), this rank stops after its first task.");
      break;
    }
  }
  // Every rank ends the same way, whatever went wrong on it, so that no rank waits for another.
  exchange.SetPinned(nullptr);
  exchange.Finish();
  const bool leftover = exchange.HasLeftoverMessage(); // collective
  if (exchange.Aborted())
  {
    return "The render was aborted: " + exchange.GetProblem();
  }
  if (prefetched.HadMissingBrick() || parking.HadMissingBrick())
  {
    return "Internal error: a brick was missing during a prefetched march.";
  }
  if (leftover)
  {
    return "Internal error: a message of the shared buffer was left over after the render.";
  }
  statistics[RankStatistics::CpuSeconds] = ProcessCpuSeconds() - cpuStart;
  statistics[RankStatistics::CpuWaitingSeconds] = statistics[RankStatistics::CpuSeconds] -
    statistics[RankStatistics::CpuPlanningSeconds] - statistics[RankStatistics::CpuMarchSeconds] -
    statistics[RankStatistics::CpuServingSeconds];
  statistics[orc::RankStatistics::Evictions] = static_cast<double>(in.Store.GetEvictions());
  statistics[orc::RankStatistics::OwnBrickBytes] = static_cast<double>(in.Store.GetOwnBytes());
  statistics[orc::RankStatistics::HostSharedBytes] = static_cast<double>(in.Store.GetHostSharedBytes());
  statistics[orc::RankStatistics::PeakCacheBytes] = static_cast<double>(in.Store.GetPeakCacheBytes());
  statistics[orc::RankStatistics::PeakBrickBytes] = statistics[orc::RankStatistics::OwnBrickBytes] + statistics[orc::RankStatistics::PeakCacheBytes];
  return "";
}

} // namespace orc

/// Instantiates orc::RunRankLoop for voxels of type T (in the orcRankLoop*.cxx files).
#define ORC_RANK_LOOP_FOR(T)                                                                        \
  template std::string orc::RunRankLoop<T>(vtkAlgorithm*, vtkMPIController*, orc::SharedBuffer&,     \
    const orc::TransferFunctionTable&, const orc::MinMaxOctree*, const int[3],                      \
    const orc::MarchSettings&, const orc::PixelJob&, vtkSMPThreadLocal<orc::MarchCounters>&,        \
    orc::Schedule, orc::TaskDirection, const std::vector<std::int64_t>&, orc::RankStatistics&,     \
    std::vector<std::int64_t>&, std::vector<std::int64_t>&, std::vector<orc::TaskReads>&)

#endif
