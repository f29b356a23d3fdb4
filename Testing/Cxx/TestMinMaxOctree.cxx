// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// The min-max octree against brute force: every node's range over the voxels it covers.
#include "orcMinMaxOctree.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace
{

template <typename T>
void CheckAgainstBruteForce(const int dims[3], int leafSize, const std::vector<T>& voxels)
{
  orc::MinMaxOctree tree;
  tree.Initialize(dims, leafSize);
  const int layers = tree.GetLevel(0).Dims[2];
  // Two disjoint calls, as two threads would make them.
  tree.ComputeLeaves(voxels.data(), 0, layers / 2);
  tree.ComputeLeaves(voxels.data(), layers / 2, layers);
  tree.ComputeUpperLevels();

  const orc::MinMaxOctree::Level& root = tree.GetLevel(tree.GetNumberOfLevels() - 1);
  ASSERT_EQ(root.Dims[0] * root.Dims[1] * root.Dims[2], 1);
  for (int l = 0; l < tree.GetNumberOfLevels(); ++l)
  {
    const orc::MinMaxOctree::Level& level = tree.GetLevel(l);
    for (int c = 0; c < level.Dims[2]; ++c)
      for (int b = 0; b < level.Dims[1]; ++b)
        for (int a = 0; a < level.Dims[0]; ++a)
        {
          int lo[3], hi[3];
          const int node[3] = { a, b, c };
          for (int k = 0; k < 3; ++k)
          {
            tree.NodeBounds(l, node[k], k, lo[k], hi[k]);
            ASSERT_LT(lo[k], hi[k]) << "empty node at level " << l;
          }
          double mn = std::numeric_limits<double>::infinity(), mx = -mn;
          for (int z = lo[2]; z <= hi[2]; ++z)
            for (int y = lo[1]; y <= hi[1]; ++y)
              for (int x = lo[0]; x <= hi[0]; ++x)
              {
                const double v = voxels[(static_cast<size_t>(z) * dims[1] + y) * dims[0] + x];
                if (!std::isnan(v))
                {
                  mn = std::min(mn, v);
                  mx = std::max(mx, v);
                }
              }
          const size_t i = level.Index(a, b, c);
          ASSERT_EQ(level.Min[i], mn) << "level " << l << " node " << a << "," << b << "," << c;
          ASSERT_EQ(level.Max[i], mx) << "level " << l << " node " << a << "," << b << "," << c;
        }
  }
  // The root covers the whole volume.
  int lo, hi;
  for (int k = 0; k < 3; ++k)
  {
    tree.NodeBounds(tree.GetNumberOfLevels() - 1, 0, k, lo, hi);
    EXPECT_EQ(lo, 0);
    EXPECT_EQ(hi, dims[k] - 1);
  }
}

} // namespace

TEST(MinMaxOctree, MatchesBruteForceOnRandomVolumesOfOddSizes)
{
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> value(-1000.0f, 3000.0f);
  const int sizes[][3] = { { 2, 2, 2 }, { 3, 5, 7 }, { 17, 9, 33 }, { 31, 2, 13 }, { 40, 41, 19 } };
  for (const auto& dims : sizes)
  {
    std::vector<float> voxels(static_cast<size_t>(dims[0]) * dims[1] * dims[2]);
    for (float& v : voxels)
    {
      v = value(rng);
    }
    for (int leaf : { 1, 2, 3, 4, 8, 16, 64 })
    {
      SCOPED_TRACE(testing::Message() << dims[0] << "x" << dims[1] << "x" << dims[2] << " leaf " << leaf);
      CheckAgainstBruteForce(dims, leaf, voxels);
    }
  }
}

