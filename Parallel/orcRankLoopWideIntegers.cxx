// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// orc::RunRankLoop for voxels of int and long integers: the types are split over a few files so that
// they compile in parallel (see orcRankLoop.h).
#include "orcRankLoop.txx"

ORC_RANK_LOOP_FOR(int);
ORC_RANK_LOOP_FOR(unsigned int);
ORC_RANK_LOOP_FOR(long);
ORC_RANK_LOOP_FOR(unsigned long);
