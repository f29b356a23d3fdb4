// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// orc::RunRankLoop for voxels of 8- and 16-bit integers: the types are split over a few files so that
// they compile in parallel (see orcRankLoop.h).
#include "orcRankLoop.txx"

ORC_RANK_LOOP_FOR(char);
ORC_RANK_LOOP_FOR(signed char);
ORC_RANK_LOOP_FOR(unsigned char);
ORC_RANK_LOOP_FOR(short);
ORC_RANK_LOOP_FOR(unsigned short);
