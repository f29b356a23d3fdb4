// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   orc::TaskQueue
 * @brief   one rank's queue of image tasks, and the schedules that fill it (the paper's section 2.3)
 *
 * A task is a run of SegmentLength pixels of the pixel order (the Hilbert curve). The schedules:
 *  - Contiguous: the curve cut into one equal run of tasks per rank (static contiguous);
 *  - Interleaved: task t to rank t mod N (static interleaved, round-robin);
 *  - Stealing: contiguous at first, then idle ranks steal (dynamic: distributed queues, stealing):
 *    the default, as a rank's run of the curve keeps its bricks together frame after frame;
 *  - InterleavedStealing: round-robin at first, then stealing: the paper's best.
 * A contiguous share may follow the tasks' costs in an earlier frame (their march times, the same on
 * every rank): each rank's run of the curve then holds an equal part of the frame's expected cost
 * instead of an equal count of tasks, so that the ranks finish together with little stealing, and a
 * thief's stolen tasks (whose bricks it seldom holds) are few.
 * The owner takes tasks from the front; a thief is given the back half. A rank's share can be taken
 * backwards along the pixel order (TaskDirection): every other frame, so that the bricks a frame read
 * last, which the rank's least-recently-used cache holds, are those the next frame reads first, and a
 * camera path whose frames need more remote bricks than the cache holds does not miss on every one.
 */
#ifndef orcTaskQueue_h
#define orcTaskQueue_h

#include "OctreeRayCastParallelModule.h" // for export macro

#include <cstdint>
#include <deque>
#include <vector>

namespace orc
{

enum class Schedule : int
{
  Contiguous = 0,
  Interleaved = 1,
  Stealing = 2,
  InterleavedStealing = 3
};

/// The order a rank takes its share of the tasks in: along the pixel order, or against it.
enum class TaskDirection : int
{
  Forward = 0,
  Backward = 1
};

class OCTREERAYCASTPARALLEL_EXPORT TaskQueue
{
public:
  /// Fill the queue with this rank's share of `tasks` tasks under the schedule, to be taken in
  /// `direction` along the pixel order. A contiguous share follows `costs` (ContiguousShareBegin).
  void Assign(Schedule schedule, std::int64_t tasks, int rank, int ranks,
    TaskDirection direction = TaskDirection::Forward, const std::vector<std::int64_t>& costs = {});

  /**
   * The first task of rank `rank`'s contiguous share (`ranks` for the end): tasks * rank / ranks, or,
   * with one cost a task (any unit, at least 0, not all 0), the first task whose middle lies at or
   * past rank / ranks of the costs' sum along the curve. Integer arithmetic, so that every rank finds
   * the same cuts from the same costs, and the shares tile the tasks.
   */
  static std::int64_t ContiguousShareBegin(
    std::int64_t tasks, int rank, int ranks, const std::vector<std::int64_t>& costs = {});

  static bool Steals(Schedule s) { return s == Schedule::Stealing || s == Schedule::InterleavedStealing; }

  bool Empty() const { return this->Tasks.empty(); }
  std::size_t Size() const { return this->Tasks.size(); }
  /// The next task of the owner.
  std::int64_t Take();
  /// The back half of the queue (rounded down), for a thief.
  std::vector<std::int64_t> GiveHalf();
  void Add(const std::vector<std::int64_t>& tasks);
  /// The tasks of the whole render, over all ranks: ids 0 .. GetNumberOfTasks() - 1.
  std::int64_t GetNumberOfTasks() const { return this->TaskCount; }

private:
  std::deque<std::int64_t> Tasks;
  std::int64_t TaskCount = 0;
};

} // namespace orc

#endif