// Integer voxels (what CT and MRI volumes hold): every node of every level, the occupancy blocks, and
// blocks and leaves accumulated over boxes that overlap by a voxel (as the shared buffer's bricks
// are) are the brute-force ranges, for every integer type up to 32 bits, values at the type's ends
// included.
template <typename T>
void CheckIntegerVolumes(std::mt19937& rng)
{
  std::uniform_int_distribution<long long> value(std::numeric_limits<T>::lowest(), std::numeric_limits<T>::max());
  const int sizes[][3] = { { 2, 2, 2 }, { 3, 5, 7 }, { 17, 9, 33 }, { 31, 2, 13 }, { 40, 41, 19 } };
  for (const auto& dims : sizes)
  {
    std::vector<T> voxels(static_cast<size_t>(dims[0]) * dims[1] * dims[2]);
    for (T& v : voxels)
    {
      v = static_cast<T>(value(rng));
    }
    voxels.front() = std::numeric_limits<T>::lowest();
    voxels.back() = std::numeric_limits<T>::max();
    for (int leaf : { 1, 2, 3, 4, 8, 16, 64 })
    {
      SCOPED_TRACE(testing::Message() << dims[0] << "x" << dims[1] << "x" << dims[2] << " leaf " << leaf);
      CheckAgainstBruteForce(dims, leaf, voxels);
    }
    // Blocks and leaves over two boxes split along each axis in turn, each box's voxels on their own.
    for (int axis = 0; axis < 3; ++axis)
    {
      SCOPED_TRACE(testing::Message() << dims[0] << "x" << dims[1] << "x" << dims[2] << " split on " << axis);
      orc::MinMaxOctree whole, boxed;
      for (orc::MinMaxOctree* tree : { &whole, &boxed })
      {
        tree->Initialize(dims, 8);
        tree->InitializeOccupancy();
      }
      whole.ComputeOccupancy(voxels.data(), 0, whole.GetOccupancy().Dims[2]);
      whole.ComputeLeaves(voxels.data(), 0, whole.GetLevel(0).Dims[2]);
      boxed.ResetLeaves(0, boxed.GetLevel(0).Dims[2]);
      const int cut = dims[axis] / 2;
      for (int half = 0; half < 2; ++half)
      {
        int box[6] = { 0, dims[0] - 1, 0, dims[1] - 1, 0, dims[2] - 1 };
        box[2 * axis + (half ? 0 : 1)] = cut; // [0, cut] and [cut, end]: one voxel in both
        std::vector<T> part;
        for (int z = box[4]; z <= box[5]; ++z)
          for (int y = box[2]; y <= box[3]; ++y)
            for (int x = box[0]; x <= box[1]; ++x)
              part.push_back(voxels[(static_cast<size_t>(z) * dims[1] + y) * dims[0] + x]);
        boxed.AccumulateOccupancy(part.data(), box, 0, boxed.GetOccupancy().Dims[2]);
        boxed.AccumulateLeaves(part.data(), box, 0, boxed.GetLevel(0).Dims[2]);
      }
      EXPECT_EQ(whole.GetOccupancy().Min, boxed.GetOccupancy().Min);
      EXPECT_EQ(whole.GetOccupancy().Max, boxed.GetOccupancy().Max);
      EXPECT_EQ(whole.GetLeafMinima(), boxed.GetLeafMinima());
      EXPECT_EQ(whole.GetLeafMaxima(), boxed.GetLeafMaxima());
    }
  }
}

TEST(MinMaxOctree, IntegerVoxelsMatchBruteForceWholeAndInBoxes)
{
  std::mt19937 rng(8);
  CheckIntegerVolumes<char>(rng);
  CheckIntegerVolumes<signed char>(rng);
  CheckIntegerVolumes<unsigned char>(rng);
  CheckIntegerVolumes<short>(rng);
  CheckIntegerVolumes<unsigned short>(rng);
  CheckIntegerVolumes<int>(rng);
  CheckIntegerVolumes<unsigned int>(rng);
}

namespace
{
/// The range of the voxels of occupancy block (a, b, c), its corners included, NaN left out: by brute force.
template <typename T>
void BlockRange(const std::vector<T>& voxels, const int dims[3], int a, int b, int c, double& mn, double& mx)
{
  mn = std::numeric_limits<double>::infinity();
  mx = -mn;
  for (int z = 4 * c; z <= std::min(4 * c + 4, dims[2] - 1); ++z)
    for (int y = 4 * b; y <= std::min(4 * b + 4, dims[1] - 1); ++y)
      for (int x = 4 * a; x <= std::min(4 * a + 4, dims[0] - 1); ++x)
      {
        const double v = voxels[(static_cast<size_t>(z) * dims[1] + y) * dims[0] + x];
        if (!std::isnan(v))
        {
          mn = std::min(mn, v);
          mx = std::max(mx, v);
        }
      }
}
} // namespace

