// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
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
 *
 * For gradient opacity, each node (and block) can also bound the gradient magnitude of its samples
 * (ComputeGradientBounds): the trilinear field's gradient is the trilinear interpolation of the
 * voxels' central differences D (orcShading.h), so by convexity its length anywhere in a node is at
 * most the largest |D| of its voxels; and where every voxel's difference along an axis has one sign,
 * at least the smallest size of that component (else the lower bound is 0 along that axis). Classify() then uses the two-dimensional table
 * of the paper's section 1.2, over (scalar, gradient magnitude), and a node whose gradients are all
 * too small (or too large) to have opacity is transparent, whatever its scalars.
 *
 * Below the leaves, an optional finer occupancy grid (blocks of 4 x 4 x 4 cells, ranged and
 * classified the same way) lets a ray skip the empty parts of a translucent leaf too, without making
 * the octree itself deeper: the leaf size stays the paper's parameter (its Table 1).
 */
#ifndef orcMinMaxOctree_h
#define orcMinMaxOctree_h

#include "OctreeRayCastFiltersModule.h" // for export macro
#include "orcTransferFunctionTable.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

namespace orc
{

class OCTREERAYCASTFILTERS_EXPORT MinMaxOctree
{
public:
  /// Nodes on a grid: their states, and their gradient bounds if ComputeGradientBounds ran.
  struct NodeGrid
  {
    int Dims[3];  // nodes along each axis
    int Span;     // cells along each edge of a node: K 2^l
    std::vector<double> GradientMin, GradientMax; // index space, if ComputeGradientBounds ran
    std::vector<NodeState> State;
    size_t Index(int a, int b, int c) const
    {
      return (static_cast<size_t>(c) * this->Dims[1] + b) * this->Dims[0] + a;
    }
  };
  /// Nodes on a grid with their value ranges (min > max: no value but NaN), held as V.
  template <typename V>
  struct RangedGrid : NodeGrid
  {
    std::vector<V> Min, Max;
  };
  /// A level of the tree: ranges as doubles, exact for every scalar type but 64-bit integers.
  using Level = RangedGrid<double>;
  /**
   * The occupancy blocks: ranges as floats, rounded outwards (exact for float voxels and for
   * integers of magnitude up to 2^24), which halves the largest part of the tree's memory. The leaves made from the blocks
   * (ComputeLeavesFromOccupancy) take the rounded ranges; a wider range only classifies a node less
   * often as transparent or opaque.
   */
  using BlockGrid = RangedGrid<float>;

  /// Cells along each edge of an occupancy block (a power of two: a cell's block is a shift).
  static constexpr int BlockShift = 2;
  static constexpr int BlockSize = 1 << BlockShift;

  /// Lay out the levels for a volume of `pointDims` voxels (at least 2 per axis) and leaf size K >= 1.
  void Initialize(const int pointDims[3], int leafSize);

  /**
   * Range the occupancy blocks with z index in [blockZBegin, blockZEnd) from the whole volume.
   * Disjoint calls may run at once. Call InitializeOccupancy() first, once: it lays the blocks out
   * with empty ranges.
   */
  void InitializeOccupancy();
  template <typename T>
  void ComputeOccupancy(const T* voxels, int blockZBegin, int blockZEnd);
  /**
   * Fill the ranges of leaves with z index in [leafZBegin, leafZEnd) from the occupancy blocks, once
   * they are computed: the same ranges as ComputeLeaves, without reading the voxels again. Only for
   * leaf sizes that are multiples of BlockSize (a leaf is then a whole number of blocks).
   */
  void ComputeLeavesFromOccupancy(int leafZBegin, int leafZEnd);

  /// Widen the blocks' ranges by the voxels of a box, as AccumulateLeaves does for the leaves.
  template <typename T>
  void AccumulateOccupancy(const T* voxels, const int box[6], int blockZBegin, int blockZEnd);
  std::vector<float>& GetBlockMinima() { return this->Blocks.Min; }
  std::vector<float>& GetBlockMaxima() { return this->Blocks.Max; }
  /// True once InitializeOccupancy() was called: the blocks exist (and are classified with the tree).
  bool HasOccupancy() const { return !this->Blocks.State.empty(); }
  /// The occupancy blocks, as a level: block (a, b, c) covers cells [4a, 4a + 4) along x, and so on.
  const BlockGrid& GetOccupancy() const { return this->Blocks; }

