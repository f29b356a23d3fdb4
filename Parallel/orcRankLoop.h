// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @brief   one rank's render loop over the distributed shared buffer (the paper's section 2.5)
 *
 * Take a task from the queue (or steal one); find which bricks its rays will read; fetch those that
 * are neither this rank's own nor in its cache, all together; march the task's pixels on the worker
 * threads; repeat. When no rank has work left, finish. Meanwhile the other ranks' brick and steal
 * requests are served whenever this rank waits, and between chunks of a march. The next task's
 * bricks are asked for before the current task is marched, so that their transfer overlaps the work.
 *
 * The bricks a task needs are found from the screen, once per frame (BrickFootprints): a brick is
 * needed by the tasks whose pixels its projection covers, which holds every brick their rays can
 * reach, without marching them twice. A brick whose whole range is transparent under the transfer
 * function is never needed nor read: its samples are empty.
 *
 * If a task's remote bricks cannot all fit in the cache at once, the task is marched on this thread
 * alone, and each missing brick is fetched when a sample first needs it (the paper's page-fault-like
 * miss), evicting the least recently used one: this is the regime in which a small cache thrashes.
 *
 * All MPI calls are made by the calling thread; the worker threads (vtkSMPTools) only march.
 *
 * The loop is a template on the voxel type whose marchers over bricks make most of this module's
 * code, so it is compiled a few types to a file (orcRankLoop*.cxx, from orcRankLoop.txx), in
 * parallel. This header only declares.
 */
#ifndef orcRankLoop_h
#define orcRankLoop_h

#include "orcBrickExchange.h"
#include "orcRayMarcher.h"
#include "orcSharedBuffer.h"
#include "orcTaskQueue.h"

#include "vtkSMPThreadLocal.h"

#include <string>
#include <vector>

class vtkAlgorithm;
class vtkMPIController;

namespace orc
{

/// What a task's rays read (the remote bricks) when this rank last marched it, if it did.
struct TaskReads
{
  bool Known = false;
  std::vector<int> Bricks;
};

/**
 * The loop above, for one rank: collective over `ranks`. Writes the pixels of the tasks this rank
 * did into job.Result (the others stay as they were); returns a problem, or an empty string.
 *
 * The bricks of the next task are asked for before the current task is marched, so their transfer
 * overlaps the work; the march goes in chunks, between which the rank serves the others' requests.
 * Contiguous shares follow `expectedCosts` (TaskQueue::ContiguousShareBegin: one a task, the same on
 * every rank, or empty); `taskNanoseconds` gets the march time of each task this rank did (0 for the
 * others), which summed over the ranks are the next frame's expected costs.
 *
 * The composite march fetches its bricks on demand: a ray that reaches a brick this rank does not
 * hold parks there, and once a task's pixels are marched, the bricks its parked rays await are
 * fetched and the rays go on, round by round, until none is left (so only bricks that samples read
 * move). `taskReads` keeps, by task, the remote bricks this rank's rays read when it last marched
 * the task: those are asked for first, and for the next task while this one is marched. After a
 * first frame, a task this rank did not march before (stolen, or moved by the contiguous shares)
 * asks for the bricks its footprint may reach (orc::BrickFootprints) instead; in a first frame
 * nothing is asked for before the march. A task whose bricks to ask for would not fit in the cache
 * at once is all on demand. The intensity projections and preintegration, which read single
 * samples, fetch the bricks a task's footprint may reach before it is marched, always.
 */
template <typename T>
std::string RunRankLoop(vtkAlgorithm* self, vtkMPIController* ranks, SharedBuffer& in,
  const TransferFunctionTable& table, const MinMaxOctree* octree, const int dims[3],
  const MarchSettings& settings, const PixelJob& job,
  vtkSMPThreadLocal<MarchCounters>& counters, Schedule schedule, TaskDirection direction,
  const std::vector<std::int64_t>& expectedCosts, RankStatistics& statistics,
  std::vector<std::int64_t>& marchedTasks, std::vector<std::int64_t>& taskNanoseconds,
  std::vector<TaskReads>& taskReads);

} // namespace orc

#endif