// Leaves ranged from the occupancy blocks (one pass over the voxels) equal leaves ranged from the
// voxels; and every block's range is its voxels' (the blocks are a level of span 4 below the leaves).
TEST(MinMaxOctree, LeavesFromOccupancyBlocksEqualLeavesFromVoxels)
{
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> value(-1000.0f, 3000.0f);
  const int sizes[][3] = { { 2, 2, 2 }, { 5, 9, 6 }, { 17, 9, 33 }, { 40, 41, 19 } };
  for (const auto& dims : sizes)
  {
    std::vector<float> voxels(static_cast<size_t>(dims[0]) * dims[1] * dims[2]);
    for (float& v : voxels)
    {
      v = value(rng);
    }
    voxels[voxels.size() / 2] = std::numeric_limits<float>::quiet_NaN();
    for (int leaf : { 4, 8, 16, 64 })
    {
      SCOPED_TRACE(testing::Message() << dims[0] << "x" << dims[1] << "x" << dims[2] << " leaf " << leaf);
      orc::MinMaxOctree direct, fromBlocks;
      direct.Initialize(dims, leaf);
      fromBlocks.Initialize(dims, leaf);
      const int layers = direct.GetLevel(0).Dims[2];
      direct.ComputeLeaves(voxels.data(), 0, layers);
      fromBlocks.InitializeOccupancy();
      fromBlocks.ComputeOccupancy(voxels.data(), 0, fromBlocks.GetOccupancy().Dims[2]);
      fromBlocks.ComputeLeavesFromOccupancy(0, layers);
      EXPECT_EQ(direct.GetLeafMinima(), fromBlocks.GetLeafMinima());
      EXPECT_EQ(direct.GetLeafMaxima(), fromBlocks.GetLeafMaxima());
      const orc::MinMaxOctree::BlockGrid& blocks = fromBlocks.GetOccupancy();
      for (int c = 0; c < blocks.Dims[2]; ++c)
        for (int b = 0; b < blocks.Dims[1]; ++b)
          for (int a = 0; a < blocks.Dims[0]; ++a)
          {
            double mn, mx;
            BlockRange(voxels, dims, a, b, c, mn, mx);
            ASSERT_EQ(blocks.Min[blocks.Index(a, b, c)], mn);
            ASSERT_EQ(blocks.Max[blocks.Index(a, b, c)], mx);
          }
    }
  }
}

// The blocks hold their ranges as floats, rounded outwards: for doubles that no float holds (and
// beyond the float range), each block's range still holds every voxel of it, as tightly as floats
// can, and so do the leaves ranged from the blocks.
TEST(MinMaxOctree, BlockRangesRoundedToFloatsHoldEveryVoxel)
{
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  const int dims[3] = { 13, 10, 9 };
  std::vector<double> voxels(static_cast<size_t>(dims[0]) * dims[1] * dims[2]);
  const double specials[] = { 1e300, -1e300, 3.4028235677973366e38, -3.4028235677973366e38, 1.0 + 1e-12,
    0.1, -0.1, 1e-300, -1e-300, std::numeric_limits<double>::infinity() };
  for (size_t i = 0; i < voxels.size(); ++i)
  {
    voxels[i] = i % 7 == 0 ? specials[(i / 7) % 10]
                           : value(rng) * std::pow(10.0, static_cast<int>(i % 9) - 4);
  }
  orc::MinMaxOctree tree;
  tree.Initialize(dims, 4);
  tree.InitializeOccupancy();
  tree.ComputeOccupancy(voxels.data(), 0, tree.GetOccupancy().Dims[2]);
  tree.ComputeLeavesFromOccupancy(0, tree.GetLevel(0).Dims[2]);
  const orc::MinMaxOctree::BlockGrid& blocks = tree.GetOccupancy();
  const orc::MinMaxOctree::Level& leaves = tree.GetLevel(0);
  for (int c = 0; c < blocks.Dims[2]; ++c)
    for (int b = 0; b < blocks.Dims[1]; ++b)
      for (int a = 0; a < blocks.Dims[0]; ++a)
      {
        double mn, mx;
        BlockRange(voxels, dims, a, b, c, mn, mx);
        const size_t i = blocks.Index(a, b, c);
        SCOPED_TRACE(testing::Message() << "block " << a << " " << b << " " << c << ": " << mn << " " << mx);
        ASSERT_LE(static_cast<double>(blocks.Min[i]), mn);
        ASSERT_GE(static_cast<double>(blocks.Max[i]), mx);
        // As tight as floats allow: the next float inwards would leave a voxel out.
        const float inwardMin = std::nextafter(blocks.Min[i], std::numeric_limits<float>::infinity());
        const float inwardMax = std::nextafter(blocks.Max[i], -std::numeric_limits<float>::infinity());
        ASSERT_GT(static_cast<double>(inwardMin), mn);
        ASSERT_LT(static_cast<double>(inwardMax), mx);
        const size_t leaf = leaves.Index(a, b, c); // a leaf of 4 cells is one block
        ASSERT_EQ(leaves.Min[leaf], static_cast<double>(blocks.Min[i]));
        ASSERT_EQ(leaves.Max[leaf], static_cast<double>(blocks.Max[i]));
      }
}

