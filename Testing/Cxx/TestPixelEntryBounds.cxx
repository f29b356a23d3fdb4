// SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers
// SPDX-License-Identifier: BSD-3-Clause
// Per pixel of the image, where its ray may first see anything (orc::PixelEntryBounds), the same
// whether tested by tiles on demand or by bands all at once: a lower
// bound of where the pixel's ray enters every node that is not transparent (occupancy block or
// leaf), checked by this test's own slab test of the ray against each node's box, and tight: within
// a thousandth of a cell of it; +infinity exactly where the ray meets none. On the real CT head,
// from outside, from inside and in a parallel projection, with and without occupancy blocks.
#include "orcTestHelpers.h"

#include "orcMinMaxOctree.h"
#include "orcRayCamera.h"
#include "orcPixelEntryBounds.h"
#include "orcTransferFunctionTable.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace
{

/// The CT head's octree (leaves of 8, with or without occupancy blocks), classified for bone: opacity
/// from 300 on.
void BoneOctree(vtkImageData* head, bool blocks, orc::MinMaxOctree& tree)
{
  int dims[3];
  head->GetDimensions(dims);
  const short* voxels = static_cast<const short*>(head->GetPointData()->GetScalars()->GetVoidPointer(0));
  tree.Initialize(dims, 8);
  if (blocks)
  {
    tree.InitializeOccupancy();
    tree.ComputeOccupancy(voxels, 0, tree.GetOccupancy().Dims[2]);
    tree.ComputeLeavesFromOccupancy(0, tree.GetLevel(0).Dims[2]);
  }
  else
  {
    tree.ComputeLeaves(voxels, 0, tree.GetLevel(0).Dims[2]);
  }
  tree.ComputeUpperLevels();
  const int n = 256;
  std::vector<float> rgb(3 * n, 1.0f), alpha(n, 0.0f);
  for (int i = 0; i < n; ++i)
  {
    alpha[i] = -1024.0 + i * (4095.0 / (n - 1)) >= 300.0 ? 0.8f : 0.0f;
  }
  orc::TransferFunctionTable table;
  table.Build(rgb.data(), alpha.data(), n, -1024.0, 3071.0, 1.0, 1.0);
  tree.Classify(table);
}

/// Where the ray enters the closed box [lo, hi] at or after t = 0; +infinity if it misses it.
double EntryIntoBox(const orc::Ray& ray, const double lo[3], const double hi[3])
{
  double t0 = 0.0, t1 = HUGE_VAL;
  for (int k = 0; k < 3; ++k)
  {
    if (ray.Direction[k] == 0.0)
    {
      if (ray.Origin[k] < lo[k] || ray.Origin[k] > hi[k])
      {
        return HUGE_VAL;
      }
      continue;
    }
    double ta = (lo[k] - ray.Origin[k]) / ray.Direction[k], tb = (hi[k] - ray.Origin[k]) / ray.Direction[k];
    if (ta > tb)
    {
      std::swap(ta, tb);
    }
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1 ? t0 : HUGE_VAL;
}

struct Tally
{
  int Hit = 0;    // pixels whose ray meets a leaf that is not transparent
  int Missed = 0; // the others
  int Culled = 0; // those of them whose bound is +infinity
  int Grazed = 0; // those of them that meet a box widened by BoxMargin
};

/// The box of node (a, b, c) of the tested nodes (level 0, or the blocks: -1).
void NodeBox(const orc::MinMaxOctree& tree, int level, const int node[3], double lo[3], double hi[3])
{
  for (int k = 0; k < 3; ++k)
  {
    int x0, x1;
    if (level < 0)
    {
      x0 = node[k] * orc::MinMaxOctree::BlockSize;
      x1 = std::min(x0 + orc::MinMaxOctree::BlockSize, tree.GetPointDimensions()[k] - 1);
    }
    else
    {
      tree.NodeBounds(0, node[k], k, x0, x1);
    }
    lo[k] = x0;
    hi[k] = x1;
  }
}

/// Check every pixel's ray against every node that is not transparent (the blocks if `blocks`);
/// `tight` where every node lies in front of the eye (else no pixel has a bound).
Tally CheckBounds(
  const orc::RayCamera& camera, const orc::MinMaxOctree& tree, bool blocks, bool tight, int w, int h)
{
  orc::PixelEntryBounds bounds, allAtOnce; // tiles tested on demand; bands tested in parallel
  bounds.Prepare(camera, tree, w, h, true);
  allAtOnce.Prepare(camera, tree, w, h, false);
  EXPECT_EQ(bounds.GetLevel(), blocks ? -1 : 0) << "the head's bone nodes are few enough to test each";
  EXPECT_EQ(allAtOnce.GetNumberOfBoxes(), bounds.GetNumberOfBoxes());
  const orc::MinMaxOctree::NodeGrid& leaves = blocks
    ? static_cast<const orc::MinMaxOctree::NodeGrid&>(tree.GetOccupancy())
    : tree.GetLevel(0);
  Tally tally;
  // The boxes of the nodes that are not transparent, as they are and widened by BoxMargin.
  std::vector<std::array<double, 6>> boxes, widenedBoxes;
  for (int c = 0; c < leaves.Dims[2]; ++c)
    for (int b = 0; b < leaves.Dims[1]; ++b)
      for (int a = 0; a < leaves.Dims[0]; ++a)
      {
        if (leaves.State[leaves.Index(a, b, c)] != orc::NodeState::Transparent)
        {
          const int node[3] = { a, b, c };
          std::array<double, 6> box;
          NodeBox(tree, blocks ? -1 : 0, node, box.data(), box.data() + 3);
          boxes.push_back(box);
          for (int k = 0; k < 3; ++k)
          {
            box[k] -= orc::PixelEntryBounds::BoxMargin;
            box[3 + k] += orc::PixelEntryBounds::BoxMargin;
          }
          widenedBoxes.push_back(box);
        }
      }
  for (int j = 0; j < h; ++j)
  {
    for (int i = 0; i < w; ++i)
    {
      const orc::Ray ray = camera.PixelRay(i, j);
      double first = HUGE_VAL, widened = HUGE_VAL; // into the boxes, and into them widened
      for (std::size_t n = 0; n < boxes.size(); ++n)
      {
        first = std::min(first, EntryIntoBox(ray, boxes[n].data(), boxes[n].data() + 3));
        widened = std::min(widened, EntryIntoBox(ray, widenedBoxes[n].data(), widenedBoxes[n].data() + 3));
      }
      const double bound = bounds.At(i, j);
      EXPECT_EQ(allAtOnce.At(i, j), bound) << "pixel " << i << "," << j;
      EXPECT_LE(bound, first) << "pixel " << i << "," << j;
      if (!tight)
      {
        EXPECT_EQ(bound, -HUGE_VAL) << "pixel " << i << "," << j;
      }
      else if (widened > 0.0)
      {
        // Tight: where the ray enters the boxes as widened against rounding (BoxMargin), to
        // rounding, or +infinity exactly where it misses them all.
        EXPECT_GE(bound, widened == HUGE_VAL ? HUGE_VAL : widened - 1e-12 * widened) << "pixel " << i << "," << j;
      }
      tally.Hit += first < HUGE_VAL ? 1 : 0;
      tally.Missed += first == HUGE_VAL ? 1 : 0;
      tally.Culled += first == HUGE_VAL && bound == HUGE_VAL ? 1 : 0;
      tally.Grazed += first == HUGE_VAL && widened < HUGE_VAL ? 1 : 0;
    }
  }
  // The nodes are joined into boxes of several a side, not tested one by one (nor in runs of up to
  // 4 along x only: those hold at most 4 nodes a box).
  std::cout << "nodes that are not transparent " << boxes.size() << ", boxes tested "
            << bounds.GetNumberOfBoxes() << "\n";
  if (tight)
  {
    EXPECT_LT(bounds.GetNumberOfBoxes() * 4, boxes.size());
  }
  return tally;
}


} // namespace

class PixelEntryBoundsTest : public testing::TestWithParam<bool>
{
};

TEST_P(PixelEntryBoundsTest, LieJustBeforeEveryNodeThatIsNotTransparentFromAnyView)
{
  vtkSmartPointer<vtkImageData> head = orctest::ReadDataset("cthead");
  ASSERT_TRUE(head) << "run Data/fetch_data.py first (data folder " << orctest::DataDirectory() << ")";
  const bool blocks = GetParam();
  orc::MinMaxOctree tree;
  BoneOctree(head, blocks, tree);
  const double origin[3] = { 0, 0, 0 };
  double spacing[3];
  head->GetSpacing(spacing);
  const double indexToWorld[9] = { spacing[0], 0, 0, 0, spacing[1], 0, 0, 0, spacing[2] };
  const int w = 96, h = 80;

  vtkSmartPointer<vtkCamera> outside = orctest::FramingCamera(head, 30, 15, double(w) / h);
  vtkSmartPointer<vtkCamera> parallel = orctest::FramingCamera(head, -60, 5, double(w) / h);
  parallel->ParallelProjectionOn();
  parallel->SetParallelScale(90.0);
  vtkNew<vtkCamera> inside; // in the middle of the skull, looking at its side
  inside->SetPosition(122, 122, 80);
  inside->SetFocalPoint(300, 140, 90);
  inside->SetViewUp(0, 0, 1);
  inside->SetViewAngle(60);
  for (vtkCamera* view : { outside.Get(), parallel.Get(), inside.Get() })
  {
    SCOPED_TRACE(testing::Message() << "camera at " << view->GetPosition()[0] << ","
                                    << view->GetPosition()[1] << "," << view->GetPosition()[2]);
    orc::RayCamera camera;
    ASSERT_TRUE(camera.Configure(orctest::ViewOf(view), w, h, origin, indexToWorld));
    const Tally tally = CheckBounds(camera, tree, blocks, view != inside.Get(), w, h);
    std::cout << "rays meeting bone leaves " << tally.Hit << ", missing them " << tally.Missed
              << ", of which culled " << tally.Culled << ", grazing one " << tally.Grazed << "\n";
    EXPECT_GT(tally.Hit, w * h / 10) << "the view sees the skull";
    if (view != inside.Get())
    {
      EXPECT_GT(tally.Missed, w * h / 20);
      EXPECT_EQ(tally.Culled + tally.Grazed, tally.Missed) << "every pixel that sees nothing gets no ray";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(OccupancyBlocksAndLeaves, PixelEntryBoundsTest, testing::Bool(),
  [](const testing::TestParamInfo<bool>& info) { return info.param ? "Blocks" : "Leaves"; });
