// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
#include "orcTileEntryBounds.h"

#include "orcMinMaxOctree.h"
#include "orcRayCamera.h"

#include <algorithm>
#include <cmath>

namespace orc
{

namespace
{

/// The finest level with at most `budget` nodes that are not transparent (the root, if none has).
int FinestLevelWithin(const MinMaxOctree& octree, std::int64_t budget)
{
  const int levels = octree.GetNumberOfLevels();
  for (int l = 0; l + 1 < levels; ++l)
  {
    const std::vector<NodeState>& states = octree.GetLevel(l).State;
    const auto seen = std::count_if(
      states.begin(), states.end(), [](NodeState s) { return s != NodeState::Transparent; });
    if (seen <= budget)
    {
      return l;
    }
  }
  return levels - 1;
}

} // namespace

void TileEntryBounds::Compute(const RayCamera& camera, const MinMaxOctree& octree, int width, int height)
{
  this->TilesX = (width + TileSize - 1) >> TileShift;
  this->TilesY = (height + TileSize - 1) >> TileShift;
  this->Bounds.assign(static_cast<std::size_t>(this->TilesX) * this->TilesY, HUGE_VAL);
  this->Level = FinestLevelWithin(octree, MaximumBoxes);
  this->Boxes = 0;
  const MinMaxOctree::Level& level = octree.GetLevel(this->Level);
  for (int c = 0; c < level.Dims[2]; ++c)
  {
    for (int b = 0; b < level.Dims[1]; ++b)
    {
      for (int a = 0; a < level.Dims[0]; ++a)
      {
        if (level.State[level.Index(a, b, c)] == NodeState::Transparent)
        {
          continue;
        }
        // The node's cells, as a box in continuous index coordinates (a cell i spans [i, i + 1]).
        const int node[3] = { a, b, c };
        double lo[3], hi[3];
        for (int k = 0; k < 3; ++k)
        {
          int first, last;
          octree.NodeBounds(this->Level, node[k], k, first, last);
          lo[k] = first;
          hi[k] = last;
        }
        ++this->Boxes;
        const double nearest = camera.BoxNearestDistance(lo, hi);
        int footprint[4] = { 0, width - 1, 0, height - 1 }; // a corner behind the eye: everywhere
        camera.BoxFootprint(lo, hi, footprint);
        const int x0 = std::max(footprint[0], 0), x1 = std::min(footprint[1], width - 1);
        const int y0 = std::max(footprint[2], 0), y1 = std::min(footprint[3], height - 1);
        for (int ty = y0 >> TileShift; x0 <= x1 && ty <= y1 >> TileShift; ++ty)
        {
          double* row = this->Bounds.data() + static_cast<std::size_t>(ty) * this->TilesX;
          for (int tx = x0 >> TileShift; tx <= x1 >> TileShift; ++tx)
          {
            row[tx] = std::min(row[tx], nearest);
          }
        }
      }
    }
  }
}

} // namespace orc