TEST(MinMaxOctree, LeavesNaNOut)
{
  const int dims[3] = { 9, 6, 5 };
  std::vector<float> voxels(9 * 6 * 5, 1.0f);
  voxels[3] = std::numeric_limits<float>::quiet_NaN();
  voxels[100] = 5.0f;
  for (int z = 0; z < 5; ++z) // one whole leaf column of NaN
    for (int y = 0; y < 6; ++y)
      voxels[(z * 6 + y) * 9 + 8] = std::numeric_limits<float>::quiet_NaN();
  CheckAgainstBruteForce(dims, 2, voxels);
}

TEST(MinMaxOctree, ClassifiesEveryNodeWithTheTable)
{
  const int dims[3] = { 12, 12, 12 };
  std::vector<float> voxels(12 * 12 * 12);
  for (int z = 0; z < 12; ++z)
    for (int y = 0; y < 12; ++y)
      for (int x = 0; x < 12; ++x)
        voxels[(z * 12 + y) * 12 + x] = x < 6 ? 0.0f : 100.0f; // empty half, dense half
  orc::MinMaxOctree tree;
  tree.Initialize(dims, 4);
  tree.ComputeLeaves(voxels.data(), 0, tree.GetLevel(0).Dims[2]);
  tree.ComputeUpperLevels();
  // Opacity 0 up to 50, then 1 up to 100.
  const int n = 101;
  std::vector<float> rgb(3 * n, 1.0f), alpha(n);
  for (int i = 0; i < n; ++i)
  {
    alpha[i] = i <= 50 ? 0.0f : 1.0f;
  }
  orc::TransferFunctionTable table;
  table.Build(rgb.data(), alpha.data(), n, 0.0, 100.0, 1.0, 1.0);
  tree.Classify(table);
  const orc::MinMaxOctree::Level& leaves = tree.GetLevel(0);
  ASSERT_EQ(leaves.Dims[0], 3); // 11 cells / 4 -> 3 leaves: [0,4] [4,8] [8,11]
  for (int c = 0; c < 3; ++c)
    for (int b = 0; b < 3; ++b)
    {
      EXPECT_EQ(leaves.State[leaves.Index(0, b, c)], orc::NodeState::Transparent);
      EXPECT_EQ(leaves.State[leaves.Index(1, b, c)], orc::NodeState::Translucent);
      EXPECT_EQ(leaves.State[leaves.Index(2, b, c)], orc::NodeState::Opaque);
    }
  const orc::MinMaxOctree::Level& root = tree.GetLevel(tree.GetNumberOfLevels() - 1);
  EXPECT_EQ(root.State[0], orc::NodeState::Translucent);
}

