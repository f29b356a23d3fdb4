// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// orc::MarchTasks for voxels of long long integers, float and double: the types are split over a
// few files so that they compile in parallel (see orcMarchTasks.h).
#include "orcMarchTasks.txx"

ORC_MARCH_TASKS_FOR(long long);
ORC_MARCH_TASKS_FOR(unsigned long long);
ORC_MARCH_TASKS_FOR(float);
ORC_MARCH_TASKS_FOR(double);
