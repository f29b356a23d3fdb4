// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// orc::MarchTasks for voxels of 8- and 16-bit integers: the types are split over a few files so that
// they compile in parallel (see orcMarchTasks.h).
#include "orcMarchTasks.txx"

ORC_MARCH_TASKS_FOR(char);
ORC_MARCH_TASKS_FOR(signed char);
ORC_MARCH_TASKS_FOR(unsigned char);
ORC_MARCH_TASKS_FOR(short);
ORC_MARCH_TASKS_FOR(unsigned short);