// Each leaf's transparent leap, for each octant, is the edge of the largest cube of transparent leaves
// that has the leaf as its corner and extends along the octant (leaves beyond the grid count as
// transparent), against brute force on blobs of material in empty space; 0 for the other leaves.
TEST(MinMaxOctree, TransparentLeapsAreTheLargestTransparentCubesAhead)
{
  const int dims[3] = { 47, 38, 29 };
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double blobs[5][4];
  for (auto& b : blobs)
  {
    b[0] = u(rng) * dims[0], b[1] = u(rng) * dims[1], b[2] = u(rng) * dims[2], b[3] = 2.0 + 6.0 * u(rng);
  }
  std::vector<float> voxels(static_cast<size_t>(dims[0]) * dims[1] * dims[2]);
  for (int z = 0; z < dims[2]; ++z)
    for (int y = 0; y < dims[1]; ++y)
      for (int x = 0; x < dims[0]; ++x)
      {
        float v = 0.0f;
        for (const auto& b : blobs)
        {
          const double d2 = (x - b[0]) * (x - b[0]) + (y - b[1]) * (y - b[1]) + (z - b[2]) * (z - b[2]);
          v = d2 < b[3] * b[3] ? 100.0f : v;
        }
        voxels[(static_cast<size_t>(z) * dims[1] + y) * dims[0] + x] = v;
      }
  const int n = 101;
  std::vector<float> rgb(3 * n, 1.0f), alpha(n, 0.0f);
  std::fill(alpha.begin() + 51, alpha.end(), 0.5f);
  orc::TransferFunctionTable table;
  table.Build(rgb.data(), alpha.data(), n, 0.0, 100.0, 1.0, 1.0);
  for (int leafSize : { 2, 3, 8 })
  {
    SCOPED_TRACE(testing::Message() << "leaf " << leafSize);
    orc::MinMaxOctree tree;
    tree.Initialize(dims, leafSize);
    tree.ComputeLeaves(voxels.data(), 0, tree.GetLevel(0).Dims[2]);
    tree.ComputeUpperLevels();
    tree.Classify(table);
    const orc::MinMaxOctree::Level& leaves = tree.GetLevel(0);
    const int* g = leaves.Dims;
    const auto transparent = [&](int a, int b, int c) {
      return a < 0 || b < 0 || c < 0 || a >= g[0] || b >= g[1] || c >= g[2] ||
        leaves.State[leaves.Index(a, b, c)] == orc::NodeState::Transparent;
    };
    // Leaves that are not transparent, summed over boxes: a cube is tested in constant time.
    std::vector<int> sums(static_cast<size_t>(g[0] + 1) * (g[1] + 1) * (g[2] + 1), 0);
    const auto sum = [&](int a, int b, int c) -> int& {
      return sums[(static_cast<size_t>(c) * (g[1] + 1) + b) * (g[0] + 1) + a];
    };
    for (int c = 1; c <= g[2]; ++c)
      for (int b = 1; b <= g[1]; ++b)
        for (int a = 1; a <= g[0]; ++a)
          sum(a, b, c) = (transparent(a - 1, b - 1, c - 1) ? 0 : 1) + sum(a - 1, b, c) + sum(a, b - 1, c) +
            sum(a, b, c - 1) - sum(a - 1, b - 1, c) - sum(a - 1, b, c - 1) - sum(a, b - 1, c - 1) +
            sum(a - 1, b - 1, c - 1);
    const auto cubeIsTransparent = [&](int a, int b, int c, const int step[3], int edge) {
      int lo[3], hi[3]; // the cube's leaves inside the grid, [lo, hi)
      const int corner[3] = { a, b, c };
      for (int k = 0; k < 3; ++k)
      {
        const int far = corner[k] + (edge - 1) * step[k];
        lo[k] = std::max(0, std::min(corner[k], far));
        hi[k] = std::min(g[k], std::max(corner[k], far) + 1);
      }
      const int inside = sum(hi[0], hi[1], hi[2]) - sum(lo[0], hi[1], hi[2]) - sum(hi[0], lo[1], hi[2]) -
        sum(hi[0], hi[1], lo[2]) + sum(lo[0], lo[1], hi[2]) + sum(lo[0], hi[1], lo[2]) +
        sum(hi[0], lo[1], lo[2]) - sum(lo[0], lo[1], lo[2]);
      return inside == 0;
    };
    int leapsLongerThanOne = 0;
    for (int octant = 0; octant < 8; ++octant)
    {
      const std::uint8_t* leaps = tree.GetTransparentLeaps(octant);
      const int step[3] = { octant & 1 ? -1 : 1, octant & 2 ? -1 : 1, octant & 4 ? -1 : 1 };
      for (int c = 0; c < g[2]; ++c)
        for (int b = 0; b < g[1]; ++b)
          for (int a = 0; a < g[0]; ++a)
          {
            const int leap = leaps[leaves.Index(a, b, c)];
            if (!transparent(a, b, c))
            {
              ASSERT_EQ(leap, 0) << "a leaf that is not transparent at " << a << "," << b << "," << c;
              continue;
            }
            ASSERT_GE(leap, 1);
            ASSERT_TRUE(cubeIsTransparent(a, b, c, step, leap))
              << "octant " << octant << " leaf " << a << "," << b << "," << c << " leap " << leap;
            ASSERT_TRUE(leap == orc::MinMaxOctree::MaximumLeap || !cubeIsTransparent(a, b, c, step, leap + 1))
              << "octant " << octant << " leaf " << a << "," << b << "," << c << " leap " << leap
              << " is not the largest";
            leapsLongerThanOne += leap > 1 ? 1 : 0;
          }
    }
    EXPECT_GT(leapsLongerThanOne, 0);
  }
}