  /// The leaf that holds cell i along an axis: a table, so a ray needs no division.
  const int* GetLeafOfCell(int axis) const { return this->LeafOfCell[axis].data(); }

  /**
   * For each leaf (indexed as level 0), how many levels up its state reaches: the level of its
   * largest ancestor that is transparent (or opaque) as the leaf is; 0 for a translucent leaf. Set by
   * Classify(), so that a ray finds the largest node of one state around it with one load.
   */
  const std::uint8_t* GetLeafReach() const { return this->LeafReach.data(); }

  /**
   * The transparent leaps of one octant of ray directions (0-7: bit a set for a ray going towards
   * lower indices along axis a), indexed as the leaves: for a transparent leaf, the edge n >= 1, in
   * leaves, of the largest cube of transparent leaves that has this leaf as its corner and extends
   * from it along the octant's directions (leaves beyond the volume count as transparent; n is at
   * most MaximumLeap); 0 for a leaf that is not transparent. Set by Classify(). A ray in that octant
   * that is in the leaf leaves the cube only through its far faces, so it may skip to them: further
   * than the transparent ancestor reaches, wherever space is empty in front of the ray but not behind
   * it (empty-space skipping with directional Chebyshev distances, as in Deakin and Knackstedt 2020).
   * Null for a tree of more than MaximumLeapLeaves leaves (8 bytes a leaf): rays then skip a
   * transparent leaf's largest transparent ancestor, as the reach gives it.
   */
  const std::uint8_t* GetTransparentLeaps(int octant) const
  {
    return this->TransparentLeaps.empty()
      ? nullptr
      : this->TransparentLeaps.data() + static_cast<std::size_t>(octant) * this->Levels[0].State.size();
  }
  static constexpr int MaximumLeap = 255;
  static constexpr std::size_t MaximumLeapLeaves = std::size_t(1) << 24;

