// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
#include "orcMinMaxOctree.h"

namespace orc
{

void MinMaxOctree::Initialize(const int pointDims[3], int leafSize)
{
  this->LeafSize = leafSize;
  this->Levels.clear();
  this->Blocks = BlockGrid();
  int dims[3];
  for (int axis = 0; axis < 3; ++axis)
  {
    this->PointDims[axis] = pointDims[axis];
    const int cells = pointDims[axis] - 1;
    dims[axis] = (cells + leafSize - 1) / leafSize;
    this->LeafOfCell[axis].resize(cells);
    for (int i = 0; i < cells; ++i)
    {
      this->LeafOfCell[axis][i] = i / leafSize;
    }
  }
  int span = leafSize;
  for (;;)
  {
    Level level;
    std::copy(dims, dims + 3, level.Dims);
    level.Span = span;
    const size_t count = static_cast<size_t>(dims[0]) * dims[1] * dims[2];
    level.Min.resize(count);
    level.Max.resize(count);
    level.State.assign(count, NodeState::Translucent);
    this->Levels.push_back(std::move(level));
    if (dims[0] == 1 && dims[1] == 1 && dims[2] == 1)
    {
      break;
    }
    for (int& d : dims)
    {
      d = (d + 1) / 2;
    }
    span *= 2;
  }
}

void MinMaxOctree::InitializeOccupancy()
{
  BlockGrid& blocks = this->Blocks;
  for (int axis = 0; axis < 3; ++axis)
  {
    blocks.Dims[axis] = (this->PointDims[axis] - 1 + BlockSize - 1) / BlockSize;
  }
  blocks.Span = BlockSize;
  const size_t count = static_cast<size_t>(blocks.Dims[0]) * blocks.Dims[1] * blocks.Dims[2];
  blocks.Min.resize(count);
  blocks.Max.resize(count);
  blocks.State.assign(count, NodeState::Translucent);
  ResetRanges(blocks, 0, blocks.Dims[2]);
}

template <typename V>
void MinMaxOctree::Coarsen(const RangedGrid<V>& fine, Level& coarse, int factor, int zBegin, int zEnd)
{
  // Gradient bounds go up with the ranges where both levels have them (leaves made from blocks
  // take theirs from the blocks' too).
  const bool gradients = !fine.GradientMax.empty() && !coarse.GradientMax.empty();
  for (int c = zBegin; c < zEnd; ++c)
  {
    for (int b = 0; b < coarse.Dims[1]; ++b)
    {
      for (int a = 0; a < coarse.Dims[0]; ++a)
      {
        double lo = std::numeric_limits<double>::infinity(), hi = -lo, steepest = 0.0, gentlest = lo;
        for (int z = c * factor; z < std::min((c + 1) * factor, fine.Dims[2]); ++z)
        {
          for (int y = b * factor; y < std::min((b + 1) * factor, fine.Dims[1]); ++y)
          {
            for (int x = a * factor; x < std::min((a + 1) * factor, fine.Dims[0]); ++x)
            {
              const size_t i = fine.Index(x, y, z);
              lo = std::min(lo, static_cast<double>(fine.Min[i]));
              hi = std::max(hi, static_cast<double>(fine.Max[i]));
              steepest = gradients ? std::max(steepest, fine.GradientMax[i]) : steepest;
              gentlest = gradients ? std::min(gentlest, fine.GradientMin[i]) : gentlest;
            }
          }
        }
        const size_t i = coarse.Index(a, b, c);
        coarse.Min[i] = lo;
        coarse.Max[i] = hi;
        if (gradients)
        {
          coarse.GradientMin[i] = gentlest;
          coarse.GradientMax[i] = steepest;
        }
      }
    }
  }
}

void MinMaxOctree::ComputeLeavesFromOccupancy(int leafZBegin, int leafZEnd)
{
  Coarsen(this->Blocks, this->Levels[0], this->LeafSize / BlockSize, leafZBegin, leafZEnd);
}

void MinMaxOctree::ResetLeaves(int leafZBegin, int leafZEnd)
{
  ResetRanges(this->Levels[0], leafZBegin, leafZEnd);
}

void MinMaxOctree::ComputeUpperLevels()
{
  for (size_t l = 1; l < this->Levels.size(); ++l)
  {
    Coarsen(this->Levels[l - 1], this->Levels[l], 2, 0, this->Levels[l].Dims[2]);
  }
}

void MinMaxOctree::PrepareGradientBounds()
{
  const auto prepare = [](NodeGrid& level) {
    level.GradientMin.assign(level.State.size(), 0.0);
    level.GradientMax.assign(level.State.size(), 0.0);
  };
  prepare(this->Blocks);
  for (Level& level : this->Levels)
  {
    prepare(level);
  }
}

template <typename V>
void MinMaxOctree::ClassifyLevel(RangedGrid<V>& level, const TransferFunctionTable& table,
  const GradientOpacityTable* gradient, const double gradientStretch[2])
{
  const bool bounded = gradient && !level.GradientMax.empty();
  for (size_t i = 0; i < level.State.size(); ++i)
  {
    // A node of only NaN voxels has an empty range (min > max): nothing in it can be seen.
    NodeState state = level.Min[i] > level.Max[i] ? NodeState::Transparent
                                                   : table.Classify(level.Min[i], level.Max[i]);
    if (state != NodeState::Transparent && bounded)
    {
      // A little beyond the bounds: a sample's magnitude is computed in another order. A node the
      // scalars call opaque stays so unless it is transparent: the walk marches it whole either way,
      // in long stretches (its gradients may still take some samples' opacity).
      const double gentlest = level.GradientMin[i] * gradientStretch[0] * (1.0 - 1e-9);
      const double steepest = level.GradientMax[i] * gradientStretch[1] * (1.0 + 1e-9);
      const NodeState both = gradient->Classify(table, level.Min[i], level.Max[i], gentlest, steepest);
      state = both == NodeState::Transparent ? both : state;
    }
    level.State[i] = state;
  }
}

void MinMaxOctree::Classify(
  const TransferFunctionTable& table, const GradientOpacityTable* gradient, const double gradientStretch[2])
{
  const double none[2] = { 0.0, 0.0 };
  gradientStretch = gradientStretch ? gradientStretch : none;
  for (Level& level : this->Levels)
  {
    ClassifyLevel(level, table, gradient, gradientStretch);
  }
  ClassifyLevel(this->Blocks, table, gradient, gradientStretch);
  const Level& leaves = this->Levels[0];
  this->LeafReach.assign(leaves.State.size(), 0);
  int lo[3] = { leaves.Dims[0], leaves.Dims[1], leaves.Dims[2] }, hi[3] = { 0, 0, 0 }; // in leaves
  for (int c = 0; c < leaves.Dims[2]; ++c)
  {
    for (int b = 0; b < leaves.Dims[1]; ++b)
    {
      for (int a = 0; a < leaves.Dims[0]; ++a)
      {
        const NodeState state = leaves.State[leaves.Index(a, b, c)];
        int reach = 0;
        while (state != NodeState::Translucent && reach + 1 < this->GetNumberOfLevels())
        {
          const Level& parent = this->Levels[reach + 1];
          const int up = reach + 1;
          if (parent.State[parent.Index(a >> up, b >> up, c >> up)] != state)
          {
            break;
          }
          ++reach;
        }
        this->LeafReach[leaves.Index(a, b, c)] = static_cast<std::uint8_t>(reach);
        if (state != NodeState::Transparent)
        {
          const int node[3] = { a, b, c };
          for (int k = 0; k < 3; ++k)
          {
            lo[k] = std::min(lo[k], node[k]);
            hi[k] = std::max(hi[k], node[k] + 1);
          }
        }
      }
    }
  }
  for (int k = 0; k < 3; ++k)
  {
    this->VisibleLo[k] = lo[k] * this->LeafSize;
    this->VisibleHi[k] = std::min(hi[k] * this->LeafSize, this->PointDims[k] - 1);
  }
  this->ComputeTransparentLeaps();
}

void MinMaxOctree::ComputeTransparentLeaps()
{
  // The largest cube of transparent leaves with its corner at a leaf is one more than the smallest of
  // the cubes at its seven neighbours towards the octant (their union, with the leaf, covers the
  // bigger cube). Each octant is computed as the one towards higher indices, on a grid mirrored
  // along the axes its rays go down, padded by one layer of "beyond the volume" ahead; row by row,
  // from the far corner back: first the least of the six neighbours in the rows ahead (which the
  // compiler vectorizes), then the chain along the row itself.
  const Level& leaves = this->Levels[0];
  const int* n = leaves.Dims;
  const std::size_t count = leaves.State.size();
  if (count > MaximumLeapLeaves)
  {
    this->TransparentLeaps.clear(); // too many leaves to keep 8 bytes each: ancestors only
    return;
  }
  this->TransparentLeaps.assign(8 * count, 0);
  const std::size_t px = n[0] + 1, py = n[1] + 1;
  std::vector<std::uint8_t> grid(px * py * (n[2] + 1)), ahead(px);
  const auto at = [&](int a, int b, int c) { return grid.data() + (c * py + b) * px + a; };
  for (int octant = 0; octant < 8; ++octant)
  {
    const bool down[3] = { (octant & 1) != 0, (octant & 2) != 0, (octant & 4) != 0 };
    std::uint8_t* leap = this->TransparentLeaps.data() + octant * count;
    std::fill(grid.begin(), grid.end(), static_cast<std::uint8_t>(MaximumLeap)); // the padding
    for (int c = n[2] - 1; c >= 0; --c)
    {
      for (int b = n[1] - 1; b >= 0; --b)
      {
        const std::uint8_t* up = at(0, b + 1, c);
        const std::uint8_t* next = at(0, b, c + 1);
        const std::uint8_t* both = at(0, b + 1, c + 1);
        for (int a = 0; a < n[0]; ++a)
        {
          ahead[a] = std::min({ up[a], up[a + 1], next[a], next[a + 1], both[a], both[a + 1] });
        }
        std::uint8_t* row = at(0, b, c);
        const std::size_t first = (static_cast<std::size_t>(down[2] ? n[2] - 1 - c : c) * n[1] +
                                    (down[1] ? n[1] - 1 - b : b)) * n[0];
        for (int a = n[0] - 1; a >= 0; --a)
        {
          const std::size_t i = first + (down[0] ? n[0] - 1 - a : a);
          const int smallest = std::min(ahead[a], row[a + 1]);
          row[a] = leaves.State[i] == NodeState::Transparent
            ? static_cast<std::uint8_t>(std::min(smallest + 1, MaximumLeap))
            : 0;
          leap[i] = row[a];
        }
      }
    }
  }
}

size_t MinMaxOctree::GetNumberOfNodes() const
{
  size_t count = 0;
  for (const Level& level : this->Levels)
  {
    count += level.State.size();
  }
  return count;
}

} // namespace orc
