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
    this->Row = layout.GetSlotDims()[0];
    this->Slice = this->Row * layout.GetSlotDims()[1];
    this->SlotVoxels = static_cast<std::ptrdiff_t>(layout.GetSlotVoxels());
    this->Voxels.resize(layout.GetNumberOfBricks());
    for (int b = 0; b < layout.GetNumberOfBricks(); ++b)
    {
      this->Voxels[b] = static_cast<std::ptrdiff_t>(layout.SlotVoxels(b));
    }
    this->Apron = apron;
    this->Shift = -1;
    for (int shift = 0; shift < 31; ++shift)
    {
      this->Shift = (1 << shift) == size ? shift : this->Shift;
    }
    std::copy(bricks, bricks + 3, this->Counts);
  }

  /// log2 of the brick size, or -1 if it is not a power of two.
  int SizeShift() const { return this->Shift; }
  int GetApron() const { return this->Apron; }
  const int* BrickCounts() const { return this->Counts; }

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
  /// A brick's row and slice strides (its slot's: the same for every brick).
  void Strides(int, std::ptrdiff_t& row, std::ptrdiff_t& slice) const
  {
    row = this->Row;
    slice = this->Slice;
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
  /// The elements a brick is stored in (BrickLayout::SlotVoxels), and those of a whole slot.
  std::ptrdiff_t NumberOfVoxels(int brick) const { return this->Voxels[brick]; }
  std::ptrdiff_t NumberOfSlotVoxels() const { return this->SlotVoxels; }

private:
  std::vector<int> BrickOf[3], Local[3];
  std::vector<std::ptrdiff_t> Voxels;
  std::ptrdiff_t Row = 0, Slice = 0, SlotVoxels = 0;
  int BricksX = 0, BricksXY = 0, Size = 0, Apron = 0, Shift = -1;
  int Counts[3] = { 0, 0, 0 };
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
    , ZeroSlot(static_cast<std::size_t>(lookup.NumberOfSlotVoxels()), T(0))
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

  /**
   * Whether the march's lanes may read each sample's brick themselves (SampleRun::BrickSlots): where
   * bricks are a power of two of cells (the default 32) and their slots are indexed in 32 bits.
   */
  bool LanesCanCrossBricks() const
  {
    return this->Lookup.SizeShift() >= 0 &&
      this->Lookup.NumberOfSlotVoxels() * static_cast<std::ptrdiff_t>(sizeof(T)) < (std::ptrdiff_t(1) << 31);
  }

  /**
   * A run over bricks lane by lane: the slots held now (the store's table: a transparent brick held
   * is read too, its samples' opacity 0 found rather than known), the bricks' geometry, and the zero
   * slot that the lanes of bricks not held read.
   */
  void PrepareLaneRun(SampleRun& run) const
  {
    run.BrickSlots = this->Table.data();
    run.BrickShift = this->Lookup.SizeShift();
    run.BrickApron = this->Lookup.GetApron();
    for (int a = 0; a < 3; ++a) // a loop, not std::copy: GCC 12 calls memmove for these
    {
      run.BrickCounts[a] = this->Lookup.BrickCounts()[a];
    }
    this->Lookup.Strides(0, run.RowStride, run.SliceStride);
    run.Voxels = this->ZeroSlot.data();
    const std::ptrdiff_t count = this->Lookup.NumberOfSlotVoxels(); // the zero slot's
    run.LastWord = static_cast<std::int32_t>(count * static_cast<std::ptrdiff_t>(sizeof(T)) - 4);
    run.LastPair = static_cast<std::int32_t>(count - 2);
  }

  /**
   * Mark the bricks the lanes read for `count` samples (their ids, in sample order) as read. A ray
   * leaves a brick (a convex box) once: samples i and i + 7 in one brick have every sample between
   * them in it too, so eight at a time need one look.
   */
  void MarkLaneReads(const std::int32_t* bricks, int count) const
  {
    if (!this->Reads)
    {
      return;
    }
    int last = -1;
    const auto mark = [&](int brick) {
      if (brick != last)
      {
        last = brick;
        this->Reads[brick].store(1, std::memory_order_relaxed);
      }
    };
    int i = 0;
    for (; i + 8 <= count; i += 8)
    {
      if (bricks[i] == bricks[i + 7])
      {
        mark(bricks[i]);
        continue;
      }
      for (int n = i; n < i + 8; ++n)
      {
        mark(bricks[n]);
      }
    }
    for (; i < count; ++i)
    {
      mark(bricks[i]);
    }
  }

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
  const std::vector<T> ZeroSlot;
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

/**
 * One rank's loop over the shared buffer for one frame (RunRankLoop): the tasks it takes or steals;
 * for each, how its bricks are found (its rays' reads of the frame before, its footprint, or on demand
 * as its rays park) and fetched; its march on the rank's threads; and the end that every rank shares.
 */
template <typename T>
class RankLoop
{
public:
  RankLoop(vtkAlgorithm* self, vtkMPIController* ranks, SharedBuffer& in,
    const TransferFunctionTable& table, const MinMaxOctree* octree, const int dims[3],
    const MarchSettings& settings, const PixelJob& job, vtkSMPThreadLocal<MarchCounters>& counters,
    Schedule schedule, TaskDirection direction, const std::vector<std::int64_t>& expectedCosts,
    RankStatistics& statistics, std::vector<std::int64_t>& marchedTasks,
    std::vector<std::int64_t>& taskNanoseconds, std::vector<TaskReads>& taskReads);

  /// Every task, then the end (collective); a problem, or an empty string.
  std::string Run();

private:
  using Bricked = BrickedVolume<T>;
  using Marcher = RayMarcher<T, Bricked>;
  using StepMarcher = NodeStepMarcher<T, Bricked>;

  /// Work on this rank's threads: its wall time is busy time (and returned), its CPU time `cpu`'s.
  double Busy(RankStatistics::Statistic cpu, const std::function<void()>& work);

  // -- Which bricks a task needs, and asking for them ----------------------------------------------
  TaskPlan Plan(std::int64_t task);
  /// The next task: this rank's own, or stolen; its plan (Task -1: no work left anywhere).
  TaskPlan PlanNext();
  /// Ask for the plan's remote bricks that are not held now.
  void Request(TaskPlan& p);
  /// A brick fetched at its first miss, waiting for it (the faulting march's source).
  const char* Fault(int brick);
  void Pin(const std::vector<int>& ids);
  void UnpinAll();

  // -- Marching --------------------------------------------------------------------------------------
  /// A task whose bricks are asked for before it is marched; `next` is planned (and asked for, if
  /// both fit in the cache: then `requested`) meanwhile. Returns the march's time.
  double MarchFetched(TaskPlan& current, TaskPlan& next, bool& requested);
  /// A task with more bricks than the cache holds, fetched as the march misses them.
  double MarchFaulting(const TaskPlan& current, TaskPlan& next, bool& requested);
  /// Work over [0, n) on this rank's threads (here, with one: a parallel loop costs).
  void InParallel(std::size_t n, const std::function<void(std::size_t, std::size_t)>& work);
  /// A task's pixels chunk by chunk (`pixels` marches [b, e) of the job's order), a poll between,
  /// timed as one (the clocks are system calls, too dear per chunk). Returns the time.
  double MarchChunks(std::int64_t task, const std::function<void(std::size_t, std::size_t)>& pixels);
  /// Pixels [first, last) with the prefetched (or faulting) source.
  void MarchPrefetched(bool faults, std::size_t first, std::size_t last, MarchCounters& mine);
  template <typename M>
  double MarchOnDemand(const M& m, const TaskPlan& planned);
  template <typename M, typename Rays>
  std::size_t NextFetchRound(const M& m, Rays& waiting, std::vector<int>& round) const;
  void FetchRound(const std::vector<int>& round, std::vector<std::uint8_t>& fetched);
  template <typename Rays>
  void CollectParked(vtkSMPThreadLocal<Rays>& parked, Rays& waiting);
  void KeepReads(std::int64_t task, const std::vector<std::uint8_t>& fetched);
  /// A task done: its pixels this rank's, its time the next frame's cost, the progress.
  void FinishTask(std::int64_t task, double marched);
  /// The end every rank shares, whatever went wrong on it; the problem, and the statistics.
  std::string End();

  /// Assign the queue and reset the cache's peak, before the exchange (which reads the queue).
  static bool Prepare(TaskQueue& queue, SharedBuffer& in, Schedule schedule, TaskDirection direction,
    const std::vector<std::int64_t>& expectedCosts, vtkMPIController* ranks, const PixelJob& job);
  /// `reads` laid out for the job's tasks; true if none is known (a first frame).
  static bool LayOutReads(std::vector<TaskReads>& reads, const PixelJob& job);

  vtkAlgorithm* Self;
  vtkMPIController* Ranks;
  SharedBuffer& In;
  const PixelJob& Job;
  vtkSMPThreadLocal<MarchCounters>& Counters;
  const Schedule TaskSchedule;
  RankStatistics& Statistics;
  std::vector<std::int64_t>& MarchedTasks;
  std::vector<std::int64_t>& TaskNanoseconds;
  std::vector<TaskReads>& KnownReads;

  // Progress: this rank's share of the tasks (an abort cannot be honoured alone: ranks depend on
  // each other's bricks until all are done).
  const double Share;
  TaskQueue Queue;
  const bool Prepared;
  BrickExchange Exchange;
  const int Bricks;
  const std::size_t Budget;
  const BrickLookup Lookup;
  vtkNew<vtkTimerLog> Timer;
  const double CpuStart;

  // Rays fetch their bricks on demand, parking where one is absent (FetchesOnDemand); or the
  // bricks a task's rays may read are found from their footprints on the screen (made when first
  // needed, once a frame) and fetched before the task is marched.
  const bool OnDemand;
  const bool FirstFrame;
  std::unique_ptr<BrickFootprints> Footprints;

  const std::function<const char*(int)> FaultIn;
  std::vector<std::atomic<std::uint8_t>> ReadNow; // by brick: read in the task being marched
  const Bricked Prefetched, Faulting, Parking;
  const Marcher PrefetchedMarcher, FaultingMarcher, ParkingMarcher;
  // For a maximum error, each leaf at its own step (orc::NodeStepMarcher) instead.
  std::unique_ptr<const StepMarcher> SteppedPrefetched, SteppedFaulting, SteppedParking;
  static constexpr std::size_t Chunk = 64; // pixels marched between two polls
  const int Threads;

  // The bricks that must stay in the cache (by brick id), and which are set.
  std::vector<std::uint8_t> Pinned;
  std::vector<int> PinnedIds;
};

template <typename T>
RankLoop<T>::RankLoop(vtkAlgorithm* self, vtkMPIController* ranks, SharedBuffer& in,
  const TransferFunctionTable& table, const MinMaxOctree* octree, const int dims[3],
  const MarchSettings& settings, const PixelJob& job, vtkSMPThreadLocal<MarchCounters>& counters,
  Schedule schedule, TaskDirection direction, const std::vector<std::int64_t>& expectedCosts,
  RankStatistics& statistics, std::vector<std::int64_t>& marchedTasks,
  std::vector<std::int64_t>& taskNanoseconds, std::vector<TaskReads>& taskReads)
  : Self(self)
  , Ranks(ranks)
  , In(in)
  , Job(job)
  , Counters(counters)
  , TaskSchedule(schedule)
  , Statistics(statistics)
  , MarchedTasks(marchedTasks)
  , TaskNanoseconds(taskNanoseconds)
  , KnownReads(taskReads)
  , Share(std::max(1.0, double(job.NumberOfTasks()) / ranks->GetNumberOfProcesses()))
  , Prepared(Prepare(this->Queue, in, schedule, direction, expectedCosts, ranks, job))
  , Exchange(ranks, in.Store, this->Queue, statistics)
  , Bricks(in.Layout.GetNumberOfBricks())
  , Budget(in.Store.GetCacheBudget())
  , Lookup(in.Layout)
  , CpuStart(ProcessCpuSeconds())
  , OnDemand(FetchesOnDemand(settings))
  , FirstFrame(LayOutReads(taskReads, job))
  , FaultIn([this](int brick) { return this->Fault(brick); })
  , ReadNow(this->OnDemand ? this->Bricks : 0)
  , Prefetched(this->Lookup, in.Store.Table(), in.BrickStates, nullptr)
  , Faulting(this->Lookup, in.Store.Table(), in.BrickStates, &this->FaultIn)
  , Parking(this->Lookup, in.Store.Table(), in.BrickStates, nullptr, true, this->ReadNow.data())
  , PrefetchedMarcher(this->Prefetched, dims, table, octree, settings)
  , FaultingMarcher(this->Faulting, dims, table, octree, settings)
  , ParkingMarcher(this->Parking, dims, table, octree, settings)
  , Threads(vtkSMPTools::GetEstimatedNumberOfThreads())
  , Pinned(this->Bricks)
{
  marchedTasks.clear();
  taskNanoseconds.assign(static_cast<std::size_t>(job.NumberOfTasks()), 0);
  if (MarchesByNodeSteps(settings, octree))
  {
    this->SteppedPrefetched.reset(new StepMarcher(this->Prefetched, dims, octree, settings));
    this->SteppedFaulting.reset(new StepMarcher(this->Faulting, dims, octree, settings));
    this->SteppedParking.reset(new StepMarcher(this->Parking, dims, octree, settings));
  }
}

template <typename T>
bool RankLoop<T>::Prepare(TaskQueue& queue, SharedBuffer& in, Schedule schedule,
  TaskDirection direction, const std::vector<std::int64_t>& expectedCosts, vtkMPIController* ranks,
  const PixelJob& job)
{
  queue.Assign(schedule, job.NumberOfTasks(), ranks->GetLocalProcessId(),
    ranks->GetNumberOfProcesses(), direction, expectedCosts);
  in.Store.ResetPeak();
  return true;
}

template <typename T>
bool RankLoop<T>::LayOutReads(std::vector<TaskReads>& reads, const PixelJob& job)
{
  if (reads.size() != static_cast<std::size_t>(job.NumberOfTasks()))
  {
    reads.assign(static_cast<std::size_t>(job.NumberOfTasks()), {}); // another image's tasks
  }
  return std::none_of(reads.begin(), reads.end(), [](const TaskReads& r) { return r.Known; });
}

template <typename T>
std::string RankLoop<T>::Run()
{
  const int rank = this->Ranks->GetLocalProcessId();
  const bool injectFault = TestSwitch("ORC_TEST_FAIL_RANK") == rank;
  const int malformedMessage = rank == 0 ? TestSwitch("ORC_TEST_CORRUPT_MESSAGE") : -1;
  TaskPlan current = this->PlanNext();
  bool requested = false; // current's bricks already asked for, while the previous task ran
  while (current.Task >= 0 && !this->Exchange.Aborted())
  {
    TaskPlan next;
    const double marched = this->OnDemand || current.RemoteBytes <= this->Budget
      ? this->MarchFetched(current, next, requested)
      : this->MarchFaulting(current, next, requested);
    this->FinishTask(current.Task, marched);
    current = std::move(next);
    if (malformedMessage > 0 && this->Statistics[RankStatistics::TasksDone] == 1)
    {
      this->Exchange.SendMalformedMessage(malformedMessage); // the next rank is to abort the render
    }
    if (injectFault)
    {
      // As an error in the middle of a render: every other rank is told, and stops too.
      this->Exchange.Abort("rank " + std::to_string(rank) +
        ": injected fault (ORC_TEST_FAIL_RANK), this rank stops after its first task.");
      break;
    }
  }
  return this->End();
}

template <typename T>
double RankLoop<T>::Busy(RankStatistics::Statistic cpu, const std::function<void()>& work)
{
  const double cpuBefore = ProcessCpuSeconds();
  this->Timer->StartTimer();
  work();
  this->Timer->StopTimer();
  this->Statistics[RankStatistics::BusySeconds] += this->Timer->GetElapsedTime();
  this->Statistics[cpu] += ProcessCpuSeconds() - cpuBefore;
  return this->Timer->GetElapsedTime();
}

template <typename T>
TaskPlan RankLoop<T>::Plan(std::int64_t task)
{
  TaskPlan p;
  p.Task = task;
  const TaskReads& read = this->KnownReads[static_cast<std::size_t>(task)];
  if (!this->OnDemand || (!read.Known && !this->FirstFrame))
  {
    // Planned; or on demand, a task this rank did not march the frame before (stolen, or moved by
    // the contiguous shares): its footprint.
    if (!this->Footprints)
    {
      this->Busy(RankStatistics::CpuPlanningSeconds, [&] {
        this->Footprints.reset(new BrickFootprints(this->In.Layout, this->In.BrickStates, this->Job));
      });
    }
    this->Footprints->Needed(task, p.Needed);
  }
  else
  {
    // On demand, what the task's rays read when this rank last marched it is asked for first (a
    // still or slowly turning camera reads the same again); the rest is fetched as rays park.
    for (const int b : read.Bricks)
    {
      if (b < this->Bricks && this->In.BrickStates[b] != NodeState::Transparent)
      {
        p.Needed.push_back(b);
      }
    }
  }
  for (const int b : p.Needed)
  {
    p.RemoteBytes += this->In.Store.IsLocal(b) ? 0 : this->In.Store.BrickBytes(b);
  }
  if (this->OnDemand && p.RemoteBytes > this->Budget)
  {
    p = TaskPlan(); // more than the cache holds at once: all on demand
    p.Task = task;
  }
  return p;
}

template <typename T>
TaskPlan RankLoop<T>::PlanNext()
{
  this->Exchange.Poll();
  if (this->Queue.Empty() && !(TaskQueue::Steals(this->TaskSchedule) && this->Exchange.Steal()))
  {
    return TaskPlan();
  }
  return this->Plan(this->Queue.Take());
}

template <typename T>
void RankLoop<T>::Request(TaskPlan& p)
{
  p.Fetch.clear();
  for (const int b : p.Needed)
  {
    if (!this->In.Store.IsLocal(b))
    {
      if (this->In.Store.Find(b))
      {
        // Hits; on demand, they are counted as the task reads them (KeepReads).
        this->Statistics[RankStatistics::CacheHits] += this->OnDemand ? 0 : 1;
      }
      else
      {
        p.Fetch.push_back(b);
      }
    }
  }
  this->Statistics[RankStatistics::CacheMisses] += p.Fetch.size();
  this->Exchange.RequestBricks(p.Fetch);
}

template <typename T>
const char* RankLoop<T>::Fault(int brick)
{
  if (this->Exchange.Aborted())
  {
    return nullptr; // the render is stopping: ask for nothing more
  }
  ++this->Statistics[RankStatistics::CacheMisses];
  this->Exchange.RequestBricks({ brick });
  this->Exchange.AwaitBricks();
  return this->In.Store.Find(brick);
}

template <typename T>
void RankLoop<T>::Pin(const std::vector<int>& ids)
{
  for (const int b : ids)
  {
    this->Pinned[b] = 1;
  }
  this->PinnedIds.insert(this->PinnedIds.end(), ids.begin(), ids.end());
}

template <typename T>
void RankLoop<T>::UnpinAll()
{
  for (const int b : this->PinnedIds)
  {
    this->Pinned[b] = 0;
  }
  this->PinnedIds.clear();
}

template <typename T>
double RankLoop<T>::MarchFetched(TaskPlan& current, TaskPlan& next, bool& requested)
{
  this->UnpinAll();
  this->Pin(current.Needed);
  this->Exchange.SetPinned(&this->Pinned);
  if (!requested)
  {
    this->Request(current);
  }
  this->Exchange.AwaitBricks();
  // Ask for the next task's bricks now, if both tasks' bricks fit in the cache together.
  next = this->PlanNext();
  requested = next.Task >= 0 && current.RemoteBytes + next.RemoteBytes <= this->Budget;
  if (requested)
  {
    this->Pin(next.Needed);
    this->Request(next);
  }
  // What the polls between the chunks spent serving other ranks is taken out of the march.
  const double servingBefore = this->Statistics[RankStatistics::CpuServingSeconds];
  double marched;
  if (!this->OnDemand)
  {
    marched = this->MarchChunks(current.Task, [&](std::size_t b, std::size_t e) {
      this->MarchPrefetched(false, b, e, this->Counters.Local());
    });
  }
  else if (this->SteppedParking)
  {
    marched = this->MarchOnDemand(*this->SteppedParking, current);
  }
  else
  {
    marched = this->MarchOnDemand(this->ParkingMarcher, current);
  }
  this->Statistics[RankStatistics::CpuMarchSeconds] -=
    this->Statistics[RankStatistics::CpuServingSeconds] - servingBefore;
  return marched;
}

template <typename T>
double RankLoop<T>::MarchFaulting(const TaskPlan& current, TaskPlan& next, bool& requested)
{
  // Marched here, fetching each brick on its first miss (nothing else is on its way: a next task is
  // only asked for when both fit).
  ++this->Statistics[RankStatistics::FaultedTasks];
  this->Exchange.SetPinned(nullptr);
  const double marched = this->Busy(RankStatistics::CpuMarchSeconds, [&] {
    this->MarchPrefetched(
      true, this->Job.TaskBegin(current.Task), this->Job.TaskEnd(current.Task), this->Counters.Local());
  });
  next = this->PlanNext();
  requested = false;
  return marched;
}

template <typename T>
void RankLoop<T>::InParallel(std::size_t n, const std::function<void(std::size_t, std::size_t)>& work)
{
  if (this->Threads <= 1)
  {
    work(0, n);
    return;
  }
  vtkSMPTools::For(0, static_cast<vtkIdType>(n), 16,
    [&](vtkIdType b, vtkIdType e) { work(static_cast<std::size_t>(b), static_cast<std::size_t>(e)); });
}

template <typename T>
double RankLoop<T>::MarchChunks(
  std::int64_t task, const std::function<void(std::size_t, std::size_t)>& pixels)
{
  const std::size_t begin = this->Job.TaskBegin(task), end = this->Job.TaskEnd(task);
  return this->Busy(RankStatistics::CpuMarchSeconds, [&] {
    for (std::size_t first = begin; first < end && !this->Exchange.Aborted(); first += Chunk)
    {
      this->InParallel(std::min(end, first + Chunk) - first,
        [&](std::size_t b, std::size_t e) { pixels(first + b, first + e); });
      this->Exchange.Poll();
    }
  });
}

template <typename T>
void RankLoop<T>::MarchPrefetched(bool faults, std::size_t first, std::size_t last, MarchCounters& mine)
{
  if (this->SteppedPrefetched)
  {
    MarchPixels(faults ? *this->SteppedFaulting : *this->SteppedPrefetched, this->Job, first, last, mine);
  }
  else
  {
    MarchPixels(faults ? this->FaultingMarcher : this->PrefetchedMarcher, this->Job, first, last, mine);
  }
}

/**
 * A task's march with its bricks fetched on demand: its pixels chunk by chunk, a poll between; then,
 * round by round, the bricks that the parked rays await (as many as the cache holds at once, pinned
 * while they are read) and the rays that awaited them, until no ray is parked. Returns the march's
 * time (the waits for bricks left out).
 */
template <typename T>
template <typename M>
double RankLoop<T>::MarchOnDemand(const M& m, const TaskPlan& planned)
{
  using Rays = std::vector<ParkedRay<typename M::RayWalk>>;
  vtkSMPThreadLocal<Rays> parkedHere;
  Rays waiting;
  double marched = this->MarchChunks(planned.Task, [&](std::size_t b, std::size_t e) {
    MarchPixels(m, this->Job, b, e, this->Counters.Local(), &parkedHere.Local());
  });
  this->CollectParked(parkedHere, waiting);
  std::vector<std::uint8_t> fetched(this->Bricks); // by brick: fetched for this task
  for (const int b : planned.Fetch)
  {
    fetched[b] = 1;
  }
  while (!waiting.empty() && !this->Exchange.Aborted())
  {
    std::vector<int> round;
    const std::size_t resumed = this->NextFetchRound(m, waiting, round);
    this->FetchRound(round, fetched);
    if (this->Exchange.Aborted())
    {
      break;
    }
    marched += this->Busy(RankStatistics::CpuMarchSeconds, [&] {
      this->InParallel(resumed, [&](std::size_t b, std::size_t e) {
        ResumeParkedRays(m, this->Job, waiting, b, e, this->Counters.Local(), parkedHere.Local());
      });
    });
    waiting.erase(waiting.begin(), waiting.begin() + static_cast<std::ptrdiff_t>(resumed));
    this->CollectParked(parkedHere, waiting);
  }
  this->KeepReads(planned.Task, fetched);
  return marched;
}

/// Sort the parked rays by the brick they await and take this round's bricks: the first awaited
/// ones that fit in the cache together (one at least). Returns how many rays await them (the first).
template <typename T>
template <typename M, typename Rays>
std::size_t RankLoop<T>::NextFetchRound(const M&, Rays& waiting, std::vector<int>& round) const
{
  std::sort(waiting.begin(), waiting.end(), [](const auto& a, const auto& b) {
    return M::AwaitedBrick(a.W) < M::AwaitedBrick(b.W);
  });
  std::size_t bytes = 0, rays = 0;
  for (; rays < waiting.size(); ++rays)
  {
    const int b = M::AwaitedBrick(waiting[rays].W);
    if (round.empty() || round.back() != b)
    {
      if (!round.empty() && bytes + this->In.Store.BrickBytes(b) > this->Budget)
      {
        break;
      }
      round.push_back(b);
      bytes += this->In.Store.BrickBytes(b);
    }
  }
  return rays;
}

/// Fetch a round's bricks (those not held), pinned, and wait for them (serving others meanwhile).
template <typename T>
void RankLoop<T>::FetchRound(const std::vector<int>& round, std::vector<std::uint8_t>& fetched)
{
  this->UnpinAll();
  this->Pin(round);
  this->Exchange.SetPinned(&this->Pinned);
  std::vector<int> fetch;
  for (const int b : round)
  {
    if (!this->In.Store.Find(b))
    {
      fetch.push_back(b);
      fetched[b] = 1;
    }
  }
  this->Statistics[RankStatistics::CacheMisses] += fetch.size();
  ++this->Statistics[RankStatistics::FetchRounds];
  this->Exchange.RequestBricks(fetch);
  this->Exchange.AwaitBricks();
}

/// Move the rays the threads parked to `waiting` (and count them).
template <typename T>
template <typename Rays>
void RankLoop<T>::CollectParked(vtkSMPThreadLocal<Rays>& parked, Rays& waiting)
{
  const std::size_t before = waiting.size();
  for (Rays& rays : parked)
  {
    waiting.insert(waiting.end(), rays.begin(), rays.end());
    rays.clear();
  }
  this->Statistics[RankStatistics::ParkedRays] += waiting.size() - before;
}

/// The remote bricks the task read: kept for its next march, counted as hits where the task did not
/// fetch them, and marked used in the cache (LRU).
template <typename T>
void RankLoop<T>::KeepReads(std::int64_t task, const std::vector<std::uint8_t>& fetched)
{
  TaskReads& known = this->KnownReads[static_cast<std::size_t>(task)];
  known.Known = true;
  known.Bricks.clear();
  for (int b = 0; b < this->Bricks; ++b)
  {
    if (!this->ReadNow[b].load(std::memory_order_relaxed))
    {
      continue; // (a load, not an exchange: a locked exchange a brick a task costs)
    }
    this->ReadNow[b].store(0, std::memory_order_relaxed);
    if (!this->In.Store.IsLocal(b))
    {
      this->Statistics[RankStatistics::CacheHits] += fetched[b] ? 0 : 1;
      this->In.Store.Find(b);
      known.Bricks.push_back(b);
    }
  }
}

template <typename T>
void RankLoop<T>::FinishTask(std::int64_t task, double marched)
{
  ++this->Statistics[RankStatistics::TasksDone];
  this->MarchedTasks.push_back(task); // its pixels are this rank's to send
  this->TaskNanoseconds[static_cast<std::size_t>(task)] =
    std::max<std::int64_t>(1, std::llround(marched * 1e9));
  this->Self->UpdateProgress(std::min(0.99, this->Statistics[RankStatistics::TasksDone] / this->Share));
}

template <typename T>
std::string RankLoop<T>::End()
{
  // Every rank ends the same way, whatever went wrong on it, so that no rank waits for another.
  this->Exchange.SetPinned(nullptr);
  this->Exchange.Finish();
  const bool leftover = this->Exchange.HasLeftoverMessage(); // collective
  if (this->Exchange.Aborted())
  {
    return "The render was aborted: " + this->Exchange.GetProblem();
  }
  if (this->Prefetched.HadMissingBrick() || this->Parking.HadMissingBrick())
  {
    return "Internal error: a brick was missing during a prefetched march.";
  }
  if (leftover)
  {
    return "Internal error: a message of the shared buffer was left over after the render.";
  }
  RankStatistics& s = this->Statistics;
  s[RankStatistics::CpuSeconds] = ProcessCpuSeconds() - this->CpuStart;
  s[RankStatistics::CpuWaitingSeconds] = s[RankStatistics::CpuSeconds] -
    s[RankStatistics::CpuPlanningSeconds] - s[RankStatistics::CpuMarchSeconds] -
    s[RankStatistics::CpuServingSeconds];
  const BrickStore& store = this->In.Store;
  s[RankStatistics::Evictions] = static_cast<double>(store.GetEvictions());
  s[RankStatistics::OwnBrickBytes] = static_cast<double>(store.GetOwnBytes());
  s[RankStatistics::HostSharedBytes] = static_cast<double>(store.GetHostSharedBytes());
  s[RankStatistics::PeakCacheBytes] = static_cast<double>(store.GetPeakCacheBytes());
  s[RankStatistics::PeakBrickBytes] = s[RankStatistics::OwnBrickBytes] + s[RankStatistics::PeakCacheBytes];
  return "";
}

template <typename T>
std::string RunRankLoop(vtkAlgorithm* self, vtkMPIController* ranks, SharedBuffer& in,
  const TransferFunctionTable& table, const MinMaxOctree* octree, const int dims[3],
  const MarchSettings& settings, const PixelJob& job,
  vtkSMPThreadLocal<MarchCounters>& counters, Schedule schedule, TaskDirection direction,
  const std::vector<std::int64_t>& expectedCosts, RankStatistics& statistics,
  std::vector<std::int64_t>& marchedTasks, std::vector<std::int64_t>& taskNanoseconds,
  std::vector<TaskReads>& taskReads)
{
  RankLoop<T> loop(self, ranks, in, table, octree, dims, settings, job, counters, schedule, direction,
    expectedCosts, statistics, marchedTasks, taskNanoseconds, taskReads);
  return loop.Run();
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