  /**
   * The box of cells [lo, hi) per axis around every leaf that is not transparent, as Classify() left
   * it (lo >= hi on some axis if every leaf is transparent): outside it, nothing can be seen.
   */
  void GetVisibleBox(int lo[3], int hi[3]) const
  {
    std::copy(this->VisibleLo, this->VisibleLo + 3, lo);
    std::copy(this->VisibleHi, this->VisibleHi + 3, hi);
  }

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
   * (inclusive voxel bounds `box` = x0, x1, y0, y1, z0, z1, stored x fastest from `voxels`; only
   * its voxels inside the volume are read, so a brick's slot may pass the far faces). The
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

  /**
   * Bound the index-space gradient magnitude in each leaf and occupancy block with z index in
   * [zBegin, zEnd) of their level (leaves: level 0; blocks: if there are any, with the same range of
   * block indices): above by the largest |D| of their voxels, D a voxel's central differences
   * (one-sided at the volume's faces; NaN left out), below by the length of the per-axis smallest
   * |D_a| where all D_a share a sign (0 where a NaN is met: its gradient reads as 0). Call PrepareGradientBounds() first, once; then, as for
   * the ranges, ComputeUpperLevels() carries the bounds up. Disjoint calls may run at once.
   */
  void PrepareGradientBounds();
  template <typename T>
  void ComputeGradientBounds(const T* voxels, bool blocks, int zBegin, int zEnd);
  bool HasGradientBounds() const { return !this->Levels.empty() && !this->Levels[0].GradientMax.empty(); }

  /**
   * Store the state of every node (and occupancy block) under the transfer function; with a
   * gradient opacity table, under the two-dimensional one, each node's gradient bounds (if they were
   * computed) taken to the world by the least and the largest stretch of an index-space gradient
   * (`gradientStretch`): a node is transparent if the two-dimensional table says so, else it keeps
   * its scalar state (opaque then means: every scalar entry has opacity, which the walk marches in
   * long stretches, though the gradient may take some samples'). Without bounds, a node is classified
   * by its scalars alone.
   */
  void Classify(const TransferFunctionTable& table, const GradientOpacityTable* gradient = nullptr,
    const double gradientStretch[2] = nullptr);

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
  /// Fill TransparentLeaps from the leaves' states (Classify's last step).
  void ComputeTransparentLeaps();
  template <typename V>
  static void ClassifyLevel(RangedGrid<V>& level, const TransferFunctionTable& table,
    const GradientOpacityTable* gradient, const double gradientStretch[2]);
  template <typename V>
  static void ResetRanges(RangedGrid<V>& level, int zBegin, int zEnd);
  /// Range the nodes of `coarse` with z index in [zBegin, zEnd), each over its factor^3 nodes of `fine`.
  template <typename V>
  static void Coarsen(const RangedGrid<V>& fine, Level& coarse, int factor, int zBegin, int zEnd);
  template <typename T, typename V>
  static void AccumulateRanges(RangedGrid<V>& nodes, const int pointDims[3], const T* voxels,
    const int box[6], int zBegin, int zEnd);

  int PointDims[3] = { 0, 0, 0 };
  int LeafSize = 0;
  std::vector<Level> Levels;
  BlockGrid Blocks; // the finer occupancy below the leaves (empty until InitializeOccupancy)
  std::vector<std::uint8_t> LeafReach;
  std::vector<std::uint8_t> TransparentLeaps; // 8 octants, each a grid of leaves
  int VisibleLo[3] = { 0, 0, 0 }, VisibleHi[3] = { 0, 0, 0 };
  std::vector<int> LeafOfCell[3];
};

template <typename T>
void MinMaxOctree::ComputeGradientBounds(const T* voxels, bool blocks, int zBegin, int zEnd)
{
  NodeGrid& nodes = blocks ? static_cast<NodeGrid&>(this->Blocks) : this->Levels[0];
  const int* n = this->PointDims;
  const std::ptrdiff_t stride[3] = { 1, n[0], static_cast<std::ptrdiff_t>(n[0]) * n[1] };
  // A voxel's difference along an axis: central inside, one-sided at the faces, as the gradient's.
  const auto difference = [&](const T* v, int i, int axis) {
    const std::ptrdiff_t s = stride[axis];
    if (i == 0)
    {
      return static_cast<double>(v[s]) - static_cast<double>(v[0]);
    }
    if (i == n[axis] - 1)
    {
      return static_cast<double>(v[0]) - static_cast<double>(v[-s]);
    }
    return 0.5 * (static_cast<double>(v[s]) - static_cast<double>(v[-s]));
  };
  const int K = nodes.Span;
  for (int c = zBegin; c < zEnd; ++c)
  {
    for (int b = 0; b < nodes.Dims[1]; ++b)
    {
      for (int a = 0; a < nodes.Dims[0]; ++a)
      {
        double largest = 0.0; // squared
        double lo[3] = { HUGE_VAL, HUGE_VAL, HUGE_VAL }, hi[3] = { -HUGE_VAL, -HUGE_VAL, -HUGE_VAL };
        bool nan = false;
        for (int z = c * K; z <= std::min(c * K + K, n[2] - 1); ++z)
        {
          for (int y = b * K; y <= std::min(b * K + K, n[1] - 1); ++y)
          {
            for (int x = a * K; x <= std::min(a * K + K, n[0] - 1); ++x)
            {
              const T* v = voxels + z * stride[2] + y * stride[1] + x;
              const double d[3] = { difference(v, x, 0), difference(v, y, 1), difference(v, z, 2) };
              const double squared = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
              largest = squared > largest ? squared : largest; // NaN compares false: left out
              nan = nan || !(squared == squared);
              for (int k = 0; k < 3; ++k)
              {
                lo[k] = d[k] < lo[k] ? d[k] : lo[k];
                hi[k] = d[k] > hi[k] ? d[k] : hi[k];
              }
            }
          }
        }
        double least = 0.0; // squared: each axis whose differences share a sign adds its smallest
        for (int k = 0; k < 3; ++k)
        {
          const double smallest = lo[k] > 0.0 ? lo[k] : (hi[k] < 0.0 ? -hi[k] : 0.0);
          least += smallest * smallest;
        }
        nodes.GradientMin[nodes.Index(a, b, c)] = nan ? 0.0 : std::sqrt(least);
        nodes.GradientMax[nodes.Index(a, b, c)] = std::sqrt(largest);
      }
    }
  }
}

template <typename T>
void MinMaxOctree::AccumulateLeaves(const T* voxels, const int box[6], int leafZBegin, int leafZEnd)
{
  AccumulateRanges(this->Levels[0], this->PointDims, voxels, box, leafZBegin, leafZEnd);
}

template <typename T>
void MinMaxOctree::AccumulateOccupancy(const T* voxels, const int box[6], int blockZBegin, int blockZEnd)
{
  AccumulateRanges(this->Blocks, this->PointDims, voxels, box, blockZBegin, blockZEnd);
}

template <typename T>
void MinMaxOctree::ComputeOccupancy(const T* voxels, int blockZBegin, int blockZEnd)
{
  const int whole[6] = { 0, this->PointDims[0] - 1, 0, this->PointDims[1] - 1, 0,
    this->PointDims[2] - 1 };
  ResetRanges(this->Blocks, blockZBegin, blockZEnd);
  this->AccumulateOccupancy(voxels, whole, blockZBegin, blockZEnd);
}

/// The largest V at most `d`, and the smallest at least `d`: a range held as V still holds its values.
template <typename V>
V RoundDown(double d)
{
  if constexpr (std::is_same<V, double>::value)
  {
    return d;
  }
  else
  {
    const V lowest = std::numeric_limits<V>::lowest(), highest = std::numeric_limits<V>::max();
    if (std::isinf(d) || (d >= lowest && d <= highest))
    {
      const V v = static_cast<V>(d);
      return v > d ? std::nextafter(v, -std::numeric_limits<V>::infinity()) : v;
    }
    return d > highest ? highest : -std::numeric_limits<V>::infinity();
  }
}

template <typename V>
V RoundUp(double d)
{
  return -RoundDown<V>(-d);
}

template <typename V>
void MinMaxOctree::ResetRanges(RangedGrid<V>& level, int zBegin, int zEnd)
{
  const size_t layer = static_cast<size_t>(level.Dims[0]) * level.Dims[1];
  std::fill(level.Min.begin() + zBegin * layer, level.Min.begin() + zEnd * layer,
    std::numeric_limits<V>::infinity());
  std::fill(level.Max.begin() + zBegin * layer, level.Max.begin() + zEnd * layer,
    -std::numeric_limits<V>::infinity());
}

template <typename T, typename V>
void MinMaxOctree::AccumulateRanges(RangedGrid<V>& nodes, const int pointDims[3], const T* voxels,
  const int box[6], int zBegin, int zEnd)
{
  const int K = nodes.Span;
  const size_t nx = box[1] - box[0] + 1;
  const size_t nxy = nx * (box[3] - box[2] + 1);
  // Node a holds voxels [aK, aK + K]: those of the box lie in nodes floor((x0 - 1) / K) ...
  int first[3], last[3];
  for (int k = 0; k < 3; ++k)
  {
    first[k] = std::max(0, (box[2 * k] - 1) / K);
    last[k] = std::min(nodes.Dims[k] - 1, box[2 * k + 1] / K);
  }
  first[2] = std::max(first[2], zBegin);
  last[2] = std::min(last[2], zEnd - 1);
  for (int c = first[2]; c <= last[2]; ++c)
  {
    const int z0 = std::max(c * K, box[4]), z1 = std::min({ c * K + K, pointDims[2] - 1, box[5] });
    for (int b = first[1]; b <= last[1]; ++b)
    {
      const int y0 = std::max(b * K, box[2]), y1 = std::min({ b * K + K, pointDims[1] - 1, box[3] });
      for (int a = first[0]; a <= last[0]; ++a)
      {
        const int x0 = std::max(a * K, box[0]), x1 = std::min({ a * K + K, pointDims[0] - 1, box[1] });
        const size_t i = nodes.Index(a, b, c);
        double lo = nodes.Min[i], hi = nodes.Max[i];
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
        nodes.Min[i] = RoundDown<V>(lo);
        nodes.Max[i] = RoundUp<V>(hi);
      }
    }
  }
}

} // namespace orc

#endif
