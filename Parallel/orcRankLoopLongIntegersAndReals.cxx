// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// orc::RunRankLoop for voxels of long long integers, float and double: the types are split over a
// few files so that they compile in parallel (see orcRankLoop.h).
#include "orcRankLoop.txx"

ORC_RANK_LOOP_FOR(long long);
ORC_RANK_LOOP_FOR(unsigned long long);
ORC_RANK_LOOP_FOR(float);
ORC_RANK_LOOP_FOR(double);
