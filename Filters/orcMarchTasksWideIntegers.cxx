// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// orc::MarchTasks for voxels of int and long integers: the types are split over a few files so that
// they compile in parallel (see orcMarchTasks.h).
#include "orcMarchTasks.txx"

ORC_MARCH_TASKS_FOR(int);
ORC_MARCH_TASKS_FOR(unsigned int);
ORC_MARCH_TASKS_FOR(long);
ORC_MARCH_TASKS_FOR(unsigned long);
