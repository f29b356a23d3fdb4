/**
 * @class   orc::MinMaxOctree
 * @brief   min-max octree over the cells of a volume (Wilhelms and Van Gelder 1990)
 *
 * The paper's section 1.1: the root holds the minimum and maximum scalar of the whole volume; halving
 * it along x, y and z gives eight children holding the same for their blocks, and so on down to
 * leaves of K x K x K cells. The tree depends neither on the view nor on the transfer function, so it
 * is built once per volume and reused for every render.
 *
 * The tree is stored without pointers, as a pyramid of levels: level 0 is the grid of leaves
 * (ceil(cells / K) along each axis), and each level above halves the one below (rounding up) until a
 * single root remains. Node (a, b, c) of level l covers cells [a K 2^l, (a + 1) K 2^l) along x, and
 * so on, clipped to the volume. Its range is taken over the cell corners, that is the voxels
 * [a K 2^l, (a + 1) K 2^l] inclusive, so it bounds every trilinear sample taken inside the node.
 *
 * NaN voxels are left out of the ranges; the marcher treats samples that touch them as empty.
 *
 * Classify() stores each node's state (transparent, opaque, translucent) under a transfer function,
 * so a ray reads a node's state with one load.
 */
#ifndef orcMinMaxOctree_h
#define orcMinMaxOctree_h

#include "OctreeRayCastFiltersModule.h" // for export macro
#include "orcTransferFunctionTable.h"

#include <algorithm>
#include <cstddef>
#include <limits>
#include <vector>

namespace orc
{

class OCTREERAYCASTFILTERS_EXPORT MinMaxOctree
{
public:
  struct Level
  {
    int Dims[3];  // nodes along each axis
    int Span;     // cells along each edge of a node: K 2^l
    std::vector<double> Min, Max;
    std::vector<NodeState> State;
    size_t Index(int a, int b, int c) const
    {
      return (static_cast<size_t>(c) * this->Dims[1] + b) * this->Dims[0] + a;
    }
  };

  /// Lay out the levels for a volume of `pointDims` voxels (at least 2 per axis) and leaf size K >= 1.
  void Initialize(const int pointDims[3], int leafSize);

  /// Fill the ranges of leaves with z index in [leafZBegin, leafZEnd). Disjoint calls may run at once.
  template <typename T>
  void ComputeLeaves(const T* voxels, int leafZBegin, int leafZEnd)
  {
    const int whole[6] = { 0, this->PointDims[0] - 1, 0, this->PointDims[1] - 1, 0,
      this->PointDims[2] - 1 };
    this->ResetLeaves(leafZBegin, leafZEnd);
    this->AccumulateLeaves(voxels, whole, leafZBegin, leafZEnd);
  }

  /// Set the ranges of leaves with z index in [leafZBegin, leafZEnd) to empty (min > max).
  void ResetLeaves(int leafZBegin, int leafZEnd);

  /**
   * Widen the ranges of the leaves with z index in [leafZBegin, leafZEnd) by the voxels of a box
   * (inclusive voxel bounds `box` = x0, x1, y0, y1, z0, z1, stored x fastest from `voxels`). The
   * union of boxes that cover the volume, as a rank's bricks and the other ranks' do, gives every
   * leaf its range; ranges from different ranks combine by min and max.
   */
  template <typename T>
  void AccumulateLeaves(const T* voxels, const int box[6], int leafZBegin, int leafZEnd);

  /// The leaves' minima and maxima, for combining across ranks.
  std::vector<double>& GetLeafMinima() { return this->Levels[0].Min; }
  std::vector<double>& GetLeafMaxima() { return this->Levels[0].Max; }

  /// Fill every level above the leaves from the one below.
  void ComputeUpperLevels();

  /// Store the state of every node under the transfer function.
  void Classify(const TransferFunctionTable& table);

  int GetLeafSize() const { return this->LeafSize; }
  int GetNumberOfLevels() const { return static_cast<int>(this->Levels.size()); }
  const Level& GetLevel(int l) const { return this->Levels[l]; }
  const int* GetPointDimensions() const { return this->PointDims; }
  size_t GetNumberOfNodes() const;

  /// Cell box of a node along one axis: [lo, hi] in index coordinates.
  void NodeBounds(int level, int a, int axis, int& lo, int& hi) const
  {
    const int span = this->Levels[level].Span;
    lo = a * span;
    hi = std::min(lo + span, this->PointDims[axis] - 1);
  }

private:
  int PointDims[3] = { 0, 0, 0 };
  int LeafSize = 0;
  std::vector<Level> Levels;
};

template <typename T>
void MinMaxOctree::AccumulateLeaves(const T* voxels, const int box[6], int leafZBegin, int leafZEnd)
{
  Level& leaves = this->Levels[0];
  const int K = this->LeafSize;
  const size_t nx = box[1] - box[0] + 1;
  const size_t nxy = nx * (box[3] - box[2] + 1);
  // Leaf a holds voxels [aK, aK + K]: those of the box lie in leaves floor((x0 - 1) / K) ...
  int first[3], last[3];
  for (int k = 0; k < 3; ++k)
  {
    first[k] = std::max(0, (box[2 * k] - 1) / K);
    last[k] = std::min(leaves.Dims[k] - 1, box[2 * k + 1] / K);
  }
  first[2] = std::max(first[2], leafZBegin);
  last[2] = std::min(last[2], leafZEnd - 1);
  for (int c = first[2]; c <= last[2]; ++c)
  {
    const int z0 = std::max(c * K, box[4]), z1 = std::min({ c * K + K, this->PointDims[2] - 1, box[5] });
    for (int b = first[1]; b <= last[1]; ++b)
    {
      const int y0 = std::max(b * K, box[2]), y1 = std::min({ b * K + K, this->PointDims[1] - 1, box[3] });
      for (int a = first[0]; a <= last[0]; ++a)
      {
        const int x0 = std::max(a * K, box[0]), x1 = std::min({ a * K + K, this->PointDims[0] - 1, box[1] });
        const size_t i = leaves.Index(a, b, c);
        double lo = leaves.Min[i], hi = leaves.Max[i];
        for (int z = z0; z <= z1; ++z)
        {
          for (int y = y0; y <= y1; ++y)
          {
            const T* row = voxels + (z - box[4]) * nxy + (y - box[2]) * nx - box[0];
            for (int x = x0; x <= x1; ++x)
            {
              const double v = static_cast<double>(row[x]);
              lo = v < lo ? v : lo; // NaN compares false both ways and is left out
              hi = v > hi ? v : hi;
            }
          }
        }
        leaves.Min[i] = lo;
        leaves.Max[i] = hi;
      }
    }
  }
}

} // namespace orc

#endif
