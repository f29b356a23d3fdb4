// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
/**
 * @brief   a frame's march of its tasks, for one voxel type
 *
 * The tasks go to this process's threads over the flat volume (on several ranks, vtkPOctreeRayCaster
 * gives them to the paper's per-rank loop instead). The march is a template on the voxel type whose
 * marchers make most of the library's code, so it is compiled apart from vtkOctreeRayCaster.cxx, a few
 * types to a file (orcMarchTasks*.cxx, from orcMarchTasks.txx), and those files compile in parallel.
 * This header only declares.
 */
#ifndef orcMarchTasks_h
#define orcMarchTasks_h

#include "orcRayMarcher.h"

#include "vtkSMPThreadLocal.h"

class vtkAlgorithm;

namespace orc
{

/**
 * March every task of `job` for voxels of type T (`voxels`, the whole volume of `dims`) on this
 * process's threads, and write its pixels. Returns whether the algorithm's abort stopped it early.
 */
template <typename T>
bool MarchTasks(vtkAlgorithm* self, const T* voxels, const int dims[3], const TransferFunctionTable& table,
  const MinMaxOctree* octree, const MarchSettings& settings, const PixelJob& job,
  vtkSMPThreadLocal<MarchCounters>& counters);

} // namespace orc

#endif
