#include "orcMinMaxOctree.h"

namespace orc
{

void MinMaxOctree::Initialize(const int pointDims[3], int leafSize)
{
  this->LeafSize = leafSize;
  this->Levels.clear();
  int dims[3];
  for (int axis = 0; axis < 3; ++axis)
  {
    this->PointDims[axis] = pointDims[axis];
    const int cells = pointDims[axis] - 1;
    dims[axis] = (cells + leafSize - 1) / leafSize;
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

void MinMaxOctree::ResetLeaves(int leafZBegin, int leafZEnd)
{
  Level& leaves = this->Levels[0];
  const size_t layer = static_cast<size_t>(leaves.Dims[0]) * leaves.Dims[1];
  std::fill(leaves.Min.begin() + leafZBegin * layer, leaves.Min.begin() + leafZEnd * layer,
    std::numeric_limits<double>::infinity());
  std::fill(leaves.Max.begin() + leafZBegin * layer, leaves.Max.begin() + leafZEnd * layer,
    -std::numeric_limits<double>::infinity());
}

void MinMaxOctree::ComputeUpperLevels()
{
  for (size_t l = 1; l < this->Levels.size(); ++l)
  {
    const Level& below = this->Levels[l - 1];
    Level& level = this->Levels[l];
    for (int c = 0; c < level.Dims[2]; ++c)
    {
      for (int b = 0; b < level.Dims[1]; ++b)
      {
        for (int a = 0; a < level.Dims[0]; ++a)
        {
          double lo = std::numeric_limits<double>::infinity();
          double hi = -lo;
          for (int cz = 2 * c; cz < std::min(2 * c + 2, below.Dims[2]); ++cz)
          {
            for (int cy = 2 * b; cy < std::min(2 * b + 2, below.Dims[1]); ++cy)
            {
              for (int cx = 2 * a; cx < std::min(2 * a + 2, below.Dims[0]); ++cx)
              {
                const size_t i = below.Index(cx, cy, cz);
                lo = std::min(lo, below.Min[i]);
                hi = std::max(hi, below.Max[i]);
              }
            }
          }
          const size_t i = level.Index(a, b, c);
          level.Min[i] = lo;
          level.Max[i] = hi;
        }
      }
    }
  }
}

void MinMaxOctree::Classify(const TransferFunctionTable& table)
{
  for (Level& level : this->Levels)
  {
    for (size_t i = 0; i < level.State.size(); ++i)
    {
      // A node of only NaN voxels has an empty range (min > max): nothing in it can be seen.
      level.State[i] = level.Min[i] > level.Max[i] ? NodeState::Transparent
                                                   : table.Classify(level.Min[i], level.Max[i]);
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
