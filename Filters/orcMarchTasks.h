// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @brief   a frame's march of its tasks, for one voxel type
 *
 * On one rank, the tasks go to this rank's threads over the flat volume; on several, to the paper's
 * per-rank loop over the distributed shared buffer (orcRankLoop.h). Both are templates on the voxel
 * type whose marchers make most of the library's code, so they are compiled apart from
 * vtkOctreeRayCaster.cxx, a few types to a file (orcMarchTasks*.cxx, from orcMarchTasks.txx), and
 * those files compile in parallel. This header only declares.
 */
#ifndef orcMarchTasks_h
#define orcMarchTasks_h

#include "orcBrickExchange.h"
#include "orcRayMarcher.h"
#include "orcSharedBuffer.h"
#include "orcTaskQueue.h"

#include "vtkSMPThreadLocal.h"

#include <string>

class vtkAlgorithm;
class vtkMPIController;

namespace orc
{

/**
 * March every task of `job` for voxels of type T and write its pixels. With `ranks` null, on this
 * rank's threads over `voxels`, the whole volume (`buffer`, `schedule` and `statistics` unused);
 * `aborted` tells whether the algorithm's abort stopped it early. With `ranks`, collectively over
 * them, from the bricks of `buffer` (`voxels` unused), by `schedule`, with this rank's figures in
 * `statistics`. Returns a problem, or an empty string.
 */
template <typename T>
std::string MarchTasks(vtkAlgorithm* self, vtkMPIController* ranks, SharedBuffer& buffer, const T* voxels,
  const int dims[3], const TransferFunctionTable& table, const MinMaxOctree* octree,
  const MarchSettings& settings, const PixelJob& job, vtkSMPThreadLocal<MarchCounters>& counters,
  Schedule schedule, RankStatistics& statistics, bool& aborted);

} // namespace orc

#endif
